#!/usr/bin/env bash
# Instructions per SQP-RTI phase (prepare = shift + linearise + QP prepare; feedback = QP solve +
# step; total = both) for the armhf pampc-timing under qemu-arm, counted by our TCG plugin
# (toolchain/qemu-plugin/, libpampc_insn_count.so), next to the host build counted by callgrind.
# valgrind cannot run ARM code on an x86 host; qemu's plugin counts the guest (ARM) instructions
# the emulator executes, which is deterministic for a given binary and input, like callgrind.
#
# Method (the same for every column): pampc-timing --shadow-phase PHASE copies the OCP and the
# solver each tick and runs PHASE once more on the copy; --shadow-phase none does the copies only.
# So I(PHASE, K) - I(none, K) is PHASE's instructions over K ticks. Start-up and argument parsing
# cancel by also taking differences between K = N and K = 2N ticks:
#   per tick = [(I(PHASE,2N) - I(none,2N)) - (I(PHASE,N) - I(none,N))] / N   (ticks N+1 .. 2N)
# and total - (prepare + feedback) is printed as a check: a few instructions per tick at most
# (total runs both copies in one tick; alignment-dependent library paths differ by a handful of
# instructions; callgrind shows the same), i.e. ~1e-5 of the tick.
# pampc-timing reads its mode flags as volatile (no loop unswitching into per-mode versions) and
# starts on a fixed stack offset. The counts are identical run to run for the same binary,
# arguments and environment. Measured, not understood: on armhf the count of the copies-only
# work still moves by ~2-4 instructions per tick with the size of the environment (-E PAD=x),
# so compare columns counted with the same environment; it is ~1e-5 of a tick.
#
# usage: toolchain/timing/instructions-armhf.sh [--arm-binary PATH] [--host-binary PATH]
#          [--plugin PATH] [--iterations N] [--horizon-nodes N] [--reference hover|circle]
#          [--perception on|off] [--columns LIST] [--json]
#   --columns: comma list of armhf-float, armhf-double (qemu-arm + plugin), host-double
#     (callgrind), host-double-qemu (qemu-x86_64 + plugin: checks the plugin against callgrind).
#     Default: every column whose binary / tool is there.
#   --arm-binary: the cross-built pampc-timing (default build-timing2-armhf/toolchain/timing/...)
#   --host-binary, --plugin: from the host build (default build-timing2/...)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
arm_binary="${repo}/build-timing2-armhf/toolchain/timing/pampc-timing"
host_binary="${repo}/build-timing2/toolchain/timing/pampc-timing"
plugin="${repo}/build-timing2/toolchain/timing/qemu-plugin/libpampc_insn_count.so"
sysroot=/usr/arm-linux-gnueabihf
iterations=50
nodes=20
reference=hover
perception=on
columns=""
json=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --arm-binary) arm_binary="$2"; shift 2 ;;
    --host-binary) host_binary="$2"; shift 2 ;;
    --plugin) plugin="$2"; shift 2 ;;
    --iterations) iterations="$2"; shift 2 ;;
    --horizon-nodes) nodes="$2"; shift 2 ;;
    --reference) reference="$2"; shift 2 ;;
    --perception) perception="$2"; shift 2 ;;
    --columns) columns="$2"; shift 2 ;;
    --json) json=1; shift ;;
    -h|--help) sed -n "2,$(( $(grep -n '^set -euo' "$0" | cut -d: -f1) - 1 ))p" "$0"; exit 0 ;;
    *) echo "instructions-armhf.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ "${iterations}" =~ ^[1-9][0-9]*$ ]] || { echo "instructions-armhf.sh: --iterations N > 0" >&2; exit 2; }

if [[ -z "${columns}" ]]; then
  [[ -x "${arm_binary}" && -f "${plugin}" ]] && command -v qemu-arm >/dev/null &&
    columns="armhf-float,armhf-double"
  [[ -x "${host_binary}" ]] && command -v valgrind >/dev/null && columns="${columns:+${columns},}host-double"
  [[ -n "${columns}" ]] || { echo "instructions-armhf.sh: no binary / counter found (see --help)" >&2; exit 1; }
fi

tmp="$(mktemp -d)"
trap 'rm -rf "${tmp}"' EXIT

