"""Multi-start excitation studies (paper §6.4) fanned out as Dask tasks: the same script on one machine and on a cluster.

    python -m cmtm.study fixtures/scenarios/humanoid-pe.json --starts 8 --seed 1 --out study.csv
                                                # a LocalCluster, one single-threaded worker per core
    python -m cmtm.study ... --scheduler tcp://host:8786     # an existing Dask cluster
    python -m cmtm.study ... --serial                        # no Dask: the same table from this process

Every start is one task: load the scenario, set its initial-guess seed (seed + start), optimize it with
cmtm.optimize_identification, and return one row (the kappa and feasibility on the 4x check grid, the cost,
iterations, seconds and the synthetic identification's median error over the noise seeds). The best start is the one
`cmtm-bench identify --starts` keeps (cmtm.best_start: feasible first, then the smallest kappa, then the lowest start),
so a result does not depend on where or in which order the tasks ran; the optimizer's results do not depend on its
thread count either, so the Dask table equals the serial one bitwise. Workers must be able to read the scenario and
its model at the same absolute paths (a shared file system or the same checkout) and import cmtm.

A task that fails (an exception in the optimization, or a worker that died under it: distributed's KilledWorker) is
listed under "missing" with its message; the other starts are kept. At most as many starts are in flight as the
cluster has worker threads, the next one submitted when one finishes: a worker then holds only the start it runs (a
group of a few tasks is not queued by Dask's scheduler but handed to the workers at once, and a worker that died took
its waiting start down with it). Exit code of the command: 0 if every start ran
and the best is feasible, 1 if a start is missing or none is feasible, 2 on bad arguments (an unreadable scenario, an
--out directory that does not exist, a scheduler that cannot be reached), before any work.
"""
from __future__ import annotations

import argparse
import csv
import itertools
import os
import sys
import time
from typing import Any, Callable, Dict, List, Optional

import cmtm

COLUMNS = ["start", "seed", "initial_kappa", "kappa", "feasible", "final_cost", "iterations", "seconds", "error_median",
           "error_min", "error_max"]


def run_start(scenario_path: str, start: int, seed: int, max_iterations: int = -1, threads: int = 1,
              route: str = "dgc", noise_seeds: int = 20) -> Dict[str, Any]:
    """One start of the study: the scenario at `scenario_path` with initial-guess seed `seed`, optimized."""
    scenario = cmtm.IdentificationScenario.load(scenario_path)
    scenario.guess_seed = seed
    r = cmtm.optimize_identification(scenario, route=route, threads=threads, max_iterations=max_iterations,
                                     noise_seeds=noise_seeds)
    error = r["identification"]["over_seeds"]["relative_error"]
    return {"start": start, "seed": seed, "initial_kappa": r["initial_kappa"], "kappa": r["check"]["kappa"],
            "feasible": bool(r["check"]["feasible"]), "final_cost": r["final_cost"], "iterations": r["iterations"],
            "seconds": r["seconds"], "error_median": error["median"], "error_min": error["min"],
            "error_max": error["max"]}


