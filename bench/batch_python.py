#!/usr/bin/env python3
"""cmtm.Batch from Python against the same C++ batch work (Batch._time_cpp: buffers allocated once, no Python in the
loop), with fresh outputs and with out= buffers, on 1 thread; and the batch RNEA against Pinocchio's rneaInParallel
(the pin wheel's ModelPool) on 1 and 2 threads, same states, after checking they agree. Interleaved rounds, median and
range. Writes OUT/batch_python.json (machine, compiler, flags, git revision) and prints tables. Models: Talos
(example-robot-data, fixed base, as cmtm-batch-bench) and serial:80 (ours only: Pinocchio has no generator for it)."""
import argparse
import os
import statistics
import sys
import time

import numpy as np

import cmtm
import cmtm.pinocchio
from bench_env import machine, robots_dir, write_report


def talos_path():
    d = robots_dir()
    p = os.path.join(d, "talos_data", "robots", "talos_reduced.urdf") if d else None
    return p if p and os.path.exists(p) else None


def states(model, count):
    s = [cmtm.random_state(model, 1000 + b) for b in range(count)]
    return tuple(np.ascontiguousarray(np.array([x[i] for x in s])) for i in range(3))


def best_of(call, number):
    t0 = time.perf_counter()
    for _ in range(number):
        call()
    return (time.perf_counter() - t0) / number


