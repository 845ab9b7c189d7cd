"""Newton-type steps with our Hessian-vector products against L-BFGS with our gradients, on a static problem of the
robot's dynamics (docs/theory.md §15): the configuration q that puts a tool frame at a target while holding the
least gravity torque, h(q) = 1/2 w_p |p_tool(q) - p*|^2 + 1/2 w_t |tau(q, 0, 0)|^2, on the Panda arm (example-robot-
data, nv 9, its hand) and on serial:30 (its last link), where L-BFGS needs hundreds of iterations.
8 cases: a configuration q* (cmtm.random_state seeds 1..8) gives a reachable target p* = p_hand(q*), and every
method starts from q* + 0.3 rad of uniform noise (fixed seed), so that they meet the same local minimum: a
comparison of local convergence. The paper's §6.3 trajectory is bench/newton_motion.py. BLAS runs on one thread (OPENBLAS_NUM_THREADS=1): with
its threads on a busy 2-core machine, scipy's L-BFGS-B took 3.4 ms per step instead of 0.03 ms.

Methods (scipy.optimize.minimize, the same h and gradient, DGC's, for all): L-BFGS-B (gradient only), trust-krylov
and Newton-CG (gradient and hessp: Workspace.hessian_vector, forward over reverse, O(N) per product), trust-exact (the
full q-q block of Workspace.cost_hessian). For each run: iterations, evaluations of h, of the gradient and of
products, wall time, the final h, and the time to reach within 1e-8 (relative) of the best final h of all methods on
that start (a run stopped by a NaN step of the solver counts as a breakdown). Writes OUT/newton.json and OUT/newton.md (medians over the starts that every method solved).
Usage: .venv/bin/python bench/newton_vs_lbfgs.py [--out results/second-order]
Exit codes: 0 written, 2 bad environment.
"""
import argparse
import os
import sys
import time

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")  # before numpy: one BLAS thread for every method alike
import numpy as np  # noqa: E402

from bench_env import ROOT, CountedObjective, machine, optional, robots_dir, write_reports

W_POSITION, W_TORQUE, STARTS = 100.0, 0.01, 8
METHODS = ["L-BFGS-B", "trust-krylov", "Newton-CG", "trust-exact"]


class Counted(CountedObjective):
    """h, its gradient and products at q (dq = ddq = 0), recording (time, h) at each new point."""

    def __init__(self, cmtm, ws, model, cost):
        super().__init__()
        self.ws, self.cost, self.nv = ws, cost, model.nv
        self.zero = np.zeros(model.nv)
        self.trace, self.t0 = [], time.perf_counter()

    def value_and_gradient(self, q):
        value, gq, _, _ = self.ws.dgc_gradient(self.cost, q, self.zero, self.zero)
        return value, gq

    def new_point(self, q, value):
        self.trace.append((time.perf_counter() - self.t0, value))

    def product(self, q, p):
        v = np.concatenate([p, self.zero, self.zero])
        return self.ws.hessian_vector(self.cost, q, self.zero, self.zero, v)[1][: self.nv]

    def hessian(self, q):
        return self.ws.cost_hessian(self.cost, q, self.zero, self.zero)[: self.nv, : self.nv]


