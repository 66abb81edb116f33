#!/usr/bin/env python3
"""Figures like the paper's from one or two SIL run directories (each with log.csv + summary.json).

  /usr/bin/python3 sim/plot/plot_run.py RUN_DIR [RUN_DIR2] [--out DIR]

Two run dirs are drawn side by side (e.g. out/on out/two-step of `pampc-sil --compare`). Writes:
  path3d.png        3D path, camera viewing direction (arrows) and the point of interest
  reprojection.png  the point of interest in the image plane, coloured by depth
  attitude.png      roll / pitch / yaw and commanded thrust over time
  compute.png       histogram of the controller's compute time per tick
and prints where they are. Uses Debian's matplotlib: run with /usr/bin/python3.
"""
import argparse
import csv
import json
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:  # pragma: no cover
    sys.exit("plot_run.py: matplotlib not found; run it with /usr/bin/python3 (Debian's python3-matplotlib)")

def load(run_dir):
    with open(os.path.join(run_dir, "log.csv")) as f:
        rows = list(csv.DictReader(f))
    cols = {k: [float(r[k]) for r in rows] for k in rows[0].keys()} if rows else {}
    summary = {}
    sp = os.path.join(run_dir, "summary.json")
    if os.path.exists(sp):
        with open(sp) as f:
            summary = json.load(f)
    return cols, summary


def title_of(run_dir, summary):
    mode = summary.get("mode", "on" if summary.get("perception", True) else "off")
    return "%s, perception %s" % (summary.get("scenario", os.path.basename(run_dir)), mode)


def plot_path(ax, c, title):
    ax.plot(c["px"], c["py"], c["pz"], color="k", lw=1.2, label="path")
    ax.plot(c["ref_px"], c["ref_py"], c["ref_pz"], color="0.6", lw=0.8, ls="--", label="reference")
    n = len(c["t_s"])
    step = max(1, n // 40)
    for i in range(0, n, step):
        d = (c["cam_axis_x"][i], c["cam_axis_y"][i], c["cam_axis_z"][i])  # optical axis, world
        ax.quiver(c["px"][i], c["py"][i], c["pz"][i], d[0], d[1], d[2], length=0.35, color="r", lw=0.7)
        if c["poi_exists"][i] > 0.5:
            ax.plot([c["px"][i], c["poi_x"][i]], [c["py"][i], c["poi_y"][i]], [c["pz"][i], c["poi_z"][i]],
                    color="b", lw=0.3, alpha=0.5)
    px = [c["poi_x"][i] for i in range(n) if c["poi_exists"][i] > 0.5]
    if px:
        ax.scatter(px, [c["poi_y"][i] for i in range(n) if c["poi_exists"][i] > 0.5],
                   [c["poi_z"][i] for i in range(n) if c["poi_exists"][i] > 0.5], color="b", s=4, label="point of interest")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title + "\n(red: camera axis, blue: to the point of interest)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")


def plot_reprojection(ax, c, title, width=640, height=480):
    vis = [i for i in range(len(c["t_s"])) if c["poi_visible"][i] > 0.5]
    if vis:
        sc = ax.scatter([c["poi_u_px"][i] for i in vis], [c["poi_v_px"][i] for i in vis],
                        c=[c["poi_depth_m"][i] for i in vis], cmap="viridis", s=5)
        plt.colorbar(sc, ax=ax, label="depth [m]")
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)  # image v grows downwards
    ax.plot([width / 2], [height / 2], "r+", ms=12)
    ax.set_aspect("equal")
    ax.set_xlabel("u [px]")
    ax.set_ylabel("v [px]")
    ax.set_title("%s\nvisible %.0f %% of ticks" % (title, 100.0 * len(vis) / max(1, len(c["t_s"]))), fontsize=9)


def plot_attitude(axes, c, title):
    t = c["t_s"]
    axes[0].plot(t, c["roll_deg"], label="roll")
    axes[0].plot(t, c["pitch_deg"], label="pitch")
    axes[0].plot(t, c["yaw_deg"], label="yaw", lw=0.8)
    axes[0].set_ylabel("attitude [deg]")
    axes[0].legend(fontsize=7)
    axes[0].set_title(title, fontsize=9)
    axes[1].plot(t, c["cmd_thrust_m_s2"], color="k")
    axes[1].set_ylabel("thrust [m/s^2]")
    axes[1].set_xlabel("t [s]")


def plot_compute(ax, c, title):
    v = [c["total_us"][i] for i in range(len(c["t_s"])) if c["init_tick"][i] < 0.5]
    if v:
        ax.hist(v, bins=60, color="steelblue")
        vs = sorted(v)
        ax.axvline(vs[len(vs) // 2], color="k", ls="--", label="median %.0f us" % vs[len(vs) // 2])
        ax.legend(fontsize=7)
    ax.set_xlabel("feedback + preparation per tick [us] (host)")
    ax.set_ylabel("ticks")
    ax.set_title(title, fontsize=9)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="one or two run directories")
    ap.add_argument("--out", help="where the PNGs go (default: the first run directory, or its parent for two)")
    a = ap.parse_args()
    if len(a.runs) > 2:
        ap.error("one or two run directories")
    data = []
    for r in a.runs:
        if not os.path.exists(os.path.join(r, "log.csv")):
            sys.exit("plot_run.py: no log.csv in '%s'" % r)
        c, s = load(r)
        if not c:
            sys.exit("plot_run.py: '%s/log.csv' has no rows" % r)
        data.append((c, title_of(r, s), s.get("image_width", 640), s.get("image_height", 480)))
    out = a.out or (a.runs[0] if len(a.runs) == 1 else os.path.dirname(os.path.abspath(a.runs[0])))
    os.makedirs(out, exist_ok=True)
    n = len(data)
    written = []

    fig = plt.figure(figsize=(6.5 * n, 5.5))
    for k, (c, t, _, _) in enumerate(data):
        plot_path(fig.add_subplot(1, n, k + 1, projection="3d"), c, t)
    written.append(os.path.join(out, "path3d.png"))
    fig.tight_layout()
    fig.savefig(written[-1], dpi=120)

    fig, axs = plt.subplots(1, n, figsize=(6.5 * n, 4.5), squeeze=False)
    for k, (c, t, w, h) in enumerate(data):
        plot_reprojection(axs[0][k], c, t, w, h)
    written.append(os.path.join(out, "reprojection.png"))
    fig.tight_layout()
    fig.savefig(written[-1], dpi=120)

    fig, axs = plt.subplots(2, n, figsize=(6.5 * n, 5.5), squeeze=False, sharex="col")
    for k, (c, t, _, _) in enumerate(data):
        plot_attitude([axs[0][k], axs[1][k]], c, t)
    written.append(os.path.join(out, "attitude.png"))
    fig.tight_layout()
    fig.savefig(written[-1], dpi=120)

    fig, axs = plt.subplots(1, n, figsize=(6.5 * n, 3.8), squeeze=False)
    for k, (c, t, _, _) in enumerate(data):
        plot_compute(axs[0][k], c, t)
    written.append(os.path.join(out, "compute.png"))
    fig.tight_layout()
    fig.savefig(written[-1], dpi=120)

    print("figures written:")
    for w in written:
        print("  " + w)


if __name__ == "__main__":
    main()