def _failure(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def run_study(scenario_path: str, starts: int, seed: Optional[int] = None, max_iterations: int = -1, threads: int = 1,
              route: str = "dgc", noise_seeds: int = 20, client: Any = None,
              task: Callable[..., Dict[str, Any]] = run_start) -> Dict[str, Any]:
    """Runs `starts` starts (seeds seed, seed + 1, ...; default the scenario's initial_guess.seed) serially in this
    process (client None) or as tasks on a dask.distributed Client. Returns rows (one per finished start, by start),
    missing (start, seed and the failure's message), best (the kept start or None) and seconds (wall clock)."""
    if starts < 1:
        raise ValueError("starts: must be >= 1")
    path = os.path.abspath(scenario_path)
    first = cmtm.IdentificationScenario.load(path).guess_seed if seed is None else seed  # a bad file fails here
    seeds = [first + i for i in range(starts)]
    arguments = [(path, i, seeds[i], max_iterations, threads, route, noise_seeds) for i in range(starts)]
    rows: List[Dict[str, Any]] = []
    missing: List[Dict[str, Any]] = []
    began = time.perf_counter()
    if client is None:
        for a in arguments:
            try:
                rows.append(task(*a))
            except Exception as e:  # noqa: BLE001 -- reported per start, as a worker's failure is
                missing.append({"start": a[1], "seed": a[2], "error": _failure(e)})
    else:
        from dask.distributed import as_completed
        slots = max(1, sum(client.nthreads().values()))
        waiting = iter(arguments)
        in_flight: Dict[Any, tuple] = {}

        def submit(a):
            f = client.submit(task, *a, pure=False)
            in_flight[f] = a
            return f

        done = as_completed([submit(a) for a in itertools.islice(waiting, slots)])
        for f in done:
            a = in_flight.pop(f)
            try:
                rows.append(f.result())
            except Exception as e:  # noqa: BLE001 -- the task's exception or distributed.KilledWorker
                missing.append({"start": a[1], "seed": a[2], "error": _failure(e)})
            f.release()  # its result is here now: nothing to recompute if its worker dies later
            following = next(waiting, None)
            if following is not None:
                done.add(submit(following))
    seconds = time.perf_counter() - began
    rows.sort(key=lambda r: r["start"])
    missing.sort(key=lambda m: m["start"])
    index = cmtm.best_start([r["kappa"] for r in rows], [r["feasible"] for r in rows])
    return {"rows": rows, "missing": missing, "best": rows[index]["start"] if index >= 0 else None, "seconds": seconds}


def write_table(study: Dict[str, Any], path: str) -> None:
    """The study as CSV: COLUMNS, then kept (1 for the best start); missing starts as comment lines at the end."""
    with open(path + ".tmp", "w", newline="") as f:  # moved into place when complete
        w = csv.writer(f)
        w.writerow(COLUMNS + ["kept"])
        for r in study["rows"]:
            w.writerow([int(r[c]) if isinstance(r[c], bool) else f"{r[c]:.10g}" if isinstance(r[c], float) else r[c]
                        for c in COLUMNS] +
                       [1 if r["start"] == study["best"] else 0])
        for m in study["missing"]:
            f.write(f"# missing start {m['start']} (seed {m['seed']}): {m['error']}\n")
    os.replace(path + ".tmp", path)


def _print(study: Dict[str, Any]) -> None:
    for r in study["rows"]:
        print(f"start {r['start']} (seed {r['seed']}): kappa {r['initial_kappa']:.4g} -> {r['kappa']:.4g}, "
              f"{'feasible' if r['feasible'] else 'NOT feasible'}, {r['iterations']} iterations, {r['seconds']:.1f} s, "
              f"identification error {r['error_median']:.3g} (median)")
    for m in study["missing"]:
        print(f"start {m['start']} (seed {m['seed']}) MISSING: {m['error']}")
    print(f"best start: {study['best']}; {len(study['rows'])} of {len(study['rows']) + len(study['missing'])} starts "
          f"in {study['seconds']:.1f} s")


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m cmtm.study", description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="a cmtm-identification scenario, e.g. fixtures/scenarios/humanoid-pe.json")
    p.add_argument("--starts", type=int, default=8, help="initial guesses (default 8)")
    p.add_argument("--seed", type=int, default=None, help="the first start's guess seed (default: the scenario's)")
    p.add_argument("--max-iterations", type=int, default=-1, help="L-BFGS iterations per start (default: the scenario's)")
    p.add_argument("--threads", type=int, default=1, help="threads of each start's optimization (default 1)")
    p.add_argument("--noise-seeds", type=int, default=20, help="noise draws of the synthetic identification")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    where.add_argument("--serial", action="store_true", help="no Dask: run the starts one after another here")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="LocalCluster workers, one thread each (default: one per core)")
    p.add_argument("--out", help="write the table as CSV here")
    a = p.parse_args(argv)
    for name in ("starts", "workers", "noise_seeds"):
        if getattr(a, name) < 1:
            p.error(f"--{name.replace('_', '-')}: must be >= 1")
    if a.max_iterations == 0 or a.max_iterations < -1:
        p.error("--max-iterations: must be >= 1")
    if a.threads < 0:
        p.error("--threads: must be >= 0")
    try:
        cmtm.IdentificationScenario.load(a.scenario)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if a.out:  # before any work: a study must not end in a traceback for want of a directory
        directory = os.path.dirname(os.path.abspath(a.out))
        if not os.path.isdir(directory) or not os.access(directory, os.W_OK):
            print(f"error: --out {a.out}: the directory '{directory}' does not exist or is not writable", file=sys.stderr)
            return 2
    options = dict(seed=a.seed, max_iterations=a.max_iterations, threads=a.threads, noise_seeds=a.noise_seeds)
    if a.serial:
        study = run_study(a.scenario, a.starts, **options)
    else:
        from dask.distributed import Client, LocalCluster
        if a.scheduler:
            try:
                client = Client(a.scheduler)  # waits up to distributed.comm.timeouts.connect
            except (OSError, ValueError) as e:  # refused, timed out (TimeoutError is an OSError), bad address
                print(f"error: --scheduler {a.scheduler}: cannot connect ({type(e).__name__}: {e})", file=sys.stderr)
                return 2
            with client:
                study = run_study(a.scenario, a.starts, client=client, **options)
        else:
            with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True) as cluster, \
                    Client(cluster) as client:
                study = run_study(a.scenario, a.starts, client=client, **options)
    _print(study)
    if a.out:
        write_table(study, a.out)
    best = next((r for r in study["rows"] if r["start"] == study["best"]), None)
    return 0 if not study["missing"] and best is not None and best["feasible"] else 1


if __name__ == "__main__":
    sys.exit(main())
