#!/usr/bin/env bash
# Every struct of the IDL is @final (docs/topics.md, "Wire contract"): Fast DDS 2.9 writes plain
# XCDR1 whatever the annotation, and another DDS implementation that defaults to appendable
# (XCDR2 only) silently matches nothing. Names each struct without the annotation.
set -euo pipefail
idl=${1:?usage: idl-extensibility-check.sh FILE.idl}
bad=$(grep -nE '^[[:space:]]*(@[a-z_]+(\([^)]*\))?[[:space:]]+)*struct[[:space:]]' "$idl" |
  grep -vE '@final[[:space:]]+struct[[:space:]]' || true)
structs=$(grep -cE '(^|[[:space:]])struct[[:space:]]+[A-Za-z_]+[[:space:]]*\{' "$idl" || true)
if [[ -n $bad ]]; then
  echo "$idl: struct without @final (state the extensibility, see docs/topics.md):"
  echo "$bad"
  exit 1
fi
if [[ $structs -eq 0 ]]; then
  echo "$idl: no struct found"
  exit 1
fi
echo "$idl: all $structs structs @final"
