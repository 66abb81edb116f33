#!/usr/bin/env python3
"""Static worst-case stack of a call tree, from GCC's -fcallgraph-info=su files (.ci).

    stack_callgraph.py --entry REGEX [--indirect REGEX ...] [--show N] DIR_OR_FILE...

Reads every *.ci file under the given directories (GCC writes one per object when compiling
with -fcallgraph-info=su: nodes are functions with their own frame size, edges are calls),
finds the function whose demangled name matches --entry (the first match that has a frame
size), and sums frame sizes along the deepest call path below it.

  - An indirect call (virtual / function pointer) is taken as a call to the deepest of the
    functions matching any --indirect REGEX (the HAL implementations the tick calls through
    its interfaces). Without --indirect, or for an indirect call below one already resolved,
    it counts 0 bytes and is listed as unresolved.
  - A function with no .ci node (libc, libm, libstdc++) counts 0 bytes and is listed as
    external; a "dynamic" frame (alloca / VLA) is listed too.
  - Recursion makes the figure unbounded: reported, exit 1.
Prints one line "stack-static: entry=... bytes=N functions=M" and the deepest path; exit 0,
1 (recursion or no entry found), 2 (usage, no .ci files).
"""
import argparse
import os
import re
import sys

NODE_RE = re.compile(r'^node: \{ title: "(?P<title>(?:[^"\\]|\\.)*)" label: "(?P<label>(?:[^"\\]|\\.)*)"')
EDGE_RE = re.compile(r'^edge: \{ sourcename: "(?P<src>(?:[^"\\]|\\.)*)" targetname: "(?P<dst>(?:[^"\\]|\\.)*)"')
BYTES_RE = re.compile(r'(\d+) bytes \(([a-z,]+)\)')
INDIRECT = "__indirect_call"
# GCC names weak / COMDAT functions (templates, explicit instantiations) "FILE:_Zmangled" in the
# object that defines them and "_Zmangled" where they are called: one function, one name.
FILE_PREFIX_RE = re.compile(r'^.*:(?=_Z)')


def norm(title):
    return FILE_PREFIX_RE.sub("", title)


def load(paths):
    frames = {}    # title -> (bytes, qualifier)
    names = {}     # title -> demangled name
    calls = {}     # title -> set of titles
    files = 0
    ci_files = []
    for p in paths:
        if os.path.isfile(p):
            ci_files.append(p)
        for d, _, fs in os.walk(p):
            ci_files.extend(os.path.join(d, f) for f in fs if f.endswith(".ci"))
    for full in sorted(set(ci_files)):
        files += 1
        with open(full, errors="replace") as fh:
            for line in fh:
                m = NODE_RE.match(line)
                if m:
                    t = norm(m.group("title"))
                    label = m.group("label").replace("\\n", "\n")
                    names.setdefault(t, label.split("\n")[0])
                    b = BYTES_RE.search(label)
                    if b:
                        size, qual = int(b.group(1)), b.group(2)
                        # the same inline / template function in several objects: the
                        # largest frame (different inlining decisions)
                        if t not in frames or size > frames[t][0]:
                            frames[t] = (size, qual)
                    continue
                m = EDGE_RE.match(line)
                if m:
                    calls.setdefault(norm(m.group("src")), set()).add(norm(m.group("dst")))
    return files, frames, names, calls


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--entry", required=True, help="regex on the demangled name of the root")
    ap.add_argument("--indirect", action="append", default=[],
                    help="regex: candidates of an indirect call (repeatable)")
    ap.add_argument("--show", type=int, default=12, help="path entries to print")
    ap.add_argument("paths", nargs="+")
    a = ap.parse_args()

    files, frames, names, calls = load(a.paths)
    # GCC emits the base-object constructor / destructor (C2 / D2) and calls the complete-object
    # one (C1 / D1), an alias of it when there are no virtual bases: same code, same frame.
    for t in list(calls) + [d for ds in calls.values() for d in ds]:
        for alias, real in (("C1E", "C2E"), ("D1E", "D2E")):
            r = t.replace(alias, real, 1)
            if t not in frames and alias in t and r in frames:
                frames[t] = frames[r]
                names.setdefault(t, names.get(r, r))
    if files == 0:
        print("stack-static: no .ci files under %s (build with -fcallgraph-info=su)" % " ".join(a.paths))
        return 2
    entry_re = re.compile(a.entry)
    entries = sorted(t for t in frames if entry_re.search(names.get(t, t)))
    if not entries:
        print("stack-static: no function with a frame matches --entry '%s' (%d .ci files)" % (a.entry, files))
        return 1
    entry = entries[0]
    indirect_res = [re.compile(r) for r in a.indirect]
    candidates = sorted(t for t in frames if any(r.search(names.get(t, t)) for r in indirect_res))

    memo = {}
    externals, dynamic, unresolved = set(), set(), [0]
    cycle = []
    on_path = set()

    def deepest(t, inside):
        key = (t, inside)
        if key in memo:
            return memo[key]
        if key in on_path:
            cycle.append(names.get(t, t))
            return (0, [])
        on_path.add(key)
        own = 0
        if t in frames:
            own, qual = frames[t]
            if "dynamic" in qual:
                dynamic.add(names.get(t, t) + " (" + qual + ")")
        elif t != INDIRECT:
            externals.add(names.get(t, t))
        targets = set(calls.get(t, ()))
        child_inside = inside
        if t == INDIRECT:
            if candidates and not inside:
                targets = set(candidates)
                child_inside = True
            else:
                unresolved[0] += 1
        best = (0, [])
        for c in sorted(targets):
            r = deepest(c, child_inside)
            if r[0] > best[0]:
                best = r
        on_path.discard(key)
        label = names.get(t, t) if t != INDIRECT else "(indirect call)"
        res = (own + best[0], [(own, label)] + best[1])
        memo[key] = res
        return res

    total, path = deepest(entry, False)
    print("stack-static: entry=%s bytes=%d functions=%d ci_files=%d" % (names.get(entry, entry), total,
                                                                          len(memo), files))
    print("stack-static: deepest path (own frame bytes, function):")
    for own, label in path[: a.show]:
        print("stack-static:   %6d  %s" % (own, label[:150]))
    if len(path) > a.show:
        print("stack-static:   ... %d more" % (len(path) - a.show))
    if candidates:
        print("stack-static: indirect calls resolved to %d candidate(s) matching %s" % (len(candidates), a.indirect))
    if unresolved[0]:
        print("stack-static: %d indirect call site(s) unresolved (counted 0 bytes)" % unresolved[0])
    if externals:
        ext = sorted(externals)
        print("stack-static: %d external function(s) counted 0 bytes (libc/libm/libstdc++): %s%s"
              % (len(ext), ", ".join(e[:40] for e in ext[:12]), " ..." if len(ext) > 12 else ""))
    if dynamic:
        print("stack-static: dynamic frames (alloca/VLA): %s" % ", ".join(sorted(dynamic)))
    if cycle:
        print("stack-static: RECURSION through %s: the static figure is unbounded" % ", ".join(sorted(set(cycle))))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
