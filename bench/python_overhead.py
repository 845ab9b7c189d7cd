#!/usr/bin/env python3
"""Call overhead of the Python module: ws.compute_derivatives(q, dq, ddq), ws.torque_jacobian() and ws.tau() from Python against the same C++ work timed
inside the library (Workspace._time_cpp: the output allocated and filled, no Python in the loop), side by side in
interleaved rounds on one robot. Writes OUT/overhead.json (with machine, compiler, flags and git revision) and prints
a table. Default robot: Talos of example-robot-data with a floating base (as in cmtm-bench robots)."""
import argparse
import os
import statistics
import sys
import timeit

import numpy as np

import cmtm
from bench_env import machine, robots_dir, write_report



def default_robot():
    directory = robots_dir()
    path = os.path.join(directory, "talos_data", "robots", "talos_full_v2.urdf") if directory else None
    return path if path and os.path.exists(path) else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", help="URDF path (default: Talos from example-robot-data in .venv)")
    parser.add_argument("--fixed-base", action="store_true", help="no floating base")
    parser.add_argument("--rounds", type=int, default=15, help="interleaved rounds (default 15); the median is reported")
    parser.add_argument("--min-time", type=float, default=0.05, help="seconds per measurement (default 0.05)")
    parser.add_argument("--out", help="directory for overhead.json (default: print only)")
    args = parser.parse_args()
    if args.rounds < 1 or not args.min_time > 0:
        parser.error("--rounds must be >= 1 and --min-time > 0")
    robot = args.robot or default_robot()
    if robot is None:
        print("python_overhead: no --robot given and example-robot-data is not in .venv (scripts/setup.sh --peers)",
              file=sys.stderr)
        return 2
    try:
        model = cmtm.Model.from_urdf(robot, floating_base=not args.fixed_base)
    except ValueError as e:
        print(f"python_overhead: {e}", file=sys.stderr)
        return 2
    ws = cmtm.Workspace(model)
    state = cmtm.random_state(model, 1)
    ws.compute_derivatives(*state)
    calls = {"compute_derivatives": lambda: ws.compute_derivatives(*state), "torque_jacobian": ws.torque_jacobian,
             "tau": ws.tau}
    rows = {}
    for name, call in calls.items():
        number = max(1, int(args.min_time / max(1e-7, timeit.timeit(call, number=20) / 20)))
        py, cpp = [], []
        for _ in range(args.rounds):  # interleaved, so that a noisy moment hits both sides
            py.append(timeit.timeit(call, number=number) / number)
            cpp.append(ws._time_cpp(name, number))
        overhead = [p - c for p, c in zip(py, cpp)]
        rows[name] = {"calls_per_measurement": number, "python_us": 1e6 * statistics.median(py),
                      "cpp_us": 1e6 * statistics.median(cpp), "overhead_us": 1e6 * statistics.median(overhead),
                      "overhead_us_min": 1e6 * min(overhead), "overhead_us_max": 1e6 * max(overhead)}
    shape = ws.torque_jacobian().shape
    report = {
        "robot": os.path.basename(robot), "floating_base": not args.fixed_base, "nv": model.nv,
        "torque_jacobian_shape": list(shape), "rounds": args.rounds, "calls": rows,
        "machine": machine(),
        "python": sys.version.split()[0], "numpy": np.__version__, "build": cmtm.build_info(),
    }
    print(f"{os.path.basename(robot)} (nv = {model.nv}), median of {args.rounds} interleaved rounds:")
    print(f"{'call':>20} {'Python [us]':>12} {'C++ [us]':>10} {'overhead [us]':>14}")
    for name, r in rows.items():
        print(f"{name:>20} {r['python_us']:12.2f} {r['cpp_us']:10.2f} {r['overhead_us']:14.2f}")
    if args.out:
        write_report(args.out, "overhead.json", report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
