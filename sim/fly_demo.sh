#!/usr/bin/env bash
# The README's first command: build the SIL, fly circle at 3 m/s with perception on and off,
# print the side-by-side table, write the figures and say where they are.
#   sim/fly_demo.sh [SCENARIO (default circle-3ms)] [BUILD_DIR (default build)] [OUT_DIR (default out/<scenario>)]
# Installs nothing itself: run toolchain/setup-host.sh first on a fresh machine.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
scenario="${1:-circle-3ms}"
build="${2:-$here/build}"
out="${3:-$here/out/$scenario}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" -j2 --target pampc-sil
"$build/sim/pampc-sil" --scenario "$here/sim/scenarios/$scenario.yaml" --compare --out "$out"
/usr/bin/python3 "$here/sim/plot/plot_run.py" "$out/on" "$out/off" --out "$out"
