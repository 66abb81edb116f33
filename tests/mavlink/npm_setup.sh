#!/bin/sh
# Test set-up of the MAVLink cross-check: installs the independent implementation (npm packages
# node-mavlink and mavlink-mappings, with mavlink-mappings-gen) into PREFIX. Fails loudly when
# node/npm or the npm registry is missing: the cross-check must never be skipped silently.
set -eu
prefix="$1"
for tool in node npm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "FAIL: '$tool' not found; install Debian's nodejs and npm (toolchain/setup-host.sh)" >&2
    exit 1
  fi
done
if [ -f "$prefix/node_modules/node-mavlink/package.json" ] &&
   [ -f "$prefix/node_modules/mavlink-mappings/package.json" ] &&
   [ -f "$prefix/node_modules/mavlink-mappings-gen/package.json" ]; then
  echo "node-mavlink already installed in $prefix"
  exit 0
fi
mkdir -p "$prefix"
if ! npm install --no-audit --no-fund --prefix "$prefix" node-mavlink mavlink-mappings; then
  echo "FAIL: npm install of node-mavlink / mavlink-mappings failed (is the npm registry reachable?)" >&2
  exit 1
fi
test -f "$prefix/node_modules/mavlink-mappings-gen/package.json" || {
  echo "FAIL: mavlink-mappings-gen (a dependency of mavlink-mappings) is missing" >&2
  exit 1
}
