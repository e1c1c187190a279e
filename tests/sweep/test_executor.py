"""Execution of a study (samtb.sweep.executor): ``samtb sweep`` in-process, on local workers, on a cluster.

Contract (issue 5): the same numbers through 1 worker (in-process), 2 local
workers (``--workers 2``) and a running Dask LocalCluster of 2 processes
(``--scheduler``) -- compared exactly up to 1e-12 relative to each history's
scale (same code, same inputs); a killed driver or worker loses only the
cases in flight and a re-run completes the study without recomputing any
stored case; an invalid case is recorded with its one-line message while the
others finish. Library errors name the argument (``scheduler``); the command line names its flag.

The study is ``examples/study_small.toml`` (tests/sweep/sweep_support.py).
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from sweep_support import EXAMPLE, assert_same_numbers, entry_stats, example_data, invoke, write_study

from samtb.common.errors import CaseError
from samtb.sweep import CaseStore, assemble, connect, default_store, execute, open_study, study_from_dict


def test_bad_options_are_one_line(tmp_path):
    for args, key in ((["--workers", "0"], "--workers"), (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
                                                          "--scheduler")):
        res = invoke("sweep", EXAMPLE, "-o", tmp_path / "x.nc", *args)
        assert res.exit_code == 2 and res.stderr.count("\n") == 1 and key in res.stderr
    res = invoke("sweep", EXAMPLE, "-o", tmp_path / "x.txt")
    assert res.exit_code == 2 and "-o/--output" in res.stderr


def test_unreachable_scheduler_names_the_argument_not_the_flag():
    with pytest.raises(CaseError) as err:
        connect("tcp://127.0.0.1:1", timeout="1s")
    assert err.value.key == "scheduler" and str(err.value).startswith("scheduler = 'tcp://127.0.0.1:1': cannot connect")


def test_rerun_skips_every_stored_case(reference, tmp_path):
    ds, out, _ = reference
    before = entry_stats(default_store(out))
    res = invoke("sweep", EXAMPLE, "-o", out, "--workers", "1")
    assert res.exit_code == 0 and "9 reused" in res.output and "0 computed" in res.output
    assert entry_stats(default_store(out)) == before
    assert_same_numbers(open_study(out), ds)


def test_zip_study_reuses_the_product_studys_entries(reference, tmp_path):
    """The store is keyed by content: a zipped study over the same cases computes nothing."""
    ds, out, _ = reference
    data = example_data()
    data["axes"] = {"motion.omega": [4.0, 8.0], "material.index": [0.5, 2.0]}
    data["sweep"]["combine"] = "zip"
    path = write_study(tmp_path / "zip.toml", data)
    res = invoke("sweep", path, "-o", tmp_path / "zip.nc", "--store", default_store(out), "--workers", "1")
    assert res.exit_code == 0 and "2 reused" in res.output and "0 computed" in res.output, res.output
    z = open_study(tmp_path / "zip.nc")
    assert z["v_tip"].dims == ("case", "t") and z["omega"].dims == ("case",)
    np.testing.assert_array_equal(z["v_tip"].values[1], ds["v_tip"].sel(omega=8.0, index=2.0).values)


# ------------------------------------------------------------------ executors agree
def test_two_local_workers_give_the_same_numbers(reference, tmp_path):
    ds, _, _ = reference
    out = tmp_path / "w2.nc"
    res = invoke("sweep", EXAMPLE, "-o", out, "--workers", "2")
    assert res.exit_code == 0, res.stderr
    assert "LocalCluster, 2 worker processes" in res.output and "9 computed" in res.output
    assert_same_numbers(open_study(out), ds)


def test_without_dask_a_study_runs_serially_and_says_how_to_parallelise(reference, tmp_path, monkeypatch):
    """A plain ``pip install samtb`` has no Dask: ``--workers 2`` runs in-process and names the extra;
    ``--scheduler`` is refused in one line (exit 2)."""
    import importlib

    ex = importlib.import_module("samtb.sweep.executor")

    monkeypatch.setattr(ex, "dask_available", lambda: False)
    ds, _, _ = reference
    out = tmp_path / "serial.nc"
    res = invoke("sweep", EXAMPLE, "-o", out, "--workers", "2")
    assert res.exit_code == 0, res.stderr
    assert "in-process (serial: parallel runs need Dask: pip install 'samtb[sweep]')" in res.output
    assert_same_numbers(open_study(out), ds)
    res = invoke("sweep", EXAMPLE, "-o", tmp_path / "s.nc", "--scheduler", "tcp://127.0.0.1:1")
    assert res.exit_code == 2 and res.stderr.count("\n") == 1 and "samtb[sweep]" in res.stderr


def test_running_cluster_of_two_processes_gives_the_same_numbers(reference, cluster, tmp_path):
    ds, _, _ = reference
    out = tmp_path / "cluster.nc"
    res = invoke("sweep", EXAMPLE, "-o", out, "--scheduler", cluster.scheduler_address)
    assert res.exit_code == 0, res.stderr
    assert f"Dask cluster at {cluster.scheduler_address}" in res.output
    assert_same_numbers(open_study(out), ds)


# ------------------------------------------------------------------ nothing lost
def test_killed_worker_loses_nothing(reference, cluster, tmp_path):
    """SIGKILL a worker process mid-sweep: Dask reruns its case elsewhere, the study completes."""
    from dask.distributed import Client

    ds, _, _ = reference
    study = study_from_dict(example_data())
    plan = study.plan()
    store = CaseStore(tmp_path / "store")
    killed = []
    with Client(cluster.scheduler_address) as client:
        client.wait_for_workers(2)
        pids = client.run(os.getpid)

        def kill_one(record, outcome):
            if not killed and outcome.computed >= 2:
                pid = next(iter(pids.values()))
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)

        outcome = execute(plan, store, client=client, on_record=kill_one)
    assert killed and outcome.complete and not outcome.lost and outcome.computed == 9
    assert_same_numbers(assemble(plan, store), ds)


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def test_killed_driver_resumes_without_recomputing(reference, cluster, tmp_path):
    """SIGKILL the driver of a 2-worker sweep mid-way, re-run: finished cases are kept untouched, none is missing.

    (The re-run goes to the shared cluster with --scheduler, to spare a cluster start-up: the store does
    not care which executor fills it.)
    """
    ds, _, _ = reference
    out = tmp_path / "killed.nc"
    store_dir = default_store(out)
    env = dict(os.environ, MPLBACKEND="Agg")
    command = [sys.executable, "-c", "import sys; from samtb.cli import main; sys.exit(main())"]
    proc = subprocess.Popen([*command, "sweep", str(EXAMPLE), "-o", str(out), "--workers", "2"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 60.0
        while len(entry_stats(store_dir)) < 2:
            assert proc.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline, "no case stored within 60 s"
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)              # the driver only: its workers must notice and go
        proc.wait(timeout=10)
        before = entry_stats(store_dir)
        deadline = time.monotonic() + 30.0
        while _group_alive(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _group_alive(proc.pid), "worker processes outlived their driver"
    finally:
        if proc.poll() is None or _group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
    assert entry_stats(store_dir) == before             # nothing written after the kill
    assert 2 <= len(before) < 9 and not out.exists()
    for name in before:                                  # every stored entry is complete and readable
        assert CaseStore(store_dir).get(name[:-4]) is not None
    res = invoke("sweep", EXAMPLE, "-o", out, "--scheduler", cluster.scheduler_address)
    assert res.exit_code == 0, res.stderr
    assert f"{len(before)} reused" in res.output and f"{9 - len(before)} computed" in res.output, res.output
    after = entry_stats(store_dir)
    assert len(after) == 9 and all(after[k] == v for k, v in before.items())   # untouched: same inode, mtime
    assert_same_numbers(open_study(out), ds)


def test_invalid_case_is_recorded_and_the_others_finish(tmp_path):
    data = example_data()
    data["axes"] = {"motion.omega": [6.0], "material.index": [1.0, -1.0]}
    path = write_study(tmp_path / "one_bad.toml", data)
    out = tmp_path / "one_bad.nc"
    res = invoke("sweep", path, "-o", out, "--workers", "1")
    assert res.exit_code == 0, res.stderr
    assert "material.index = -1.0: must be >= 0" in res.output and "1 ok, 1 failed" in res.output
    ds = open_study(out)
    assert ds["status"].values.tolist() == [["ok", "failed"]]
    assert str(ds["error"].values[0, 1]).startswith("material.index = -1.0:")
    assert np.isfinite(ds["v_tip"].values[0, 0]).all() and np.isnan(ds["v_tip"].values[0, 1]).all()
    with out.with_suffix(".csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert rows[1]["status"] == "failed" and rows[1]["error"].startswith("material.index = -1.0") and rows[1]["max_v_tip"] == ""
    assert len(entry_stats(default_store(out))) == 2        # the failure is stored too
    res = invoke("sweep", path, "-o", out, "--workers", "1")
    assert "2 reused" in res.output and "0 computed" in res.output


def test_failing_run_is_recorded_and_retried_on_request(tmp_path, monkeypatch):
    """A run that raises (here: a patched solver failure) is stored with its message; --retry-failed redoes it."""
    import samtb.api
    from samtb.solve.integrate import SimulationError

    real = samtb.api.simulate

    def flaky(case, **kw):
        if case.data["material"]["index"] == 2.0:
            raise SimulationError("step size too small", 0.25, None)
        return real(case, **kw)

    data = example_data()
    data["axes"] = {"material.index": [1.0, 2.0]}
    path = write_study(tmp_path / "flaky.toml", data)
    out = tmp_path / "flaky.nc"
    monkeypatch.setattr(samtb.api, "simulate", flaky)
    res = invoke("sweep", path, "-o", out, "--workers", "1")
    assert res.exit_code == 0, res.stderr
    ds = open_study(out)
    assert ds["status"].values.tolist() == ["ok", "failed"]
    assert ds["error"].values[1] == "simulation failed at t = 0.25 s: step size too small"
    assert ds["failed_at"].values[1] == 0.25
    monkeypatch.setattr(samtb.api, "simulate", real)
    res = invoke("sweep", path, "-o", out, "--workers", "1")
    assert "2 reused" in res.output and open_study(out)["status"].values.tolist() == ["ok", "failed"]
    res = invoke("sweep", path, "-o", out, "--workers", "1", "--retry-failed")
    assert "1 reused" in res.output and "1 computed" in res.output
    assert open_study(out)["status"].values.tolist() == ["ok", "ok"]


def test_dry_run_counts_without_running(reference, tmp_path):
    _, out, _ = reference
    res = invoke("sweep", EXAMPLE, "-o", out, "--dry-run")
    assert res.exit_code == 0 and "9 stored" in res.output and "0 to run" in res.output
    res = invoke("sweep", EXAMPLE, "-o", tmp_path / "new.nc", "--dry-run")
    assert "0 stored" in res.output and "9 to run" in res.output and not default_store(tmp_path / "new.nc").exists()
