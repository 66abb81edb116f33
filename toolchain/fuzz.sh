#!/usr/bin/env bash
# Runs one libFuzzer target for longer than the test command does.
#   bash toolchain/fuzz.sh TARGET [SECONDS=600] [RUNS]   (RUNS: stop after that many executions)
#   TARGET: fuzz_board_params | fuzz_scenario | fuzz_mavlink | fuzz_controller
#   PAMPC_FUZZ_PRESET=host-fuzz (default: clang -O2, ASan + UBSan, edge coverage only, in
#     build-fuzz/; fuzz_controller runs ~7x faster than in the test command's build) or
#     host-sanitize (the test command's build: -O1, every comparison traced too, build-sanitize/)
# Configures and builds that preset's build for the target if needed. The corpus grows in
# BUILD/fuzz-corpus/TARGET across runs (the committed seeds are read only); a crash is saved as
# BUILD/fuzz-artifacts/TARGET-crash-*, and the last line says how many executions ran and how
# long. Exit status: libFuzzer's (0 = nothing found).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${1:?usage: toolchain/fuzz.sh TARGET [SECONDS]}"
seconds="${2:-600}"
runs_arg=()
[[ -n "${3:-}" ]] && runs_arg=(-runs="$3")
case "${target}" in
  fuzz_board_params) seeds="${root}/toolchain/board" ;;
  fuzz_scenario) seeds="${root}/sim/scenarios" ;;
  fuzz_mavlink) seeds="${root}/tests/fuzz/seeds/mavlink" ;;
  fuzz_controller) seeds="${root}/tests/fuzz/seeds/controller" ;;
  *) echo "fuzz.sh: unknown target '${target}'" >&2; exit 2 ;;
esac
preset="${PAMPC_FUZZ_PRESET:-host-fuzz}"
case "${preset}" in
  host-fuzz) build="${root}/build-fuzz" ;;
  host-sanitize) build="${root}/build-sanitize" ;;
  *) echo "fuzz.sh: PAMPC_FUZZ_PRESET must be host-fuzz or host-sanitize, not '${preset}'" >&2; exit 2 ;;
esac
[[ -f "${build}/CMakeCache.txt" ]] || cmake --preset "${preset}" -S "${root}" >/dev/null
cmake --build "${build}" -j "${PAMPC_JOBS:-2}" --target "${target}" >/dev/null
corpus="${build}/fuzz-corpus/${target}"
mkdir -p "${corpus}" "${build}/fuzz-artifacts"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
t0=$(date +%s)
rc=0
"${build}/tests/fuzz/${target}" -max_total_time="${seconds}" "${runs_arg[@]}" -max_len=4096 -print_final_stats=1 \
  -artifact_prefix="${build}/fuzz-artifacts/${target}-" "${corpus}" "${seeds}" \
  2> "${build}/fuzz-artifacts/${target}.log" || rc=$?
runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "${build}/fuzz-artifacts/${target}.log" | tail -n 1)
echo "fuzz.sh: ${target} (${preset}): ${runs:-?} executions in $(($(date +%s) - t0)) s, exit ${rc}" \
     "(log: ${build}/fuzz-artifacts/${target}.log)"
exit "${rc}"
