#!/usr/bin/env bash
# Instructions per SQP-RTI phase (prepare = shift + linearise + QP prepare; feedback = QP solve +
# step; total), counted by valgrind's callgrind: deterministic for a given binary and inputs,
# unlike wall time. Uses pampc-timing's --callgrind-phase, which toggles collection around the
# chosen phase of the K measured ticks only (initialisation is not counted); the count is / K.
# For the armhf build (qemu-arm, our TCG plugin) and a like-for-like host column see
# instructions-armhf.sh (same phases, counted by differences of --shadow-phase runs).
#
# usage: toolchain/timing/instructions.sh [--binary PATH] [--build-dir DIR] [--iterations K]
#          [--horizon-nodes N] [--scalar float|double] [--reference hover|circle]
#          [--perception on|off] [--json]
# Without --binary it configures and builds a PORTABLE Release pampc-timing (plain -O3, no
# -march=native: valgrind cannot run AVX-512 code, and counts must compare like for like).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
binary=""
build_dir="${repo}/build-callgrind"
iterations=200
nodes=20
scalar=double
reference=hover
perception=on
json=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --binary) binary="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --iterations) iterations="$2"; shift 2 ;;
    --horizon-nodes) nodes="$2"; shift 2 ;;
    --scalar) scalar="$2"; shift 2 ;;
    --reference) reference="$2"; shift 2 ;;
    --perception) perception="$2"; shift 2 ;;
    --json) json=1; shift ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "instructions.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

command -v valgrind >/dev/null || { echo "instructions.sh: valgrind not found" >&2; exit 1; }

if [[ -z "${binary}" ]]; then
  cmake -S "${repo}" -B "${build_dir}" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_FLAGS_RELEASE="-O3 -DNDEBUG" -DCMAKE_CXX_FLAGS="" \
    -DPAMPC_BUILD_TESTS=OFF -DPAMPC_BUILD_SIM=OFF -DPAMPC_BUILD_BENCH=OFF >/dev/null
  cmake --build "${build_dir}" -j2 --target pampc-timing >/dev/null
  binary="${build_dir}/toolchain/timing/pampc-timing"
  if grep -q -- "-march=native" "${build_dir}/compile_commands.json" 2>/dev/null; then
    echo "instructions.sh: the build uses -march=native; counts would not be portable" >&2
    exit 1
  fi
fi
[[ -x "${binary}" ]] || { echo "instructions.sh: no executable ${binary}" >&2; exit 1; }

tmp="$(mktemp -d)"
trap 'rm -rf "${tmp}"' EXIT
declare -A per_tick
for phase in prepare feedback total; do
  out="${tmp}/callgrind.${phase}"
  valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="${out}" \
    "${binary}" --iterations "${iterations}" --horizon-nodes "${nodes}" --scalar "${scalar}" \
    --reference "${reference}" --perception "${perception}" --callgrind-phase "${phase}" \
    >/dev/null 2>"${tmp}/valgrind.${phase}.log" ||
    { cat "${tmp}/valgrind.${phase}.log" >&2; exit 1; }
  ir="$(awk '/^(summary|totals):/ {print $2; exit}' "${out}")"
  [[ -n "${ir}" ]] || { echo "instructions.sh: no count in ${out}" >&2; exit 1; }
  per_tick[${phase}]=$(( ir / iterations ))
done

if [[ ${json} -eq 1 ]]; then
  printf '{"prepare_instructions": %d, "feedback_instructions": %d, "total_instructions": %d, ' \
    "${per_tick[prepare]}" "${per_tick[feedback]}" "${per_tick[total]}"
  printf '"iterations": %d, "horizon_nodes": %d, "scalar": "%s", "reference": "%s", "perception": "%s"}\n' \
    "${iterations}" "${nodes}" "${scalar}" "${reference}" "${perception}"
else
  echo "instructions per RTI tick (callgrind, ${iterations} ticks, N = ${nodes}, ${scalar}, ${reference}, perception ${perception})"
  echo "  binary: ${binary}"
  printf '  prepare   %10d\n  feedback  %10d\n  total     %10d\n' \
    "${per_tick[prepare]}" "${per_tick[feedback]}" "${per_tick[total]}"
fi
