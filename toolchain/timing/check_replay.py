#!/usr/bin/env python3
"""Tests of pampc-timing --replay LOG.csv (ctest, host only).

  check_replay.py BINARY LOG.csv                       replay a recorded log: contract JSON,
                                                       ticks == data rows (counted here with
                                                       the csv module), text mode, error cases
  check_replay.py BINARY --record PAMPC_SIL SCENARIO   record a short SIL run first, then the same

Error cases (each must fail with a non-zero exit and a message naming the place):
missing file; missing columns (all of them named); a row with a non-number (file:line and the
column); a short row (file:line); time going backwards (file:line)."""
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_timing_json import contract_errors  # noqa: E402

failures = []


def expect(cond, what):
    if not cond:
        failures.append(what)


def run(binary, *args):
    return subprocess.run([binary, *args], capture_output=True, text=True)


def data_rows(path):
    with open(path, newline="") as f:
        return sum(1 for row in csv.reader(f)) - 1  # minus the header


def has_delivered_poi(log):
    with open(log, newline="") as f:
        return "poi_meas_x" in next(csv.reader(f))


def check_replay(binary, log, want_delivered=None):
    rows = data_rows(log)
    delivered = has_delivered_poi(log)
    if want_delivered is not None:
        expect(delivered == want_delivered,
               f"{log}: poi_meas_* columns {'present' if delivered else 'absent'}")
    expect(rows > 0, f"{log}: no data rows")
    p = run(binary, "--replay", log, "--json")
    expect(p.returncode == 0, f"--replay --json exit {p.returncode}: {p.stderr}")
    if p.returncode != 0:
        return
    doc = json.loads(p.stdout)
    for e in contract_errors(doc):
        failures.append("contract: " + e)
    expect(doc.get("iterations") == rows, f"iterations {doc.get('iterations')} != {rows} rows")
    expect(doc.get("rows") == rows, f"rows {doc.get('rows')} != {rows}")
    expect(doc.get("source") == "replay", f"source {doc.get('source')!r}")
    want_poi = "delivered" if delivered else "true"
    expect(doc.get("replay_poi") == want_poi, f"replay_poi {doc.get('replay_poi')!r} != {want_poi!r}")
    expect(("no poi_meas_* columns" in p.stderr) == (not delivered),
           f"stderr note on the true point of interest wrong: {p.stderr.strip()!r}")
    expect(doc.get("init_ticks") == 1, f"init_ticks {doc.get('init_ticks')} (want 1 initialisation)")
    expect(doc.get("idle_ticks", -1) + doc.get("fallback_ticks", -1) < rows,
           f"every tick idle or fallback: {doc}")
    t = run(binary, "--replay", log)
    expect(t.returncode == 0, f"--replay (text) exit {t.returncode}: {t.stderr}")
    expect(f"replay of {log}: {rows} rows = ticks" in t.stdout, "text: no 'replay of' line")
    expect("histogram of total" in t.stdout, "text: no histogram")
    print(f"replay ok: {rows} rows, total_us p50 {doc['total_us']['p50']}")


def expect_error(binary, path, needles, what):
    p = run(binary, "--replay", path, "--json")
    expect(p.returncode != 0, f"{what}: exit 0 (want an error)")
    expect(p.stdout.strip() == "", f"{what}: printed a summary: {p.stdout[:200]}")
    for n in needles:
        expect(n in p.stderr, f"{what}: stderr lacks {n!r}: {p.stderr.strip()}")


def check_errors(binary, log, tmp):
    with open(log) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")

    missing = os.path.join(tmp, "does-not-exist.csv")
    expect_error(binary, missing, [missing, "cannot open"], "missing file")

    drop = {"est_qw", "poi_x"}
    keep = [i for i, h in enumerate(header) if h not in drop]
    cut = os.path.join(tmp, "cut.csv")
    with open(cut, "w") as f:
        for ln in lines:
            fields = ln.split(",")
            f.write(",".join(fields[i] for i in keep) + "\n")
    expect_error(binary, cut, [cut + ":1:", "est_qw", "poi_x"], "missing columns")

    bad = os.path.join(tmp, "bad.csv")
    col = header.index("est_px")
    with open(bad, "w") as f:
        for n, ln in enumerate(lines):
            if n == 5:  # file line 6
                fields = ln.split(",")
                fields[col] = "1.2x"
                ln = ",".join(fields)
            f.write(ln + "\n")
    expect_error(binary, bad, [bad + ":6:", "est_px", "1.2x"], "bad number")

    short = os.path.join(tmp, "short.csv")
    with open(short, "w") as f:
        for n, ln in enumerate(lines):
            f.write((",".join(ln.split(",")[:10]) if n == 3 else ln) + "\n")
    expect_error(binary, short, [short + ":4:", "fields"], "short row")

    back = os.path.join(tmp, "back.csv")
    with open(back, "w") as f:
        for n, ln in enumerate(lines):
            if n == 7:
                fields = ln.split(",")
                fields[header.index("t_s")] = "-1.0"
                ln = ",".join(fields)
            f.write(ln + "\n")
    expect_error(binary, back, [back + ":8:", "backwards"], "time backwards")

    if "poi_meas_x" in header:  # the delivered point of interest: all of its columns or none
        partial = os.path.join(tmp, "partial-poi.csv")
        keep = [i for i, h in enumerate(header) if h != "poi_meas_vz"]
        with open(partial, "w") as f:
            for ln in lines:
                fields = ln.split(",")
                f.write(",".join(fields[i] for i in keep) + "\n")
        expect_error(binary, partial, [partial + ":1:", "lacks poi_meas_vz"], "partial poi_meas")

    empty = os.path.join(tmp, "header-only.csv")
    with open(empty, "w") as f:
        f.write(lines[0] + "\n")
    expect_error(binary, empty, [empty, "no data rows"], "header only")


def main():
    if len(sys.argv) == 3:
        binary, log = sys.argv[1], sys.argv[2]
        with tempfile.TemporaryDirectory() as tmp:
            check_replay(binary, log)
            check_errors(binary, log, tmp)
    elif len(sys.argv) == 5 and sys.argv[2] == "--record":
        binary, sil, scenario = sys.argv[1], sys.argv[3], sys.argv[4]
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "run")
            r = subprocess.run([sil, "--scenario", scenario, "--set", "duration_s=0.5", "--out", out],
                               capture_output=True, text=True)
            expect(r.returncode == 0, f"pampc-sil exit {r.returncode}: {r.stderr}")
            if r.returncode == 0:
                log = os.path.join(out, "log.csv")
                check_replay(binary, log, want_delivered=True)  # today's SIL logs what it delivered
                check_errors(binary, log, tmp)
    else:
        print(__doc__)
        sys.exit(2)
    if failures:
        print("\n".join("FAIL: " + f for f in failures))
        sys.exit(1)
    print("ok")


if __name__ == "__main__":
    main()
