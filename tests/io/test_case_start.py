"""[motion] start in case files (issue 10 part 7): accepted by every motion kind, recorded on the
Case, passed to the simulation; bad values are one-line errors naming motion.start."""

import pytest

from samtb.common.errors import CaseError
from samtb.io.case import case_from_dict, case_table_keys, is_case_key
from samtb.model.motion import ConstantSpeed

MOTIONS = {
    "spin-up": {"kind": "spin-up", "omega": 4.0, "ramp_time": 15.0},
    "constant": {"kind": "constant", "omega": 2.0},
    "table": {"kind": "table", "time": [0.0, 1.0, 2.0, 3.0], "angle": [0.0, 0.1, 0.3, 0.6]},
    "free": {"kind": "free", "torque": 0.0, "initial_speed": 0.5},
}


def case(motion):
    return {"hub": {"radius": 0.5, "moment_of_inertia": 5.0},
            "beam": {"length": 8.0, "area": 7.297e-5, "second_moment": 8.219e-9},
            "material": {"density": 2767.0, "youngs_modulus": 6.895e10},
            "motion": motion, "simulation": {"duration": 0.2, "output_step": 0.1}}


@pytest.mark.parametrize("kind", list(MOTIONS))
@pytest.mark.parametrize("start", ["steady", "rest"])
def test_every_kind_takes_start(kind, start):
    c = case_from_dict(case(MOTIONS[kind] | {"start": start}))
    assert c.start == start
    assert case_from_dict(case(MOTIONS[kind])).start is None      # the default: simulate_model decides
    assert is_case_key("motion.start", {kind}) and "start" in case_table_keys("motion.start", {kind})


def test_constant_keeps_its_flag():
    assert case_from_dict(case(MOTIONS["constant"] | {"start": "rest"})).motion == ConstantSpeed(2.0, 0.0, False)
    assert case_from_dict(case(MOTIONS["constant"])).motion == ConstantSpeed(2.0, 0.0, True)


@pytest.mark.parametrize("kind", list(MOTIONS))
@pytest.mark.parametrize("value,reason", [("steadyy", "must be one of"), ("Rest", "must be one of"),
                                          (1, "must be one of"), (True, "must be one of")])
def test_bad_start_names_the_key(kind, value, reason):
    with pytest.raises(CaseError, match=rf"^motion.start = {value!r}: {reason}") as info:
        case_from_dict(case(MOTIONS[kind] | {"start": value}))
    assert "\n" not in str(info.value)


def test_slew_and_pd_take_start_too():
    """Every motion kind takes ``start`` (issue 10 part 7): a slew or a PD hub under gravity starts in its droop."""
    for motion in ({"kind": "slew", "angle": 1.0, "slew_time": 2.0}, {"kind": "pd", "target": 1.0, "kp": 1.0, "kd": 1.0}):
        assert is_case_key("motion.start", {motion["kind"]})
        assert case_from_dict(case(motion | {"start": "steady"})).start == "steady"


@pytest.mark.parametrize("start,expected", [(None, "steady"), ("rest", "rest")])
def test_the_case_start_reaches_the_result(start, expected):
    """A free hub released at 0.5 rad/s: default "steady", or the case's start, in the result's metadata."""
    from samtb.api import simulate

    motion = MOTIONS["free"] | ({} if start is None else {"start": start})
    data = case(motion)
    data["model"] = {"modes": 2}
    data["simulation"] = {"duration": 0.01, "output_step": 0.005}
    result = simulate(case_from_dict(data))
    assert result.metadata["start"] == expected and result.metadata["start_speed"] == 0.5


def test_simulate_prints_the_start(tmp_path):
    """`samtb simulate` names the start of a run at speed (and says it was the default)."""
    from click.testing import CliRunner

    from samtb.cli import main

    text = """[hub]\nradius = 0.5\nmoment_of_inertia = 5.0\n[beam]\nlength = 8.0\narea = 7.297e-5\nsecond_moment = 8.219e-9
[material]\ndensity = 2767.0\nyoungs_modulus = 6.895e10\n[model]\nmodes = 2
[motion]\nkind = "free"\ninitial_speed = 0.5\n[simulation]\nduration = 0.1\noutput_step = 0.05\n"""
    path = tmp_path / "free.toml"
    path.write_text(text)
    out = CliRunner().invoke(main, ["simulate", str(path), "-o", str(tmp_path / "f.csv"), "--no-plot"])
    assert out.exit_code == 0, out.output
    assert "start           steady: the equilibrium at theta_dot(0) = 0.5 rad/s, q_dot = 0 (default)" in out.output
