#!/usr/bin/env bash
# The feedback phase's worst case over the adversarial set (pampc-timing --adversarial,
# adversarial_set.hpp), as the markdown of docs/worst-case.md:
#   1. wall time on this host, double and float: per family the median and the maximum over the
#      seeds (each case the minimum of 5 runs), the most working-set changes / interior-point
#      iterations, fallbacks and unusable statuses;
#   2. instructions of each family's worst case (by wall time): host by callgrind
#      (--callgrind-phase feedback), armhf float by qemu-arm and our TCG plugin, as the difference
#      of the case with and without its feedback (FAMILY:SEED:1 - FAMILY:SEED:0).
#
# usage: toolchain/timing/worst_case.sh [--host-binary PATH] [--arm-binary PATH] [--plugin PATH]
#          [--seeds S] [--horizon-nodes N]
#   defaults: build/ and build-armhf/ pampc-timing, build/'s plugin, 50 seeds, N = 20.
#   The armhf column is left out (and said so) when the cross binary, qemu-arm or the plugin is
#   missing: cmake --build build-armhf --target pampc-timing builds the binary.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
host_binary="${repo}/build/toolchain/timing/pampc-timing"
arm_binary="${repo}/build-armhf/toolchain/timing/pampc-timing"
plugin="${repo}/build/toolchain/timing/qemu-plugin/libpampc_insn_count.so"
seeds=50
nodes=20
while [[ $# -gt 0 ]]; do
  case "$1" in
    --host-binary) host_binary="$2"; shift 2 ;;
    --arm-binary) arm_binary="$2"; shift 2 ;;
    --plugin) plugin="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --horizon-nodes) nodes="$2"; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "worst_case.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -x "${host_binary}" ]] || { echo "worst_case.sh: no executable ${host_binary}" >&2; exit 1; }
command -v valgrind >/dev/null || { echo "worst_case.sh: valgrind not found" >&2; exit 1; }
have_arm=0
[[ -x "${arm_binary}" && -f "${plugin}" ]] && command -v qemu-arm >/dev/null && have_arm=1

tmp="$(mktemp -d)"
trap 'rm -rf "${tmp}"' EXIT

callgrind_count() {  # scalar case
  valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="${tmp}/cg" \
    "${host_binary}" --adversarial-case "$2" --scalar "$1" --horizon-nodes "${nodes}" \
    --callgrind-phase feedback >/dev/null 2>"${tmp}/cg.log" || true
  awk '/^(summary|totals):/ {print $2; exit}' "${tmp}/cg"
}

qemu_count() {  # case (float), with :1 or :0
  qemu-arm -L /usr/arm-linux-gnueabihf -plugin "${plugin}" -d plugin -D "${tmp}/q.log" \
    "${arm_binary}" --adversarial-case "$1" --scalar float --horizon-nodes "${nodes}" \
    >/dev/null 2>&1 || true
  sed -n 's/^pampc_insn_count: guest_instructions=\([0-9][0-9]*\)$/\1/p' "${tmp}/q.log"
}

echo "Made by \`toolchain/timing/worst_case.sh --seeds ${seeds} --horizon-nodes ${nodes}\` on $(date -u +%Y-%m-%d)"
echo "at commit $(git -C "${repo}" rev-parse --short HEAD), $(nproc) cores ($(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -n 1))."
echo
for scalar in double float; do
  "${host_binary}" --adversarial --seeds "${seeds}" --scalar "${scalar}" --horizon-nodes "${nodes}" \
    --json > "${tmp}/${scalar}.json" || true
done
/usr/bin/python3 - "${tmp}" <<'EOF'
import json, sys
tmp = sys.argv[1]
for scalar in ("double", "float"):
    r = json.load(open("%s/%s.json" % (tmp, scalar)))
    print("| scalar | family | cases | feedback p50 (us) | feedback max (us) | worst seed | most working-set changes | most IPM iterations | fallbacks | unusable statuses |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for f in r["families"]:
        print("| %s | %s | %d | %.1f | %.1f | %d | %d | %d | %d | %d |" % (
            scalar, f["family"], f["cases"], f["feedback_p50_us"], f["feedback_max_us"],
            f["worst_seed"], f["max_active_set_iterations"], f["max_ipm_iterations"],
            f["fallbacks"], f["unusable"]))
    with open("%s/%s.worst" % (tmp, scalar), "w") as w:
        for f in r["families"]:
            w.write("%s:%d\n" % (f["family"], f["worst_seed"]))
    print()
    c = r["caps"]
    print("%s: caps %d working-set changes, %d interior-point iterations, %d polish rounds; worst "
          "feedback %.1f us (%s); caps held: %s; every usable command finite and within bounds: "
          "%s." % (scalar, c["active_set_iterations"], c["ipm_iterations"], c["polish_rounds"],
                   r["worst_feedback_us"], r["worst_case"], "yes" if r["caps_held"] else "NO",
                   "yes" if r["commands_ok"] else "NO"))
    print()
EOF
echo "Instructions of each family's worst case (one feedback):"
echo
echo "| family | double case | host double (callgrind) | float case | host float (callgrind) | armhf float (qemu-arm) |"
echo "|---|---|---|---|---|---|"
while read -r case_f; do
  case_d="$(grep "^${case_f%%:*}:" "${tmp}/double.worst")"
  d="$(callgrind_count double "${case_d}")"
  f="$(callgrind_count float "${case_f}")"
  a="not counted"
  if [[ ${have_arm} -eq 1 ]]; then
    with="$(qemu_count "${case_f}:1")"
    without="$(qemu_count "${case_f}:0")"
    [[ -n "${with}" && -n "${without}" ]] && a=$((with - without))
  fi
  echo "| ${case_f%%:*} | ${case_d#*:} | ${d} | ${case_f#*:} | ${f} | ${a} |"
done < "${tmp}/float.worst"
if [[ ${have_arm} -ne 1 ]]; then
  echo
  echo "(armhf: no cross-built pampc-timing, qemu-arm or plugin; not counted)"
fi
