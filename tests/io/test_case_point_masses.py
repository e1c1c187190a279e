"""The [[point_mass]] tables of a case file (docs/case-files.md): parsed into PointMass objects, one-line errors
naming point_mass[i].key and the value, and the simulate / frequencies / campbell commands taking them."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from click.testing import CliRunner

from samtb import PointMass, case_from_dict, model_of
from samtb.cli import main
from samtb.io.case import CaseError

BASE = """
[beam]
length = 2.0
area = 1e-3
second_moment = 8e-8

[material]
density = 2700.0
youngs_modulus = 70e9

[model]
theory = "euler-bernoulli"
modes = 8

[vibration]
speeds = [0.0]
"""

TIP = """
[[point_mass]]
position = 2.0
mass = 5.4
"""


def data(*masses):
    return {"beam": {"length": 2.0, "area": 1e-3, "second_moment": 8e-8},
            "material": {"density": 2700.0, "youngs_modulus": 70e9}, "point_mass": list(masses)}


def test_tables_become_point_masses_in_order():
    c = case_from_dict(data({"position": 1.0, "mass": 2.0, "moment_of_inertia": 0.1, "offset": 0.05},
                            {"position": 2.0, "mass": 1.0}))
    assert c.point_masses == (PointMass(1.0, 2.0, 0.1, 0.05), PointMass(2.0, 1.0))
    assert model_of(c).point_masses == c.point_masses
    assert case_from_dict(data()).point_masses == () and "point_mass" not in case_from_dict(
        {k: v for k, v in data().items() if k != "point_mass"}).data


@pytest.mark.parametrize("table,key,value", [
    ({"position": 1.0, "mass": -1.0}, "point_mass[1].mass", "-1.0"),
    ({"position": 2.5, "mass": 1.0}, "point_mass[1].position", "2.5"),
    ({"position": 0.0, "mass": 1.0}, "point_mass[1].position", "0.0"),
    ({"position": -0.5, "mass": 1.0}, "point_mass[1].position", "-0.5"),
    ({"position": 1.0, "mass": float("nan")}, "point_mass[1].mass", "nan"),
    ({"position": 1.0, "mass": 1.0, "offset": float("inf")}, "point_mass[1].offset", "inf"),
    ({"position": 1.0, "mass": 1.0, "moment_of_inertia": -0.1}, "point_mass[1].moment_of_inertia", "-0.1"),
    ({"position": 1.0}, "point_mass[1].mass", None),
    ({"position": 1.0, "mass": 1.0, "masss": 2.0}, "point_mass[1].masss", "2.0"),
])
def test_bad_values_name_key_and_value(table, key, value):
    """The second table is the bad one: its index (from 0, file order) and key are named, with the value."""
    with pytest.raises(CaseError) as exc:
        case_from_dict(data({"position": 1.0, "mass": 1.0}, table))
    msg = str(exc.value)
    assert msg.startswith(key) and "\n" not in msg
    if value is not None:
        assert value in msg


def test_point_mass_must_be_an_array_of_tables_on_a_dimensional_case():
    with pytest.raises(CaseError, match="^point_mass"):
        case_from_dict({**data(), "point_mass": {"position": 1.0, "mass": 1.0}})
    with pytest.raises(CaseError, match="^point_mass"):
        case_from_dict({"dimensionless": {}, "point_mass": [{"position": 1.0, "mass": 1.0}]})


def test_frequencies_command_takes_the_tip_mass(tmp_path):
    """samtb frequencies with a tip mass mu = 1: the first frequency is b^2 sqrt(EI/(rho A l^4)), b = 1.2479174
    (root of the tip-mass frequency equation, tests/analysis/test_point_mass_frequencies.py), to 1e-5 (the CSV's digits
    and 8 modes)."""
    case = tmp_path / "tip.toml"
    case.write_text(BASE + TIP)
    expected = 1.24791741 ** 2 * np.sqrt(70e9 * 8e-8 / (2700.0 * 1e-3 * 2.0**4))
    for model in ("bending", "coupled", "flapwise"):
        out = tmp_path / f"{model}.csv"
        r = CliRunner().invoke(main, ["frequencies", str(case), "--model", model, "--count", "1", "-o", str(out), "-q"])
        assert r.exit_code == 0, r.output
        rows = list(csv.DictReader(out.open()))
        assert float(rows[0]["frequency"]) == pytest.approx(expected, rel=1e-5), model


def test_simulate_and_bad_case_exit_codes(tmp_path):
    case = tmp_path / "spin.toml"
    case.write_text(BASE + TIP + '\n[motion]\nkind = "spin-up"\nomega = 2.0\nramp_time = 1.0\n'
                    "\n[simulation]\nduration = 1.5\noutput_step = 0.01\n")
    out = tmp_path / "spin.csv"
    r = CliRunner().invoke(main, ["simulate", str(case), "-o", str(out), "--no-plot", "-q"])
    assert r.exit_code == 0, r.output
    bad = tmp_path / "bad.toml"
    bad.write_text(BASE + TIP.replace("mass = 5.4", "mass = -5.4"))
    r = CliRunner().invoke(main, ["frequencies", str(bad), "-q"])
    assert r.exit_code == 2
    lines = [ln for ln in (r.stderr if hasattr(r, "stderr") else r.output).splitlines() if ln.strip()]
    assert len(lines) == 1 and "point_mass[0].mass = -5.4" in lines[0]


def test_campbell_command_takes_the_tip_mass(tmp_path):
    """samtb campbell of the tip-mass case: its first branch at speed 0 is the tip-mass frequency (as above)."""
    case = tmp_path / "tip.toml"
    case.write_text(BASE + TIP)
    png, table = tmp_path / "c.png", tmp_path / "c.csv"
    r = CliRunner().invoke(main, ["campbell", str(case), "--model", "flapwise", "--count", "2", "--speeds", "0:20:3",
                                  "-o", str(png), "--csv", str(table), "-q"])
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader(table.open()))
    expected = 1.24791741 ** 2 * np.sqrt(70e9 * 8e-8 / (2700.0 * 1e-3 * 2.0**4))
    first = [row for row in rows if float(row[next(k for k in row if k.startswith("speed"))]) == 0.0]
    values = [float(v) for row in first for k, v in row.items() if k.startswith("frequency") or k.startswith("branch")]
    assert any(abs(v / expected - 1) < 1e-5 for v in values), rows[:3]


def test_keys_are_documented():
    """docs/case-files.md's [[point_mass]] section lists every key of the schema (its table rows name them bare)."""
    from pathlib import Path

    from samtb.io.case import PointMassIn

    doc = (Path(__file__).resolve().parents[2] / "docs" / "case-files.md").read_text()
    section = doc[doc.index("## `[[point_mass]]`"):]
    section = section[: section.index("\n## ")]
    for name in PointMassIn.model_fields:
        assert f"| `{name}` |" in section, name
