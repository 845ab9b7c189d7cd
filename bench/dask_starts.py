#!/usr/bin/env python3
"""The multi-start study of cmtm.study serially and on a Dask LocalCluster (2 single-threaded workers by default):
wall time of each, the speed-up, the cluster's start-up time (not in the speed-up), and whether both give the same
table bitwise. Each start's optimization runs on 1 thread on both sides. Writes OUT/dask_starts.json and
OUT/starts.csv (the table) with machine, compiler, flags and git revision."""
import argparse
import os
import sys
import time

import cmtm
from cmtm import study
from bench_env import ROOT, machine, write_report


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default=os.path.join(ROOT, "fixtures", "scenarios", "humanoid-pe.json"))
    parser.add_argument("--starts", type=int, default=8)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--max-iterations", type=int, default=150, help="per start (default 150)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", help="directory for dask_starts.json and starts.csv")
    args = parser.parse_args()
    if args.starts < 1 or args.workers < 1 or args.max_iterations < 1:
        parser.error("--starts, --workers and --max-iterations must be >= 1")
    from dask.distributed import Client, LocalCluster
    options = dict(seed=args.seed, max_iterations=args.max_iterations, threads=1)
    serial = study.run_study(args.scenario, args.starts, **options)
    t0 = time.perf_counter()
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        client.run(lambda: __import__("cmtm") and None)  # workers import the module before the clock starts
        startup = time.perf_counter() - t0
        spread = study.run_study(args.scenario, args.starts, client=client, **options)

    def strip(rows):
        return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]

    same = strip(serial["rows"]) == strip(spread["rows"]) and serial["best"] == spread["best"]
    speedup = serial["seconds"] / spread["seconds"]
    print(f"{args.starts} starts x {args.max_iterations} iterations of {os.path.basename(args.scenario)}: serial "
          f"{serial['seconds']:.1f} s, Dask LocalCluster ({args.workers} workers) {spread['seconds']:.1f} s = "
          f"{speedup:.2f}x (cluster start-up {startup:.1f} s, not counted); tables "
          f"{'bitwise identical' if same else 'DIFFER'}; best start {spread['best']}, missing {len(spread['missing'])}")
    report = {"scenario": os.path.relpath(args.scenario, ROOT), "starts": args.starts, "seed": args.seed,
              "max_iterations": args.max_iterations, "workers": args.workers, "threads_per_start": 1,
              "serial_seconds": serial["seconds"], "dask_seconds": spread["seconds"], "speedup": speedup,
              "cluster_startup_seconds": startup, "tables_identical": same, "best_start": spread["best"],
              "missing": spread["missing"], "rows": spread["rows"],
              "machine": machine(),
              "python": sys.version.split()[0], "build": cmtm.build_info()}
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        os.makedirs(args.out, exist_ok=True)
        study.write_table(spread, os.path.join(args.out, "starts.csv"))
        write_report(args.out, "dask_starts.json", report)
    return 0 if same and not spread["missing"] else 1


if __name__ == "__main__":
    sys.exit(main())
