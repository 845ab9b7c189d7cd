"""Newton-type steps against L-BFGS on the paper's §6.3 trajectory optimization (the spherical arm through two via
points past three obstacles, fixtures/scenarios/spherical-arm.json), from the scenario's initial guess.

Today's solver is L-BFGS (Ceres) in penalty rounds, `cmtm.optimize_motion` (as `cmtm-bench optimize`). The other
methods run the same rounds from Python on `cmtm.MotionProblem`: round 1 without the torque-limit penalty (the
scenario's geometry_first), then the weights of violated constraints times the scenario's growth, at most its rounds
and its iterations per round. Every method uses DGC's gradient; trust-krylov and Newton-CG also the analytic
Hessian-vector product (`MotionProblem.hessian_vector`: per sample forward mode over DGC's reverse pass, the capsule
distances' second derivatives included, docs/theory.md §15). SciPy's L-BFGS-B is the like-for-like L-BFGS for them
(the same Python driver and line-search library family).

For each method: rounds, iterations, evaluations of the cost, of the gradient and of products, wall time, the final
cost under the final weights of today's solver (so that all are compared on one function), whether the result meets
the hard constraints (torque limits, clearance, via tolerances), and the time at which the cost under those weights
first reached today's final cost (within 1e-6 relative); and, in round 1 (the same function for all), the time to the
highest cost at which any method ended that round (a level all reached: local convergence alone). The other methods get at most 10 times today's wall time
(at least a minute): a run stopped so is marked. BLAS on one thread (OPENBLAS_NUM_THREADS=1).
Writes OUT/newton_motion.json and OUT/newton_motion.md.
Usage: .venv/bin/python bench/newton_motion.py [--out results/second-order] [--methods a,b,...] [--max-iterations N]
Exit codes: 0 written, 2 bad environment or arguments.
"""
import argparse
import os
import sys
import time

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")  # before numpy: one BLAS thread for every method alike
import numpy as np  # noqa: E402

from bench_env import ROOT, CountedObjective, machine, optional, write_reports

SCENARIO = os.path.join(ROOT, "fixtures", "scenarios", "spherical-arm.json")
METHODS = ["ceres-lbfgs", "L-BFGS-B", "trust-krylov", "Newton-CG"]
WEIGHTS = ("torque_limit", "clearance", "via")  # the weights the rounds raise
NAMES = {"h": "cost", "grad": "gradient", "hessp": "hessian_vector"}  # CountedObjective's counts in the report
TIME_FACTOR = 10  # the other methods stop after 10 times today's wall time (at least a minute)


class Counted(CountedObjective):
    """The problem's cost, gradient and products at x, recording (time, round, x) at each new point."""

    def __init__(self, problem, round_index, t0, trace):
        super().__init__()
        self.problem, self.round, self.t0, self.trace = problem, round_index, t0, trace

    def value_and_gradient(self, x):
        return self.problem.cost_and_gradient(x)

    def new_point(self, x, value):
        self.trace.append((time.perf_counter() - self.t0, self.round, x, value))

    def product(self, x, v):
        return self.problem.hessian_vector(x, v)


def scenario_settings(path):
    import json
    with open(path) as f:
        o = json.load(f).get("optimizer", {})
    return {"max_iterations": o.get("max_iterations", 3000), "iterations_per_round": o.get("iterations_per_round", 500),
            "penalty_rounds": o.get("penalty_rounds", 6), "penalty_growth": o.get("penalty_growth", 10.0),
            "geometry_first": o.get("geometry_first", True)}


