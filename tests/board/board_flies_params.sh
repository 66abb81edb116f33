#!/bin/sh
# pampc-board flies what its parameter file says: the file sets the hover setpoint and PX4's hover
# thrust, the board binary closes the loop over MAVLink/UDP with mavlink_fake_vehicle (estimator +
# flight controller on 127.0.0.1, the model integrated with the thrust map of ITS hover thrust).
#  1. file: hover_position_ned_m = -0.4, 0.6, -1.5 (PX4's NED: world ENU (0.6, -0.4, 1.5)),
#     hover_thrust_normalised = 0.35; vehicle 0.35:
#     the vehicle ends within 0.15 m of the file's setpoint (not where it started, (0, 0, 1)).
#  2. the same file with the disturbance observer off and --hover-thrust 0.5 against the 0.35
#     vehicle: the flag overrides the file and the wrong map must show (the vehicle gets
#     0.5/0.35 = 1.43x the thrust the MPC wants, an error the MPC without the observer cannot
#     remove): the vertical error is > 0.1 m and more than 5x the matched run's (measured:
#     0.19 m vs 0.007 m).
#  3. the same wrong map with the observer on (the default): offset-free over MAVLink, the
#     vertical error back under 0.05 m.
# The vehicle's clock is 1234.567 s ahead of the board's CLOCK_MONOTONIC (issue 12): the board
# must sync with it by TIMESYNC and stamp the estimates with their time_usec (a stamp mapped
# wrongly by that much would be refused and nothing would fly).
set -eu
board="$1"
vehicle="$2"
dir="$(mktemp -d)"
vpid=""
trap '[ -n "$vpid" ] && kill "$vpid" 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; for f in "$dir"/*.err "$dir"/*.txt; do [ -f "$f" ] && { echo "--- $f"; cat "$f"; }; done; exit 1; }

cat > "$dir/hover.conf" <<CONF
# test file: a hover setpoint away from the start, PX4 hover thrust of the (fake) vehicle
hover_position_ned_m = -0.4, 0.6, -1.5
hover_heading_deg = 90
hover_thrust_normalised = 0.35
operator_modes = 0          # fly the fixed setpoint from the first estimate (docs/px4-offboard.md)
CONF
{ cat "$dir/hover.conf"; echo "disturbance_observer = 0"; } > "$dir/hover-noobs.conf"

run() {  # name, parameter file, extra pampc-board args...
  name="$1"; conf="$2"; shift 2
  port=$((20000 + ($$ + ${#name}) % 20000))
  "$vehicle" --app-port "$port" --report "$dir/$name.txt" --start 0,0,1 --hover-thrust 0.35 \
    --clock-offset-s 1234.567 --duration-s 7 2>"$dir/$name-vehicle.err" &
  vpid=$!
  "$board" --params "$conf" "$@" --io mavlink --udp-bind "127.0.0.1:$port" \
    --duration-s 6 --priority 0 --no-mlock --log "$dir/$name.csv" 2>"$dir/$name-board.err" || fail "$name: pampc-board exit $?"
  wait "$vpid" || fail "$name: vehicle exit $?"
  vpid=""
  [ -s "$dir/$name.txt" ] || fail "$name: no vehicle report"
  grep -q "world ENU (0.60, -0.40, 1.50) m, yaw 0.0 deg" "$dir/$name-board.err" || fail "$name: file hover not used"
  sed -n 's/^position_m=//p' "$dir/$name.txt"
}

p=$(run matched "$dir/hover-noobs.conf")
echo "matched hover thrust: final position $p"
echo "$p" | awk -F, '{ d = sqrt(($1 - 0.6)^2 + ($2 + 0.4)^2 + ($3 - 1.5)^2); print "  distance to the file setpoint " d " m"; exit !(d < 0.15) }' ||
  fail "the vehicle did not reach the file's hover setpoint"

# the on-board telemetry log beside the tick log (hal/linux/telemetry_log.hpp): 10 Hz, and the
# last plan ends at the setpoint
t="$dir/matched.csv.telemetry.csv"
[ -s "$t" ] || fail "no telemetry log $t"
head -1 "$t" | grep -q "^tick,t_s,operator_mode,source,solver_status" || fail "telemetry log header"
rows=$(($(wc -l < "$t") - 1))
[ "$rows" -ge 55 ] && [ "$rows" -le 61 ] || fail "telemetry log has $rows rows, want ~60 (6 s at 10 Hz)"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
  END { d = sqrt(($c["px7_m"] - 0.6)^2 + ($c["py7_m"] + 0.4)^2 + ($c["pz7_m"] - 1.5)^2)
        print "  telemetry: last plan ends " d " m from the setpoint, " $c["plan_points"] " points, operator_mode " $c["operator_mode"]
        exit !($c["plan_points"] == 8 && d < 0.1 && $c["operator_mode"] == 255) }' "$t" ||
  fail "the telemetry log's last plan"
grep -q "pampc-board: telemetry: [0-9]* records written to $t, 0 dropped" "$dir/matched-board.err" || fail "no telemetry summary"

# the stamps: synced, almost every estimate at the sender's time of validity, nothing refused
stamps="$(grep "pampc-board: stamps:" "$dir/matched-board.err")" || fail "no stamps summary"
echo "  $stamps"
echo "$stamps" | grep -q "refused 0 in the future, 0 too old, 0 zero; time sync synced" || fail "stamps refused or not synced"
sender=$(echo "$stamps" | sed -n 's/.*stamps: odometry \([0-9]*\) at the sender.s time.*/\1/p')
[ -n "$sender" ] && [ "$sender" -ge 450 ] || fail "only $sender estimates stamped at the sender's time"

ez_matched=$(echo "$p" | awk -F, '{ e = $3 - 1.5; print (e < 0 ? -e : e) }')
p=$(run mismatched "$dir/hover-noobs.conf" --hover-thrust 0.5)
echo "--hover-thrust 0.5 against a 0.35 vehicle: final position $p"
echo "$p" | awk -F, -v m="$ez_matched" '{ e = $3 - 1.5; if (e < 0) e = -e
  print "  vertical error " e " m (matched: " m " m)"; exit !(e > 0.1 && e > 5 * m) }' ||
  fail "--hover-thrust did not reach the PX4 thrust map"
p=$(run observed "$dir/hover.conf" --hover-thrust 0.5)
echo "the same wrong map with the disturbance observer (default): final position $p"
echo "$p" | awk -F, '{ e = $3 - 1.5; if (e < 0) e = -e; print "  vertical error " e " m"; exit !(e < 0.05) }' ||
  fail "the disturbance observer did not remove the thrust-map error"
echo ok