# count COLUMN PHASE K -> prints the guest instruction count of one whole run
count() {
  local column="$1" phase="$2" k="$3" log="${tmp}/run.log" scalar
  scalar="${column##*-}"
  [[ "${scalar}" == qemu ]] && scalar=double
  local args=(--shadow-phase "${phase}" --iterations "${k}" --horizon-nodes "${nodes}"
              --scalar "${scalar}" --reference "${reference}" --perception "${perception}")
  rm -f "${log}" "${tmp}/cg.out"
  case "${column}" in
    armhf-*)
      [[ -x "${arm_binary}" ]] || { echo "instructions-armhf.sh: no ${arm_binary}" >&2; return 1; }
      [[ -f "${plugin}" ]] || { echo "instructions-armhf.sh: no plugin ${plugin}" >&2; return 1; }
      qemu-arm -L "${sysroot}" -plugin "${plugin}" -d plugin -D "${log}" \
        "${arm_binary}" "${args[@]}" >"${tmp}/stdout" 2>"${tmp}/stderr" ||
        { cat "${tmp}/stderr" >&2; return 1; } ;;
    host-double-qemu)
      qemu-x86_64 -plugin "${plugin}" -d plugin -D "${log}" \
        "${host_binary}" "${args[@]}" >"${tmp}/stdout" 2>"${tmp}/stderr" ||
        { cat "${tmp}/stderr" >&2; return 1; } ;;
    host-double)
      valgrind --tool=callgrind --callgrind-out-file="${tmp}/cg.out" \
        "${host_binary}" "${args[@]}" >"${tmp}/stdout" 2>"${tmp}/stderr" ||
        { cat "${tmp}/stderr" >&2; return 1; }
      awk '/^(summary|totals):/ {print $2; exit}' "${tmp}/cg.out"
      return 0 ;;
    *) echo "instructions-armhf.sh: unknown column ${column}" >&2; return 1 ;;
  esac
  grep -q "shadow phase ${phase}, ${k} ticks" "${tmp}/stdout" ||
    { echo "instructions-armhf.sh: ${column}: pampc-timing did not run ${k} ticks:" >&2;
      cat "${tmp}/stdout" "${tmp}/stderr" >&2; return 1; }
  sed -n 's/^pampc_insn_count: guest_instructions=\([0-9][0-9]*\)$/\1/p' "${log}"
}

declare -A per_tick check emulated
IFS=',' read -r -a cols <<<"${columns}"
for c in "${cols[@]}"; do
  declare -A I=()
  for phase in none prepare feedback total; do
    for k in "${iterations}" "$((2 * iterations))"; do
      v="$(count "${c}" "${phase}" "${k}")" || exit 1
      [[ "${v}" =~ ^[0-9]+$ ]] || { echo "instructions-armhf.sh: ${c}: no count for ${phase} K=${k}" >&2; exit 1; }
      I[${phase},${k}]="${v}"
    done
  done
  # "EMULATED" from pampc-timing itself (the last run's stderr)
  emulated[${c}]=false
  grep -q "EMULATED" "${tmp}/stderr" && emulated[${c}]=true
  declare -A raw=()
  for phase in prepare feedback total; do
    raw[${phase}]=$(( (I[${phase},$((2 * iterations))] - I[none,$((2 * iterations))]) - (I[${phase},${iterations}] - I[none,${iterations}]) ))
    per_tick[${c},${phase}]=$(( (raw[${phase}] + iterations / 2) / iterations ))
  done
  check[${c}]=$(( raw[total] - raw[prepare] - raw[feedback] ))
  unset I raw
done

counter_of() { case "$1" in host-double) echo callgrind ;; host-double-qemu) echo qemu-x86_64-plugin ;; *) echo qemu-arm-plugin ;; esac; }
if [[ ${json} -eq 1 ]]; then
  printf '{"iterations": %d, "ticks_counted": "%d..%d", "horizon_nodes": %d, "reference": "%s", "perception": "%s", "columns": [' \
    "${iterations}" "$((iterations + 1))" "$((2 * iterations))" "${nodes}" "${reference}" "${perception}"
  sep=""
  for c in "${cols[@]}"; do
    printf '%s\n  {"column": "%s", "counter": "%s", "prepare_instructions": %d, "feedback_instructions": %d, "total_instructions": %d, "total_minus_sum": %d, "emulated": %s}' \
      "${sep}" "${c}" "$(counter_of "${c}")" "${per_tick[${c},prepare]}" "${per_tick[${c},feedback]}" \
      "${per_tick[${c},total]}" "${check[${c}]}" "${emulated[${c}]}"
    sep=","
  done
  printf '\n]}\n'
else
  echo "instructions per RTI tick (mean of ticks $((iterations + 1))..$((2 * iterations)); runs of ${iterations} and $((2 * iterations)) ticks differenced)"
  echo "N = ${nodes}, ${reference}, perception ${perception}"
  printf '  %-17s %-19s %12s %12s %12s %8s\n' column counter prepare feedback total check
  for c in "${cols[@]}"; do
    printf '  %-17s %-19s %12d %12d %12d %8d\n' "${c}" "$(counter_of "${c}")" "${per_tick[${c},prepare]}" \
      "${per_tick[${c},feedback]}" "${per_tick[${c},total]}" "${check[${c}]}"
  done
  echo "  (check = total - prepare - feedback over all counted ticks: a few per tick at most)"
fi
