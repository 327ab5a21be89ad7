#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (ASan + UBSan, libraries instrumented
# for coverage) in a separate build directory and runs each for SECONDS seconds.
#
#   tests/fuzz/run-fuzzers.sh [SECONDS] [TARGET...]
#
# Environment: BUILD_DIR (default <repo>/build-fuzz), WORK_DIR (default $BUILD_DIR/fuzz-work:
# grown corpora, crash artifacts, logs), JOBS (build parallelism, default 2), CXX (default
# clang++). The committed seed corpora in tests/fuzz/corpus/<target>/ are read, never written.
# Dictionaries of keys and column names are in tests/fuzz/dict/.
# Prints executions and crashes per target; exits 1 if any target crashed.
set -euo pipefail

SECONDS_PER_TARGET="${1:-60}"
shift || true
ALL_TARGETS=(fuzz_run_csv fuzz_scenario_yaml fuzz_vehicle_yaml fuzz_launch_yaml fuzz_contact_batch
  fuzz_mcap_reader fuzz_yaml_load)
if [[ $# -gt 0 ]]; then TARGETS=("$@"); else TARGETS=("${ALL_TARGETS[@]}"); fi

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "${HERE}/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-${REPO}/build-fuzz}"
WORK_DIR="${WORK_DIR:-${BUILD_DIR}/fuzz-work}"
JOBS="${JOBS:-2}"
CXX_BIN="${CXX:-clang++}"

# Libraries get coverage instrumentation (fuzzer-no-link) and the sanitizers; the fuzz targets
# add -fsanitize=fuzzer themselves. -O1 with assertions and libstdc++ bounds checks.
SAN_FLAGS="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined"
SAN_FLAGS+=" -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS"
cmake -S "${REPO}" -B "${BUILD_DIR}" -G Ninja \
  -DCMAKE_CXX_COMPILER="${CXX_BIN}" \
  -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS="${SAN_FLAGS}" \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DRAILTWIN_BUILD_FUZZERS=ON -DRAILTWIN_WITH_DDS=OFF \
  -DRAILTWIN_BUILD_TESTS=OFF -DRAILTWIN_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "${BUILD_DIR}" --target "${TARGETS[@]}" -j "${JOBS}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

declare -A RESULT
status=0
for t in "${TARGETS[@]}"; do
  exe="${BUILD_DIR}/tests/fuzz/${t}"
  seeds="${HERE}/corpus/${t}"
  corpus="${WORK_DIR}/corpus/${t}"
  artifacts="${WORK_DIR}/artifacts/${t}"
  log="${WORK_DIR}/${t}.log"
  dict_args=()
  max_len=4096
  case "${t}" in
    fuzz_run_csv) dict_args=(-dict="${HERE}/dict/run_csv.dict") ;;
    fuzz_scenario_yaml | fuzz_vehicle_yaml | fuzz_yaml_load) dict_args=(-dict="${HERE}/dict/yaml_config.dict") ;;
    fuzz_launch_yaml) dict_args=(-dict="${HERE}/dict/launch_yaml.dict") ;;
    fuzz_contact_batch) dict_args=(-dict="${HERE}/dict/contact_batch.dict") ;;
    # A recording's header alone carries the IDL schemas (about 15 kB each).
    fuzz_mcap_reader) max_len=65536 ;;
  esac
  mkdir -p "${corpus}" "${artifacts}"
  rm -f "${artifacts}"/crash-* "${artifacts}"/leak-* "${artifacts}"/timeout-* "${artifacts}"/oom-*
  echo "== ${t}: ${SECONDS_PER_TARGET} s (log ${log})"
  # Fork mode with -ignore_crashes keeps fuzzing after a finding, so every distinct input that
  # crashes within the time is kept under ${artifacts}.
  set +e
  "${exe}" "${corpus}" "${seeds}" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="${SECONDS_PER_TARGET}" -timeout=10 -rss_limit_mb=2048 -max_len="${max_len}" \
    -artifact_prefix="${artifacts}/" "${dict_args[@]}" >"${log}" 2>&1
  rc=$?
  set -e
  execs="$(grep -oE '^#[0-9]+:' "${log}" | tail -1 | tr -d '#:')"
  counters="$(grep -oE 'oom/timeout/crash: [0-9]+/[0-9]+/[0-9]+' "${log}" | tail -1 |
    awk '{print $2}')"
  saved="$(find "${artifacts}" -type f | wc -l)"
  RESULT[$t]="${execs:-?} ${counters:-?/?/?} ${saved} ${rc}"
  if [[ "${saved}" -gt 0 ]]; then status=1; fi
done

printf '\n%-20s %8s %12s %18s %10s\n' target seconds executions oom/timeout/crash artifacts
for t in "${TARGETS[@]}"; do
  read -r execs counters saved rc <<<"${RESULT[$t]}"
  printf '%-20s %8s %12s %18s %10s\n' "${t}" "${SECONDS_PER_TARGET}" "${execs}" "${counters}" \
    "${saved}"
done
if [[ ${status} -ne 0 ]]; then
  echo "findings: inputs under ${WORK_DIR}/artifacts/<target>/ (reproduce: <fuzzer> <file>)"
fi
exit ${status}