def scipy_rounds(cmtm, minimize, scenario, settings, method, budget, seconds_budget):
    """The penalty rounds of optimizeMotion with a SciPy method, stopped after seconds_budget of wall time (a solve
    is interrupted at its next iteration); returns (result, trace of (t, round, x))."""
    problem = cmtm.MotionProblem(scenario)
    x = problem.initial_guess()
    torque_weight = problem.weights["torque_limit"]
    if settings["geometry_first"]:
        problem.weights = {"torque_limit": 0.0}
    trace, rounds, iterations, totals = [], [], 0, {"h": 0, "grad": 0, "hessp": 0}
    t0 = time.perf_counter()
    out_of_time = False

    def callback(*_):
        if time.perf_counter() - t0 > seconds_budget:
            raise StopIteration

    for r in range(settings["penalty_rounds"]):
        if iterations >= budget or time.perf_counter() - t0 > seconds_budget:
            out_of_time = time.perf_counter() - t0 > seconds_budget
            break
        f = Counted(problem, r, t0, trace)
        cap = min(settings["iterations_per_round"], budget - iterations)
        kwargs = {"jac": f.jac}
        if method == "L-BFGS-B":
            options = {"maxiter": cap, "gtol": 1e-10, "ftol": 1e-15, "maxcor": 20}
        elif method == "Newton-CG":
            kwargs["hessp"] = f.hessp
            options = {"maxiter": cap, "xtol": 1e-10}
        else:
            kwargs["hessp"] = f.hessp
            options = {"maxiter": cap, "gtol": 1e-8}
        start = time.perf_counter()
        try:
            res = minimize(f.fun, x, method=method, options=options, callback=callback, **kwargs)
            x, nit, message = res.x, int(res.nit), str(res.message)
        except ValueError as e:  # a non-finite direction from the solver, refused by hessian_vector
            x, nit, message = (trace[-1][2] if trace else x), 0, f"stopped: {e}"
        iterations += nit
        for k in totals:
            totals[k] += f.calls[k]
        c = problem.constraints(x)
        rounds.append({"round": r + 1, "iterations": nit, "seconds": time.perf_counter() - start, "message": message,
                       "weights": {k: problem.weights[k] for k in WEIGHTS}, "cost": problem.cost(x),
                       "feasible": bool(c["feasible"]), **{f"{NAMES[k]}_evaluations": f.calls[k] for k in totals}})
        if c["feasible"] or r + 1 >= settings["penalty_rounds"] or iterations >= budget:
            break
        w = problem.weights
        if w["torque_limit"] == 0.0:
            problem.weights = {"torque_limit": torque_weight}
        elif not c["torque_ok"]:
            problem.weights = {"torque_limit": w["torque_limit"] * settings["penalty_growth"]}
        if not c["clearance_ok"]:
            problem.weights = {"clearance": w["clearance"] * settings["penalty_growth"]}
        if not c["via_ok"]:
            problem.weights = {"via": w["via"] * settings["penalty_growth"]}
    seconds = time.perf_counter() - t0
    out_of_time = out_of_time or seconds > seconds_budget
    return {"x": x, "iterations": iterations, "rounds": rounds, "seconds": seconds, "out_of_time": out_of_time, **{f"{NAMES[k]}_evaluations": v for k, v in totals.items()}}, trace


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "second-order"))
    ap.add_argument("--methods", default=",".join(METHODS), help="comma-separated, of " + ", ".join(METHODS))
    ap.add_argument("--max-iterations", type=int, default=-1, help="iterations over all rounds (-1: the scenario's)")
    args = ap.parse_args()
    methods = [m for m in args.methods.split(",") if m]
    unknown = [m for m in methods if m not in METHODS]
    if unknown or not methods or methods[0] != "ceres-lbfgs":
        print(f"newton_motion: --methods must start with ceres-lbfgs and name some of {', '.join(METHODS)}; got "
              f"{args.methods}", file=sys.stderr)
        return 2
    if args.max_iterations == 0 or args.max_iterations < -1:
        print("newton_motion: --max-iterations must be >= 1 or -1", file=sys.stderr)
        return 2
    try:
        import cmtm
        import scipy
        from scipy.optimize import minimize
    except ImportError as e:
        print(f"newton_motion: {e} (bash scripts/setup.sh --peers, and PYTHONPATH=build/python)", file=sys.stderr)
        return 2
    scenario = cmtm.MotionScenario.load(SCENARIO)
    settings = scenario_settings(SCENARIO)
    budget = args.max_iterations if args.max_iterations > 0 else settings["max_iterations"]
    t = time.perf_counter()
    today_trace = []  # (t, round index, cost under that round's weights) per iteration
    today = cmtm.optimize_motion(scenario, "dgc", threads=1, max_iterations=budget,
                                 progress=lambda rnd, it, cost, gnorm: today_trace.append(
                                     (time.perf_counter() - t, rnd - 1, cost)))
    today_wall = time.perf_counter() - t
    final_weights = today["final_weights"]
    judge = cmtm.MotionProblem(scenario)  # the common function: today's final weights
    judge.weights = final_weights
    target = judge.cost(today["x"])
    results = {"ceres-lbfgs": {"iterations": today["iterations"], "rounds": today["rounds"],
                               "gradient_evaluations": today["gradient_evaluations"], "cost_evaluations": None,
                               "hessian_vector_evaluations": 0, "seconds": today["seconds"], "wall_s": today_wall,
                               "final_cost": target, "feasible": bool(today["constraints"]["feasible"]),
                               "min_clearance": today["constraints"]["min_clearance"],
                               "time_to_target_s": today["seconds"]}}
    seconds_budget = max(60.0, TIME_FACTOR * today["seconds"])
    round1 = {"ceres-lbfgs": [(tt, cost) for tt, rr, cost in today_trace if rr == 0]}
    for method in methods[1:]:
        print(f"newton_motion: {method} ...", file=sys.stderr, flush=True)
        r, trace = scipy_rounds(cmtm, minimize, scenario, settings, method, budget, seconds_budget)
        round1[method] = [(tt, value) for tt, rr, _, value in trace if rr == 0]
        c = judge.constraints(r["x"])
        reach = None
        last_round = len(r["rounds"]) - 1
        # the first point, in a round whose weights are the common ones, at or below today's final cost
        for (tt, rr, x, _) in trace:
            if r["rounds"][rr]["weights"] == {k: final_weights[k] for k in WEIGHTS} and \
                    judge.cost(x) <= target * (1 + 1e-6):
                reach = tt
                break
        results[method] = {"iterations": r["iterations"], "rounds": len(r["rounds"]), "per_round": r["rounds"],
                           "gradient_evaluations": r["gradient_evaluations"], "cost_evaluations": r["cost_evaluations"],
                           "hessian_vector_evaluations": r["hessian_vector_evaluations"], "seconds": r["seconds"],
                           "wall_s": r["seconds"], "final_cost": judge.cost(r["x"]), "feasible": bool(c["feasible"]),
                           "min_clearance": c["min_clearance"], "time_to_target_s": reach,
                           "final_round_weights": r["rounds"][last_round]["weights"], "out_of_time": r["out_of_time"]}
    # Round 1 (the same weights for every method): the time each took to reach the highest cost at which any
    # of them ended that round, a level all reached (local convergence on one function, whatever the later rounds).
    level = max(min(c for _, c in points) for points in round1.values() if points)
    for m, points in round1.items():
        reached = [tt for tt, c in points if c <= level]
        results[m]["round1_final_cost"] = min(c for _, c in points) if points else None
        results[m]["round1_time_to_level_s"] = reached[0] if reached else None
    # the cost of one gradient and one product at the initial guess (medians of 20)
    x0 = judge.initial_guess()
    v = np.random.default_rng(7).uniform(-1, 1, judge.size)
    def median_time(f, n=20):
        ts = []
        for _ in range(n):
            t = time.perf_counter()
            f()
            ts.append(time.perf_counter() - t)
        return float(np.median(ts))
    unit = {"gradient_ms": 1e3 * median_time(lambda: judge.cost_and_gradient(x0)),
            "hessian_vector_ms": 1e3 * median_time(lambda: judge.hessian_vector(x0, v))}
    report = {"machine": machine(), "build": cmtm.build_info(), "scipy": scipy.__version__, "scenario": SCENARIO,
              "settings": settings, "budget": budget, "seconds_budget": seconds_budget, "final_weights": final_weights, "target_cost": target,
              "unit": unit, "round1_level": level, "methods": results}
    stopped = [m for m, r in results.items() if r.get("out_of_time")]
    md = ["# Newton-type steps against L-BFGS on the §6.3 trajectory optimization (spherical arm)", "",
          f"{scenario.name}: {judge.size} parameters, penalty rounds as `cmtm-bench optimize` (at most "
          f"{settings['penalty_rounds']} rounds of {settings['iterations_per_round']} iterations, {budget} in all); "
          f"costs under today's final weights {final_weights}. One gradient {unit['gradient_ms']:.2f} ms, one "
          f"Hessian-vector product {unit['hessian_vector_ms']:.2f} ms (serial, at the initial guess). SciPy "
          f"{scipy.__version__}. Stopped at {seconds_budget:.0f} s of wall time: {', '.join(stopped) or 'none'}.", "",
          "| method | rounds | iterations | gradients | Hessian-vector products | wall [s] | final cost | feasible | "
          "min clearance [m] | time to today's final cost [s] | round 1: lowest cost | round 1: time to "
          f"{level:.4g} [s] |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m, r in results.items():
        md.append(f"| {m} | {r['rounds']} | {r['iterations']} | {r['gradient_evaluations']} | "
                  f"{r['hessian_vector_evaluations']} | {r['wall_s']:.2f} | {r['final_cost']:.6g} | "
                  f"{'yes' if r['feasible'] else 'no'} | {r['min_clearance']:.4f} | {optional(r['time_to_target_s'], '.2f')} | "
                  f"{optional(r['round1_final_cost'], '.4g')} | {optional(r['round1_time_to_level_s'], '.2f')} |")
    write_reports(args.out, "newton_motion", report, md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
