#!/usr/bin/env python3
"""A point of interest far off the optical axis: does the controller turn the camera to it?

  /usr/bin/python3 sim/eval/off_axis.py [--sil build/sim/pampc-sil] [--seeds 20]
      [--azimuths 90,150,179] [--jobs 2] [--set KEY=VALUE ...] --out DIR

Flies sim/scenarios/poi-off-axis.yaml (hover, free heading, forward camera, a fixed point 2 m
away at camera height, azimuth_deg off the optical axis) for every azimuth and seed with
  bearing      the default perception residual (controller.perception_residual=1)
  image-plane  the paper's image coordinates (controller.perception_residual=0)
  off          no perception cost
(--set is added to every flight, before the form's own sets) and writes DIR/off_axis.md (and .csv): how many seeds bring the point into view (and keep it:
>= 95 % of the ticks after the first visible one), and when (mean and worst first-visible time).
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from evaluate import ROOT, provenance  # noqa: E402

FORMS = [("bearing", "on", ["controller.perception_residual=1"]),
         ("image-plane", "on", ["controller.perception_residual=0"]),
         ("off", "off", [])]


def fly(sil, azimuth, seed, mode, sets):
    a = math.radians(azimuth)
    tmp = tempfile.mkdtemp(prefix="pampc-offaxis-")
    try:
        cmd = [sil, "--scenario", os.path.join(ROOT, "sim", "scenarios", "poi-off-axis.yaml"), "--quiet",
               "--perception", mode, "--out", tmp, "--set", "seed=%d" % seed,
               "--set", "poi.position=[%.6f, %.6f, 1.0]" % (2 * math.cos(a), 2 * math.sin(a))]
        for s in sets:
            cmd += ["--set", s]
        res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if res.returncode != 0:
            sys.exit("off_axis.py: %s failed: %s" % (" ".join(cmd), res.stderr.strip()[-300:]))
        with open(os.path.join(tmp, "summary.json")) as f:
            return json.load(f)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sil", default=os.path.join(ROOT, "build", "sim", "pampc-sil"))
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--azimuths", default="90,150,179")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override for every flight (repeatable)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    if not os.access(args.sil, os.X_OK):
        sys.exit("off_axis.py: %s is not an executable" % args.sil)
    azimuths = [float(a) for a in args.azimuths.split(",") if a.strip()]
    jobs = [(az, name, mode, sets, seed) for az in azimuths for (name, mode, sets) in FORMS
            for seed in range(1, args.seeds + 1)]
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        results = list(pool.map(lambda j: fly(args.sil, j[0], j[4], j[2], args.set + j[3]), jobs))
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for (az, name, mode, sets, seed), s in zip(jobs, results):
        first = s.get("first_visible_s")
        kept = first is not None and s.get("visible_after_first_fraction", 0) >= 0.95
        rows.append({"azimuth_deg": az, "residual": name, "seed": seed, "completed": s["completed"],
                     "first_visible_s": "" if first is None else first, "in_view": kept})
    with open(os.path.join(args.out, "off_axis.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    lines = [provenance("sim/eval/off_axis.py"), "", "| azimuth off the optical axis | residual | in view (kept >= 95 %) | "
             "first visible: mean s | worst s |", "|---|---|---|---|---|"]
    for az in azimuths:
        for (name, _, _) in FORMS:
            rs = [r for r in rows if r["azimuth_deg"] == az and r["residual"] == name]
            seen = [float(r["first_visible_s"]) for r in rs if r["in_view"]]
            lines.append("| %g deg | %s | %d/%d | %s | %s |" % (
                az, name, len(seen), len(rs), "%.2f" % (sum(seen) / len(seen)) if seen else "-",
                "%.2f" % max(seen) if seen else "-"))
    with open(os.path.join(args.out, "off_axis.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
