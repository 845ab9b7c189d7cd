#!/usr/bin/env python3
"""Draws a `cmtm-bench identify --out DIR` run (paper §6.4).

Usage: plot_identification.py DIR   (reads DIR/summary.json, trajectory.csv, links.csv, iterations.csv)

Writes DIR/zmp.png (the ZMP path inside its box around the stance sole, seen from above), DIR/contact.png (the
contact force with its friction bounds and the normal-force minimum over time, and the joint torques under the
contact as a fraction of their limits when the scenario has some), DIR/convergence.png (kappa and the
cost per L-BFGS iteration, penalty rounds marked) and DIR/snapshots.png (stick figures at several instants).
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


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def column(rows, key):
    return np.array([float(r[key]) for r in rows])


def plot_zmp(d, summary, rows):
    g = summary["geometry"]
    c = np.array(g["stance_centre"][:2])
    ax_x = np.array(g["stance_x_axis"])
    ax_x = ax_x / np.linalg.norm(ax_x)
    ax_y = np.array([-ax_x[1], ax_x[0]])
    box = g["zmp_box"]
    p = np.stack([column(rows, "zmp_x"), column(rows, "zmp_y")], axis=1) - c
    u, w = p @ ax_x * 100, p @ ax_y * 100  # cm in the sole frame
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.add_patch(plt.Rectangle((-box["back"] * 100, -box["lateral"] * 100), (box["front"] + box["back"]) * 100,
                               2 * box["lateral"] * 100, fill=False, color="r", lw=1.5, label="ZMP box"))
    ax.plot(u, w, lw=0.8, label="ZMP (reference RNEA, samples)")
    ax.plot([0], [0], "k+", ms=10, label="stance sole centre")
    ax.set_xlabel("forward [cm] (sole frame)")
    ax.set_ylabel("left [cm]")
    ax.set_aspect("equal")
    ax.set_title("ZMP of the optimized motion, seen from above")
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "zmp.png"), dpi=120)
    plt.close(fig)


def plot_contact(d, summary, rows):
    g = summary["geometry"]
    t = column(rows, "t")
    fz = column(rows, "Fz")
    limited = "torque_ratio_max" in rows[0] and max(column(rows, "torque_ratio_max")) > 0
    fig, axes = plt.subplots(2 if limited else 1, 1, figsize=(8, 6.5 if limited else 4), sharex=True, squeeze=False)
    ax = axes[0][0]
    ax.plot(t, fz, label="F_z")
    ax.plot(t, np.abs(column(rows, "Fx")), label="|F_x|")
    ax.plot(t, np.abs(column(rows, "Fy")), label="|F_y|")
    ax.plot(t, g["friction"] * fz, "k--", lw=0.8, label="mu F_z (friction bound)")
    ax.axhline(g["min_normal_force"], color="r", lw=0.8, ls=":", label="F_min")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylabel("contact force [N]")
    ax.set_title("contact force on the stance foot (= total external force)")
    ax.legend(fontsize=8, ncol=3)
    if limited:  # the joint torques under the contact, as a fraction of their limits
        tx = axes[1][0]
        tx.plot(t, column(rows, "torque_ratio_max"), label="max over joints of |tau_c| / tau_max")
        tx.axhline(1.0, color="r", lw=0.8, ls=":", label="limit")
        tx.set_ylim(0, 1.1)
        tx.set_ylabel("torque / limit")
        tx.legend(fontsize=8)
    axes[-1][0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "contact.png"), dpi=120)
    plt.close(fig)


def plot_convergence(d, summary, rows):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for route in sorted({r["gradient"] for r in rows}):
        rr = [r for r in rows if r["gradient"] == route]
        k = np.arange(len(rr))
        a1.semilogy(k, [float(r["kappa"]) for r in rr], label=route)
        a2.semilogy(k, [float(r["cost"]) for r in rr], label=route)
        starts = [i for i in range(1, len(rr)) if rr[i]["round"] != rr[i - 1]["round"]]
        for s in starts:
            a1.axvline(s, color="grey", lw=0.5)
            a2.axvline(s, color="grey", lw=0.5)
    a1.set_ylabel("condition number kappa")
    a2.set_ylabel("cost (log kappa + penalties)")
    a2.set_xlabel("L-BFGS iteration (grey: new penalty round)")
    a1.legend()
    a1.set_title("kappa {:.4g} -> {:.4g}".format(summary["run"]["kappa"][0], summary["final_check"]["kappa"]))
    fig.tight_layout()
    fig.savefig(os.path.join(d, "convergence.png"), dpi=120)
    plt.close(fig)


def plot_snapshots(d, links):
    times = sorted({float(r["t"]) for r in links})
    pick = times[:: max(1, len(times) // 6)][:6]
    fig, axes = plt.subplots(1, len(pick), figsize=(3 * len(pick), 4), sharey=True)
    for ax, t in zip(np.atleast_1d(axes), pick):
        rows = [r for r in links if abs(float(r["t"]) - t) < 1e-9]
        pos = {r["link"]: (float(r["x"]), float(r["y"]), float(r["z"])) for r in rows}
        for r in rows:
            if r["parent"]:
                a, b = pos[r["parent"]], pos[r["link"]]
                ax.plot([a[1], b[1]], [a[2], b[2]], "b-", lw=1.5)  # front view: y (left) vs z
        ax.axhline(0, color="k", lw=0.8)
        ax.set_title("t = {:.1f} s".format(t), fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(-0.5, 0.5)
        ax.set_xlabel("y [m]")
    np.atleast_1d(axes)[0].set_ylabel("z [m]")
    fig.suptitle("front view of the link origins")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "snapshots.png"), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    d = sys.argv[1]
    summary = json.load(open(os.path.join(d, "summary.json")))
    rows = read_csv(os.path.join(d, "trajectory.csv"))
    plot_zmp(d, summary, rows)
    plot_contact(d, summary, rows)
    plot_convergence(d, summary, read_csv(os.path.join(d, "iterations.csv")))
    plot_snapshots(d, read_csv(os.path.join(d, "links.csv")))
    print("plots written to " + d)
    return 0


if __name__ == "__main__":
    sys.exit(main())
