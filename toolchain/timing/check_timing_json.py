#!/usr/bin/env python3
"""Runs pampc-timing with the given arguments and checks its --json output against the contract
in shared/DESIGN.md ("Timing analysis"): every key present, every statistic finite, non-negative
and ordered (p50 <= p99 <= p999 <= max, std >= 0). Usage: check_timing_json.py BINARY ARGS...
(check_replay.py imports contract_errors() from here.)"""
import json
import math
import subprocess
import sys


def contract_errors(doc):
    """The contract violations of one pampc-timing --json object (empty list: conforming)."""
    errors = []
    for phase in ("prepare_us", "feedback_us", "total_us"):
        st = doc.get(phase)
        if not isinstance(st, dict):
            errors.append(f"{phase} missing")
            continue
        for k in ("mean", "std", "p50", "p99", "p999", "max"):
            v = st.get(k)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                errors.append(f"{phase}.{k} = {v!r} (want a finite number >= 0)")
        if not errors and not (st["p50"] <= st["p99"] <= st["p999"] <= st["max"]):
            errors.append(f"{phase} quantiles not ordered: {st}")
        if not errors and not (0 < st["mean"] <= st["max"]):
            errors.append(f"{phase} mean outside (0, max]: {st}")
    for k in ("iterations", "horizon_nodes", "load", "deadline_misses"):
        if not isinstance(doc.get(k), int) or doc[k] < 0:
            errors.append(f"{k} = {doc.get(k)!r} (want an integer >= 0)")
    if doc.get("scalar") not in ("float", "double"):
        errors.append(f"scalar = {doc.get('scalar')!r}")
    for k in ("emulated", "fifo"):
        if not isinstance(doc.get(k), bool):
            errors.append(f"{k} = {doc.get(k)!r} (want a boolean)")
    if doc.get("load_kind") not in ("cpu", "memory"):
        errors.append(f"load_kind = {doc.get('load_kind')!r}")
    return errors


def main():
    out = subprocess.run(sys.argv[1:], check=True, capture_output=True, text=True).stdout
    doc = json.loads(out)
    errors = contract_errors(doc)
    if "--iterations" in sys.argv and doc.get("iterations") != int(sys.argv[sys.argv.index("--iterations") + 1]):
        errors.append("iterations differs from --iterations")
    if errors:
        print("\n".join(errors))
        print(out)
        sys.exit(1)
    print("ok", json.dumps(doc["total_us"]))


if __name__ == "__main__":
    main()
