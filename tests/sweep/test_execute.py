"""Parameter studies: ``samtb sweep`` / ``samtb plot``, the per-case store, Dask execution.

Contract (issue 5): the same numbers through 1 worker (in-process), 2 local
workers (``--workers 2``) and a running Dask LocalCluster of 2 processes
(``--scheduler``) -- compared exactly up to 1e-12 relative to each history's
scale (same code, same inputs); a killed driver or worker loses only the
cases in flight and a re-run completes the study without recomputing any
stored case; an invalid case is recorded with its one-line message while the
others finish; an invalid study file is one line on stderr naming the key,
exit status 2.

The study is ``examples/study_small.toml`` (3 speeds x 3 gradient indices,
1 s simulated, ~0.3 s a case).
"""

from __future__ import annotations

import copy
import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from samtb import __version__
from samtb.io.case import CaseError
from samtb.sweep.store import CaseStore, Record
from samtb.sweep.study import (HISTORIES, assemble, config_hash, default_store, execute, local_cluster, metric, open_study,
                         study_from_dict)

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "study_small.toml"
RTOL = 1e-12          # executors must agree to this, relative to the scale of each history


# ------------------------------------------------------------------ helpers
def example_data() -> dict:
    with EXAMPLE.open("rb") as fh:
        return tomllib.load(fh)


def _literal(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_literal(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {_literal(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


def dump_study(data: dict) -> str:
    """TOML text of a study (tables as headers, quoted keys so that dotted axis keys stay keys)."""
    lines = []

    def table(node: dict, path: list[str]):
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict)}
        if path and (scalars or not node):
            lines.append("[" + ".".join(json.dumps(p) for p in path) + "]")
        for k, v in scalars.items():
            lines.append(f"{json.dumps(k)} = {_literal(v)}")
        for k, v in node.items():
            if isinstance(v, dict):
                table(v, path + [k])

    table(data, [])
    return "\n".join(lines) + "\n"


def write_study(path: Path, data: dict) -> Path:
    path.write_text(dump_study(data))
    assert tomllib.loads(path.read_text()) == data
    return path


def invoke(*args):
    from click.testing import CliRunner

    from samtb.cli import main

    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=True)


def assert_same_numbers(a, b):
    """Same cases, same status, every history equal to RTOL relative to its scale (NaN where NaN)."""
    assert a["status"].values.tolist() == b["status"].values.tolist()
    np.testing.assert_array_equal(a["t"].values, b["t"].values)
    for name in HISTORIES:
        x, y = a[name].values, b[name].values
        assert x.shape == y.shape
        np.testing.assert_array_equal(np.isnan(x), np.isnan(y))
        scale = np.nanmax(np.abs(x)) if np.isfinite(x).any() else 0.0
        np.testing.assert_allclose(x, y, rtol=RTOL, atol=RTOL * scale, equal_nan=True, err_msg=name)


def entry_stats(store_dir: Path) -> dict:
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in Path(store_dir).glob("*.npz")}


