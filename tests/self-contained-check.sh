#!/usr/bin/env bash
# Fails if any tracked file names a path outside the repository: a user's clone has nothing
# beside it, so the build, the tests, the demo and the docs must find everything inside.
set -euo pipefail
cd "$1"
git rev-parse --is-inside-work-tree >/dev/null 2>&1 || { echo "not a git checkout: skipped"; exit 77; }
# A relative path that climbs out of the repository root into a sibling folder (the reference
# material beside a developer's checkout: shared, data or seed one level up).
hits=$(git grep -nIE '(^|[^.[:alnum:]_])\.\./(shared|data|seed)(/|\b)' -- . ':!tests/self-contained-check.sh' || true)
if [[ -n $hits ]]; then
  echo "paths outside the repository:"
  echo "$hits"
  exit 1
fi
[[ -f tests/data/contact/exact-ab1.csv && -f tests/data/README.md ]] || {
  echo "tests/data: the reference data or its provenance is missing"
  exit 1
}
echo "no tracked file reads from outside the repository; reference data in tests/data"
