#!/usr/bin/env bash
# Board build report of the cross-built pampc-board (run by ctest in the armhf build as
# BoardReport.*, so the README's test command prints it). Checks, each of which can fail:
#   binary     the unstripped and the stripped binary exist, are ELF executables for the target
#              machine, and the stripped one has no symbol table
#   size       text / data / bss of the stripped binary (target size tool); stripping must not
#              change them (it only drops what is not loaded)
#   needed     the shared libraries it needs (readelf -d NEEDED) are a subset of
#              libc, libm, libstdc++, libgcc_s, ld-linux (none: static, the default)
#   workspace  static RAM of the controller workspace: sizeof of each part, printed by a
#              cross-built program under the emulator, and nm -S of the unstripped binary: the
#              static app object (main()::flight_app) must be exactly sizeof(FlightApp)
#   stack      worst-case stack of one control tick, by stack painting (board_tick_stack_tests
#              under the emulator): the test must pass and every high-water mark be below
#              --stack-budget bytes (default 65536)
# and one figure that is reported, not checked (a cross-check of the painted figure):
#   static     GCC's -fcallgraph-info=su frames summed over the call tree of the tick
#              (toolchain/board/stack_callgraph.py over the build's .ci files)
#
# Usage: board-report.sh --binary FILE --stripped FILE --size TOOL --readelf TOOL --nm TOOL
#          [--emulator "qemu-arm -L SYSROOT"] --workspace-program FILE --stack-test FILE
#          [--callgraph-dir DIR] [--stack-budget BYTES] [--expect-fail CHECK] [--out FILE]
# --out FILE also writes the report there (toolchain/test-all.sh prints it after the armhf tests:
# ctest shows a passing test's output only with -V).
# Exit 0 when every check passes, 1 when one fails, 2 on a usage error.
# --expect-fail CHECK inverts it (the proof that a check can fail): exit 0 only when CHECK
# failed, 1 otherwise.
set -uo pipefail

binary="" stripped="" size_tool="" readelf="" nm_tool="" emulator="" workspace_prog=""
stack_test="" callgraph_dir="" stack_budget=65536 expect_fail="" out_file=""
allowed_needed="libc.so.6 libm.so.6 libstdc++.so.6 libgcc_s.so.1 ld-linux-armhf.so.3 ld-linux.so.3 ld-linux-aarch64.so.1"

usage() { sed -n '2,27p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  [[ $# -ge 2 ]] || usage
  case "$1" in
    --binary) binary="$2" ;;
    --stripped) stripped="$2" ;;
    --size) size_tool="$2" ;;
    --readelf) readelf="$2" ;;
    --nm) nm_tool="$2" ;;
    --emulator) emulator="$2" ;;
    --workspace-program) workspace_prog="$2" ;;
    --stack-test) stack_test="$2" ;;
    --callgraph-dir) callgraph_dir="$2" ;;
    --stack-budget) stack_budget="$2" ;;
    --expect-fail) expect_fail="$2" ;;
    --out) out_file="$2" ;;
    *) echo "board-report: unknown argument '$1'" >&2; usage ;;
  esac
  shift 2
done
for v in binary stripped size_tool readelf nm_tool workspace_prog stack_test; do
  [[ -n "${!v}" ]] || { echo "board-report: missing --${v//_/-}" >&2; usage; }
done
[[ "${stack_budget}" =~ ^[0-9]+$ ]] || { echo "board-report: --stack-budget must be bytes" >&2; exit 2; }
case "${expect_fail}" in ""|binary|size|needed|workspace|stack) ;; *) echo "board-report: unknown check '${expect_fail}'" >&2; exit 2 ;; esac

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ -n "${out_file}" ]]; then
  exec > >(tee "${out_file}") 2>&1
fi
failed=()
row() {  # check, status, text
  printf 'board-report: %-9s %-4s %s\n' "$1" "$2" "$3"
  [[ "$2" == FAIL ]] && failed+=("$1")
  return 0
}
# shellcheck disable=SC2086  # the emulator is a command line ("qemu-arm -L /usr/arm-linux-gnueabihf")
run_target() { ${emulator} "$@"; }

echo "board-report: ---- board build report: $(basename "${binary}") ----"

# ---- binary --------------------------------------------------------------------------------
machine=""
if [[ ! -f "${binary}" || ! -f "${stripped}" ]]; then
  row binary FAIL "missing: $( [[ -f "${binary}" ]] || echo "${binary} " )$( [[ -f "${stripped}" ]] || echo "${stripped}" )"
