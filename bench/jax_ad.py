#!/usr/bin/env python3
"""Reverse-mode AD in JAX next to CMTM and DGC: the inverse dynamics tau = M(q) a + h(q, v) of adam-robotics' JAX
backend (its mass matrix and bias force from the URDF), differentiated by jax.jacrev (the full torque Jacobian) and
jax.grad (the gradient of 1/2 |tau|^2), both under jax.jit, timed per call and per state under jax.vmap over a batch
(how a JAX user runs a trajectory). Our times come from `cmtm-bench scale` on the same URDF in the same job; our
values from the Python module `cmtm`, against which every JAX result is checked (1e-9, relative to max(1, |ours|)).

The robots are taken with a fixed base: adam's floating base uses the mixed representation (world-aligned base
frame), ours the body frame, so the base block is left out rather than converted; a robot adam cannot load is
reported with its error. Writes OUT/jax.json (with the versions, machine and our build) and OUT/jax.md."""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

from bench_env import ROOT, cpu_model, robots_dir

ROBOTS = [  # the robots of `cmtm-bench robots`, all with a fixed base here
    ("ur5", "ur_description/urdf/ur5_robot.urdf"),
    ("panda", "panda_description/urdf/panda.urdf"),
    ("kinova", "kinova_description/robots/kinova.urdf"),
    ("solo12", "solo_description/robots/solo12.urdf"),
    ("anymal_c", "anymal_c_simple_description/urdf/anymal.urdf"),
    ("go2", "go2_description/urdf/go2.urdf"),
    ("talos", "talos_data/robots/talos_full_v2.urdf"),
    ("romeo", "romeo_description/urdf/romeo.urdf"),
    ("g1", "g1_description/urdf/g1_29dof_rev_1_0.urdf"),
    ("icub", "icub_description/robots/icub.urdf"),
]


def per_call_seconds(fn, args, min_time, rounds):
    """Median over rounds of the mean time of one call (result blocked on), each round at least min_time long."""
    fn(*args).block_until_ready()
    samples = []
    for _ in range(rounds):
        n, start = 0, time.perf_counter()
        while True:
            fn(*args).block_until_ready()
            n += 1
            elapsed = time.perf_counter() - start
            if elapsed >= min_time:
                break
        samples.append(elapsed / n)
    return statistics.median(samples)


def our_times(cli, urdf, min_time):
    """cmtm-bench scale on the URDF (fixed base): CMTM full Jacobian (Fig. 3) and DGC of 1/2 |tau|^2 (Fig. 5), ns."""
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([cli, "scale", "-m", urdf, "--figure", "all", "--methods", "cmtm-full,dgc", "--min-time",
                        str(min_time), "--out", out], check=True, stdout=subprocess.DEVNULL)
        rows = {}
        with open(os.path.join(out, "scale.csv")) as f:
            header = f.readline().strip().split(",")
            for line in f:
                r = dict(zip(header, line.strip().split(",")))
                rows[(int(r["figure"]), r["method"])] = float(r["median_ns"])
        return {"rnea_ns": rows[(3, "rnea")], "cmtm_full_ns": rows[(3, "cmtm-full")], "dgc_ns": rows[(5, "dgc")]}


