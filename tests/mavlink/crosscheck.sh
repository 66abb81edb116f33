#!/bin/sh
# Runs crosscheck.js: TOOL is the C++ helper, JS the script, PREFIX the npm prefix, XML our
# dialect file, WORK a scratch folder.
set -eu
tool="$1"; js="$2"; prefix="$3"; xml="$4"; work="$5"
command -v node >/dev/null 2>&1 || { echo "FAIL: node not found" >&2; exit 1; }
[ -d "$prefix/node_modules/node-mavlink" ] || { echo "FAIL: node-mavlink not installed in $prefix" >&2; exit 1; }
mkdir -p "$work"
exec node "$js" "$tool" "$prefix" "$xml" "$work"