else
  header=$("${readelf}" -h "${stripped}" 2>&1)
  machine=$(sed -n 's/^ *Machine: *//p' <<< "${header}")
  type=$(sed -n 's/^ *Type: *\([A-Z]*\).*/\1/p' <<< "${header}")
  symtab=$("${readelf}" -S "${stripped}" 2>/dev/null | grep -c '\.symtab' || true)
  if [[ -z "${machine}" || ( "${type}" != EXEC && "${type}" != DYN ) ]]; then
    row binary FAIL "${stripped} is not an ELF executable: ${header%%$'\n'*}"
  elif [[ "${symtab}" -ne 0 ]]; then
    row binary FAIL "${stripped} still has a symbol table (not stripped)"
  else
    row binary OK "$(basename "${stripped}"): ELF ${type} for ${machine}, stripped, $(stat -c %s "${stripped}") B on disk (unstripped for debugging: $(basename "${binary}"), $(stat -c %s "${binary}") B)"
  fi
fi

# ---- size ----------------------------------------------------------------------------------
read_size() { "${size_tool}" -B "$1" 2>/dev/null | awk 'NR == 2 { print $1, $2, $3 }'; }
if [[ -f "${stripped}" && -f "${binary}" ]]; then
  s_stripped=$(read_size "${stripped}") s_full=$(read_size "${binary}")
  if [[ -z "${s_stripped}" ]]; then
    row size FAIL "${size_tool} cannot read ${stripped}"
  elif [[ "${s_stripped}" != "${s_full}" ]]; then
    row size FAIL "stripping changed text/data/bss: ${s_full} -> ${s_stripped}"
  else
    read -r text data bss <<< "${s_stripped}"
    row size OK "text ${text} B, data ${data} B, bss ${bss} B (stripped = unstripped; static RAM data+bss $((data + bss)) B)"
  fi
else
  row size FAIL "no binary to measure"
fi

