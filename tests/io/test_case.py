"""Case files: validation into the library's objects, and CaseError's key/value contract (Python side).

The CLI side of the same contract (exit 2, one line) is in test_cli.py.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

import samtb
from samtb.io import case as config
from samtb.io.case import MISSING, CaseError, case_from_dict, load_case, read_toml
from samtb.model.materials import Homogeneous, Polynomial, PowerLaw
from samtb.model.motion import ConstantSpeed, FreeHub, SpinUp, TabulatedMotion
from samtb.model.sections import TaperedSection

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"

MINIMAL = {
    "beam": {"length": 2.0, "area": 1e-4, "second_moment": 1e-9},
    "material": {"density": 2700.0, "youngs_modulus": 70e9},
}


def minimal(**tables) -> dict:
    data = {k: dict(v) for k, v in MINIMAL.items()}
    for name, table in tables.items():
        data[name] = table
    return data


def error_of(data) -> CaseError:
    with pytest.raises(CaseError) as info:
        case_from_dict(data)
    return info.value


# ---------------------------------------------------------------- valid cases


def test_kane_example_objects():
    case = load_case(EXAMPLES / "kane.toml")
    assert case.name == "kane"
    assert case.hub == samtb.Hub(0.0, 0.0)
    assert case.beam.length == 8.0
    assert case.beam.section == TaperedSection(7.297e-5, 8.219e-9, 1.0, 1.0)
    assert case.beam.material == Homogeneous(2767.0, 6.895e10, 0.3)
    assert case.beam.shear_factor == pytest.approx(5 / 6)
    assert case.options.theory == "timoshenko" and case.options.modes == 5 and case.options.basis == "default"
    assert case.motion == SpinUp(4.0, 15.0)
    assert case.simulation.duration == 30.0 and case.simulation.output_step == 0.01
    assert case.simulation.method == "Radau" and case.simulation.max_step == math.inf


def test_fgm_example_objects():
    case = load_case(EXAMPLES / "fgm_wedge.toml")
    mat = case.beam.material
    assert isinstance(mat, PowerLaw) and mat.index == 1.0
    assert mat.root.density == 2027.0 and mat.tip.youngs_modulus == 200e9
    assert case.beam.section == TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2)
    rho, e, g = mat.at([0.0, 0.5, 1.0])
    assert list(rho) == pytest.approx([2027.0, 0.5 * (2027.0 + 5700.0), 5700.0])
    assert list(e) == pytest.approx([70e9, 135e9, 200e9])
    assert list(g) == pytest.approx([70e9 / 2.6, 135e9 / 2.6, 200e9 / 2.6])


def test_defaults():
    case = case_from_dict(minimal())
    assert case.hub == samtb.Hub(0.0, 0.0)
    assert case.beam.shear_factor == pytest.approx(5 / 6)
    assert case.beam.section.depth_ratio == 1.0 and case.beam.section.width_ratio == 1.0
    assert case.beam.material.poisson_ratio == 0.3
    assert case.beam.material.shear == pytest.approx(70e9 / 2.6)
    o = case.options
    assert (o.theory, o.modes, o.basis, o.rotary_inertia, o.elements, o.points, o.root_grading) == (
        "timoshenko", 5, "default", False, 4, None, 1.0)
    assert case.motion is None and case.simulation is None
    assert case.name == "case"


def test_simulation_settings():
    case = case_from_dict(minimal(simulation={"duration": 1.0, "output_step": 0.1}))
    assert case.simulation.tolerances.rtol == 1e-6
    assert case.simulation.method == "Radau" and case.simulation.max_step == math.inf
    case = case_from_dict(minimal(simulation={"duration": 2.0, "output_step": 0.5, "rtol": 1e-5, "atol_slope": 1e-9,
                                              "atol_strain": 1e-12, "method": "BDF", "max_step": 0.01}))
    s = case.simulation
    assert (s.duration, s.output_step, s.method, s.max_step) == (2.0, 0.5, "BDF", 0.01)
    assert (s.tolerances.rtol, s.tolerances.atol_slope, s.tolerances.atol_strain) == (1e-5, 1e-9, 1e-12)


def test_integers_are_numbers():
    """TOML integers are accepted where a real number is expected (density = 2700)."""
    data = minimal()
    data["beam"]["length"] = 2
    data["material"]["density"] = 2700
    case = case_from_dict(data)
    assert case.beam.length == 2 and case.beam.material.density == 2700


def test_explicit_shear_modulus_and_kind():
    case = case_from_dict(minimal(material={"kind": "homogeneous", "density": 7800.0, "youngs_modulus": 210e9,
                                            "shear_modulus": 80e9}))
    assert case.beam.material.shear == 80e9


def test_power_law_index_zero_is_tip_material():
    """P(xi) = (P_tip - P_root) xi^N + P_root: N = 0 gives the tip material everywhere (paper eq. 24)."""
    table = {"kind": "power-law", "index": 0.0, "root": {"density": 2027.0, "youngs_modulus": 70e9},
             "tip": {"density": 5700.0, "youngs_modulus": 200e9}}
    rho, e, _ = case_from_dict(minimal(material=table)).beam.material.at([0.0, 0.3, 1.0])
    assert list(rho) == [5700.0] * 3 and list(e) == [200e9] * 3


def test_polynomial_material():
    table = {"kind": "polynomial", "density": 2.0, "youngs_modulus": 3.0, "density_coefficients": [1.0, 1.0],
             "modulus_coefficients": [26.0, 16.0, 6.0, -4.0, 1.0], "poisson_ratio": 0.25}
    mat = case_from_dict(minimal(material=table)).beam.material
    assert isinstance(mat, Polynomial)
    rho, e, g = mat.at([1.0])
    assert rho[0] == pytest.approx(4.0) and e[0] == pytest.approx(3.0 * 45.0) and g[0] == pytest.approx(135.0 / 2.5)


@pytest.mark.parametrize("table, kind", [
    ({"kind": "spin-up", "omega": 2.0, "ramp_time": 5.0}, SpinUp),
    ({"kind": "constant", "omega": 3.0}, ConstantSpeed),
    ({"kind": "table", "time": [0.0, 1.0, 2.0, 3.0], "angle": [0.0, 0.1, 0.3, 0.6]}, TabulatedMotion),
    ({"kind": "free"}, FreeHub),
    ({"kind": "free", "torque": 2.0, "initial_speed": 1.0}, FreeHub),
    ({"kind": "free", "torque": {"kind": "pulse", "amplitude": 5.0, "duration": 1.0}}, FreeHub),
    ({"kind": "free", "torque": {"time": [0.0, 1.0, 2.0], "value": [0.0, 1.0, 0.0]}}, FreeHub),
], ids=["spin-up", "constant", "table", "free", "free-constant", "free-pulse", "free-table"])
def test_motions(table, kind):
    motion = case_from_dict(minimal(motion=table)).motion
    assert isinstance(motion, kind)


def test_free_torques():
    pulse = case_from_dict(minimal(motion={"kind": "free", "torque": {"kind": "pulse", "amplitude": 5.0,
                                                                       "duration": 2.0}})).motion
    assert pulse.torque(1.0) == pytest.approx(5.0) and pulse.torque(3.0) == 0.0
    const = case_from_dict(minimal(motion={"kind": "free", "torque": 2, "initial_speed": 1.5})).motion
    assert const.torque(7.0) == 2.0 and const.initial_speed == 1.5


def test_dimensionless_case_has_no_beam():
    case = case_from_dict({"dimensionless": {"mass": [1.0], "stiffness": [26.0, 16.0, 6.0, -4.0, 1.0]}})
    assert case.beam is None and case.dimensionless.stiffness == [26.0, 16.0, 6.0, -4.0, 1.0]
    with pytest.raises(CaseError) as info:
        samtb.simulate(case)
    assert info.value.key == "beam" and info.value.value is MISSING


# ---------------------------------------------------------------- errors: key and value


@pytest.mark.parametrize("edit, key, value", [
    (lambda d: d["beam"].update(lenght=d["beam"].pop("length")), "beam.lenght", 2.0),
    (lambda d: d["beam"].pop("area"), "beam.area", MISSING),
    (lambda d: d["beam"].update(length="8"), "beam.length", "8"),
    (lambda d: d["beam"].update(length=True), "beam.length", True),
    (lambda d: d["beam"].update(area=-1e-4), "beam.area", -1e-4),
    (lambda d: d["beam"].update(depth_ratio=0.0), "beam.depth_ratio", 0.0),
    (lambda d: d["material"].update(density=0.0), "material.density", 0.0),
    (lambda d: d["material"].update(youngs_modulus=math.inf), "material.youngs_modulus", math.inf),
    (lambda d: d.update(model={"modes": 0}), "model.modes", 0),
    (lambda d: d.update(model={"modes": 2.5}), "model.modes", 2.5),
    (lambda d: d.update(motion={"kind": "spinup"}), "motion.kind", "spinup"),
    (lambda d: d.update(motion={"omega": 1.0}), "motion.kind", MISSING),
    (lambda d: d.update(material={"kind": "power-law", "index": -1.0, "root": {"density": 1.0, "youngs_modulus": 1.0},
                                  "tip": {"density": 1.0, "youngs_modulus": 1.0}}), "material.index", -1.0),
    (lambda d: d.update(motion={"kind": "free", "torque": {"kind": "pulse", "amplitude": 1.0, "duration": 0.0}}),
     "motion.torque.duration", 0.0),
    (lambda d: d.update(motion={"kind": "free", "torque": {"time": [0.0, 1.0], "value": [1.0], "extra": 1}}),
     "motion.torque.extra", 1),
    (lambda d: d.update(simulation={"duration": 1.0, "output_step": 2.0}), "simulation.output_step", 2.0),
    (lambda d: d.update(simulatoin={"duration": 1.0}), "simulatoin", {"duration": 1.0}),
    (lambda d: d.pop("material"), "material", MISSING),
], ids=["typo", "missing", "string", "bool", "negative-area", "zero-taper", "zero-density", "inf-modulus", "modes-0",
        "modes-2.5", "motion-kind", "motion-kind-missing", "index-negative", "pulse-duration", "torque-table-typo",
        "output-step", "table-typo", "material-missing"])
def test_case_error_key_and_value(edit, key, value):
    data = minimal()
    edit(data)
    err = error_of(data)
    assert isinstance(err, ValueError)
    assert err.key == key
    assert err.value is value if value is MISSING else err.value == value
    message = str(err)
    assert "\n" not in message
    assert message.startswith(f"{key} = ")
    shown = "(missing)" if value is MISSING else repr(value)
    assert message.startswith(f"{key} = {shown}: ")


def test_nan_is_rejected_everywhere():
    """Every numeric key of the schema refuses NaN (pydantic allow_inf_nan=False on the strict base)."""
    assert config._Strict.model_config["allow_inf_nan"] is False
    for table, field in [("beam", "length"), ("beam", "second_moment"), ("beam", "shear_factor"),
                         ("material", "density"), ("material", "poisson_ratio")]:
        data = minimal()
        data[table][field] = math.nan
        err = error_of(data)
        assert err.key == f"{table}.{field}" and math.isnan(err.value)


def test_case_must_be_a_table():
    with pytest.raises(CaseError):
        case_from_dict([1, 2])


def test_read_toml_errors(tmp_path):
    with pytest.raises(CaseError, match="case file not found"):
        read_toml(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[beam\n")
    with pytest.raises(CaseError, match=r"bad.toml: not valid TOML \(.*line 1"):
        read_toml(bad)
    with pytest.raises(CaseError, match="is a directory"):
        read_toml(tmp_path)


def test_toml_nan_and_inf_reach_the_validator(write_case):
    """TOML's own nan / inf literals parse as floats and are refused as non-finite."""
    text = (EXAMPLES / "kane.toml").read_text().replace("length = 8.0", "length = nan")
    with pytest.raises(CaseError, match=r"^beam.length = nan: must be a finite number$"):
        load_case(write_case(text))
    text = (EXAMPLES / "kane.toml").read_text().replace("area = 7.297e-5", "area = -inf")
    with pytest.raises(CaseError, match=r"^beam.area = -inf: must be a finite number$"):
        load_case(write_case(text))


