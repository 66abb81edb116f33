#!/usr/bin/env python3
"""Seeded fault campaigns: every fault type of the SIL, many seeds each, one table.

  /usr/bin/python3 sim/eval/faults.py [--sil build/sim/pampc-sil] [--scenario circle-2ms]
      [--seeds 100] [--types gust,motor_weak,...] [--set key=value ...] [--jobs 2] --out DIR

For every fault type and seed, flies the scenario (defaults: PAMPC on the 2 m/s circle) with
one fault of that type whose time, duration and size are drawn from the seed (ranges in
FAULTS below; the scenario's own seed changes too: VIO and pixel noise, feature placement),
and writes
  DIR/runs.csv     one row per flight
  DIR/summary.md   per fault type: runs, vehicle crashes, estimator losses, commands the
                   controller produced non-finite or out of bounds BEFORE its output clamp, the
                   ticks the clamp acted on, fallback ticks, and the recovery time
Recovery time: from the fault's end until the tracking error, as the controller sees it
(estimate against reference: an estimator jump moves the frame, not the vehicle), is back
within its band before the fault (1.5 x the 95th percentile of the 2 s before the fault,
+ 5 cm), for good: the last tick outside the band within 5 s after the end. "not recovered"
when it is still outside at the end of that window (or the flight ended).
A progress line goes to stderr. Exit status 1 if any flight could not be run.
"""
import argparse
import csv
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WINDOW_S = 5.0  # how long after the fault's end recovery is looked for


def unit(rng, horizontal=False):
    while True:
        v = [rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0 if horizontal else rng.uniform(-1, 1)]
        n = math.sqrt(sum(x * x for x in v))
        if 0.1 < n <= 1.0:
            return [round(x / n, 4) for x in v]


# fault type -> function(rng) -> the fault's keys besides type and at_s
FAULTS = {
    "estimate_nan": lambda r: {"duration_s": round(r.uniform(0.01, 0.3), 3)},
    "estimate_stale": lambda r: {"duration_s": round(r.uniform(0.05, 0.45), 3)},
    "estimate_jump": lambda r: {"duration_s": 0.01, "magnitude_m": round(r.uniform(0.1, 0.5), 3),
                                "direction": unit(r)},
    "vio_reset": lambda r: {"duration_s": 0.01, "magnitude_m": round(r.uniform(0.1, 0.5), 3),
                            "direction": unit(r)},
    "features_lost": lambda r: {"duration_s": round(r.uniform(0.1, 0.4), 3)},
    "poi_behind_camera": lambda r: {"duration_s": round(r.uniform(0.05, 0.5), 3)},
    "compute_delay": lambda r: {"duration_s": round(r.uniform(0.02, 0.2), 3),
                                "delay_ms": round(r.uniform(5, 30), 1)},
    "reference_nan": lambda r: {"duration_s": round(r.uniform(0.01, 0.3), 3)},
    "reference_jump": lambda r: {"duration_s": round(r.uniform(0.2, 1.5), 3),
                                 "magnitude_m": round(r.uniform(0.1, 0.5), 3), "direction": unit(r)},
    "motor_weak": lambda r: {"duration_s": round(r.uniform(0.5, 2.0), 3), "motor": r.randrange(4),
                             "factor": round(r.uniform(0.7, 0.95), 3)},
    "gust": lambda r: {"duration_s": round(r.uniform(0.2, 1.0), 3),
                       "magnitude_m_s": round(r.uniform(1.0, 4.0), 2), "direction": unit(r, True)},
}


def fault_of(kind, seed):
    # a string seed: the same draw on every run; vio_reset draws what estimate_jump draws (the
    # same jump, announced), so the two rows pair seed by seed
    rng = random.Random("%s:%d" % ("estimate_jump" if kind == "vio_reset" else kind, seed))
    f = {"type": kind, "at_s": round(rng.uniform(6.0, 12.0), 3)}
    f.update(FAULTS[kind](rng))
    return f


def yaml_flow(d):
    def val(v):
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return str(v)
    return "{" + ", ".join("%s: %s" % (k, val(v)) for k, v in d.items()) + "}"


def percentile(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(math.ceil(q * len(v))) - 1)]


def recovery_s(log_path, fault):
    """Seconds from the fault's end until the estimate's error against the reference is back in
    its pre-fault band for good (inf: not within WINDOW_S, or the log ends first)."""
    t0, t1 = fault["at_s"], fault["at_s"] + fault["duration_s"]
    before, after = [], []
    with open(log_path) as f:
        for r in csv.DictReader(f):
            t = float(r["t_s"])
            e = math.sqrt(sum((float(r["est_p" + a]) - float(r["ref_p" + a])) ** 2 for a in "xyz"))
            if not math.isfinite(e):
                e = float("inf")
            if t0 - 2.0 <= t < t0:
                before.append(e)
            elif t1 <= t <= t1 + WINDOW_S:
                after.append((t, e))
    if not before or not after or after[-1][0] < t1 + WINDOW_S - 0.05:
        return float("inf"), float("nan")
    band = 1.5 * percentile(before, 0.95) + 0.05
    if after[-1][1] > band:
        return float("inf"), band
    last_out = max((t for t, e in after if e > band), default=None)
    return (0.0 if last_out is None else last_out - t1), band


