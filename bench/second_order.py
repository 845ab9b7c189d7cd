"""Second-order derivatives on the ten robots and serial:N (docs/theory.md §15): runs cmtm-hessian-bench (our RNEA,
DGC, the Hessian-vector product of 1/2 |tau|^2 and of lambda^T tau, the contracted Hessian of lambda^T tau, our full
first-order torque Jacobian, our four full tensors (up to nv 64), Pinocchio's rnea, computeRNEADerivatives and ComputeRNEASecondOrderDerivatives, and the
agreement of the contracted Hessians), fits the slopes of log time against log N on serial:N, and writes
OUT/second_order.csv, OUT/second_order.json (machine, build, rows, slopes), OUT/second_order.md and OUT/fig8.png.
Usage: .venv/bin/python bench/second_order.py [--out results/second-order] [--bench build/bench/cmtm-hessian-bench]
Exit codes: 0 written, 1 a contracted Hessian disagreeing with Pinocchio's beyond 1e-9, 2 bad usage or environment.
"""
import argparse
import csv
import io
import math
import os
import subprocess
import sys

from bench_env import ROOT, machine, robots_dir, write_report

# The robots table's robots (cli/reports/robots.cpp), floating ones with a free joint at the root.
ROBOTS = [("ur5", "ur_description/urdf/ur5_robot.urdf", False), ("panda", "panda_description/urdf/panda.urdf", False),
          ("kinova", "kinova_description/robots/kinova.urdf", False),
          ("solo12", "solo_description/robots/solo12.urdf", True),
          ("anymal_c", "anymal_c_simple_description/urdf/anymal.urdf", True), ("go2", "go2_description/urdf/go2.urdf", True),
          ("talos", "talos_data/robots/talos_full_v2.urdf", True), ("romeo", "romeo_description/urdf/romeo.urdf", True),
          ("g1", "g1_description/urdf/g1_29dof_rev_1_0.urdf", True), ("icub", "icub_description/robots/icub.urdf", True)]
SERIAL = [10, 20, 40, 80, 160]
SLOPES = [("rnea_us", "our RNEA"), ("dgc_us", "DGC gradient of 1/2 |tau|^2"), ("hvp_cost_us", "HVP of 1/2 |tau|^2"),
          ("torque_hessian_us", "contracted Hessian of lambda^T tau"), ("full_jacobian_us", "full first-order torque Jacobian"),
          ("pin_second_order_us", "Pinocchio ComputeRNEASecondOrderDerivatives")]


def slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "second-order"))
    ap.add_argument("--bench", default=os.path.join(ROOT, "build", "bench", "cmtm-hessian-bench"))
    args = ap.parse_args()
    base = robots_dir()
    if base is None or not os.path.isfile(args.bench):
        print("second_order: needs example-robot-data in .venv (setup.sh --peers) and the built bench "
              f"({args.bench})", file=sys.stderr)
        return 2
    specs = [("+float:" if floating else "") + os.path.join(base, path) for _, path, floating in ROBOTS]
    specs += [f"serial:{n}" for n in SERIAL]
    names = [name for name, _, _ in ROBOTS] + [f"serial:{n}" for n in SERIAL]
    print(f"second_order: {len(specs)} models ...", flush=True)
    run = subprocess.run([args.bench] + specs, capture_output=True, text=True)
    if run.returncode != 0:
        print(f"second_order: {args.bench} failed ({run.returncode}): {run.stderr.strip()}", file=sys.stderr)
        return 2
    lines = run.stdout.splitlines()
    build = lines[0].lstrip("# ").strip()
    rows = list(csv.DictReader(io.StringIO("\n".join(lines[1:]))))
    for row, name in zip(rows, names):
        row["model"] = name
        for k in row:
            if k != "model":
                row[k] = float(row[k])
    serial = [r for r in rows if r["model"].startswith("serial:")]
    slopes = {key: slope([r["nv"] for r in serial], [r[key] for r in serial]) for key, _ in SLOPES
              if all(r[key] > 0 for r in serial)}
    report = {"machine": machine(), "build": build, "rows": rows, "slopes_serial": slopes,
              "note": "times: median of 15 interleaved rounds (cmtm-hessian-bench); hvp_per_rnea = HVP of 1/2|tau|^2 "
                      "/ our RNEA; max_rel_diff_pinocchio: our contracted Hessian in Pinocchio's local-frame "
                      "convention against its four tensors contracted with the same lambda"}
    write_report(args.out, "second_order.json", report)
    with open(os.path.join(args.out, "second_order.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    md = ["# Second-order derivatives (docs/theory.md §15)", "", f"Build: {build}. Machine: {machine()['cpu']}, "
          f"{machine()['cores']} cores.", "",
          "| model | nv | our RNEA [us] | HVP [us] | HVP / RNEA | contracted Hessian [us] | full 1st-order J [us] | "
          "Hessian / J | Pinocchio 2nd-order tensors [us] | Pinocchio / ours | agreement | our tensors [us] | "
          "our tensors / Pinocchio's |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['model']} | {int(r['nv'])} | {r['rnea_us']:.2f} | {r['hvp_cost_us']:.1f} | "
                  f"{r['hvp_per_rnea']:.2f} | {r['torque_hessian_us']:.0f} | {r['full_jacobian_us']:.1f} | "
                  f"{r['torque_hessian_per_full_jacobian']:.0f} | {r['pin_second_order_us']:.0f} | "
                  f"{r['pin_second_order_per_torque_hessian']:.2f} | {r['max_rel_diff_pinocchio']:.1e} | "
                  + (f"{r['our_tensors_us']:.0f} | {r['our_tensors_per_pin']:.0f} |" if r["our_tensors_us"] > 0
                     else "- | - |"))
    md += ["", "Slopes of log time against log N on serial:N (N = " + ", ".join(map(str, SERIAL)) + "):", ""]
    md += [f"- {label}: {slopes[key]:.2f}" for key, label in SLOPES if key in slopes]
    with open(os.path.join(args.out, "second_order.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for key, label in SLOPES:
            ax.loglog([r["nv"] for r in serial], [r[key] for r in serial], "o-",
                      label=f"{label} ({slopes.get(key, float('nan')):.2f})")
        ax.set_xlabel("N (serial:N)")
        ax.set_ylabel("time [us]")
        ax.set_title("Fig. 8: second order (slope of log-log in the legend)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "fig8.png"), dpi=120)
        print(f"wrote {os.path.join(args.out, 'fig8.png')}")
    except ImportError:
        print("second_order: matplotlib not in this Python; no fig8.png", file=sys.stderr)
    worst = max(r["max_rel_diff_pinocchio"] for r in rows)
    if worst > 1e-9:
        print(f"second_order: a contracted Hessian differs from Pinocchio's by {worst:.1e} (> 1e-9)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
