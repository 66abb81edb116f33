#!/usr/bin/env python3
"""Seeded evaluation of PAMPC against the baselines a user would fly, with trade-off curves.

  /usr/bin/python3 sim/eval/evaluate.py [--sil build/sim/pampc-sil] [--scenarios a,b,...]
      [--seeds 20] [--weights 0,5,20,50,100] [--variant NAME:key=value,...] [--pampc-set key=value ...]
      [--set key=value ...] [--jobs 2] --out DIR

For every scenario and seed (--set seed=K: VIO noise and drift, pixel noise, feature placement,
gusts), flies
  PAMPC       (--perception on) once per Q_perception of --weights (a trade-off curve;
              Q_perception_velocity scales with it from the scenario's ratio), for the plain
              controller and for every --variant (more --set for its flights)
  two-step    (--perception two-step: plain MPC, heading aimed at the point of interest)
  off         (--perception off: plain MPC, same heading rule as the scenario)
and writes
  DIR/runs.csv       one row per flight (the summary.json keys that matter here)
  DIR/summary.csv    per scenario and configuration: means with 95 % intervals over seeds
                     (Student t), completion and visibility rates
  DIR/summary.md     the same as a Markdown table
  DIR/tradeoff-<scenario>.png  tracking RMSE against mean reprojection: the PAMPC curve over
                     the weights, one point per baseline, 95 % intervals as error bars
A progress line goes to stderr. Exit status 1 if any flight could not be run.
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
import threading
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_SCENARIOS = "circle-1ms,circle-2ms,circle-3ms,hover-to-hover,darkness,darkness-yaw0"
# a scenario name may carry its own overrides: name -> (file, sets)
SCENARIO_VARIANTS = {"darkness-yaw0": ("darkness", ["start.yaw_deg=0"])}
METRICS = ["completed", "crashed", "estimator_lost", "poi_visible_fraction", "mean_reprojection_px",
           "mean_image_speed_px_s", "position_rmse_m", "max_tilt_deg", "max_altitude_gain_m",
           "mean_tracked_features", "solver_failures", "fallback_ticks", "commands_non_finite",
           "commands_out_of_bounds", "all_landmarks_tracked_fraction", "final_vio_drift_m",
           "qp_iterations_mean"]

# Student t quantile for a two-sided 95 % interval, by degrees of freedom (1..30; normal beyond)
T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
       2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
       2.052, 2.048, 2.045, 2.042]


def mean_ci(values):
    """Mean and half-width of its 95 % interval (0 for fewer than two values)."""
    n = len(values)
    if n == 0:
        return float("nan"), float("nan")
    m = sum(values) / n
    if n < 2:
        return m, 0.0
    var = sum((v - m) ** 2 for v in values) / (n - 1)
    t = T95[n - 2] if n - 2 < len(T95) else 1.96
    return m, t * math.sqrt(var / n)


def scenario_file(name):
    base, sets = SCENARIO_VARIANTS.get(name, (name, []))
    return os.path.join(ROOT, "sim", "scenarios", base + ".yaml"), sets


def parse_variant(text):
    """NAME or NAME:key=value,key=value -> (name, [sets])."""
    name, _, rest = text.partition(":")
    if not name or any(c in name for c in " ,|"):
        sys.exit("evaluate.py: --variant takes NAME[:key=value,...], got '%s'" % text)
    sets = [kv for kv in rest.split(",") if kv]
    for kv in sets:
        if "=" not in kv:
            sys.exit("evaluate.py: --variant %s: '%s' is not key=value" % (name, kv))
    return name, sets


def configurations(weights, variants, pampc_sets):
    out = [("two-step", "two-step", None, []), ("off", "off", None, [])]
    for name, sets in variants:
        for w in weights:
            out.append(("%s Q=%g" % (name, w), "on", w, list(pampc_sets) + sets))
    return out


def fly(sil, scenario, seed, mode, weight, sets, velocity_ratio):
    path, scenario_sets = scenario_file(scenario)
    tmp = tempfile.mkdtemp(prefix="pampc-eval-")
    try:
        cmd = [sil, "--scenario", path, "--perception", mode, "--quiet", "--out", tmp,
               "--set", "seed=%d" % seed]
        for s in scenario_sets + sets:
            cmd += ["--set", s]
        if weight is not None:
            cmd += ["--set", "controller.Q_perception=%g" % weight,
                    "--set", "controller.Q_perception_velocity=%g" % (weight * velocity_ratio)]
        res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if res.returncode != 0:
            return None, "%s: exit %d: %s" % (" ".join(cmd), res.returncode, res.stderr.strip()[-400:])
        with open(os.path.join(tmp, "summary.json")) as f:
            return json.load(f), None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def scenario_velocity_ratio(scenario):
    """Q_perception_velocity / Q_perception of the scenario (controller defaults 1 / 20)."""
    path, _ = scenario_file(scenario)
    qp, qv = 20.0, 1.0
    try:
        import yaml  # Debian's python3-yaml
        with open(path) as f:
            doc = yaml.safe_load(f) or {}
        ctl = doc.get("controller", {}) or {}
        qp = float(ctl.get("Q_perception", qp))
        qv = float(ctl.get("Q_perception_velocity", qv))
    except ImportError:
        pass
    return qv / qp if qp > 0 else 0.05


def aggregate(rows):
    groups = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["config"]), []).append(r)
    out = []
    for (scenario, config), rs in groups.items():
        a = {"scenario": scenario, "config": config, "mode": rs[0]["mode"], "weight": rs[0]["weight"],
             "seeds": len(rs)}
        a["completed_rate"] = sum(1 for r in rs if r["completed"]) / len(rs)
        a["visible_ge_99_rate"] = sum(1 for r in rs if r["poi_visible_fraction"] >= 0.99) / len(rs)
        for k in ["poi_visible_fraction", "mean_reprojection_px", "mean_image_speed_px_s", "position_rmse_m",
                  "max_tilt_deg", "max_altitude_gain_m", "mean_tracked_features"]:
            m, h = mean_ci([float(r[k]) for r in rs])
            a[k] = m
            a[k + "_ci95"] = h
        # absent from runs of older SILs
        qp = [float(r["qp_iterations_mean"]) for r in rs if r.get("qp_iterations_mean") not in (None, "")]
        a["qp_iterations_mean"], a["qp_iterations_mean_ci95"] = mean_ci(qp) if qp else (float("nan"), float("nan"))
        for k in ["solver_failures", "commands_non_finite", "commands_out_of_bounds"]:
            a[k] = sum(int(r[k]) for r in rs)
        # every landmark (both spots, both piles) with a tracked feature: mean fraction of the
        # ticks, and the seeds where that held on every tick (absent from runs of older SILs)
        both = [float(r["all_landmarks_tracked_fraction"]) for r in rs
                if r.get("all_landmarks_tracked_fraction") not in (None, "")]
        m, h = mean_ci(both) if len(both) == len(rs) else (float("nan"), float("nan"))
        a["all_landmarks_tracked_fraction"], a["all_landmarks_tracked_fraction_ci95"] = m, h
        a["all_landmarks_always_rate"] = (sum(1 for v in both if v >= 0.999) / len(rs)
                                          if len(both) == len(rs) else float("nan"))
        out.append(a)
    return out


def paired_with_baseline(rows, agg, baseline="two-step"):
    """Per configuration: the mean per-seed difference to the baseline flown with the same seed
    (same noise, features and gusts), with its 95 % interval, for reprojection and RMSE. The
    paired interval is the fair test of "better than the baseline": the spread between seeds
    cancels."""
    base = {(r["scenario"], r["seed"]): r for r in rows if r["config"] == baseline}
    for a in agg:
        for key, short in [("mean_reprojection_px", "d_reprojection_px"), ("position_rmse_m", "d_rmse_m")]:
            d = [float(r[key]) - float(base[(r["scenario"], r["seed"])][key]) for r in rows
                 if r["scenario"] == a["scenario"] and r["config"] == a["config"]
                 and (r["scenario"], r["seed"]) in base]
            m, h = mean_ci(d)
            a[short] = m
            a[short + "_ci95"] = h
        better = (a["d_reprojection_px"] + a["d_reprojection_px_ci95"] < 0 and
                  a["d_rmse_m"] + a["d_rmse_m_ci95"] <= 0)
        no_worse = (a["d_reprojection_px"] - a["d_reprojection_px_ci95"] <= 0 and
                    a["d_rmse_m"] - a["d_rmse_m_ci95"] <= 0)
        a["vs_" + baseline.replace("-", "_")] = ("dominates" if better else
                                               "within" if no_worse else "trades")


def read_runs(path):
    """runs.csv back into rows (numbers and booleans as written by write_csv)."""
    if not os.path.exists(path):
        sys.exit("evaluate.py: --replot needs %s" % path)
    out = []
    with open(path) as f:
        for r in csv.DictReader(f):
            for k in METRICS:
                if k not in r:  # a metric the SIL of these runs did not write yet
                    continue
                v = r[k]
                r[k] = (v == "True") if v in ("True", "False") else float(v)
            r["seed"] = int(r["seed"])
            r["weight"] = float(r["weight"]) if r["weight"] != "" else ""
            out.append(r)
    return out


def write_csv(path, rows, keys):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)


def provenance(script="sim/eval/evaluate.py"):
    """The command line, the commit and the date, for the top of a generated page."""
    try:
        commit = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True).stdout.strip()
    except OSError:
        commit = "?"
    import datetime
    args = " ".join(a if " " not in a else "'%s'" % a for a in sys.argv[1:])
    return ("Made by `/usr/bin/python3 %s %s` at commit %s, %s (UTC)."
            % (script, args, commit or "?", datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M")))


def write_markdown(path, agg, seeds, made_by):
    lines = [made_by, "","| scenario | configuration | completed | visible >= 99 % | POI visible | reprojection px | "
             "image speed px/s | position RMSE m | max tilt deg | reprojection - two-step px | "
             "RMSE - two-step m | vs two-step | all landmarks tracked |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for a in agg:
        lines.append("| %s | %s | %d/%d | %d/%d | %.3f ± %.3f | %.1f ± %.1f | %.1f ± %.1f | %.3f ± %.3f | %.1f ± %.1f |" % (
            a["scenario"], a["config"], round(a["completed_rate"] * a["seeds"]), a["seeds"],
            round(a["visible_ge_99_rate"] * a["seeds"]), a["seeds"],
            a["poi_visible_fraction"], a["poi_visible_fraction_ci95"],
            a["mean_reprojection_px"], a["mean_reprojection_px_ci95"],
            a["mean_image_speed_px_s"], a["mean_image_speed_px_s_ci95"],
            a["position_rmse_m"], a["position_rmse_m_ci95"], a["max_tilt_deg"], a["max_tilt_deg_ci95"])
            + (" %+.1f ± %.1f | %+.3f ± %.3f | %s |" % (a["d_reprojection_px"], a["d_reprojection_px_ci95"],
                                                      a["d_rmse_m"], a["d_rmse_m_ci95"], a["vs_two_step"])
               if "vs_two_step" in a and a["config"] != "two-step" else " | | |")
            + (" %.3f ± %.3f (%d/%d always) |" % (a["all_landmarks_tracked_fraction"],
                                                 a["all_landmarks_tracked_fraction_ci95"],
                                                 round(a["all_landmarks_always_rate"] * a["seeds"]), a["seeds"])
               if not math.isnan(a.get("all_landmarks_tracked_fraction", float("nan"))) else " — |"))
    lines.append("")
    lines.append("Means over %d seeds with 95 %% intervals (Student t). Reprojection is over visible ticks. "
                 "The difference columns pair each flight with the two-step flight of the same seed; "
                 "'dominates': better reprojection and no worse RMSE, both outside the paired 95 %% "
                 "interval; 'within': no worse in either within the interval; 'trades': worse in one. "
                 "'All landmarks tracked': the fraction of ticks with a tracked feature on every landmark "
                 "(both piles, both spots), and the seeds where that held on every tick." % seeds)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def plot(out_dir, agg):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("evaluate.py: matplotlib not found (run with /usr/bin/python3): no figures", file=sys.stderr)
        return []
    written = []
    for scenario in sorted({a["scenario"] for a in agg}):
        rs = [a for a in agg if a["scenario"] == scenario]
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        names = []
        for a in rs:
            n = a["config"].split(" Q=")[0]
            if a["mode"] == "on" and n not in names:
                names.append(n)
        for i, name in enumerate(names):
            colour = ["C0", "C1", "C4", "C5", "C6"][i % 5]
            points = sorted([a for a in rs if a["mode"] == "on" and a["config"].split(" Q=")[0] == name],
                            key=lambda a: a["weight"])
            # the curve joins the weights that complete every seed; the others (their metrics
            # cover only the seconds before the loss) are drawn hollow, with their completion
            curve = [a for a in points if a["completed_rate"] >= 1.0]
            ax.errorbar([a["mean_reprojection_px"] for a in curve], [a["position_rmse_m"] for a in curve],
                        xerr=[a["mean_reprojection_px_ci95"] for a in curve],
                        yerr=[a["position_rmse_m_ci95"] for a in curve], fmt="o-", color=colour, capsize=3,
                        label="%s over Q_perception" % name)
            for a in points:
                label = "%g" % a["weight"]
                if a["completed_rate"] < 1.0:
                    ax.plot([a["mean_reprojection_px"]], [a["position_rmse_m"]], "o", mfc="none", color=colour)
                    label += " (%d/%d)" % (round(a["completed_rate"] * a["seeds"]), a["seeds"])
                ax.annotate(label, (a["mean_reprojection_px"], a["position_rmse_m"]),
                            textcoords="offset points", xytext=(5, 4), fontsize=7, color=colour)
        for a, colour in zip([a for a in rs if a["mode"] != "on"], ["C3", "C2"]):
            ax.errorbar([a["mean_reprojection_px"]], [a["position_rmse_m"]], xerr=[a["mean_reprojection_px_ci95"]],
                        yerr=[a["position_rmse_m_ci95"]], fmt="s", color=colour, capsize=3,
                        label="%s (completed %d/%d)" % (a["config"], round(a["completed_rate"] * a["seeds"]),
                                                        a["seeds"]))
        ax.set_xlabel("mean reprojection of the point of interest [px] (over visible ticks)")
        ax.set_ylabel("position RMSE [m]")
        ax.set_title("%s: %d seeds, means with 95 %% intervals\n(hollow: weights that did not complete every seed)"
                     % (scenario, rs[0]["seeds"]), fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = os.path.join(out_dir, "tradeoff-%s.png" % scenario)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sil", default=None, help="the pampc-sil binary (default: build/sim/pampc-sil, "
                    "or build/sim/pampc-sil-float with --scalar float)")
    ap.add_argument("--scalar", choices=["double", "float"], default="double",
                    help="the firmware's scalar: float is what the board flies")
    ap.add_argument("--scenarios", default=DEFAULT_SCENARIOS)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--weights", default="0,5,20,50,100", help="Q_perception values of the PAMPC curve")
    ap.add_argument("--pampc-set", action="append", default=[], help="extra --set for the PAMPC runs only")
    ap.add_argument("--variant", action="append", default=[],
                    help="another PAMPC curve: NAME:key=value,... (e.g. aim:controller.heading_to_poi=1); "
                         "the plain one is 'pampc' unless --no-default-variant")
    ap.add_argument("--no-default-variant", action="store_true")
    ap.add_argument("--set", action="append", default=[], help="extra --set for every run (before a variant's own, which win)")
    ap.add_argument("--no-baselines", action="store_true")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--replot", action="store_true", help="no flights: tables and figures from DIR/runs.csv")
    args = ap.parse_args()

    if args.sil is None:
        args.sil = os.path.join(ROOT, "build", "sim", "pampc-sil" + ("-float" if args.scalar == "float" else ""))
    if not os.access(args.sil, os.X_OK):
        sys.exit("evaluate.py: %s is not an executable (build it: cmake --build build --target pampc-sil)" % args.sil)
    if args.seeds < 1:
        sys.exit("evaluate.py: --seeds must be >= 1")
    try:
        weights = [float(w) for w in args.weights.split(",") if w.strip()]
    except ValueError:
        sys.exit("evaluate.py: --weights takes comma-separated numbers, got '%s'" % args.weights)
    scenarios = [s.strip() for s in args.scenarios.split(",") if s.strip()]
    for s in scenarios:
        if not os.path.exists(scenario_file(s)[0]):
            sys.exit("evaluate.py: unknown scenario '%s' (%s)" % (s, scenario_file(s)[0]))
    variants = ([] if args.no_default_variant else [("pampc", [])]) + [parse_variant(v) for v in args.variant]
    configs = configurations(weights, variants, args.pampc_set)
    if args.no_baselines:
        configs = [c for c in configs if c[1] == "on"]
    os.makedirs(args.out, exist_ok=True)

    jobs = []
    for sc in scenarios:
        ratio = scenario_velocity_ratio(sc)
        for (label, mode, weight, sets) in configs:
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                jobs.append((sc, label, mode, weight, list(args.set) + sets, seed, ratio))
    done = [0]
    lock = threading.Lock()
    errors = []

    def run(job):
        sc, label, mode, weight, sets, seed, ratio = job
        summary, err = fly(args.sil, sc, seed, mode, weight, sets, ratio)
        with lock:
            done[0] += 1
            if done[0] == len(jobs) or done[0] % max(1, len(jobs) // 100) == 0:
                sys.stderr.write("\r  evaluate: %d / %d flights (%s, %s, seed %d)        " % (done[0], len(jobs), sc, label, seed))
                sys.stderr.flush()
            if err:
                errors.append(err)
        if summary is None:
            return None
        if summary.get("scalar", args.scalar) != args.scalar:
            # e.g. --scalar float with --sil pointing at the double build: the page would claim float
            with lock:
                errors.append("%s flies the firmware in %s, not --scalar %s (use pampc-sil-float for float)"
                              % (args.sil, summary.get("scalar"), args.scalar))
            return None
        row = {"scenario": sc, "config": label, "mode": mode, "weight": "" if weight is None else weight,
               "seed": seed}
        for k in METRICS:
            row[k] = summary.get(k)
        return row

    if args.replot:
        rows = read_runs(os.path.join(args.out, "runs.csv"))
        scenarios = [s for s in scenarios if any(r["scenario"] == s for r in rows)]
        known = {c[0] for c in configs}
        configs += [(c, None, None, []) for c in dict.fromkeys(r["config"] for r in rows) if c not in known]
    else:
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            rows = [r for r in pool.map(run, jobs) if r is not None]
        sys.stderr.write("\n")
        write_csv(os.path.join(args.out, "runs.csv"), rows, ["scenario", "config", "mode", "weight", "seed"] + METRICS)
    agg = aggregate(rows)
    if any(r["config"] == "two-step" for r in rows):
        paired_with_baseline(rows, agg)
    order = {c[0]: i for i, c in enumerate(configs)}
    agg.sort(key=lambda a: (scenarios.index(a["scenario"]), order.get(a["config"], 99)))
    keys = list(agg[0].keys()) if agg else []
    write_csv(os.path.join(args.out, "summary.csv"), agg, keys)
    made_by_path = os.path.join(args.out, "made_by.txt")
    if args.replot and os.path.exists(made_by_path):
        with open(made_by_path) as f:
            made_by = f.read().strip() + " Tables and figures re-drawn from its runs.csv with --replot."
    else:
        made_by = provenance()
        with open(made_by_path, "w") as f:
            f.write(made_by + "\n")
    write_markdown(os.path.join(args.out, "summary.md"), agg, args.seeds, made_by)
    figures = plot(args.out, agg)
    with open(os.path.join(args.out, "summary.md")) as f:
        print(f.read())
    print("wrote %s/runs.csv, summary.csv, summary.md%s" % (args.out, "".join(", " + os.path.basename(p) for p in figures)))
    for e in errors:
        print("evaluate.py: failed: " + e, file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