def fly(sil, scenario, kind, seed, sets):
    fault = fault_of(kind, seed)
    tmp = tempfile.mkdtemp(prefix="pampc-faults-")
    try:
        cmd = [sil, "--scenario", os.path.join(ROOT, "sim", "scenarios", scenario + ".yaml"), "--quiet",
               "--out", tmp, "--set", "seed=%d" % seed, "--set", "faults=[%s]" % yaml_flow(fault)]
        for kv in sets:
            cmd += ["--set", kv]
        res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if res.returncode != 0:
            return None, "%s: exit %d: %s" % (" ".join(cmd), res.returncode, res.stderr.strip()[-400:])
        with open(os.path.join(tmp, "summary.json")) as f:
            s = json.load(f)
        rec, band = recovery_s(os.path.join(tmp, "log.csv"), fault)
        row = {"type": kind, "seed": seed, "fault": yaml_flow(fault), "completed": s["completed"],
               "crashed": s["crashed"], "estimator_lost": s["estimator_lost"],
               "commands_non_finite": s["commands_non_finite"], "commands_out_of_bounds": s["commands_out_of_bounds"],
               "output_clamped_ticks": s.get("output_clamped_ticks", 0), "fallback_ticks": s["fallback_ticks"],
               "solver_failures": s["solver_failures"], "position_rmse_m": s["position_rmse_m"],
               "poi_visible_fraction": s["poi_visible_fraction"], "recovery_s": rec, "band_m": band,
               "scalar": s.get("scalar", "?")}
        return row, None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def fmt_s(x):
    return "not recovered" if math.isinf(x) else "%.2f s" % x


def write_summary(path, rows, kinds, made_by):
    lines = [made_by, "",
             "| fault | runs | crashes | estimator lost | non-finite before clamp | out of bounds before clamp | "
             "clamped ticks | fallback ticks (mean) | recovered within 1 s | recovery median / worst |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for k in kinds:
        rs = [r for r in rows if r["type"] == k]
        if not rs:
            continue
        rec = [r["recovery_s"] for r in rs]
        lines.append("| %s | %d | %d | %d | %d | %d | %d | %.1f | %d/%d | %s / %s |" % (
            k, len(rs), sum(1 for r in rs if r["crashed"]), sum(1 for r in rs if r["estimator_lost"]),
            sum(int(r["commands_non_finite"]) for r in rs), sum(int(r["commands_out_of_bounds"]) for r in rs),
            sum(int(r["output_clamped_ticks"]) for r in rs), sum(int(r["fallback_ticks"]) for r in rs) / len(rs),
            sum(1 for x in rec if x <= 1.0), len(rs), fmt_s(percentile(rec, 0.5)), fmt_s(max(rec))))
    lines += ["", "Each run: one fault, its time (6-12 s into the flight), duration and size drawn from the seed "
              "(ranges: sim/eval/faults.py). Counts are sums over the runs. Recovery: from the fault's end "
              "until the estimate's error against the reference is back in its pre-fault band (1.5 x its "
              "95th percentile over the 2 s before, + 5 cm) for good, looked for over 5 s."]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sil", default=os.path.join(ROOT, "build", "sim", "pampc-sil"))
    ap.add_argument("--scenario", default="circle-2ms")
    ap.add_argument("--seeds", type=int, default=100)
    ap.add_argument("--types", default=",".join(FAULTS))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], help="extra --set for every flight (key=value)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    kinds = [k.strip() for k in args.types.split(",") if k.strip()]
    for k in kinds:
        if k not in FAULTS:
            sys.exit("faults.py: unknown fault type '%s' (one of: %s)" % (k, ", ".join(FAULTS)))
    if not os.access(args.sil, os.X_OK):
        sys.exit("faults.py: %s is not an executable (cmake --build build --target pampc-sil)" % args.sil)
    if args.seeds < 1:
        sys.exit("faults.py: --seeds must be >= 1")
    os.makedirs(args.out, exist_ok=True)
    jobs = [(k, s) for k in kinds for s in range(1, args.seeds + 1)]
    done, errors, lock = [0], [], threading.Lock()

    def run(job):
        row, err = fly(args.sil, args.scenario, job[0], job[1], args.set)
        with lock:
            done[0] += 1
            if done[0] == len(jobs) or done[0] % max(1, len(jobs) // 100) == 0:
                sys.stderr.write("\r  faults: %d / %d flights (%s, seed %d)        " % (done[0], len(jobs), job[0], job[1]))
                sys.stderr.flush()
            if err:
                errors.append(err)
        return row

    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        rows = [r for r in pool.map(run, jobs) if r is not None]
    sys.stderr.write("\n")
    keys = ["type", "seed", "fault", "completed", "crashed", "estimator_lost", "commands_non_finite",
            "commands_out_of_bounds", "output_clamped_ticks", "fallback_ticks", "solver_failures",
            "position_rmse_m", "poi_visible_fraction", "recovery_s", "band_m", "scalar"]
    with open(os.path.join(args.out, "runs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    try:
        commit = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True).stdout.strip()
    except OSError:
        commit = "?"
    import datetime
    scalar = rows[0]["scalar"] if rows else "?"
    made_by = ("Made by `/usr/bin/python3 sim/eval/faults.py %s` at commit %s, %s (UTC); %s scenario, firmware in %s."
               % (" ".join(sys.argv[1:]), commit or "?", datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"),
                  args.scenario, scalar))
    write_summary(os.path.join(args.out, "summary.md"), rows, kinds, made_by)
    with open(os.path.join(args.out, "summary.md")) as f:
        print(f.read())
    for e in errors:
        print("faults.py: failed: " + e, file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
