#!/usr/bin/env python3
"""Test of instructions-armhf.sh (ctest, host only): runs it twice with --json and the given
arguments and checks that the output is well-formed, that every column has positive prepare,
feedback and total counts with total == prepare + feedback to 1e-4 over the counted ticks
(total_minus_sum), and that the two runs give the same counts (instruction counts are
deterministic). Never a timing. Usage: check_instructions.py SCRIPT ARGS..."""
import json
import subprocess
import sys


def once(argv):
    p = subprocess.run(argv + ["--json"], capture_output=True, text=True)
    if p.returncode != 0:
        print(f"FAIL: {' '.join(argv)} exit {p.returncode}\n{p.stderr}")
        sys.exit(1)
    return json.loads(p.stdout)


def main():
    argv = sys.argv[1:]
    if not argv:
        print(__doc__)
        sys.exit(2)
    a, b = once(argv), once(argv)
    errors = []
    cols = a.get("columns")
    if not isinstance(cols, list) or not cols:
        errors.append(f"no columns: {a}")
        cols = []
    for c in cols:
        name = c.get("column")
        for k in ("prepare_instructions", "feedback_instructions", "total_instructions"):
            v = c.get(k)
            if not isinstance(v, int) or v <= 0:
                errors.append(f"{name}: {k} = {v!r} (want a positive integer)")
        # total counts both phases in one run: equal to the sum up to a few instructions per
        # tick (alignment-dependent library paths; callgrind shows the same), far below 1e-4
        slack = 1e-4 * (c.get("total_instructions") or 0) * a.get("iterations", 0)
        if not isinstance(c.get("total_minus_sum"), int) or abs(c["total_minus_sum"]) > slack:
            errors.append(f"{name}: total - (prepare + feedback) = {c.get('total_minus_sum')!r} "
                          f"(want |.| <= {slack:.0f})")
        if not isinstance(c.get("emulated"), bool):
            errors.append(f"{name}: emulated = {c.get('emulated')!r}")
        if name.startswith("armhf") and c.get("emulated") is not True:
            errors.append(f"{name}: pampc-timing did not say it runs emulated under qemu-arm")
    if a != b:
        errors.append(f"two runs differ:\n{json.dumps(a)}\n{json.dumps(b)}")
    if errors:
        print("\n".join("FAIL: " + e for e in errors))
        sys.exit(1)
    for c in cols:
        print(f"ok {c['column']}: prepare {c['prepare_instructions']} feedback "
              f"{c['feedback_instructions']} total {c['total_instructions']} per tick")


if __name__ == "__main__":
    main()
