#!/usr/bin/env python3
"""Seed-paired differences between two configurations of an evaluate.py run, as a Markdown table.

  python3 sim/eval/paired.py DIR/runs.csv [--pair "ws Q=20:pampc Q=20" ...]

For every scenario and pair A:B (config names of runs.csv), over the seeds both flew: completed
and visible >= 99 % counts, and the mean of (A - B) with its 95 % interval (Student t) for the
mean reprojection, the image speed and the position RMSE. Default pairs: the warm-start page's
(docs/warm-start.md).
"""
import argparse
import csv
import math

T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
       2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
       2.052, 2.048, 2.045, 2.042]
DEFAULT_PAIRS = ["ws Q=20:pampc Q=20", "hz20ws Q=20:hz20 Q=20"]
METRICS = [("mean_reprojection_px", 1), ("mean_image_speed_px_s", 1), ("position_rmse_m", 4)]


def mean_ci(values):
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, 0.0
    s = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    t = T95[n - 2] if n - 2 < len(T95) else 1.96
    return m, t * s / math.sqrt(n)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs")
    ap.add_argument("--pair", action="append", help="A:B, config names as in runs.csv")
    args = ap.parse_args()
    rows = list(csv.DictReader(open(args.runs)))
    by = {(r["scenario"], r["config"], r["seed"]): r for r in rows}
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    print("| scenario | comparison | completed | visible >= 99 % | d reprojection px | d image speed px/s | d RMSE m |")
    print("|---|---|---|---|---|---|---|")
    for sc in scenarios:
        for pair in args.pair or DEFAULT_PAIRS:
            a, b = pair.split(":")
            seeds = [r["seed"] for r in rows if r["scenario"] == sc and r["config"] == a
                     and (sc, b, r["seed"]) in by]
            if not seeds:
                continue
            ra = [by[(sc, a, s)] for s in seeds]
            rb = [by[(sc, b, s)] for s in seeds]
            done = lambda rs: sum(r["completed"] == "True" for r in rs)
            seen = lambda rs: sum(float(r["poi_visible_fraction"]) >= 0.99 for r in rs)
            cells = []
            for key, digits in METRICS:
                m, h = mean_ci([float(x[key]) - float(y[key]) for x, y in zip(ra, rb)])
                cells.append("%+.*f ± %.*f" % (digits, m, digits, h))
            print(f"| {sc} | {a.split()[0]} − {b.split()[0]} | {done(ra)} vs {done(rb)} | "
                  f"{seen(ra)} vs {seen(rb)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
