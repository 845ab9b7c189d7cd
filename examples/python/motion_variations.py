#!/usr/bin/env python3
"""Script §6.3 variations: the same motion-optimization scenario faster and slower (horizon and via times scaled), optimized from
Python with DGC gradients; prints a table (iterations, feasibility, peak torque / limit, clearance, time) and plots
the end-effector paths and the torques.

Usage: motion_variations.py [SCENARIO.json] [OUT_DIR] [--max-iterations N]
       (defaults: fixtures/scenarios/spherical-arm.json, the current directory, the scenario's own limit)
"""
import argparse
import json
import os
import sys

import numpy as np

import cmtm

here = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("scenario", nargs="?", default=os.path.join(here, "..", "..", "fixtures", "scenarios", "spherical-arm.json"))
parser.add_argument("out", nargs="?", default=".")
parser.add_argument("--max-iterations", type=int, default=-1)
args = parser.parse_args()

try:
    with open(args.scenario) as f:
        base = json.load(f)
except (OSError, ValueError) as e:
    print(f"motion_variations: {args.scenario}: {e}", file=sys.stderr)
    sys.exit(2)
results = {}
print(f"{'horizon [s]':>11} {'iterations':>10} {'feasible':>8} {'max |tau|/limit':>15} {'clearance [m]':>13} {'time [s]':>8}")
for scale in (0.8, 1.0, 1.25):
    # The horizon and the via points' times scaled together: the same path, faster or slower.
    variant = dict(base, horizon=scale * base.get("horizon", 2.0),
                   via_points=[dict(v, time=scale * v["time"]) for v in base.get("via_points", [])])
    try:
        scenario = cmtm.MotionScenario.from_json(json.dumps(variant), os.path.dirname(os.path.abspath(args.scenario)))
    except ValueError as e:
        print(f"motion_variations: {args.scenario}: {e}", file=sys.stderr)
        sys.exit(2)
    r = cmtm.optimize_motion(scenario, max_iterations=args.max_iterations)
    c = r["constraints"]
    peak = np.max(c["max_abs_torque"] / scenario.torque_limit)
    print(f"{scenario.horizon:11.3f} {r['iterations']:10d} {str(c['feasible']):>8} {peak:15.3f} {c['min_clearance']:13.4f} "
          f"{r['seconds']:8.2f}")
    results[scenario.horizon] = r

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, (top, side) = plt.subplots(1, 2, figsize=(10, 4))
for horizon, r in results.items():
    ee = r["end_effector"]
    top.plot(ee[:, 0], ee[:, 1], label=f"T = {horizon:.2f} s")
    side.plot(r["t"], np.linalg.norm(r["tau"], axis=1), label=f"T = {horizon:.2f} s")
top.set(xlabel="x [m]", ylabel="y [m]", title="end effector (from above)")
top.axis("equal")
side.set(xlabel="t [s]", ylabel="|tau| [N m]", title="joint torques")
side.legend()
fig.tight_layout()
path = os.path.join(args.out, "motion_variations.png")
fig.savefig(path, dpi=120)
print(f"wrote {path}")