# ---------------------------------------------------------------- the documentation lists every key


SCHEMAS = {
    "hub": [config.HubIn], "beam": [config.BeamIn],
    "material": [config.PhaseIn, config.HomogeneousIn, config.PowerLawIn, config.PolynomialIn],
    "model": [config.ModelIn],
    "motion": [config.SpinUpIn, config.ConstantIn, config.SlewIn, config.TableIn, config.FreeIn, config.PDIn],
    "motion.torque": [config.PulseIn, config.TorqueTableIn],
    "simulation": [config.SimulationIn], "dimensionless": [config.DimensionlessIn],
    "vibration": [config.VibrationIn], "damping": [config.DampingIn],
    "root": [config.RootIn],
}
SCHEMAS["loads"] = [config.LoadsIn]


def test_every_key_is_documented():
    doc = (REPO / "docs" / "case-files.md").read_text()
    documented = set(re.findall(r"`([a-z_]+(?:\.[a-z_]+)+)`", doc))
    expected = {f"{table}.{name}" for table, schemas in SCHEMAS.items() for s in schemas for name in s.model_fields}
    missing = sorted(expected - documented)
    assert not missing, f"keys of config.py not in docs/case-files.md: {missing}"
    tables = set(config._TABLES)
    for table in tables:
        assert f"[{table}]" in doc
    # and the documentation invents no keys: every dotted key it names belongs to some table's schema
    known = expected | {f"material.root.{k}" for k in config.PhaseIn.model_fields} \
        | {f"material.tip.{k}" for k in config.PhaseIn.model_fields}
    invented = sorted(k for k in documented if k.split(".")[0] in tables and k not in known)
    assert not invented, f"docs/case-files.md names keys config.py does not accept: {invented}"


