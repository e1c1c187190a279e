"""[motion] kind = "slew" in case files: the keys of the issue, their defaults, one-line errors naming the key."""

import math
import tomllib
from pathlib import Path

import pytest

from samtb.common.errors import CaseError
from samtb.io.case import case_from_dict
from samtb.model.motion import Slew

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "slew.toml"


def with_motion(motion):
    data = tomllib.loads(EXAMPLE.read_text())
    data["motion"] = motion
    return data


def test_example_is_a_90_degree_cycloidal_slew():
    motion = case_from_dict(tomllib.loads(EXAMPLE.read_text())).motion
    assert motion == Slew(math.pi / 2, 2.0, 0.0, "cycloidal")


def test_keys_and_defaults():
    m = case_from_dict(with_motion({"kind": "slew", "angle": -0.3, "slew_time": 1.5})).motion
    assert m == Slew(-0.3, 1.5) and m.start_time == 0.0 and m.profile == "cycloidal"
    m = case_from_dict(with_motion({"kind": "slew", "angle": 1.0, "slew_time": 2.0, "start_time": 0.5,
                                    "profile": "trapezoidal", "accel_fraction": 0.25})).motion
    assert m == Slew(1.0, 2.0, 0.5, "trapezoidal", 0.25)
    assert case_from_dict(with_motion({"kind": "slew", "angle": 1.0, "slew_time": 2.0,
                                       "profile": "bang-bang"})).motion.profile == "bang-bang"


@pytest.mark.parametrize("extra,message", [
    ({"slew_time": 0.0}, r"^motion.slew_time = 0.0: must be > 0"),
    ({"slew_time": -2.0}, r"^motion.slew_time = -2.0: must be > 0"),
    ({"angle": math.nan}, r"^motion.angle = nan: must be a finite number$"),
    ({"angle": math.inf}, r"^motion.angle = inf: must be a finite number$"),
    ({"profile": "s-curve"}, r"^motion.profile = 's-curve': must be one of"),
    ({"start_time": -1.0}, r"^motion.start_time = -1.0: must be >= 0"),
    ({"accel_fraction": 0.2}, r"^motion.accel_fraction = 0.2: applies only to profile = \"trapezoidal\""),
    ({"profile": "trapezoidal", "accel_fraction": 0.6}, r"^motion.accel_fraction = 0.6: must be <= 0.5$"),
    ({"start": "still"}, r"^motion.start = 'still': must be one of"),
])
def test_bad_values_name_the_key(extra, message):
    with pytest.raises(CaseError, match=message) as info:
        case_from_dict(with_motion({"kind": "slew", "angle": 1.0, "slew_time": 2.0} | extra))
    assert "\n" not in str(info.value)


def test_missing_keys():
    with pytest.raises(CaseError, match=r"^motion.slew_time"):
        case_from_dict(with_motion({"kind": "slew", "angle": 1.0}))
    with pytest.raises(CaseError, match=r"^motion.angle"):
        case_from_dict(with_motion({"kind": "slew", "slew_time": 1.0}))
