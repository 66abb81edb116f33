#!/usr/bin/env python3
"""The include rules of DESIGN.md's layers, checked on the sources: dependencies point one way
(sim -> hal -> firmware), and inside them each component includes only those below it.

  firmware/common    the scalar types, status codes and the state layout: includes nothing else
  firmware/messages  the messages that cross the controller's boundary (common)
  hal/interfaces     what the firmware's app needs from the outside (common, messages)
  firmware/model -> ocp -> solver -> control -> app   (each also: common, messages)
  firmware/app       the only firmware component that includes hal/ (hal/interfaces)
  hal/linux, hal/sim implement hal/interfaces on the board and in the SIL
  sim/               the host rig, may include all of the above

  python3 toolchain/check-include-layers.py [--root DIR] [--expect N]
Prints one line per include that breaks a rule. Exit 0 when there is none (or, with --expect N,
when there are exactly N: the rule test's proof that the check can fail).
"""
import argparse
import os
import re
import sys

BASE = {"firmware/common", "firmware/messages"}
ALLOWED = {
    "firmware/common": set(),
    "firmware/messages": {"firmware/common"},
    "hal/interfaces": BASE,
    "firmware/model": BASE,
    "firmware/ocp": BASE | {"firmware/model"},
    "firmware/solver": BASE | {"firmware/model", "firmware/ocp"},
    "firmware/control": BASE | {"firmware/model", "firmware/ocp", "firmware/solver"},
    "firmware/app": BASE | {"firmware/model", "firmware/ocp", "firmware/solver", "firmware/control",
                            "hal/interfaces"},
    "hal/sim": BASE | {"hal/interfaces"},
    "hal/linux": BASE | {"hal/interfaces", "firmware/model", "firmware/ocp", "firmware/solver",
                         "firmware/control", "firmware/app"},
}
SIM_MAY_NOT = ("tests/", "toolchain/")  # sim/ may include firmware/ and hal/, not the test tree
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def component(path):
    """firmware/model/x.hpp -> firmware/model; sim/x.cpp -> sim; None outside the layers."""
    parts = path.split("/")
    if parts[0] in ("firmware", "hal") and len(parts) >= 3:
        return "/".join(parts[:2])
    if parts[0] == "sim":
        return "sim"
    return None


def violations(root):
    found = []
    for top in ("firmware", "hal", "sim"):
        for d, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if not f.endswith((".hpp", ".cpp", ".h")):
                    continue
                rel = os.path.relpath(os.path.join(d, f), root).replace(os.sep, "/")
                own = component(rel)
                if own is None:
                    continue
                text = open(os.path.join(d, f), encoding="utf-8", errors="replace").read()
                for m in INCLUDE.finditer(text):
                    inc = m.group(1)
                    target = component(inc)
                    line = text.count("\n", 0, m.start()) + 1
                    if own == "sim":
                        if inc.startswith(SIM_MAY_NOT):
                            found.append(f"{rel}:{line}: sim/ includes {inc}")
                        continue
                    if target is None:
                        if inc.startswith(("sim/", "tests/", "toolchain/")):
                            found.append(f"{rel}:{line}: {own} includes {inc} (host code)")
                        continue
                    if target != own and target not in ALLOWED.get(own, set()):
                        found.append(f"{rel}:{line}: {own} may not include {target} ({inc})")
                    if own not in ALLOWED:
                        found.append(f"{rel}:{line}: {own} is no known layer (add it to the rules)")
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--expect", type=int, help="pass only when exactly this many violations are found")
    args = ap.parse_args()
    found = violations(args.root)
    for v in found:
        print(v)
    if args.expect is not None:
        ok = len(found) == args.expect
        print(f"check-include-layers: {len(found)} violations, expected {args.expect}")
        return 0 if ok else 1
    print(f"check-include-layers: {len(found)} violations in {args.root}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