# ------------------------------------------------------------------ the reference run (serial, in-process)
@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The example study run serially in this process through the CLI: (dataset, output path, stdout)."""
    out = tmp_path_factory.mktemp("reference") / "study.nc"
    res = invoke("sweep", EXAMPLE, "-o", out, "--workers", "1")
    assert res.exit_code == 0, res.output + res.stderr
    return open_study(out), out, res.output


@pytest.fixture(scope="module")
def cluster():
    """A running Dask LocalCluster of 2 single-threaded processes, shared by the tests that need one."""
    with local_cluster(2) as c:
        yield c


# ------------------------------------------------------------------ study files
def test_example_study_expands_to_nine_validated_runs():
    study = study_from_dict(example_data(), "study_small")
    assert study.dims == ("omega", "index") and study.shape == (3, 3)
    assert [a.key for a in study.axes] == ["motion.omega", "material.index"]
    plan = study.plan()
    assert len(plan.cases) == 9 and len(plan.runs) == 9 and not plan.invalid
    assert len({r.hash for r in plan.runs}) == 9
    c = plan.cases[5]      # C order: omega = 6, index = 2
    assert c.index == (1, 2) and c.data["motion"]["omega"] == 6.0 and c.data["material"]["index"] == 2.0
    assert c.data["beam"]["length"] == 4.0     # the base is kept


def test_config_hash_is_canonical_and_complete():
    case = example_data()["base"]
    h = config_hash(case, "simulate")
    reordered = {k: case[k] for k in reversed(list(case))}
    assert config_hash(reordered, "simulate") == h                       # key order does not matter
    assert config_hash(copy.deepcopy(case), "simulate") == h
    changed = copy.deepcopy(case)
    changed["simulation"]["rtol"] = 1e-5
    assert config_hash(changed, "simulate") != h                          # any value does
    assert config_hash(case, "frequencies", {"count": 3}) != h          # so do the analysis and its options
    assert len(h) == 64 and int(h, 16) >= 0


def test_dimension_names_last_component_else_full_key():
    data = example_data()
    data["axes"] = {"material.root.density": [2027.0, 2700.0], "material.tip.density": [5700.0],
                    "beam.depth_ratio": [0.4, 0.6]}
    study = study_from_dict(data)
    assert study.dims == ("material_root_density", "material_tip_density", "depth_ratio")
    data["axes"] = {"motion.omega": [4.0, 6.0], "material.index": [0.5, 1.0]}
    data["sweep"]["combine"] = "zip"
    study = study_from_dict(data)
    assert study.dims == ("case",) and study.shape == (2,)
    assert [c.data["material"]["index"] for c in study.plan().cases] == [0.5, 1.0]


def _edit(path: str, value):
    def edit(data):
        *tables, key = path.split("/")
        node = data
        for t in tables:
            node = node.setdefault(t, {})
        if value is KeyError:
            del node[key]
        else:
            node[key] = value
        return data

    return edit


INVALID_STUDIES = [
    ("unknown top-level table", _edit("extra/x", 1), "extra"),
    ("unknown base table", _edit("base/hubb", {"radius": 0.0}), "base.hubb"),
    ("bad combine", _edit("sweep/combine", "cartesian"), "sweep.combine"),
    ("bad analysis", _edit("sweep/analysis", "transient"), "sweep.analysis"),
    ("unknown sweep key", _edit("sweep/workers", 2), "sweep.workers"),
    ("zip of unequal axes", lambda d: _edit("sweep/combine", "zip")(_edit("axes/material.index", [0.5, 1.0])(d)),
     'axes."material.index"'),
    ("axis key not in the schema", _edit("axes/material.indx", [0.5]), 'axes."material.indx"'),
    ("axis key of another material kind", _edit("axes/material.density", [2000.0]), 'axes."material.density"'),
    ("axis key of an unknown table", _edit("axes/materials.index", [0.5]), 'axes."materials.index"'),
    ("axis value not an array", _edit("axes/motion.omega", 4.0), 'axes."motion.omega"'),
    ("empty axis", _edit("axes/motion.omega", []), 'axes."motion.omega"'),
    ("duplicate axis value", _edit("axes/motion.omega", [4.0, 4.0]), 'axes."motion.omega"'),
    ("invalid base value", _edit("base/beam/length", -4.0), "base.beam.length"),
    ("missing base table", _edit("base/motion", KeyError), "base.motion"),
    ("every case invalid", _edit("axes/material.index", [-1.0, -2.0]), "material.index"),
]


@pytest.mark.parametrize("label, edit, key", INVALID_STUDIES, ids=[s[0] for s in INVALID_STUDIES])
def test_invalid_study_file_is_one_line_naming_the_key(tmp_path, label, edit, key):
    data = edit(example_data())
    with pytest.raises(CaseError) as err:
        study_from_dict(data).plan()
    assert str(err.value).startswith(key) and "\n" not in str(err.value)
    path = write_study(tmp_path / "bad.toml", data)
    res = invoke("sweep", path, "-o", tmp_path / "bad.nc", "--workers", "1")
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"samtb: error: {key}"), res.stderr
    assert not (tmp_path / "bad.nc").exists() and not default_store(tmp_path / "bad.nc").exists()


def test_bad_options_are_one_line(tmp_path):
    for args, key in ((["--workers", "0"], "--workers"), (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
                                                          "--scheduler")):
        res = invoke("sweep", EXAMPLE, "-o", tmp_path / "x.nc", *args)
        assert res.exit_code == 2 and res.stderr.count("\n") == 1 and key in res.stderr
    res = invoke("sweep", EXAMPLE, "-o", tmp_path / "x.txt")
    assert res.exit_code == 2 and "-o/--output" in res.stderr


# ------------------------------------------------------------------ results
def test_dataset_layout_attributes_and_metrics(reference):
    ds, out, stdout = reference
    assert ds.sizes["omega"] == 3 and ds.sizes["index"] == 3 and ds.sizes["t"] == 21
    for name in ("v_tip", "u_tip", "theta"):
        assert ds[name].dims == ("omega", "index", "t") and np.isfinite(ds[name].values).all()
    assert ds["omega"].attrs["case_key"] == "motion.omega" and ds["index"].attrs["case_key"] == "material.index"
    assert ds.attrs["samtb_version"] == __version__ and ds.attrs["complete"] == 1
    assert json.loads(ds.attrs["base_case"]) == example_data()["base"]
    assert (ds["status"].values == "ok").all()
    np.testing.assert_allclose(ds["theta_dot"].sel(t=1.0).values, [[4.0] * 3, [6.0] * 3, [8.0] * 3], rtol=1e-9)
    m = metric(ds, "max_v_tip")
    np.testing.assert_array_equal(m.values, np.abs(ds["v_tip"].values).max(axis=-1))
    assert (m.sel(omega=8.0) > m.sel(omega=4.0)).all()       # faster spin-up, larger deflection
    assert "9 computed" in stdout and "0 reused" in stdout


def test_summary_csv(reference):
    ds, out, _ = reference
    with out.with_suffix(".csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 9
    assert {"omega", "index", "status", "max_v_tip", "t_max_v_tip", "final_u_tip", "final_v_tip", "error"} <= set(rows[0])
    m, tm = metric(ds, "max_v_tip"), metric(ds, "t_max_v_tip")
    final = ds["u_tip"].isel(t=-1)
    for row in rows:
        sel = dict(omega=float(row["omega"]), index=float(row["index"]))
        assert float(row["max_v_tip"]) == float(m.sel(sel)) and float(row["t_max_v_tip"]) == float(tm.sel(sel))
        assert float(row["final_u_tip"]) == float(final.sel(sel)) and row["status"] == "ok" and row["error"] == ""


def test_plot_command(reference, tmp_path):
    ds, out, _ = reference
    fig = tmp_path / "fig.png"
    res = invoke("plot", out, "--metric", "max_v_tip", "--x", "index", "--hue", "omega", "-o", fig)
    assert res.exit_code == 0, res.stderr
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    res = invoke("plot", out, "--metric", "final_u_tip", "--x", "omega", "--sel", "index=2.0", "-o", tmp_path / "u.png")
    assert res.exit_code == 0, res.stderr
    for args, key in ((["--metric", "max_v_tip", "--x", "speed"], "--x"),
                      (["--metric", "peak", "--x", "index"], "--metric"),
                      (["--metric", "max_v_tip", "--x", "index"], "--sel"),          # omega left open
                      (["--metric", "max_v_tip", "--x", "index", "--sel", "omega=5"], "--sel")):
        res = invoke("plot", out, *args, "-o", tmp_path / "bad.png")
        assert res.exit_code == 2 and res.stderr.count("\n") == 1 and key in res.stderr, res.stderr
    res = invoke("plot", tmp_path / "nothing.nc", "--x", "index", "-o", tmp_path / "n.png")
    assert res.exit_code == 2 and "not found" in res.stderr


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


def test_store_entries_are_atomic_and_damage_means_missing(tmp_path):
    store = CaseStore(tmp_path / "s")
    key = "ab" * 32
    store.put(Record(key, "simulate", "ok", {"t": np.arange(3.0)}, {"wall_time": 1.0}))
    rec = store.get(key)
    assert rec.ok and rec.info["wall_time"] == 1.0 and rec.arrays["t"].tolist() == [0.0, 1.0, 2.0]
    (tmp_path / "s" / f".{key[:16]}.x.tmp").write_bytes(b"half")      # a killed writer's leftover
    assert store.keys() == {key}
    path = store.path(key)
    path.write_bytes(path.read_bytes()[:40])                          # damaged (e.g. a copy cut short)
    assert store.get(key) is None
    assert not list((tmp_path / "s").glob("*.npz.*"))
    with pytest.raises(ValueError):
        store.path("not-a-hash")


def test_time_axis_padded_when_an_axis_changes_the_duration(tmp_path):
    data = example_data()
    data["axes"] = {"simulation.duration": [0.5, 1.0]}
    data["base"]["model"]["modes"] = 2
    study = study_from_dict(data)
    plan = study.plan()
    store = CaseStore(tmp_path / "s")
    execute(plan, store, workers=1)
    ds = assemble(plan, store)
    assert ds.sizes["t"] == 21 and ds["t"].values[-1] == 1.0
    short = ds["v_tip"].sel(duration=0.5).values
    assert np.isfinite(short[:11]).all() and np.isnan(short[11:]).all()
    assert float(metric(ds, "final_v_tip").sel(duration=0.5)) == short[10]


def test_frequency_analysis_path(tmp_path):
    vibration = pytest.importorskip("samtb.analysis.vibration")
    from samtb.io.case import case_from_dict

    data = example_data()
    data["axes"] = {"material.index": [0.5, 2.0]}
    data["sweep"]["analysis"] = ["simulate", "frequencies"]
    data["sweep"]["frequencies"] = {"count": 3, "speeds": [0.0, 4.0]}
    path = write_study(tmp_path / "freq.toml", data)
    out = tmp_path / "freq.nc"
    res = invoke("sweep", path, "-o", out, "--workers", "1")
    assert res.exit_code == 0, res.stderr
    ds = open_study(out)
    assert ds["frequency"].dims == ("index", "speed", "mode") and ds["speed"].values.tolist() == [0.0, 4.0]
    case = copy.deepcopy(data["base"])
    case["material"]["index"] = 2.0
    table = vibration.case_frequencies(case_from_dict(case), model="bending", count=3, speeds=[0.0, 4.0])
    np.testing.assert_allclose(ds["frequency"].sel(index=2.0).values, table.frequencies, rtol=1e-12)
    with out.with_suffix(".csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert float(rows[1]["frequency_1_at_0"]) == pytest.approx(table.frequencies[0, 0], rel=1e-12)
    res = invoke("plot", out, "--metric", "frequency_1", "--x", "index", "--speed", "4", "-o", tmp_path / "f.png")
    assert res.exit_code == 0, res.stderr


def test_dry_run_counts_without_running(reference, tmp_path):
    _, out, _ = reference
    res = invoke("sweep", EXAMPLE, "-o", out, "--dry-run")
    assert res.exit_code == 0 and "9 stored" in res.output and "0 to run" in res.output
    res = invoke("sweep", EXAMPLE, "-o", tmp_path / "new.nc", "--dry-run")
    assert "0 stored" in res.output and "9 to run" in res.output and not default_store(tmp_path / "new.nc").exists()
