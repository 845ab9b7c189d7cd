#!/usr/bin/env python3
"""Draws a `cmtm-bench optimize --out DIR` run as the paper's Figs. 6-8.

Usage: plot_optimization.py DIR   (reads DIR/summary.json, trajectory.csv, links.csv, iterations.csv)

Writes DIR/torque_base.png (the base joint's three torque components with their limit, Fig. 7),
DIR/torque_others.png (all other components, Fig. 8), DIR/snapshots.png (the arm among the obstacles at several
instants, Fig. 6) and DIR/convergence.png (cost and gradient norm per L-BFGS iteration, penalty rounds marked).
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def torque_columns(rows):
    return [k for k in rows[0] if k.startswith("tau:")]


def plot_torques(d, summary, rows, cols, base_joint):
    t = np.array([float(r["t"]) for r in rows])
    limits = summary["geometry"]["torque_limits"]
    run = summary["run"]
    for name, pick, title in (
        ("torque_base.png", lambda c: c.startswith("tau:" + base_joint + "."), "base joint " + base_joint),
        ("torque_others.png", lambda c: not c.startswith("tau:" + base_joint + "."), "all other joints"),
    ):
        fig, ax = plt.subplots(figsize=(7, 4))
        lim = None
        for i, c in enumerate(cols):
            if not pick(c):
                continue
            ax.plot(t, [float(r[c]) for r in rows], lw=1.2, label=c[4:])
            lim = limits[i] if lim is None else lim
        if lim is not None:
            for s in (1, -1):
                ax.axhline(s * lim, color="red", ls="--", lw=1)
            ax.text(t[-1], lim, f"limit {lim:g} N m ", color="red", va="top", ha="right", fontsize=8)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("joint torque [N m]")
        ax.set_title(f"{summary['scenario']}: torques of {title} ({run['gradient']} gradients)")
        ax.legend(fontsize=7, ncol=3 if len(ax.lines) > 6 else 1, loc="lower left")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(d, name), dpi=130)
        plt.close(fig)


def box_faces(center, half, rotation):
    c, h, R = np.array(center), np.array(half), np.array(rotation)
    corners = {}
    for sx in (-1, 1):
        for sy in (-1, 1):
            for sz in (-1, 1):
                corners[(sx, sy, sz)] = c + R @ (h * np.array([sx, sy, sz]))
    faces = []
    for axis in range(3):
        for s in (-1, 1):
            face = []
            for a, b in ((-1, -1), (-1, 1), (1, 1), (1, -1)):
                key = [0, 0, 0]
                key[axis] = s
                others = [k for k in range(3) if k != axis]
                key[others[0]], key[others[1]] = a, b
                face.append(corners[tuple(key)])
            faces.append(face)
    return faces


def draw_sphere(ax, center, r, color):
    u, v = np.mgrid[0 : 2 * math.pi : 16j, 0 : math.pi : 10j]
    ax.plot_surface(center[0] + r * np.cos(u) * np.sin(v), center[1] + r * np.sin(u) * np.sin(v),
                    center[2] + r * np.cos(v), color=color, alpha=0.35, linewidth=0)


def draw_capsule(ax, a, b, r, color):
    a, b = np.array(a), np.array(b)
    d = b - a
    n = np.linalg.norm(d)
    e = d / n
    p = np.cross(e, [1, 0, 0] if abs(e[0]) < 0.9 else [0, 1, 0])
    p /= np.linalg.norm(p)
    q = np.cross(e, p)
    th, s = np.mgrid[0 : 2 * math.pi : 16j, 0 : 1 : 2j]
    pts = a[:, None, None] + d[:, None, None] * s + r * (p[:, None, None] * np.cos(th) + q[:, None, None] * np.sin(th))
    ax.plot_surface(pts[0], pts[1], pts[2], color=color, alpha=0.35, linewidth=0)
    draw_sphere(ax, a, r, color)
    draw_sphere(ax, b, r, color)


def plot_snapshots(d, summary, rows, links):
    geo = summary["geometry"]
    fig = plt.figure(figsize=(9, 7.5))
    ax = fig.add_subplot(projection="3d")
    colors = ["tab:gray", "tab:brown", "tab:olive", "tab:pink", "tab:cyan"]
    for i, o in enumerate(geo["obstacles"]):
        col = colors[i % len(colors)]
        for s in o["shapes"]:
            if s["type"] == "box":
                ax.add_collection3d(Poly3DCollection(box_faces(s["center"], s["half_extents"], s["rotation"]),
                                                     facecolor=col, edgecolor="k", linewidths=0.3, alpha=0.35))
            elif s["type"] == "sphere":
                draw_sphere(ax, s["center"], s["radius"], col)
            else:
                draw_capsule(ax, s["from"], s["to"], s["radius"], col)
    # The arm at evenly spaced instants, early = light, late = dark.
    times = sorted({float(r["t"]) for r in links})
    shots = [times[round(k * (len(times) - 1) / 9)] for k in range(10)]
    cmap = plt.get_cmap("viridis")
    by_time = {}
    for r in links:
        by_time.setdefault(float(r["t"]), []).append(r)
    for k, t in enumerate(shots):
        caps = by_time[t]
        xs = [float(caps[0]["ax"])] + [float(c["bx"]) for c in caps]
        ys = [float(caps[0]["ay"])] + [float(c["by"]) for c in caps]
        zs = [float(caps[0]["az"])] + [float(c["bz"]) for c in caps]
        ax.plot(xs, ys, zs, "-o", color=cmap(k / 9), lw=3, ms=3, label=f"t = {t:.2f} s" if k in (0, 9) else None)
    ee = np.array([[float(r["ee_x"]), float(r["ee_y"]), float(r["ee_z"])] for r in rows])
    ax.plot(ee[:, 0], ee[:, 1], ee[:, 2], color="tab:red", lw=1, label="end-effector path")
    for v in geo["via_points"]:
        ax.scatter(*v["position"], color="red", marker="x", s=60)
    ax.scatter(*geo["target"]["position"], color="red", marker="*", s=120, label="via points (x), target (*)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_xlim(-1.2, 1.2)
    ax.set_ylim(-1.2, 1.2)
    ax.set_zlim(-0.4, 1.2)
    ax.set_box_aspect((2.4, 2.4, 1.6))
    ax.view_init(elev=32, azim=-60)
    ax.set_title(f"{summary['scenario']}: snapshots of the optimized motion")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "snapshots.png"), dpi=130)
    plt.close(fig)


def plot_convergence(d, summary, its):
    fig, ax = plt.subplots(figsize=(7, 4))
    x = np.arange(len(its))
    ax.semilogy(x, [float(r["cost"]) for r in its], label="cost")
    ax.semilogy(x, [float(r["gradient_norm"]) for r in its], label="|gradient|", alpha=0.7)
    for i in range(1, len(its)):
        if its[i]["round"] != its[i - 1]["round"]:
            ax.axvline(i, color="gray", ls=":", lw=1)
    ax.set_xlabel("L-BFGS iteration (dotted: new penalty round)")
    ax.set_title(f"{summary['scenario']}: convergence ({summary['run']['gradient']} gradients)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "convergence.png"), dpi=130)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    try:
        with open(os.path.join(d, "summary.json")) as f:
            summary = json.load(f)
        rows = read_csv(os.path.join(d, "trajectory.csv"))
        links = read_csv(os.path.join(d, "links.csv"))
        its = read_csv(os.path.join(d, "iterations.csv"))
    except (OSError, ValueError) as e:
        sys.exit(f"plot_optimization.py: cannot read the run in {d}: {e}")
    cols = torque_columns(rows)
    base_joint = summary["run"]["torque"][0]["joint"]
    plot_torques(d, summary, rows, cols, base_joint)
    plot_snapshots(d, summary, rows, links)
    plot_convergence(d, summary, its)
    print(f"wrote {d}/torque_base.png, torque_others.png, snapshots.png, convergence.png")


if __name__ == "__main__":
    main()