def _default_agrees(f, default: str) -> bool:
    """Does the docs' default column ``default`` describe the pydantic field ``f``?"""
    if default == "*required*":
        return f.is_required()
    if not default.startswith("`"):                   # in words: *unlimited*, *scaled to the response*, ...
        return not f.is_required() and default.startswith("*")
    if f.is_required() or f.default is None:
        return False                                  # a literal default the schema does not have
    text = default.split("`")[1]                      # the backticked literal; a comment may follow
    value = f.default
    if isinstance(value, bool):
        return text == str(value).lower()
    if isinstance(value, (int, float)):
        return float(text) == pytest.approx(float(value), rel=1e-6)
    if isinstance(value, str):
        return text.strip('"') == value
    if isinstance(value, list):
        return json.loads(text) == value
    raise AssertionError(f"no check for the default {value!r}")


def test_documented_defaults_match_the_schema():
    """The defaults column of docs/case-files.md agrees with the pydantic defaults."""
    doc = (REPO / "docs" / "case-files.md").read_text()
    rows = re.findall(r"^\|\s*`([a-z_]+\.[a-z_.]+)`\s*\|[^|]*\|\s*([^|]*?)\s*\|", doc, flags=re.M)
    assert len(rows) >= 40, "no key table found"
    fields: dict[str, list] = {}
    for table, schemas in SCHEMAS.items():
        for schema in schemas:
            for name, f in schema.model_fields.items():
                fields.setdefault(f"{table}.{name}", []).append(f)
    for key, default in rows:
        assert any(_default_agrees(f, default) for f in fields[key]), f"{key}: docs say {default}"
