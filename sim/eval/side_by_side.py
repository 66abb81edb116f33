#!/usr/bin/env python3
"""The README's SIL table from an evaluate.py summary: PAMPC at one weight beside the two-step
baseline and the plain MPC ("off"), per scenario, with the 95 % intervals and the paired
difference against two-step.

  /usr/bin/python3 sim/eval/side_by_side.py --summary docs/perception/double/summary.csv \
      [--weight 20] [--config pampc]

Prints a Markdown table on stdout (the README pastes it under the command that made it).
"""
import argparse
import csv
import sys

NAMES = {"circle-1ms": "circle 1 m/s", "circle-2ms": "circle 2 m/s", "circle-3ms": "circle 3 m/s",
         "hover-to-hover": "hover-to-hover", "darkness": "darkness",
         "darkness-yaw0": "darkness, start yaw 0"}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--summary", required=True)
    ap.add_argument("--weight", type=float, default=20.0)
    ap.add_argument("--config", default="pampc", help="the PAMPC configuration name of the summary")
    args = ap.parse_args()
    rows = list(csv.DictReader(open(args.summary)))
    by = {}
    for r in rows:
        by[(r["scenario"], r["config"], r["weight"])] = r
    scenarios = []
    for r in rows:
        if r["scenario"] not in scenarios:
            scenarios.append(r["scenario"])

    def pick(sc, config):
        if config in ("two-step", "off"):
            return by.get((sc, config, ""))
        for (s, c, w), r in by.items():
            if s == sc and c.split(" ")[0] == config and w != "" and abs(float(w) - args.weight) < 1e-9:
                return r
        return None

    def count(r):
        return "%d" % round(float(r["completed_rate"]) * int(r["seeds"]))

    def ci(r, key, fmt, signed=False):
        return ((("%+" + fmt[1:]) if signed else fmt) + " ± " + fmt) % (float(r[key]), float(r[key + "_ci95"]))

    print("| scenario | completed PAMPC / two-step / off | visible >= 99 % PAMPC / two-step | visible PAMPC / two-step "
          "| reprojection px PAMPC / two-step | paired difference px | image speed px/s PAMPC / two-step "
          "| RMSE m PAMPC / two-step | paired difference m |")
    print("|---|---|---|---|---|---|---|---|---|")
    missing = False
    for sc in scenarios:
        p, t, o = pick(sc, args.config), pick(sc, "two-step"), pick(sc, "off")
        if p is None or t is None or o is None:
            print("side_by_side: %s lacks one of %s Q=%g, two-step, off" % (sc, args.config, args.weight),
                  file=sys.stderr)
            missing = True
            continue
        n99 = lambda r: "%d" % round(float(r["visible_ge_99_rate"]) * int(r["seeds"]))
        print("| %s | %s / %s / %s | %s / %s | %.3f / %.3f | %s / %s | %s | %.1f / %.1f | %s / %s | %s |" % (
            NAMES.get(sc, sc), count(p), count(t), count(o), n99(p), n99(t),
            float(p["poi_visible_fraction"]), float(t["poi_visible_fraction"]),
            ci(p, "mean_reprojection_px", "%.1f"), ci(t, "mean_reprojection_px", "%.1f"),
            ci(p, "d_reprojection_px", "%.1f", True), float(p["mean_image_speed_px_s"]), float(t["mean_image_speed_px_s"]),
            ci(p, "position_rmse_m", "%.3f"), ci(t, "position_rmse_m", "%.3f"), ci(p, "d_rmse_m", "%.3f", True)))
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
