#!/usr/bin/env python3
"""Draws the paper's scaling figures from a `cmtm-bench scale` or `report` run.

Usage: plot_scaling.py DIR   (reads DIR/scale.csv and DIR/methods.json, writes DIR/fig3.png, fig4.png, fig5.png,
                              fig6.png, fig7.png and errors.png)

One log-log figure per paper figure: time per evaluation against the number of joints N, one line per method with
its fitted slope in the legend, and dashed O(N) and O(N^2) reference lines. errors.png shows each method's maximum
relative error against CMTM (Fig. 3), DGC (Figs. 4-5) or the CMTM forward-dynamics row (Fig. 6). Labels, colours, markers and the legend order are the
method registry's, as the run wrote them into methods.json (`cmtm-bench methods --json` shows the whole registry).
"""
import csv
import json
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
    6: "Fig. 6 (ours): derivatives of forward dynamics",
    7: "Fig. 7 (ours): Jacobians of one simulation step",
    8: "Fig. 8 (ours): second order, the contracted Hessian of lambda^T tau",
}


def read_styles(directory):
    """The measured methods' labels and styles, in display order, from the methods.json the run wrote."""
    path = os.path.join(directory, "methods.json")
    try:
        with open(path) as f:
            methods = json.load(f)["methods"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"plot_scaling: cannot read the method styles in {path}: {e}")
    return {m["name"]: (m["color"], m["marker"], m["label"]) for m in methods}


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
    styles = read_styles(directory)
    display_order = list(styles)
    series = {}
    for r in rows:
        key = (int(r["figure"]), r["method"])
        err = float(r["max_rel_err"]) if r["max_rel_err"] else None
        series.setdefault(key, []).append((int(r["n"]), float(r["median_ns"]) / 1e3, err))
    for figure in sorted({k[0] for k in series}):
        fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=110)
        nmin, nmax, tref = None, None, None
        for (fno, method), pts in sorted(series.items(), key=lambda kv: display_order.index(kv[0][1]) if kv[0][1] in display_order else len(display_order)):
            if fno != figure or len(pts) < 2:
                continue
            pts.sort()
            ns, ts = [p[0] for p in pts], [p[1] for p in pts]
            color, marker, label = styles.get(method, ("tab:green", ".", method))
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
        color, marker, label = styles.get(method, ("tab:green", ".", method))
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
