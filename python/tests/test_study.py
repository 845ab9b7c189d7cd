"""cmtm.study, the multi-start driver on Dask: a LocalCluster of 2 workers gives the serial table bitwise and the
starts of `cmtm-bench identify --starts`; a start that raises and a worker that dies are reported as missing with
their messages while the other starts are kept."""
import csv
import os
import subprocess
import sys

import cloudpickle
import dask
import pytest
from dask.distributed import Client, LocalCluster

import cmtm
from cmtm import study

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("CMTM_BENCH", os.path.join(ROOT, "build", "cli", "cmtm-bench"))
SCENARIO = os.path.join(ROOT, "fixtures", "scenarios", "humanoid-pe.json")
SHORT = dict(seed=3, max_iterations=4, noise_seeds=3)  # a few iterations: the equalities, not a converged design

# The failing tasks below are defined here; the workers cannot import this file, so they travel by value.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


def raises_on_start_1(path, start, seed, *rest):
    if start == 1:
        raise RuntimeError("planted failure of start 1")
    return study.run_start(path, start, seed, *rest)


def dies_on_start_2(path, start, seed, *rest):
    if start == 2:
        os._exit(3)  # the worker process ends under the task
    return study.run_start(path, start, seed, *rest)


def without_seconds(rows):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


@pytest.fixture(scope="module")
def client():
    # One attempt per task: a worker that dies fails its task at once (the default retries it on others 3 times).
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
                Client(cluster) as c:
            yield c


def test_local_cluster_equals_the_serial_run_and_identify_starts(client, tmp_path):
    serial = study.run_study(SCENARIO, 4, **SHORT)
    spread = study.run_study(SCENARIO, 4, client=client, **SHORT)
    assert spread["missing"] == [] and serial["missing"] == []
    assert [r["start"] for r in spread["rows"]] == [0, 1, 2, 3]
    assert [r["seed"] for r in spread["rows"]] == [3, 4, 5, 6]
    assert without_seconds(spread["rows"]) == without_seconds(serial["rows"])  # bitwise: floats compared exactly
    assert spread["best"] == serial["best"]
    # The starts differ (else the seeds would not reach the guess), and the kept one is the smallest kappa when none
    # is feasible after 4 iterations.
    kappas = [r["kappa"] for r in serial["rows"]]
    assert len(set(kappas)) == 4
    assert not any(r["feasible"] for r in serial["rows"])
    assert serial["best"] == kappas.index(min(kappas))
    # The same starts from the command line (2 threads there, 1 here: the optimizer does not depend on them).
    out = tmp_path / "id"
    run = subprocess.run([BIN, "identify", "-s", SCENARIO, "-q", "--starts", "4", "--seed", "3", "--max-iterations",
                          "4", "--noise-seeds", "3", "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 1, run.stderr  # not feasible after 4 iterations
    with open(out / "starts.csv") as f:
        cli = list(csv.DictReader(f))
    for row, r in zip(cli, serial["rows"]):
        assert int(row["seed"]) == r["seed"]
        assert float(row["kappa"]) == pytest.approx(r["kappa"], rel=1e-9)
        assert float(row["final_cost"]) == pytest.approx(r["final_cost"], rel=1e-9)
        assert int(row["kept"]) == (r["start"] == serial["best"])
    table = tmp_path / "study.csv"
    study.write_table(spread, str(table))
    with open(table) as f:
        written = list(csv.DictReader(f))
    assert [int(w["kept"]) for w in written] == [int(r["start"] == spread["best"]) for r in spread["rows"]]
    assert float(written[0]["kappa"]) == pytest.approx(spread["rows"][0]["kappa"], rel=1e-9)


def test_a_failing_start_and_a_dead_worker_are_reported_missing(client, tmp_path):
    raised = study.run_study(SCENARIO, 3, client=client, task=raises_on_start_1, **SHORT)
    assert [r["start"] for r in raised["rows"]] == [0, 2]
    assert raised["missing"] == [{"start": 1, "seed": 4, "error": "RuntimeError: planted failure of start 1"}]
    died = study.run_study(SCENARIO, 3, client=client, task=dies_on_start_2, **SHORT)
    assert [r["start"] for r in died["rows"]] == [0, 1]
    assert [m["start"] for m in died["missing"]] == [2]
    assert died["missing"][0]["error"].startswith("KilledWorker")
    assert died["best"] in (0, 1)
    table = tmp_path / "study.csv"
    study.write_table(died, str(table))
    assert "# missing start 2 (seed 5): KilledWorker" in table.read_text()
    # The command line: bad arguments are exit 2 before any work.
    env = dict(os.environ)
    bad = subprocess.run([sys.executable, "-m", "cmtm.study", os.path.join(ROOT, "nothing.json"), "--serial"],
                         capture_output=True, text=True, env=env)
    assert bad.returncode == 2 and "nothing.json" in bad.stderr
    bad = subprocess.run([sys.executable, "-m", "cmtm.study", SCENARIO, "--starts", "0"], capture_output=True,
                         text=True, env=env)
    assert bad.returncode == 2 and "--starts: must be >= 1" in bad.stderr
    with pytest.raises(ValueError, match="starts"):
        study.run_study(SCENARIO, 0)
    missing_dir = tmp_path / "no" / "table.csv"
    bad = subprocess.run([sys.executable, "-m", "cmtm.study", SCENARIO, "--serial", "--out", str(missing_dir)],
                         capture_output=True, text=True, env=env)
    assert bad.returncode == 2 and "does not exist or is not writable" in bad.stderr
    assert not (tmp_path / "no").exists()
    # An unreachable scheduler (nothing listens on port 1): exit 2 naming the address, after a short connect timeout.
    quick = dict(env, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="2s")
    bad = subprocess.run([sys.executable, "-m", "cmtm.study", SCENARIO, "--scheduler", "tcp://127.0.0.1:1"],
                         capture_output=True, text=True, env=quick, timeout=120)
    assert bad.returncode == 2, bad.stderr
    assert "--scheduler tcp://127.0.0.1:1: cannot connect" in bad.stderr