def study(cmtm, minimize, model, frame):
    """The methods from STARTS starts on one model: (runs, per-method medians, starts solved by every method)."""
    rng = np.random.default_rng(2026)
    runs, breakdowns = [], {m: 0 for m in METHODS}
    probe = cmtm.Workspace(model)
    zero = np.zeros(model.nv)
    for start in range(1, STARTS + 1):
        q_star = cmtm.random_state(model, start)[0]
        probe.compute_derivatives(q_star, zero, zero)
        target = np.asarray(probe.link_pose(frame)[1])
        q0 = q_star + rng.uniform(-0.3, 0.3, model.nv)
        text = f"position:{frame}:{target[0]:.6f},{target[1]:.6f},{target[2]:.6f}*{W_POSITION},torque*{W_TORQUE}"
        cost = cmtm.Cost.parse(model, text)
        per = {}
        for method in METHODS:
            ws = cmtm.Workspace(model)
            f = Counted(cmtm, ws, model, cost)
            options = {"maxiter": 2000}
            kwargs = {"jac": f.jac}
            if method in ("trust-krylov", "Newton-CG"):
                kwargs["hessp"] = f.hessp
            if method == "trust-exact":
                kwargs["hess"] = f.hess
            # gtol 1e-8 (h is about 1e-3 at the solutions): at 1e-10 trust-krylov's Lanczos solver breaks down on the
            # converged gradient (1e-9) and hands hessp a NaN direction, which hessian_vector refuses.
            if method == "L-BFGS-B":
                options.update({"gtol": 1e-8, "ftol": 1e-15, "maxcor": 20})
            elif method == "Newton-CG":
                options["xtol"] = 1e-10
            else:
                options["gtol"] = 1e-8
            t = time.perf_counter()
            try:
                r = minimize(f.fun, q0, method=method, options=options, **kwargs)
            except ValueError as e:  # a NaN direction from the solver (trust-krylov's breakdown), refused by hessp
                per[method] = {"iterations": None, "wall_s": time.perf_counter() - t, "final_h": float("inf"),
                               "success": False, "message": f"stopped: {e}", "trace": f.trace,
                               "h_evaluations": f.calls["h"], "gradient_evaluations": f.calls["grad"],
                               "hessian_vector_products": f.calls["hessp"], "hessians": f.calls["hess"]}
                continue
            wall = time.perf_counter() - t
            per[method] = {"iterations": int(r.nit), "h_evaluations": f.calls["h"], "gradient_evaluations": f.calls["grad"],
                           "hessian_vector_products": f.calls["hessp"], "hessians": f.calls["hess"], "wall_s": wall,
                           "final_h": float(r.fun), "gradient_norm": float(np.linalg.norm(f.jac(r.x))),
                           "success": bool(r.success), "message": str(r.message), "trace": f.trace}
        for m, p in per.items():
            breakdowns[m] += p["message"].startswith("stopped:")
        best = min(p["final_h"] for p in per.values())
        for p in per.values():
            reach = [t for t, h in p.pop("trace") if h <= best + 1e-8 * max(1.0, abs(best))]
            p["time_to_best_s"] = reach[0] if reach else None
        runs.append({"start": start, "target": target.tolist(), "cost": text, "best_h": best, "methods": per})
    solved = [r for r in runs if all(p["time_to_best_s"] is not None for p in r["methods"].values())]
    summary = {}
    for method in METHODS:
        rows = [r["methods"][method] for r in solved]
        def med(key):
            values = [row[key] for row in rows if row[key] is not None]
            return float(np.median(values)) if values else None
        summary[method] = {"reached_best": sum(r["methods"][method]["time_to_best_s"] is not None for r in runs),
                           "breakdowns": breakdowns[method],
                           "iterations": med("iterations"), "gradient_evaluations": med("gradient_evaluations"),
                           "hessian_vector_products": med("hessian_vector_products"), "hessians": med("hessians"),
                           "time_to_best_ms": 1e3 * med("time_to_best_s") if rows else None,
                           "wall_ms": 1e3 * med("wall_s") if rows else None,
                           # over every start, whichever minimum each method ended in
                           "all_final_h": float(np.median([r["methods"][method]["final_h"] for r in runs])),
                           "all_iterations": float(np.median([r["methods"][method]["iterations"] or 0 for r in runs])),
                           "all_wall_ms": 1e3 * float(np.median([r["methods"][method]["wall_s"] for r in runs]))}
    return runs, summary, len(solved)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "second-order"))
    args = ap.parse_args()
    base = robots_dir()
    try:
        import cmtm
        from scipy.optimize import minimize
        import scipy
    except ImportError as e:
        print(f"newton_vs_lbfgs: {e} (bash scripts/setup.sh --peers)", file=sys.stderr)
        return 2
    if base is None:
        print("newton_vs_lbfgs: example-robot-data is not in .venv (bash scripts/setup.sh --peers)", file=sys.stderr)
        return 2
    problems = [("panda", cmtm.Model.from_urdf(os.path.join(base, "panda_description", "urdf", "panda.urdf")),
                 "panda_hand"), ("serial:30", cmtm.generate("serial:30"), None)]
    report = {"machine": machine(), "build": cmtm.build_info(), "scipy": scipy.__version__,
              "weights": {"position": W_POSITION, "torque": W_TORQUE}, "starts": STARTS, "problems": {}}
    md = ["# Newton-type steps with Hessian-vector products against L-BFGS (docs/theory.md §15)", "",
          f"q minimizing 1/2 {W_POSITION} |p_tool - p*|^2 + 1/2 {W_TORQUE} |tau(q, 0, 0)|^2, {STARTS} starts 0.3 rad from "
          "a configuration reaching the target; medians over the starts on which every method reached the best final "
          "cost (within 1e-8 relative), and the medians over all starts whichever minimum each method ended in. SciPy "
          + scipy.__version__ + "."]
    for name, model, frame in problems:
        runs, summary, solved = study(cmtm, minimize, model, frame or model.frames[-1])
        report["problems"][name] = {"nv": model.nv, "frame": frame or model.frames[-1], "solved_by_all": solved,
                                    "summary": summary, "runs": runs}
        md += ["", f"## {name} (nv {model.nv}), {solved} of {STARTS} starts solved by every method", "",
               "| method | reached the best | solver breakdowns | iterations | gradients | Hessian-vector products | "
               "full Hessians | time to the best [ms] | wall [ms] | all starts: final h | iterations | wall [ms] |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for method, s in summary.items():
            md.append(f"| {method} | {s['reached_best']}/{STARTS} | {s['breakdowns']} | {optional(s['iterations'], '.0f')} | "
                      f"{optional(s['gradient_evaluations'], '.0f')} | {optional(s['hessian_vector_products'], '.0f')} | "
                      f"{optional(s['hessians'], '.0f')} | {optional(s['time_to_best_ms'], '.2f')} | {optional(s['wall_ms'], '.2f')} | "
                      f"{s['all_final_h']:.4g} | {s['all_iterations']:.0f} | {s['all_wall_ms']:.1f} |")
    write_reports(args.out, "newton", report, md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
