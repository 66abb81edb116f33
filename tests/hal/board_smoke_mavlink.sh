#!/bin/sh
# pampc-board on the MAVLink/UDP I/O with nobody on the other end (loopback): runs 1 s at 100 Hz,
# stays idle because no ODOMETRY arrives, sends no setpoint (PX4 would refuse offboard), says so,
# and exits 0. Binds an ephemeral port (:0) so parallel tests cannot collide.
set -eu
board="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
"$board" --io mavlink --udp-bind 127.0.0.1:0 --udp-peer 127.0.0.1:9 --duration-s 1 --priority 0 \
  --no-mlock --log "$dir/log.csv" 2>"$dir/stderr" || { echo "non-zero exit"; cat "$dir/stderr"; exit 1; }
rows=$(($(wc -l <"$dir/log.csv") - 1))
[ "$rows" -eq 100 ] || { echo "expected 100 rows, got $rows"; exit 1; }
[ "$(tail -n +2 "$dir/log.csv" | cut -d, -f19 | sort -u)" = "idle" ] || { echo "non-idle rows"; exit 1; }
grep -q 'I/O: MAVLink/UDP bound 127.0.0.1:[1-9][0-9]*, peer 127.0.0.1:9' "$dir/stderr" ||
  { echo "no MAVLink I/O notice"; cat "$dir/stderr"; exit 1; }
grep -q 'stopped after 100 ticks' "$dir/stderr" || { echo "no stop summary"; cat "$dir/stderr"; exit 1; }
grep -q ' 0 odometry' "$dir/stderr" || { echo "odometry arrived?"; cat "$dir/stderr"; exit 1; }
grep -q ' 0 setpoints sent' "$dir/stderr" || { echo "setpoints were sent"; cat "$dir/stderr"; exit 1; }
grep -q 'NO ESTIMATE ARRIVED' "$dir/stderr" || { echo "no 'no estimate' notice"; cat "$dir/stderr"; exit 1; }
# a malformed address is refused with a non-zero exit
if "$board" --io mavlink --udp-bind 127.0.0.1 --duration-s 1 2>"$dir/bad"; then echo "bad --udp-bind accepted"; exit 1; fi
echo ok
