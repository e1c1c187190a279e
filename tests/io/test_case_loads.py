"""The [loads] table of a case file (docs/case-files.md): the keys become a samtb.model.loads.Loads, the
time tables are read relative to the case file, and every bad value is one CaseError naming the key and
value (or the file, row and column)."""

from __future__ import annotations

import pytest

from samtb.api import model_of
from samtb.io.case import CaseError, case_from_dict, load_case
from samtb.model.loads import Loads

MINIMAL = {
    "beam": {"length": 2.0, "area": 1e-4, "second_moment": 1e-9},
    "material": {"density": 2700.0, "youngs_modulus": 70e9},
}


def case(loads, base_dir=None):
    data = {k: dict(v) for k, v in MINIMAL.items()}
    if loads is not None:
        data["loads"] = loads
    return case_from_dict(data, base_dir=base_dir)


def test_no_loads_table_is_unloaded():
    c = case(None)
    assert c.loads is None and not model_of(c).loads.active


def test_keys_become_loads_and_reach_the_model():
    c = case({"gravity": [0, -9.81], "tip_force": [1.0, -2.0], "tip_force_frame": "follower", "tip_moment": 3,
              "distributed_force": [0.5, 0.25]})
    assert c.loads == Loads(gravity=(0.0, -9.81), tip_force=(1.0, -2.0), tip_force_frame="follower", tip_moment=3.0,
                            distributed_force=(0.5, 0.25))
    assert model_of(c).loads == c.loads


def test_tables_are_read_relative_to_the_case_file(tmp_path):
    (tmp_path / "ramp.csv").write_text("# a ramp\nfactor,t\n0,0\n1,2.5\n")
    (tmp_path / "case.toml").write_text(
        '[beam]\nlength = 2.0\narea = 1e-4\nsecond_moment = 1e-9\n[material]\ndensity = 2700.0\n'
        'youngs_modulus = 70e9\n[loads]\ntip_force = [0, -5]\ntip_force_table = "ramp.csv"\n')
    c = load_case(tmp_path / "case.toml")
    assert c.loads.tip_force_table == ((0.0, 2.5), (0.0, 1.0))      # columns in either order


@pytest.mark.parametrize("loads,key", [
    ({"gravity": [0, "x"]}, "loads.gravity"),
    ({"gravity": [0, -9.81, 1]}, "loads.gravity"),
    ({"tip_force": [1.0]}, "loads.tip_force"),
    ({"tip_force": [1.0, 2.0], "tip_force_frame": "body"}, "loads.tip_force_frame"),
    ({"tip_force_frame": "follower"}, "loads.tip_force_frame"),
    ({"tip_moment": "big"}, "loads.tip_moment"),
    ({"distributed_force": [1.0, float("nan")]}, "loads.distributed_force"),
    ({"torque": 1.0}, "loads.torque"),
    ({"gravity_table": "g.csv"}, "loads.gravity_table"),
])
def test_bad_values_name_the_key(loads, key, tmp_path):
    (tmp_path / "g.csv").write_text("t,factor\n0,1\n")
    with pytest.raises(CaseError) as err:
        case(loads, base_dir=tmp_path)
    assert str(err.value).startswith(key), str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("text,where", [
    ("t,factor\n0,1\n0,2\n", "row 3, column t: must increase strictly"),
    ("t,factor\n0,1\n1,inf\n", "row 3, column factor: must be a finite number"),
    ("t,factor\n0,1\n1,abc\n", "row 3, column factor: not a number"),
    ("t\n0\n", "required column 'factor' is missing"),
    ("t,factor,x\n0,1,2\n", "row 1, column 3: unknown column 'x'"),
    ("t,factor\n0,1,3\n", "row 2: 3 cells for 2 columns"),
    ("t,factor\n", "needs at least 1 row"),
    ("", "empty file"),
])
def test_bad_tables_name_file_row_and_column(text, where, tmp_path):
    (tmp_path / "f.csv").write_text(text)
    with pytest.raises(CaseError) as err:
        case({"tip_moment": 2.0, "tip_moment_table": "f.csv"}, base_dir=tmp_path)
    msg = str(err.value)
    assert msg.startswith("loads.tip_moment_table") and "f.csv" in msg and where in msg, msg


def test_missing_table_file(tmp_path):
    with pytest.raises(CaseError) as err:
        case({"gravity": [0, -9.81], "gravity_table": "none.csv"}, base_dir=tmp_path)
    assert "loads.gravity_table" in str(err.value) and "not found" in str(err.value)


TOML = """
[beam]
length = 1.0
area = 2e-3
second_moment = 6.667e-8
[material]
density = 2700.0
youngs_modulus = 70e9
[model]
modes = 3
[loads]
gravity = [0, -9.81]
tip_force = [0, -5]
tip_force_table = "ramp.csv"
[motion]
kind = "constant"
omega = 0.0
[simulation]
duration = 0.2
output_step = 0.05
"""


def test_cli_reports_the_loads_and_writes_their_columns(tmp_path):
    """simulate prints the loads, writes potential_energy and external_work after the other columns (the
    standard columns unchanged), and T + U + V - W stays constant on the file's numbers (rtol 1e-6 run:
    1e-5 of the largest term); frequencies --model coupled takes the loads."""
    import numpy as np
    from click.testing import CliRunner

    from samtb.cli import main
    from samtb.solve.results import CSV_COLUMNS

    (tmp_path / "ramp.csv").write_text("t,factor\n0,0\n0.1,1\n")
    (tmp_path / "l.toml").write_text(TOML)
    runner = CliRunner()
    res = runner.invoke(main, ["simulate", str(tmp_path / "l.toml"), "-o", str(tmp_path / "l.csv"), "--no-plot"])
    assert res.exit_code == 0, res.output
    assert "loads           gravity = [0.0, -9.81] m/s^2; tip_force = [0.0, -5.0] N (inertial) x table" in res.output
    header = (tmp_path / "l.csv").read_text().splitlines()[0].split(",")
    assert header == list(CSV_COLUMNS) + ["potential_energy", "external_work"]
    table = np.loadtxt(tmp_path / "l.csv", delimiter=",", skiprows=1)
    col = {name: table[:, k] for k, name in enumerate(header)}
    e = col["kinetic_energy"] + col["strain_energy"] + col["potential_energy"] - col["external_work"]
    assert np.ptp(e) <= 1e-5 * np.abs(col["potential_energy"]).max()
    assert col["external_work"][-1] != 0.0
    res = runner.invoke(main, ["frequencies", str(tmp_path / "l.toml"), "--model", "coupled", "-o",
                               str(tmp_path / "f.csv")])
    assert res.exit_code == 0, res.output
    bad = TOML.replace('tip_force_table = "ramp.csv"', 'tip_force_table = "none.csv"')
    (tmp_path / "b.toml").write_text(bad)
    res = runner.invoke(main, ["simulate", str(tmp_path / "b.toml"), "-o", str(tmp_path / "b.csv"), "--no-plot"])
    assert res.exit_code == 2 and "loads.tip_force_table" in res.output and len(res.output.strip().splitlines()) == 1
