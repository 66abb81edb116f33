#!/usr/bin/env bash
# The README's test command: everything a change must pass.
#   1. toolchain/setup-host.sh           (installs missing Debian packages; silent otherwise)
#   2. host Release: configure, build, ctest (with one SIL flight under valgrind memcheck)
#                                                                      -> build/
#   3. armhf (Snapdragon Flight) cross build, ctest under qemu-arm     -> build-armhf/
#   4. sanitize: clang, AddressSanitizer + UndefinedBehaviorSanitizer build of the unit and SIL
#      suites, ctest, with each libFuzzer target for a bounded number of runs
#                                                                      -> build-sanitize/
#   (aarch64 cross build, ctest under qemu-aarch64 -> build-aarch64/: on demand, see below)
# Stops at the first failing step with a message naming it; prints one summary line at the end.
#
# Environment (all optional):
#   PAMPC_JOBS=2            parallel build/test jobs (the reference machine has 2 cores)
#   PAMPC_BUILD_PREFIX=build  build dirs are <prefix>, <prefix>-armhf, <prefix>-sanitize, ...
#   PAMPC_TARGETS="host armhf sanitize"  which builds to run; add aarch64 for the 64-bit ARM
#     build. It is out of the default run since issue 14: the board is ARMv7 (armhf, run by
#     default), aarch64 is no product target, and its clean build plus suites took 11 of the
#     37 minutes of CI (docs/building.md).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${root}"

jobs="${PAMPC_JOBS:-2}"
prefix="${PAMPC_BUILD_PREFIX:-build}"
targets="${PAMPC_TARGETS:-host armhf sanitize}"
t_start=$(date +%s)
# The sanitizer build's tests: the first report fails the test (halt), leaks included.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
summary=()

elapsed() {  # seconds since $1, as 3m07s
  local s=$(($(date +%s) - $1))
  printf '%dm%02ds' $((s / 60)) $((s % 60))
}

fail() {  # step, exit code, [log file]
  echo
  echo "test-all: FAILED at step '$1' (exit $2) after $(elapsed "${t_start}")."
  if [[ -n "${3:-}" && -f "$3" ]]; then
    echo "test-all: last lines of $3:"
    tail -n 60 "$3" | sed 's/^/  | /'
    echo "test-all: full log: $3"
  fi
  [[ ${#summary[@]} -gt 0 ]] && echo "test-all: passed before that: ${summary[*]}"
  exit "$2"
}

# Runs a quiet step (configure, build): output to a log, shown when it fails.
quiet_step() {  # name, log, command...
  local name="$1" log="$2"
  shift 2
  echo "==> ${name}"
  mkdir -p "$(dirname "${log}")"
  local rc=0
  "$@" > "${log}" 2>&1 || rc=$?
  [[ ${rc} -eq 0 ]] || fail "${name}" "${rc}" "${log}"
}

# Runs ctest (output shown), records the number of tests.
test_step() {  # name, build dir
  local name="$1" dir="$2" log="$2/test-all-ctest.log" rc=0
  echo "==> ${name}"
  ctest --test-dir "${dir}" --output-on-failure -j "${jobs}" --timeout 900 --no-tests=error \
    2>&1 | tee "${log}" || rc=$?
  [[ ${rc} -eq 0 ]] || fail "${name}" "${rc}"
  local n
  n=$(sed -n 's/.*tests passed, 0 tests failed out of \([0-9]*\).*/\1/p' "${log}" | tail -n 1)
  summary+=("${name%% *}: ${n:-?} tests")
}

build_and_test() {  # label, preset, build dir
  local label="$1" preset="$2" dir="$3" t0
  t0=$(date +%s)
  quiet_step "${label} configure (${dir})" "${dir}/test-all-configure.log" \
    cmake --preset "${preset}" -B "${dir}"
  quiet_step "${label} build" "${dir}/test-all-build.log" \
    cmake --build "${dir}" -j "${jobs}"
  rm -f "${dir}/board-report.txt"  # board build report (tests/board, armhf): written by ctest
  test_step "${label} tests" "${dir}"
  # ctest shows a passing test's output only on failure: print the board report here.
  if [[ -s "${dir}/board-report.txt" ]]; then cat "${dir}/board-report.txt"; fi
  summary[${#summary[@]} - 1]+=" ($(elapsed "${t0}"))"
}

echo "==> setup-host"
rc=0
bash toolchain/setup-host.sh || rc=$?
[[ ${rc} -eq 0 ]] || fail "setup-host" "${rc}"

for t in ${targets}; do
  case "${t}" in
    host) build_and_test "host" host-release "${prefix}" ;;
    armhf) build_and_test "armhf" armhf "${prefix}-armhf" ;;
    sanitize) build_and_test "sanitize" host-sanitize "${prefix}-sanitize" ;;
    aarch64) build_and_test "aarch64" aarch64 "${prefix}-aarch64" ;;
    *) fail "argument check: unknown target '${t}' in PAMPC_TARGETS" 2 ;;
  esac
done

echo
echo "test-all: PASSED: ${summary[*]}; total $(elapsed "${t_start}")"
