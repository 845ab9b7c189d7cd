#!/usr/bin/env python3
"""Draws the paper's scaling figures from a `cmtm-bench scale` or `report` run.

Usage: plot_scaling.py DIR   (reads DIR/scale.csv, writes DIR/fig3.png, fig4.png, fig5.png and errors.png)

One log-log figure per paper figure: time per evaluation against the number of joints N, one line per method with
its fitted slope in the legend, and dashed O(N) and O(N^2) reference lines. errors.png shows each method's maximum
relative error against CMTM (Fig. 3) or DGC (Figs. 4-5).
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TITLES = {
    3: "Fig. 3: Jacobian of the first joint's torque",
    4: "Fig. 4: gradient of a cost on one joint's torque",
    5: "Fig. 5: gradient of a cost on all N torques",
}
STYLE = {
    "rnea": ("black", "o", "RNEA (one call)"),
    "cmtm-row": ("tab:blue", "s", "CMTM row (composites, paper §4)"),
    "cmtm-row-adjoint": ("navy", "*", "CMTM row (reverse mode, DGC seed)"),
    "cmtm-full": ("tab:cyan", "^", "CMTM full Jacobian"),
    "suleiman-row": ("tab:red", "v", "Suleiman row"),
    "autodiff-row": ("tab:purple", "D", "autodiff (ceres::Jet)"),
    "fd-row": ("tab:gray", "x", "finite differences"),
    "dgc": ("tab:blue", "s", "with DGC"),
    "jacobian-route": ("tab:orange", "^", "without DGC (Jacobian)"),
    "autodiff-grad": ("tab:purple", "D", "autodiff (ceres::Jet)"),
    "fd-grad": ("tab:gray", "x", "finite differences"),
    "pinocchio-rnea": ("tab:olive", "o", "Pinocchio rnea"),
    "pinocchio-full": ("tab:green", "P", "Pinocchio computeRNEADerivatives"),
    "pinocchio-route": ("tab:green", "P", "Pinocchio derivatives + transpose"),
    "mujoco-rnea": ("tab:brown", "o", "MuJoCo mj_inverse"),
    "mujoco-fd": ("tab:brown", "X", "MuJoCo mjd_inverseFD, all rows (forward, 1e-6)"),
    "mujoco-fd-centred": ("sienna", "X", "MuJoCo mjd_inverseFD, all rows (centred, 1e-6)"),
    "mujoco-fd-tuned": ("peru", "X", "MuJoCo mjd_inverseFD, all rows (forward, 1.5e-8)"),
    "mujoco-fd-route": ("tab:brown", "X", "MuJoCo mjd_inverseFD + transpose"),
}


def slope(ns, ts):
    xs, ys = [math.log(n) for n in ns], [math.log(t) for t in ts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else float("nan")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    directory = sys.argv[1]
    path = os.path.join(directory, "scale.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"plot_scaling: cannot read {path}: {e}")
    if not rows:
        sys.exit(f"plot_scaling: {path} has no rows")
    series = {}
    for r in rows:
        key = (int(r["figure"]), r["method"])
        err = float(r["max_rel_err"]) if r["max_rel_err"] else None
        series.setdefault(key, []).append((int(r["n"]), float(r["median_ns"]) / 1e3, err))
    for figure in sorted({k[0] for k in series}):
        fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=110)
        nmin, nmax, tref = None, None, None
        for (fno, method), pts in sorted(series.items(), key=lambda kv: list(STYLE).index(kv[0][1])):
            if fno != figure or len(pts) < 2:
                continue
            pts.sort()
            ns, ts = [p[0] for p in pts], [p[1] for p in pts]
            color, marker, label = STYLE.get(method, ("tab:green", ".", method))
            ax.loglog(ns, ts, marker=marker, color=color, label=f"{label}  (slope {slope(ns, ts):.2f})")
            nmin, nmax = ns[0], ns[-1]
            if method == "rnea":
                tref = ts[0]
        if nmin is None:
            plt.close(fig)
            continue
        tref = tref or 1.0
        for order, style in ((1, ":"), (2, "--")):
            ax.loglog([nmin, nmax], [tref, tref * (nmax / nmin) ** order], style, color="0.6", linewidth=1,
                      label=f"O(N{'^2' if order == 2 else ''}) reference")
        ax.set_xlabel("number of joints N (serial arm)")
        ax.set_ylabel("time per evaluation [µs]")
        ax.set_title(TITLES.get(figure, f"Figure {figure}"))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(directory, f"fig{figure}.png"))
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=110)
    for (figure, method), pts in sorted(series.items()):
        pts = sorted(p for p in pts if p[2] is not None)
        if not pts:
            continue
        color, marker, label = STYLE.get(method, ("tab:green", ".", method))
        ax.semilogy([p[0] for p in pts], [max(p[2], 1e-17) for p in pts], marker=marker, color=color,
                    label=f"Fig. {figure}: {label}")
    ax.set_xscale("log")
    ax.set_xlabel("number of joints N")
    ax.set_ylabel("max relative error vs CMTM / DGC")
    ax.set_title("Agreement of every method with CMTM (Fig. 3) and DGC (Figs. 4-5)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "errors.png"))
    plt.close(fig)
    print(f"plots written to {directory}")


if __name__ == "__main__":
    main()
