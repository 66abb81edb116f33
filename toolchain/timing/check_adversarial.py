#!/usr/bin/env python3
"""Checks pampc-timing --adversarial --json (times are not asserted: they belong to the machine).

usage: check_adversarial.py PAMPC_TIMING [pampc-timing options...]
Asserts: the contract keys; every family ran its cases; no case exceeded the QP's caps and every
usable status came with a finite command within the input bounds (the tool's exit code says the
same); the nominal family needs no working-set change and no fallback; the set is adversarial
(the tight-bounds family reaches the working-set cap and runs the interior-point fallback), so a
change that made it easy would be seen."""
import json
import subprocess
import sys


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    cmd = [sys.argv[1], "--adversarial", "--json"] + sys.argv[2:]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if p.returncode not in (0, 3):
        print("pampc-timing failed (%d): %s" % (p.returncode, p.stderr))
        return 1
    r = json.loads(p.stdout)
    fails = []
    for key in ("scalar", "horizon_nodes", "seeds", "caps", "families", "worst_feedback_us",
                "worst_case", "caps_held", "commands_ok"):
        if key not in r:
            fails.append("missing key %s" % key)
    if fails:
        print("\n".join(fails))
        return 1
    fam = {f["family"]: f for f in r["families"]}
    for name in ("nominal", "estimate-jump", "tight-bounds", "ill-conditioned"):
        if fam.get(name, {}).get("cases") != r["seeds"]:
            fails.append("family %s did not run %d cases" % (name, r["seeds"]))
    if fails:
        print("\n".join(fails))
        return 1
    caps = r["caps"]
    for f in r["families"]:
        if f["max_active_set_iterations"] > caps["active_set_iterations"]:
            fails.append("%s: %d working-set changes over the cap %d" % (
                f["family"], f["max_active_set_iterations"], caps["active_set_iterations"]))
        if f["max_ipm_iterations"] > caps["ipm_iterations"]:
            fails.append("%s: %d interior-point iterations over the cap %d" % (
                f["family"], f["max_ipm_iterations"], caps["ipm_iterations"]))
        if f["bad_commands"] or f["caps_exceeded"]:
            fails.append("%s: %d commands not finite / out of bounds on a usable status, %d caps "
                         "exceeded" % (f["family"], f["bad_commands"], f["caps_exceeded"]))
    if not r["caps_held"] or not r["commands_ok"] or p.returncode != 0:
        fails.append("the tool reports caps_held=%s commands_ok=%s (exit %d)" % (
            r["caps_held"], r["commands_ok"], p.returncode))
    n = fam["nominal"]
    if n["max_active_set_iterations"] != 0 or n["fallbacks"] or n["unusable"]:
        fails.append("nominal: %d working-set changes, %d fallbacks, %d unusable (expected none)" % (
            n["max_active_set_iterations"], n["fallbacks"], n["unusable"]))
    t = fam["tight-bounds"]
    if t["max_active_set_iterations"] < caps["active_set_iterations"] or t["fallbacks"] == 0:
        fails.append("tight-bounds is no longer adversarial: %d working-set changes (cap %d), %d "
                     "fallbacks" % (t["max_active_set_iterations"], caps["active_set_iterations"],
                                    t["fallbacks"]))
    if fails:
        print("\n".join(fails))
        return 1
    print("adversarial set (%s, N = %d, %d seeds): caps held, usable commands finite and within "
          "bounds; worst feedback %.1f us (%s)" % (r["scalar"], r["horizon_nodes"], r["seeds"],
                                                   r["worst_feedback_us"], r["worst_case"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
