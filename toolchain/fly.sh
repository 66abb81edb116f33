#!/usr/bin/env bash
# The README's "fly" command: builds the SIL on the host and flies the default scenario with
# PAMPC and with both baselines (perception off; two-step: heading aimed at the point of
# interest), then plots PAMPC beside the two-step baseline.
#   1. toolchain/setup-host.sh
#   2. host Release build of the SIL binary                  -> build/
#   3. pampc-sil --scenario <scenario> --compare --out <out>  -> <out>/on, <out>/off, <out>/two-step
#   4. plot script over <out>/on and <out>/two-step
# Extra arguments are passed to pampc-sil (e.g. --set reference.speed_m_s=2).
set -euo pipefail

# Names of the SIL pieces, in one place (the SIL work owns them).
BUILD_DIR="build"
SIL_TARGET="pampc-sil"
SIL_BIN="${BUILD_DIR}/sim/pampc-sil"
SCENARIO="sim/scenarios/circle-3ms.yaml"
OUT_DIR="out/circle-3ms"
PLOT_SCRIPT="sim/plot/plot_run.py"
PYTHON="/usr/bin/python3"   # Debian's, which sees python3-matplotlib (see DESIGN.md)
JOBS="${PAMPC_JOBS:-2}"

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${root}"

die() {
  echo "fly: FAILED: $*" >&2
  exit 1
}

echo "==> setup-host"
bash toolchain/setup-host.sh || die "toolchain/setup-host.sh"

echo "==> configure (${BUILD_DIR})"
log="${BUILD_DIR}/fly-configure.log"
mkdir -p "${BUILD_DIR}"
cmake --preset host-release -B "${BUILD_DIR}" > "${log}" 2>&1 ||
  { tail -n 40 "${log}" >&2; die "configure (full log: ${log})"; }

echo "==> build ${SIL_TARGET}"
log="${BUILD_DIR}/fly-build.log"
cmake --build "${BUILD_DIR}" -j "${JOBS}" --target "${SIL_TARGET}" > "${log}" 2>&1 ||
  { tail -n 40 "${log}" >&2; die "build of ${SIL_TARGET} (full log: ${log})"; }
[[ -x "${SIL_BIN}" ]] || die "${SIL_BIN} was not produced by target ${SIL_TARGET}"
[[ -f "${SCENARIO}" ]] || die "scenario ${SCENARIO} not found"

echo "==> fly ${SCENARIO} (perception on, off, two-step)"
mkdir -p "${OUT_DIR}"
"${SIL_BIN}" --scenario "${SCENARIO}" --compare --out "${OUT_DIR}" "$@" ||
  die "${SIL_BIN} --scenario ${SCENARIO} --compare --out ${OUT_DIR}"

echo "==> plot"
[[ -f "${PLOT_SCRIPT}" ]] || die "plot script ${PLOT_SCRIPT} not found"
MPLBACKEND=Agg "${PYTHON}" "${PLOT_SCRIPT}" "${OUT_DIR}/on" "${OUT_DIR}/two-step" --out "${OUT_DIR}" ||
  die "${PYTHON} ${PLOT_SCRIPT} ${OUT_DIR}/on ${OUT_DIR}/two-step"

echo
echo "fly: done. Runs: ${OUT_DIR}/on, ${OUT_DIR}/off, ${OUT_DIR}/two-step (log.csv, summary.json)."
figures=$(find "${OUT_DIR}" -type f \( -name '*.png' -o -name '*.pdf' -o -name '*.svg' \) | sort)
if [[ -n "${figures}" ]]; then
  echo "fly: figures:"
  echo "${figures}" | sed 's/^/  /'
else
  echo "fly: the plot script wrote no figure under ${OUT_DIR}; see its output above."
fi
