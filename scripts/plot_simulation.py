#!/usr/bin/env python3
"""Draws a `cmtm-bench simulate --out DIR` run: the optimized motion played in MuJoCo.

Usage: plot_simulation.py DIR   (reads DIR/summary.json and DIR/tracking.csv)

Motion scenarios (the §6.3 arm): DIR/paths.png (planned and simulated joint coordinates, with feed-forward plus PD
and with the feed-forward alone) and DIR/tracking.png (tracking error and end-effector error over time, log scale;
contacts marked). Identification scenarios (the §6.4 humanoid on one foot): DIR/cop.png (the stance foot's centre of
pressure in MuJoCo against the planned ZMP over time, the base's tilt error, and the fall, if any).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot_balance(d, summary, rows, t):
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    fall = summary.get("fall_time_s")
    end = fall + 0.5 if fall is not None else t[-1]
    on = [i for i, r in enumerate(rows) if float(r["normal_force"]) > 0 and t[i] <= end]
    for ax, axis in zip(axes[:2], "xy"):
        ax.plot(t, [100 * float(r["zmp_" + axis]) for r in rows], "k-", lw=2, alpha=0.4, label="planned ZMP")
        ax.plot([t[i] for i in on], [100 * float(rows[i]["cop_" + axis]) for i in on], "tab:blue", lw=1,
                label="centre of pressure in MuJoCo (stance foot)")
        ax.set_ylabel(f"{axis} [cm] (world)")
        ax.legend(fontsize=8)
    axes[2].semilogy(t, [max(float(r["base_tilt_error"]), 1e-6) for r in rows], "tab:red", label="base tilt error [rad]")
    axes[2].semilogy(t, [max(float(r["stance_slip"]), 1e-6) for r in rows], "tab:green", label="stance-foot slip [m]")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=8)
    fall = summary.get("fall_time_s")
    for ax in axes:
        if fall is not None:  # after the fall the foot tumbles: show half a second of it
            ax.axvline(fall, color="r", ls=":", lw=1)
            ax.set_xlim(0, min(t[-1], fall + 0.5))
    title = f"{summary['scenario']} in MuJoCo {summary['mujoco']}: " + (
        "stays up" if summary["stays_up"] else f"falls at t = {fall:.2f} s (red line)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "cop.png"), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(d, "tracking.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_simulation: {d}/tracking.csv has no rows")
    t = [float(r["t"]) for r in rows]
    if "cop_x" in rows[0]:
        plot_balance(d, summary, rows, t)
        print(f"plots written to {d}")
        return
    coords = [k[len("plan:"):] for k in rows[0] if k.startswith("plan:")]
    # The six coordinates that move most in the plan.
    span = {c: max(float(r["plan:" + c]) for r in rows) - min(float(r["plan:" + c]) for r in rows) for c in coords}
    shown = sorted(coords, key=lambda c: -span[c])[:6]
    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    for ax, c in zip(axes.flat, shown):
        ax.plot(t, [float(r["plan:" + c]) for r in rows], "k-", lw=2.5, alpha=0.35, label="planned")
        ax.plot(t, [float(r["pd:" + c]) for r in rows], "tab:blue", lw=1, label="feed-forward + PD")
        ax.plot(t, [float(r["ff:" + c]) for r in rows], "tab:red", lw=0.8, ls="--", label="feed-forward alone")
        ax.set_title(c, fontsize=9)
        ax.set_ylim(min(float(r["plan:" + c]) for r in rows) - 0.5, max(float(r["plan:" + c]) for r in rows) + 0.5)
    axes[0][0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(f"{summary['scenario']} in MuJoCo {summary['mujoco']}: planned vs simulated coordinates [rad]")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "paths.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4.5))
    floor = 1e-12
    for key, color, label in [("pd", "tab:blue", "feed-forward + PD"), ("ff", "tab:red", "feed-forward alone")]:
        ax.semilogy(t, [max(float(r["tracking_" + key]), floor) for r in rows], color=color, label=f"{label}: joint error [rad]")
        ax.semilogy(t, [max(float(r["ee_error_" + key]), floor) for r in rows], color=color, ls=":",
                    label=f"{label}: end-effector error [m]")
        hits = [x for x, r in zip(t, rows) if int(r["contacts_" + key]) > 0]
        if hits:
            ax.plot(hits, [1e-1] * len(hits), "|", color=color, ms=12, label=f"{label}: contact with an obstacle")
    ax.set_xlabel("t [s]")
    ax.set_title("tracking the optimized motion (MuJoCo, RK4 at {:g} s)".format(summary["timestep_s"]))
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "tracking.png"), dpi=110)
    plt.close(fig)
    print(f"plots written to {d}")


if __name__ == "__main__":
    main()
