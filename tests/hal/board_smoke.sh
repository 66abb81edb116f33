#!/bin/sh
# pampc-board on the stand-in I/O: runs 1 s at 100 Hz without real-time privileges asked for,
# writes one CSV row per tick, says plainly that its I/O is a stand-in, and exits 0.
set -eu
board="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
"$board" --io standin --duration-s 1 --priority 0 --no-mlock --log "$dir/log.csv" 2>"$dir/stderr"
rows=$(($(wc -l <"$dir/log.csv") - 1))
[ "$rows" -eq 100 ] || { echo "expected 100 rows, got $rows"; exit 1; }
head -1 "$dir/log.csv" | grep -q '^tick,t_s,' || { echo "bad header"; exit 1; }
# every row says idle: no estimator, so the controller must not fly
[ "$(tail -n +2 "$dir/log.csv" | cut -d, -f19 | sort -u)" = "idle" ] || { echo "non-idle rows"; exit 1; }
grep -q 'STAND-IN' "$dir/stderr" || { echo "no stand-in notice"; cat "$dir/stderr"; exit 1; }
grep -q 'stopped after 100 ticks' "$dir/stderr" || { echo "no stop summary"; cat "$dir/stderr"; exit 1; }
# a bad parameter is refused with a reason and a non-zero exit
if "$board" --set no_such_parameter=1 2>"$dir/bad"; then echo "bad --set accepted"; exit 1; fi
grep -q 'refused' "$dir/bad" || { echo "no refusal message"; exit 1; }
echo ok
