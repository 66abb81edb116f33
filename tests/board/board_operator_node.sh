#!/bin/sh
# The pampc-board binary (float, the board's scalar) with its operator modes on (the default)
# against mavlink_fake_vehicle playing PX4's modes (disarmed on the ground at the start; the
# pilot arms and switches to Offboard at 1 s; offboard lost after COM_OF_LOSS_T = 0.5 s;
# disarmed on the ground), and node-mavlink as an independent ground station
# (tests/mavlink/gcs_script.js: take-off, a goal, a circle, a parameter list and sets, a
# landing). Checks what the ground station saw and where the vehicle ended (issue 13).
#   board_operator_node.sh PAMPC_BOARD FAKE_VEHICLE GCS_SCRIPT NPM_PREFIX
set -eu
board="$1"
vehicle="$2"
gcs_js="$3"
npm_prefix="$4"
dir="$(mktemp -d)"
vpid=""
gpid=""
trap '[ -n "$vpid" ] && kill "$vpid" 2>/dev/null; [ -n "$gpid" ] && kill "$gpid" 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; for f in "$dir"/*.err "$dir"/*.txt; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done; exit 1; }

port=$((20000 + ($$ + 7) % 20000))
"$vehicle" --app-port "$port" --report "$dir/vehicle.txt" --start 0.6,-0.4,0 --poi none --hover-thrust 0.5 \
  --loss-timeout-s 0.5 --duration-s 31 --px4-modes 1 --engage-at-s 1.0 --ground 1 2>"$dir/vehicle.err" &
vpid=$!
node "$gcs_js" "$npm_prefix" "$port" >"$dir/gcs.txt" 2>"$dir/gcs.err" &
gpid=$!
"$board" --io mavlink --udp-bind "127.0.0.1:$port" --duration-s 29 --priority 0 --no-mlock \
  --log "$dir/tick.csv" 2>"$dir/board.err" || fail "pampc-board exit $?"
kill -TERM "$gpid"
wait "$gpid" || fail "ground station exit $?"
gpid=""
kill -TERM "$vpid"
wait "$vpid" || fail "vehicle exit $?"
vpid=""

value() { sed -n "s/^$1=//p" "$2"; }
# the ground station: both commands accepted, every mode change, the parameter protocol, telemetry
[ "$(value ack_takeoff "$dir/gcs.txt")" = 0 ] || fail "take-off not accepted"
[ "$(value ack_land "$dir/gcs.txt")" = 0 ] || fail "landing not accepted"
texts="$(value status_texts "$dir/gcs.txt")"
for want in "pampc: ready -> hold: engaged: PX4 armed and in offboard; holding the pose" \
            "pampc: takeoff -> hold: takeoff height reached" "pampc: goal -> hold: goal reached" \
            "pampc: trajectory -> hold: trajectory flown" \
            "pampc: land -> landed: touchdown: idle, setpoints stopped" \
            "pampc: parameter max_thrust refused: "; do
  case "$texts" in *"$want"*) ;; *) fail "the ground station did not see '$want'" ;; esac
done
count="$(value param_count "$dir/gcs.txt")"
[ "$count" -gt 60 ] && [ "$(value param_values_distinct "$dir/gcs.txt")" = "$count" ] || fail "parameter list incomplete"
awk -v v="$(value max_bodyrate_xy "$dir/gcs.txt")" 'BEGIN { exit !(v > 0.1499 && v < 0.1501) }' || fail "max_bodyrate_xy not echoed as 0.15"
[ "$(value telemetry "$dir/gcs.txt")" -ge 200 ] || fail "telemetry: $(value telemetry "$dir/gcs.txt") records"
# the vehicle: down under the goal, disarmed by PX4 after the stream stopped
p="$(value position_m "$dir/vehicle.txt")"
echo "$p" | awk -F, '{ d = sqrt(($1 - 1.6)^2 + ($2 - 0.6)^2); print "vehicle ends " d " m from under the goal at height " $3; exit !(d < 0.1 && $3 < 0.01) }' ||
  fail "the vehicle did not land under the goal ($p)"
[ "$(value armed "$dir/vehicle.txt")" = 0 ] || fail "PX4 still armed"
grep -q "operator modes: [0-9]* changes, 4 requests (0 refused), ended in ready; app time re-based 0 times" "$dir/board.err" || fail "board summary"
echo ok