def torque_function(urdf, joints, n, jnp, KinDynComputations):
    """tau(x), x = [q; v; a], of adam's JAX backend for a fixed base: M(q) a + h(q, v) with our gravity (adam's default
    is -9.80665), the base rows of adam's floating-base result dropped."""
    gravity = jnp.array([0.0, 0.0, -9.81, 0.0, 0.0, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # adam warns that root_link is unused
        kd = KinDynComputations(urdf, joints, gravity=gravity)
    eye, zero6 = jnp.eye(4), jnp.zeros(6)

    def tau(x):
        q, v, a = x[:n], x[n:2 * n], x[2 * n:]
        return (kd.mass_matrix(eye, q) @ jnp.concatenate([zero6, a]) + kd.bias_force(eye, q, zero6, v))[6:]

    return tau


def agreement(model, full, grad, jnp, cmtm, seeds=(1, 2, 3)):
    """Largest relative differences (to max(1, |ours|)) of JAX's full Jacobian and gradient of 1/2 |tau|^2 against
    CMTM and DGC (the Python module) at the states of `seeds`."""
    ws = cmtm.Workspace(model)
    cost = cmtm.Cost.parse(model, "torque")
    err_full = err_grad = 0.0
    for seed in seeds:
        q, dq, ddq = cmtm.random_state(model, seed)
        x = jnp.asarray(np.concatenate([q, dq, ddq]))
        ws.compute_derivatives(q, dq, ddq)
        ours_full = ws.torque_jacobian()
        ours_grad = np.concatenate(ws.dgc_gradient(cost, q, dq, ddq)[1:])
        err_full = max(err_full, float(np.max(np.abs(np.asarray(full(x)) - ours_full)) / max(1.0, np.max(np.abs(ours_full)))))
        err_grad = max(err_grad, float(np.max(np.abs(np.asarray(grad(x)) - ours_grad)) / max(1.0, np.max(np.abs(ours_grad)))))
    return err_full, err_grad


def measure_robot(name, urdf, args, jax, jnp, KinDynComputations, cmtm):
    model = cmtm.Model.from_urdf(urdf)
    joints = [j["name"] for j in model.joints]
    if any(j["type"] not in ("revolute", "prismatic") for j in model.joints):
        return {"robot": name, "refusal": "joints other than revolute and prismatic"}
    n = model.nv
    tau = torque_function(urdf, joints, n, jnp, KinDynComputations)
    full = jax.jit(jax.jacrev(tau))
    grad = jax.jit(jax.grad(lambda x: 0.5 * jnp.sum(tau(x) ** 2)))
    t0 = time.perf_counter()
    x0 = jnp.asarray(np.concatenate(cmtm.random_state(model, 1)))
    full(x0).block_until_ready()
    grad(x0).block_until_ready()
    jit_s = time.perf_counter() - t0

    err_full, err_grad = agreement(model, full, grad, jnp, cmtm)

    # Per call, and per state under vmap over a batch.
    x = jnp.asarray(np.concatenate(cmtm.random_state(model, 7)))
    batch = jnp.asarray(np.stack([np.concatenate(cmtm.random_state(model, 100 + k)) for k in range(args.batch)]))
    vfull, vgrad = jax.jit(jax.vmap(jax.jacrev(tau))), jax.jit(jax.vmap(jax.grad(lambda x: 0.5 * jnp.sum(tau(x) ** 2))))
    row = {
        "robot": name, "nv": n, "jit_compile_s": jit_s,
        "jax_full_ns": 1e9 * per_call_seconds(full, (x,), args.min_time, args.rounds),
        "jax_grad_ns": 1e9 * per_call_seconds(grad, (x,), args.min_time, args.rounds),
        "jax_vmap_full_ns_per_state": 1e9 * per_call_seconds(vfull, (batch,), args.min_time, args.rounds) / args.batch,
        "jax_vmap_grad_ns_per_state": 1e9 * per_call_seconds(vgrad, (batch,), args.min_time, args.rounds) / args.batch,
        "full_max_rel_diff": err_full, "grad_max_rel_diff": err_grad,
    }
    row.update(our_times(args.cli, urdf, args.min_time))
    return row


def table(rows):
    md = ("| robot | nv | our RNEA [us] | CMTM full [us] | JAX jacrev, jit [us] | vmap, per state [us] | DGC [us] | JAX grad, "
          "jit [us] | vmap, per state [us] | jit grad / DGC | vmap grad / DGC | jit compile [s] | max rel diff |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        if "refusal" in r:
            md += f"| {r['robot']} | | {r['refusal']} | | | | | | | | | | |\n"
            continue
        md += (f"| {r['robot']} | {r['nv']} | {r['rnea_ns'] / 1e3:.2f} | {r['cmtm_full_ns'] / 1e3:.2f} | "
               f"{r['jax_full_ns'] / 1e3:.1f} | {r['jax_vmap_full_ns_per_state'] / 1e3:.2f} | {r['dgc_ns'] / 1e3:.2f} | "
               f"{r['jax_grad_ns'] / 1e3:.1f} | {r['jax_vmap_grad_ns_per_state'] / 1e3:.2f} | "
               f"{r['jax_grad_ns'] / r['dgc_ns']:.1f} | {r['jax_vmap_grad_ns_per_state'] / r['dgc_ns']:.2f} | "
               f"{r['jit_compile_s']:.1f} | {max(r['full_max_rel_diff'], r['grad_max_rel_diff']):.1e} |\n")
    return md


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, help="directory for jax.json and jax.md")
    parser.add_argument("--cli", default=os.path.join(ROOT, "build", "cli", "cmtm-bench"), help="cmtm-bench binary")
    parser.add_argument("--robots", default=",".join(r for r, _ in ROBOTS), help="comma-separated subset of the robots")
    parser.add_argument("--batch", type=int, default=400, help="states per vmap batch (default 400)")
    parser.add_argument("--rounds", type=int, default=5, help="timing rounds, the median is reported (default 5)")
    parser.add_argument("--min-time", type=float, default=0.05, help="seconds per round (default 0.05)")
    parser.add_argument("--robot-budget", type=float, default=300,
                        help="wall-clock seconds per robot, in its own process (default 300): anymal_c's jit did not "
                             "finish in 20 min here; past the budget the robot is reported as timed out")
    parser.add_argument("--one", help=argparse.SUPPRESS)       # internal: measure one robot into --one-out
    parser.add_argument("--one-out", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.batch < 1 or args.rounds < 1 or not args.min_time > 0:
        parser.error("--batch and --rounds must be >= 1, --min-time > 0")
    chosen = args.robots.split(",")
    unknown = [r for r in chosen if r not in dict(ROBOTS)]
    if unknown:
        parser.error(f"--robots: unknown {', '.join(unknown)}; of: {', '.join(r for r, _ in ROBOTS)}")
    directory = robots_dir()
    if directory is None or not os.access(args.cli, os.X_OK):
        print("jax_ad: needs example-robot-data in .venv and a built cmtm-bench (scripts/setup.sh --peers, "
              "scripts/build.sh)", file=sys.stderr)
        return 2
    try:
        import jax
        jax.config.update("jax_enable_x64", True)
        jax.config.update("jax_platforms", "cpu")
        import jax.numpy as jnp
        from adam.jax import KinDynComputations
        import adam
        import cmtm
    except Exception as e:  # report what does not run here, with the error
        print(f"jax_ad: JAX with adam-robotics does not run here: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    if args.one:  # the child process of one robot
        try:
            row = measure_robot(args.one, os.path.join(directory, dict(ROBOTS)[args.one]), args, jax, jnp,
                                KinDynComputations, cmtm)
        except Exception as e:  # adam cannot load every URDF: said per robot, the run goes on
            row = {"robot": args.one, "refusal": f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"}
        with open(args.one_out, "w") as f:
            json.dump(row, f)
        return 0
    rows = []
    for name in chosen:
        print(f"jax_ad: {name}", file=sys.stderr, flush=True)
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "row.json")
            cmd = [sys.executable, os.path.abspath(__file__), "--out", args.out, "--cli", args.cli, "--batch",
                   str(args.batch), "--rounds", str(args.rounds), "--min-time", str(args.min_time), "--one", name,
                   "--one-out", out]
            try:
                subprocess.run(cmd, timeout=args.robot_budget, check=False)
                with open(out) as f:
                    rows.append(json.load(f))
            except subprocess.TimeoutExpired:
                rows.append({"robot": name, "refusal": f"did not finish within {args.robot_budget:g} s "
                                                       "(adam's trace and XLA's compile under jit)"})
            except (OSError, ValueError) as e:
                rows.append({"robot": name, "refusal": f"the measuring process failed: {e}"})
    info = {"machine": cpu_model(), "cores": os.cpu_count(), "python": sys.version.split()[0],
            "jax": jax.__version__, "jaxlib": jax.lib.__version__ if hasattr(jax.lib, "__version__") else "",
            "adam": getattr(adam, "__version__", "0.5.0"), "numpy": np.__version__, "build": cmtm.build_info(),
            "batch": args.batch, "rounds": args.rounds, "min_time": args.min_time,
            "robot_budget_s": args.robot_budget}
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "jax.json"), "w") as f:
        json.dump({"info": info, "robots": rows}, f, indent=1)
    md = (f"# JAX (adam-robotics) next to CMTM\n\n{info['machine']}, jax {info['jax']}, adam {info['adam']}, our build "
          f"{info['build'].get('git_revision', '')} ({info['build'].get('compiler', '')})\n\n"
          "Fixed bases. JAX: tau = M(q) a + h(q, v) of adam's JAX backend, jax.jacrev (full Jacobian) and jax.grad "
          "(gradient of 1/2 |tau|^2) under jax.jit, float64, CPU; per call (result blocked on) and per state under "
          f"jax.vmap over {args.batch} states. Ours: cmtm-bench scale in the same job. Median of {args.rounds} rounds "
          f"of >= {args.min_time} s. Max rel diff: JAX against CMTM and DGC.\n\n" + table(rows))
    with open(os.path.join(args.out, "jax.md"), "w") as f:
        f.write(md)
    print(md)
    bad = [r["robot"] for r in rows if "refusal" not in r and max(r["full_max_rel_diff"], r["grad_max_rel_diff"]) > 1e-9]
    if bad:
        print(f"jax_ad: JAX disagrees with CMTM beyond 1e-9 on {', '.join(bad)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
