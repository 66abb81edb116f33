#!/usr/bin/env python3
"""Is a change behaviour-neutral? Flies every shipped scenario (sim/scenarios/*.yaml) with the
SIL binaries of a build, double and float, and compares with the flights of another build:
every log row and every summary field must be equal except the wall-clock timing ones. Columns
and summary keys that only the second build has (an extended output contract) are listed, not
counted as differences.

  python3 sim/eval/same_flight.py --build build --out /tmp/after
  python3 sim/eval/same_flight.py --build /tmp/old/build --out /tmp/before
  python3 sim/eval/same_flight.py --compare /tmp/before /tmp/after   # exit 1 on any difference
"""
import argparse
import concurrent.futures
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# measured on the machine, not flown: these differ from run to run
# (ticks_over_budget counts ticks whose measured compute time exceeded the board budget)
TIMING = ("feedback_us", "prepare_us", "total_us", "rti_time_us", "wall_time_s", "real_time_factor",
          "ticks_over_budget")


def fly(build, out, jobs):
    scen_dir = os.path.join(ROOT, "sim", "scenarios")
    runs = []
    for name in sorted(f[:-5] for f in os.listdir(scen_dir) if f.endswith(".yaml")):
        for suffix in ("", "-float"):
            binary = os.path.join(build, "sim", "pampc-sil" + suffix)
            runs.append((binary, os.path.join(scen_dir, name + ".yaml"), os.path.join(out, name + suffix)))

    def one(run):
        binary, scenario, dest = run
        r = subprocess.run([binary, "--scenario", scenario, "--quiet", "--out", dest],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        return dest, r.returncode, r.stderr.strip()

    with concurrent.futures.ThreadPoolExecutor(jobs) as pool:
        for dest, rc, err in pool.map(one, runs):
            print(f"{os.path.basename(dest)}: exit {rc}" + (f" ({err.splitlines()[-1]})" if rc and err else ""))


def strip(d):
    return {k: (strip(v) if isinstance(v, dict) else v) for k, v in d.items()
            if not any(t in k for t in TIMING)}


def compare(before, after):
    differing = 0
    for name in sorted(os.listdir(before)):
        a_dir, b_dir = os.path.join(before, name), os.path.join(after, name)
        if not os.path.isdir(b_dir):
            print(f"{name}: missing in {after}")
            differing += 1
            continue
        a = list(csv.reader(open(os.path.join(a_dir, "log.csv"))))
        b = list(csv.reader(open(os.path.join(b_dir, "log.csv"))))
        # columns by name: a column the later build adds (a contract extended) is no difference,
        # one it drops is
        keep = [col for col in a[0] if not any(t in col for t in TIMING)]
        missing = [col for col in keep if col not in b[0]]
        added = [col for col in b[0] if col not in a[0]]
        ia = [a[0].index(col) for col in keep if col in b[0]]
        ib = [b[0].index(col) for col in keep if col in b[0]]
        rows = sum(1 for ra, rb in zip(a[1:], b[1:]) if [ra[j] for j in ia] != [rb[j] for j in ib])
        sa = strip(json.load(open(os.path.join(a_dir, "summary.json"))))
        sb = strip(json.load(open(os.path.join(b_dir, "summary.json"))))
        same_summary = all(sb.get(k) == v for k, v in sa.items())
        ok = rows == 0 and len(a) == len(b) and not missing and same_summary
        differing += not ok
        print(f"{name}: {len(a) - 1} vs {len(b) - 1} rows, {rows} differ (timing columns aside), "
              f"summary {'equal' if same_summary else 'DIFFERS'}"
              + (f", columns missing: {missing}" if missing else "")
              + (f", columns added: {added}" if added else ""))
    print("same flights" if differing == 0 else f"{differing} flights differ")
    return 1 if differing else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", help="build dir holding sim/pampc-sil and sim/pampc-sil-float")
    ap.add_argument("--out", help="where the flights go (one dir per scenario and scalar)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    args = ap.parse_args()
    if args.compare:
        return compare(*args.compare)
    if not (args.build and args.out):
        ap.error("give --build and --out, or --compare BEFORE AFTER")
    fly(args.build, args.out, args.jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
