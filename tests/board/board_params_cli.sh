#!/bin/sh
# pampc-board's parameter flags: the deployed example file (toolchain/board/pampc.conf) passes
# --check-params; a bad file stops the app before it runs (exit != 0) with FILE:LINE: reason for
# every bad line and "nothing was applied"; the hover / thrust flags are checked and reported.
set -eu
board="$1"
conf="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; cat "$dir/err" 2>/dev/null; exit 1; }

"$board" --params "$conf" --check-params 2>"$dir/err" || fail "the deployed file is refused"
grep -q "parameters OK: file $conf" "$dir/err" || fail "no OK line"

# a bad file: two bad lines, both reported, refused before the loop starts
printf 'Q_pos_xy = 100\nQ_pos = 1\nmax_thrust = -2\n' > "$dir/bad.conf"
rc=0
"$board" --params "$dir/bad.conf" --io standin --duration-s 1 --priority 0 --no-mlock --log "$dir/log.csv" 2>"$dir/err" || rc=$?
[ "$rc" -ne 0 ] || fail "a bad file was accepted"
grep -q "$dir/bad.conf:2: unknown key 'Q_pos'" "$dir/err" || fail "line 2 not reported"
grep -q "$dir/bad.conf:3: 'max_thrust' = -2 is out of range" "$dir/err" || fail "line 3 not reported"
grep -q "nothing was applied" "$dir/err" || fail "no refusal line"
[ ! -e "$dir/log.csv" ] || fail "the app ran (log written) with a bad file"

# a missing file
if "$board" --params "$dir/none.conf" --check-params 2>"$dir/err"; then fail "a missing file was accepted"; fi
grep -q "$dir/none.conf: cannot open" "$dir/err" || fail "missing file not named"

# hover reference and PX4 hover thrust flags (they override the file), flown with the operator
# modes off (PX4's frame: local NED, heading clockwise from north; shown in the firmware's ENU too)
"$board" --params "$conf" --set operator_modes=0 --hover-ned 1,2,-1.5,90 --hover-thrust 0.45 --check-params 2>"$dir/err" || fail "--hover-ned refused"
grep -q "hover reference NED (1.00, 2.00, -1.50) m, heading 90.0 deg (world ENU (2.00, 1.00, 1.50) m, yaw 0.0 deg); PX4 hover thrust 0.450" "$dir/err" || fail "hover not reported"
"$board" --set operator_modes=0 --hover-north 1 --hover-east 0 --hover-down -2 --check-params 2>"$dir/err" || fail "--hover-north/east/down refused"
grep -q "hover reference NED (1.00, 0.00, -2.00) m, heading 0.0 deg (world ENU (0.00, 1.00, 2.00) m, yaw 90.0 deg)" "$dir/err" || fail "per-axis hover not reported"
if "$board" --set operator_modes=0 --hover-down -2 --check-params 2>"$dir/err"; then fail "an incomplete hover was accepted"; fi
grep -q "hover reference incomplete" "$dir/err" || fail "no incomplete-hover reason"
if "$board" --hover-thrust 1.5 --check-params 2>"$dir/err"; then fail "hover thrust 1.5 accepted"; fi
if "$board" --set operator_modes=0 --hover-ned 1,2,3 --check-params 2>"$dir/err"; then fail "--hover-ned with 3 values accepted"; fi
if "$board" --set operator_modes=0 --hover-ned 1,2,-1,400 --check-params 2>"$dir/err"; then fail "a heading of 400 deg accepted"; fi
grep -q "hover_heading_deg must lie in \[-360, 360\]" "$dir/err" || fail "no heading range reason"
# the ENU flags of before are refused with the conversion, not read as NED
for old in "--hover 0,0,1,0" "--hover-z 1" "--hover-yaw-deg 0"; do
  # shellcheck disable=SC2086
  if "$board" $old --check-params 2>"$dir/err"; then fail "$old accepted"; fi
  grep -q "no longer read" "$dir/err" || fail "$old: no reason"
done
# with the operator modes on (the default) a fixed setpoint is refused with the reason
if "$board" --hover-ned 1,2,-1.5,90 --check-params 2>"$dir/err"; then fail "a hover setpoint with the operator modes accepted"; fi
grep -q "is flown only with operator_modes = 0" "$dir/err" || fail "no operator-modes reason"
"$board" --check-params 2>"$dir/err" || fail "the defaults are refused"
grep -q "hover reference operator modes (engage when PX4 is armed in offboard" "$dir/err" || fail "operator modes not reported"
# the operator modes' keys go through their ranges
"$board" --set takeoff_height_m=2.5 --set gcs_system=0 --set operator_engage=1 --check-params 2>"$dir/err" || fail "operator keys refused"
grep -q "engage at the first estimate" "$dir/err" || fail "operator_engage not applied"
if "$board" --set land_speed_m_s=3 --check-params 2>"$dir/err"; then fail "land_speed_m_s=3 accepted"; fi
grep -q "'land_speed_m_s' = 3 is out of range: must lie in \[0.05, 1.5\]" "$dir/err" || fail "no land_speed range reason"
if "$board" --set gcs_system=256 --check-params 2>"$dir/err"; then fail "gcs_system=256 accepted"; fi
# --set goes through the same checks (vehicle names too)
"$board" --set mass_kg=0.5 --set max_thrust=16 --set Q_pos_z=400 --check-params 2>"$dir/err" || fail "--set refused"
if "$board" --set mass_kg=-1 --check-params 2>"$dir/err"; then fail "--set mass_kg=-1 accepted"; fi
grep -q "out of range" "$dir/err" || fail "no range reason for --set"
echo ok
