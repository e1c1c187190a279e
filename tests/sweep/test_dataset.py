"""The study Dataset (samtb.sweep.dataset): layout, attributes, metrics, the summary CSV, padded time axes,
the frequency analysis."""

from __future__ import annotations

import copy
import csv
import json

import numpy as np
import pytest
from sweep_support import example_data, invoke, write_study

from samtb import __version__
from samtb.common.errors import CaseError
from samtb.common.files import csv_cell
from samtb.sweep import CaseStore, assemble, execute, metric, open_study, study_from_dict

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
        # exactly the Dataset's numbers in samtb's one CSV format (samtb.common.files.csv_cell)
        assert row["max_v_tip"] == csv_cell(float(m.sel(sel))) and row["t_max_v_tip"] == csv_cell(float(tm.sel(sel)))
        assert row["final_u_tip"] == csv_cell(float(final.sel(sel))) and row["status"] == "ok" and row["error"] == ""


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
    assert rows[1]["frequency_1_at_0"] == csv_cell(float(ds["frequency"].sel(index=2.0, speed=0.0, mode=1)))
    res = invoke("plot", out, "--metric", "frequency_1", "--x", "index", "--speed", "4", "-o", tmp_path / "f.png")
    assert res.exit_code == 0, res.stderr


def test_bad_metric_and_dataset_name_the_argument(reference, tmp_path):
    ds, _, _ = reference
    for name in ("peak", "max_nothing", "frequency_1"):       # unknown, not a history, no frequency analysis
        with pytest.raises(CaseError) as err:
            metric(ds, name)
        assert err.value.key == "metric" and err.value.value == name
    with pytest.raises(CaseError) as err:
        open_study(tmp_path / "nothing.nc")
    assert err.value.key == "path" and "file not found" in str(err.value)
    (tmp_path / "junk.nc").write_bytes(b"not netcdf")
    with pytest.raises(CaseError) as err:
        open_study(tmp_path / "junk.nc")
    assert err.value.key == "path" and "not a readable NetCDF file" in str(err.value)