# ---- needed --------------------------------------------------------------------------------
if [[ -f "${stripped}" ]]; then
  needed=$("${readelf}" -d "${stripped}" 2>/dev/null | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
  interp=$("${readelf}" -l "${stripped}" 2>/dev/null | sed -n 's/.*Requesting program interpreter: \(.*\)\]/\1/p')
  forbidden=""
  for lib in ${needed}; do
    [[ " ${allowed_needed} " == *" ${lib} "* ]] || forbidden+="${lib} "
  done
  if [[ -n "${forbidden}" ]]; then
    row needed FAIL "forbidden shared libraries: ${forbidden}(allowed: libc, libm, libstdc++, libgcc_s, ld-linux)"
  elif [[ -z "${needed}" && -z "${interp}" ]]; then
    row needed OK "none: statically linked (no interpreter, no NEEDED entries)"
  else
    glibc=$("${readelf}" -V "${stripped}" 2>/dev/null | grep -o 'GLIBC_[0-9.]*' | sort -t_ -k2 -V | tail -n 1)
    glibcxx=$("${readelf}" -V "${stripped}" 2>/dev/null | grep -o 'GLIBCXX_[0-9.]*' | sort -t_ -k2 -V | tail -n 1)
    row needed OK "${needed}(interpreter ${interp:-none}; newest symbol versions ${glibc:-none} ${glibcxx:-})"
  fi
else
  row needed FAIL "no binary to inspect"
fi

# ---- workspace -----------------------------------------------------------------------------
ws_out=$(run_target "${workspace_prog}" 2>&1); ws_rc=$?
app_bytes=$(awk '$1 == "workspace:" && $2 == "FlightApp" { print $3 }' <<< "${ws_out}")
if [[ ${ws_rc} -ne 0 || -z "${app_bytes}" ]]; then
  row workspace FAIL "${workspace_prog} failed (exit ${ws_rc}): ${ws_out}"
else
  parts=$(awk '$1 == "workspace:" && $2 != "FlightApp" && $2 != "horizon_capacity" && $3 ~ /^[0-9]+$/ { printf "%s%s %s B", sep, $2, $3; sep = ", " }' <<< "${ws_out}")
  scalar=$(awk '$1 == "workspace:" && $2 == "scalar" { print $3 }' <<< "${ws_out}")
  horizon=$(awk '$1 == "workspace:" && $2 == "horizon_capacity" { print $3 }' <<< "${ws_out}")
  nm_app=""
  if [[ -f "${binary}" ]]; then
    nm_hex=$("${nm_tool}" -S "${binary}" 2>/dev/null | awk '$4 == "_ZZ4mainE10flight_app" { print $2 }')
    [[ -n "${nm_hex}" ]] && nm_app=$((16#${nm_hex}))
  fi
  if [[ -z "${nm_app}" ]]; then
    row workspace FAIL "FlightApp<${scalar}> ${app_bytes} B, but main()::flight_app not found by nm -S in ${binary}"
  elif [[ "${nm_app}" -ne "${app_bytes}" ]]; then
    row workspace FAIL "sizeof(FlightApp<${scalar}>) = ${app_bytes} B but the binary's main()::flight_app is ${nm_app} B (scalar or horizon differ?)"
  else
    row workspace OK "FlightApp<${scalar}> (horizon capacity ${horizon}) ${app_bytes} B (= nm -S main()::flight_app); parts: ${parts}"
    echo "board-report:                largest static objects of the binary (nm -S, bytes):"
    "${nm_tool}" -S -C --size-sort "${binary}" 2>/dev/null | awk '$3 ~ /^[bBdD]$/' | tail -n 6 | sort -r |
      while read -r _ sz _ name; do printf 'board-report:                  %8d  %s\n' "$((16#${sz}))" "${name:0:100}"; done
  fi
fi

# ---- stack (painted) -----------------------------------------------------------------------
st_out=$(run_target "${stack_test}" 2>&1); st_rc=$?
st_lines=$(grep '^board-stack:' <<< "${st_out}")
if [[ -z "${st_lines}" ]]; then
  row stack FAIL "$(basename "${stack_test}") printed no figures (exit ${st_rc}): $(grep -E 'FAILED|Failure|error' <<< "${st_out}" | head -n 5 | tr '\n' ' ')"
else
  summary=$(awk -v budget="${stack_budget}" -v board="${scalar:-float}" '
    { for (i = 2; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
      key = f["scalar"]; txt[key] = txt[key] sep[key] f["phase"] " " f["high_water_bytes"] " B"; sep[key] = ", "
      if (f["high_water_bytes"] + 0 > max) { max = f["high_water_bytes"] + 0; where = f["scalar"] " " f["phase"] } }
    END { n = split("float double", order, " ")
          for (i = 1; i <= n; i++) if (order[i] in txt) printf "%s%s: %s; ", order[i], (order[i] == board ? " (board)" : ""), txt[order[i]]
          printf "| %d | %s | %s\n", max, where, (max < budget ? "ok" : "over") }' <<< "${st_lines}")
  IFS='|' read -r phases max_bytes max_where verdict <<< "${summary}"
  painted_board=$(awk -v s="${scalar:-float}" '{ for (i = 2; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
    if (f["scalar"] == s && f["high_water_bytes"] + 0 > m) m = f["high_water_bytes"] + 0 } END { print m + 0 }' <<< "${st_lines}")
  max_bytes="${max_bytes// /}"
  if [[ "${verdict}" == *over* ]]; then
    row stack FAIL "tick stack high-water ${max_bytes} B (${max_where# }) >= budget ${stack_budget} B; ${phases}"
  elif [[ ${st_rc} -ne 0 ]]; then
    row stack FAIL "$(basename "${stack_test}") failed (exit ${st_rc}): $(grep -E '^\[  FAILED  \]|Failure' <<< "${st_out}" | head -n 4 | tr '\n' ' '); ${phases}"
  else
    row stack OK "tick stack high-water by painting (${emulator:+under ${emulator%% *}, }${machine:-target}): ${phases}max ${max_bytes} B < budget ${stack_budget} B"
  fi
fi

# ---- static figure (reported) ---------------------------------------------------------------
if [[ -n "${callgraph_dir}" ]] && command -v /usr/bin/python3 >/dev/null 2>&1; then
  # The tick: FlightAppT<...>::controlTick as compiled into pampc-board. The HAL calls are
  # virtual: an indirect call is taken as the deepest of the board's HAL implementations.
  # GCC labels templates as "f(S) [with S = float; ...]": the board's scalar picks the copies.
  sc="${scalar:-float}"
  st_static=$(/usr/bin/python3 "${here}/board/stack_callgraph.py" \
    --entry "FlightAppT<.*>::controlTick\\(.*S = ${sc};" \
    --indirect "UdpBoardIo<S>::(latestEstimate|latestPoi|sendCommand)\\(.*S = ${sc}\\]" \
    --indirect 'MonotonicClock::now_ns\(' \
    --indirect "RingLogSink<S, N>::pushRecord\\(.*S = ${sc};" \
    --indirect "StandIn[A-Za-z]*<S>::[a-zA-Z]*\\(.*S = ${sc}\\]" \
    "${callgraph_dir}" 2>&1); sc_rc=$?
  bytes=$(sed -n 's/^stack-static: entry=.* bytes=\([0-9]*\) .*/\1/p' <<< "${st_static}" | head -n 1)
  if [[ ${sc_rc} -eq 0 && -n "${bytes}" ]]; then
    row static INFO "GCC -fcallgraph-info=su frames summed over the deepest call path from pampc-board's controlTick (${sc}): ${bytes} B (painted ${sc} max ${painted_board:-?} B, which includes the test's own frames)"
  else
    row static INFO "not available (${st_static%%$'\n'*})"
  fi
  sed 's/^stack-static:/board-report:               /' <<< "${st_static}" | tail -n +2
fi

if [[ -n "${expect_fail}" ]]; then
  if [[ " ${failed[*]} " == *" ${expect_fail} "* ]]; then
    echo "board-report: expected failure of check '${expect_fail}' seen: the check can fail"
    exit 0
  fi
  echo "board-report: EXPECTED check '${expect_fail}' to fail, failed: ${failed[*]:-none}"
  exit 1
fi
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "board-report: FAILED: ${failed[*]}"
  exit 1
fi
echo "board-report: PASSED (binary, size, needed, workspace, stack)"