def summary(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def overhead_rows(model, Q, DQ, DDQ, rounds, joint):
    """Python (fresh output, out=) against C++ per call, 1 thread."""
    batch = cmtm.Batch(model, 1)
    calls = {
        "inverse_dynamics": ("", lambda out: batch.inverse_dynamics(Q, DQ, DDQ, out=out)),
        "torque_rows": (joint, lambda out: batch.torque_rows(Q, DQ, DDQ, joint, out=out)),
        "cost_gradients": ("torque", lambda out: batch.cost_gradients(Q, DQ, DDQ, "torque", out=out)),
        "torque_jacobians": ("", lambda out: batch.torque_jacobians(Q, DQ, DDQ, out=out)),
    }
    rows = {}
    for name, (argument, call) in calls.items():
        out = call(None)
        once = best_of(lambda: call(out), 1)
        number = max(1, int(0.3 / max(once, 1e-6)))
        cpp, fresh, reused = [], [], []
        for _ in range(rounds):  # interleaved
            cpp.append(batch._time_cpp(name, Q, DQ, DDQ, argument, number))
            fresh.append(best_of(lambda: call(None), number))
            reused.append(best_of(lambda: call(out), number))
        B = Q.shape[0]
        rows[name] = {"calls_per_measurement": number, "cpp_us_per_state": 1e6 * statistics.median(cpp) / B,
                      "python_over_cpp_fresh": summary([f / c for f, c in zip(fresh, cpp)]),
                      "python_over_cpp_out": summary([r / c for r, c in zip(reused, cpp)])}
    return rows


def pinocchio_rows(model, path, Q, DQ, DDQ, rounds):
    """Batch.inverse_dynamics against pin.rneaInParallel on 1 and 2 threads (Pinocchio's column-major (n, B) arrays)."""
    import pinocchio as pin
    pm = pin.buildModelFromUrdf(path)
    cm = cmtm.pinocchio.PinocchioMap(model, pm)
    qp, vp, ap = (np.asfortranarray(np.array(x).T) for x in zip(*(cm.state_to_pinocchio(Q[b], DQ[b], DDQ[b])
                                                                   for b in range(Q.shape[0]))))
    B = Q.shape[0]
    pool = pin.ModelPool(pm, 2)
    tau_pin = np.zeros((pm.nv, B), order="F")
    pin.rneaInParallel(1, pool, qp, vp, ap, tau_pin)
    ours = cmtm.Batch(model, 1).inverse_dynamics(Q, DQ, DDQ)
    ours_pin = np.array([cm.torque_to_pinocchio(Q[b], ours[b]) for b in range(B)]).T
    error = float(np.abs(ours_pin - tau_pin).max() / max(1.0, np.abs(tau_pin).max()))
    rows = {"max_relative_difference": error}
    for threads in (1, 2):
        batch = cmtm.Batch(model, threads)
        out = batch.inverse_dynamics(Q, DQ, DDQ)
        ours_t, pin_t = [], []
        number = max(1, int(0.3 / max(best_of(lambda: batch.inverse_dynamics(Q, DQ, DDQ, out=out), 1), 1e-6)))
        for _ in range(rounds):
            ours_t.append(best_of(lambda: batch.inverse_dynamics(Q, DQ, DDQ, out=out), number))
            pin_t.append(best_of(lambda: pin.rneaInParallel(threads, pool, qp, vp, ap, tau_pin), number))
        rows[f"threads_{threads}"] = {"ours_us_per_state": 1e6 * statistics.median(ours_t) / B,
                                      "pinocchio_us_per_state": 1e6 * statistics.median(pin_t) / B,
                                      "ours_over_pinocchio": summary([o / p for o, p in zip(ours_t, pin_t)])}
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", type=int, default=1000, help="B, states per batch (default 1000)")
    parser.add_argument("--rounds", type=int, default=7, help="interleaved rounds (default 7)")
    parser.add_argument("--out", help="directory for batch_python.json (default: print only)")
    args = parser.parse_args()
    if args.states < 1 or args.rounds < 1:
        parser.error("--states and --rounds must be >= 1")
    path = talos_path()
    if path is None:
        print("batch_python: example-robot-data is not in .venv (scripts/setup.sh --peers)", file=sys.stderr)
        return 2
    report = {"states": args.states, "rounds": args.rounds, "models": {},
              "machine": machine(),
              "python": sys.version.split()[0], "numpy": np.__version__, "build": cmtm.build_info()}
    for name, model in (("talos_reduced", cmtm.Model.from_urdf(path)), ("serial:80", cmtm.generate("serial:80"))):
        Q, DQ, DDQ = states(model, args.states)
        joint = model.joints[model.joints.__len__() // 2]["name"]
        entry = {"nv": model.nv, "row_joint": joint, "overhead": overhead_rows(model, Q, DQ, DDQ, args.rounds, joint)}
        if name == "talos_reduced":
            entry["pinocchio_rnea_in_parallel"] = pinocchio_rows(model, path, Q, DQ, DDQ, args.rounds)
        report["models"][name] = entry
        print(f"{name} (nv = {model.nv}), B = {args.states}, 1 thread, median [range] of {args.rounds} rounds:")
        print(f"{'call':>18} {'C++ us/state':>13} {'Python/C++ fresh':>24} {'Python/C++ out=':>24}")
        for call, r in entry["overhead"].items():
            f, o = r["python_over_cpp_fresh"], r["python_over_cpp_out"]
            print(f"{call:>18} {r['cpp_us_per_state']:13.2f} {f['median']:8.3f} [{f['min']:.3f}, {f['max']:.3f}]"
                  f" {o['median']:8.3f} [{o['min']:.3f}, {o['max']:.3f}]")
        if "pinocchio_rnea_in_parallel" in entry:
            p = entry["pinocchio_rnea_in_parallel"]
            print(f"  RNEA against pin.rneaInParallel (max relative difference {p['max_relative_difference']:.1e}):")
            for threads in (1, 2):
                t = p[f"threads_{threads}"]
                r = t["ours_over_pinocchio"]
                print(f"    {threads} thread(s): ours {t['ours_us_per_state']:.2f} us/state, Pinocchio "
                      f"{t['pinocchio_us_per_state']:.2f}, ratio {r['median']:.3f} [{r['min']:.3f}, {r['max']:.3f}]")
    if report["models"]["talos_reduced"]["pinocchio_rnea_in_parallel"]["max_relative_difference"] > 1e-9:
        print("batch_python: our batch RNEA and Pinocchio's disagree", file=sys.stderr)
        return 1
    if args.out:
        write_report(args.out, "batch_python.json", report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
