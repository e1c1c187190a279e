"""The [damping] table of a case file (docs/case-files.md): the retardation time given or derived from a
damping ratio, its one-line errors, and the CLI's report of the eta used."""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from samtb.analysis.bending import bending_problem
from samtb.cli import main
from samtb.io.case import CaseError, case_from_dict

MINIMAL = {
    "beam": {"length": 2.0, "area": 1e-4, "second_moment": 1e-9},
    "material": {"density": 2700.0, "youngs_modulus": 70e9},
}


def case(damping, **tables):
    data = {k: dict(v) for k, v in MINIMAL.items()}
    data.update(tables)
    if damping is not None:
        data["damping"] = damping
    return case_from_dict(data)


def test_no_damping_table_is_undamped():
    c = case(None)
    assert c.damping is None and c.options.retardation_time == 0.0


def test_retardation_time_is_taken_as_given():
    c = case({"retardation_time": 0.004})
    assert c.options.retardation_time == 0.004 and c.damping.ratio is None
    assert c.damping.metadata() == {"retardation_time": 0.004}


@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli", "hybrid"])
def test_ratio_gives_eta_from_the_bending_frequency_at_rest(theory):
    """eta = 2 zeta / omega_k, omega_k of the non-rotating bending problem of the case's discretisation
    (hybrid and linear bend as Euler–Bernoulli beams). For the slender uniform beam omega_2 is close to the
    Euler–Bernoulli closed form 22.0345 sqrt(EI / (rho A l^4)) (docs/model.md §7), within 1e-3 (shear)."""
    c = case({"ratio": 0.05, "mode": 2}, model={"theory": theory, "modes": 6})
    ref = 22.0345 * math.sqrt(70e9 * 1e-9 / (2700.0 * 1e-4 * 2.0**4))
    assert c.damping.omega == pytest.approx(ref, rel=1e-3)
    assert c.options.retardation_time == pytest.approx(2 * 0.05 / c.damping.omega, rel=1e-14)
    bend = "euler-bernoulli" if theory == "hybrid" else theory
    exact = bending_problem(c.beam, c.hub, theory=bend, modes=6).solve(0.0, 2).frequencies[1]
    assert c.damping.omega == pytest.approx(exact, rel=1e-12)
    assert c.damping.metadata() == {"retardation_time": c.options.retardation_time, "damping_ratio": 0.05,
                                    "damping_mode": 2}


@pytest.mark.parametrize("damping,key", [
    ({"retardation_time": -1e-3}, "damping.retardation_time"),
    ({"retardation_time": float("inf")}, "damping.retardation_time"),
    ({"ratio": -0.1}, "damping.ratio"),
    ({"ratio": 1.0}, "damping.ratio"),
    ({"ratio": float("nan")}, "damping.ratio"),
    ({"ratio": 0.1, "retardation_time": 0.01}, "damping.ratio"),
    ({"ratio": 0.1, "mode": 0}, "damping.mode"),
    ({"ratio": 0.1, "mode": 1.5}, "damping.mode"),
    ({"ratio": 0.1, "mode": 50}, "damping.mode"),
    ({"retardation_time": 0.01, "mode": 2}, "damping.mode"),
    ({"zeta": 0.1}, "damping.zeta"),
    ("0.1", "damping"),
])
def test_bad_damping_names_the_key(damping, key):
    with pytest.raises(CaseError) as info:
        case(damping)
    assert info.value.key == key
    assert "\n" not in str(info.value)


def test_damping_needs_a_dimensional_case():
    data = {"dimensionless": {"speeds": [0.0]}, "damping": {"ratio": 0.1}}
    with pytest.raises(CaseError) as info:
        case_from_dict(data)
    assert info.value.key == "damping"


TOML = """
[beam]
length = 2.0
area = 1e-4
second_moment = 1e-9
[material]
density = 2700.0
youngs_modulus = 70e9
[model]
modes = 4
[motion]
kind = "spin-up"
omega = 2.0
ramp_time = 1.0
[simulation]
duration = 1.5
output_step = 0.05
[vibration]
speeds = [0.0, 5.0]
[damping]
ratio = 0.03
"""


def test_cli_reports_eta_and_writes_the_damped_columns(tmp_path):
    """simulate prints the eta used and writes dissipated_energy as the last CSV column (> 0, rising);
    frequencies --model coupled adds damping_ratio and natural_frequency, and mode 1 at rest has zeta."""
    (tmp_path / "d.toml").write_text(TOML)
    runner = CliRunner()
    res = runner.invoke(main, ["simulate", str(tmp_path / "d.toml"), "-o", str(tmp_path / "d.csv"), "--no-plot"])
    assert res.exit_code == 0, res.output
    assert "damping         eta = " in res.output and "zeta = 0.03 in mode 1" in res.output
    header = (tmp_path / "d.csv").read_text().splitlines()[0].split(",")
    assert header[-1] == "dissipated_energy"
    table = np.loadtxt(tmp_path / "d.csv", delimiter=",", skiprows=1)
    assert table[-1, -1] > 0 and np.all(np.diff(table[:, -1]) >= 0)
    res = runner.invoke(main, ["frequencies", str(tmp_path / "d.toml"), "--model", "coupled", "-o",
                               str(tmp_path / "f.csv")])
    assert res.exit_code == 0, res.output
    lines = (tmp_path / "f.csv").read_text().splitlines()
    assert lines[0] == "speed,mode,frequency,frequency_hz,bending_participation,damping_ratio,natural_frequency"
    first = [float(v) for v in lines[1].split(",")]
    assert first[5] == pytest.approx(0.03, rel=1e-9)
    assert first[2] == pytest.approx(first[6] * math.sqrt(1 - 0.03**2), rel=1e-9)


def test_undamped_frequency_columns_are_unchanged(tmp_path):
    (tmp_path / "u.toml").write_text(TOML.split("[damping]")[0])
    res = CliRunner().invoke(main, ["frequencies", str(tmp_path / "u.toml"), "--model", "coupled", "-o",
                                    str(tmp_path / "f.csv")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "f.csv").read_text().splitlines()[0] == "speed,mode,frequency,frequency_hz,bending_participation"


def test_campbell_of_a_damped_case_is_the_undamped_diagram():
    """The Campbell diagram leaves the damping out (docs/model.md §3.7): the branches equal the undamped
    case's exactly, and a damped case with overdamped stretch modes still has all its branches."""
    from samtb.analysis.campbell import campbell

    damped = case({"ratio": 0.3}, model={"modes": 4}, vibration={"speeds": [0.0, 5.0]})
    plain = case(None, model={"modes": 4}, vibration={"speeds": [0.0, 5.0]})
    a = campbell(damped, count=4, speeds=[0.0, 2.0, 5.0], refine=False)
    b = campbell(plain, count=4, speeds=[0.0, 2.0, 5.0], refine=False)
    assert np.array_equal(a.frequencies, b.frequencies)


def test_asking_for_more_modes_than_oscillate_names_count():
    from samtb.analysis.frequencies import case_frequencies

    with pytest.raises(CaseError) as info:
        case_frequencies(case({"ratio": 0.3}, model={"modes": 4}), model="coupled", count=9)
    assert info.value.key == "count" and "damped beyond critical" in str(info.value)
