"""Case files: TOML data, validated, turned into the immutable objects of the library.

A case file is data, never code: it is parsed with :mod:`tomllib` and checked
by pydantic models that forbid unknown keys, demand the right types (no silent
string-to-number or float-to-int conversion) and finite, physically admissible
numbers. Every failure becomes a :class:`CaseError` whose one-line message
names the offending key and value, e.g.::

    beam.length = -8.0: must be > 0

Schema (SI units; see README and ``examples/``)::

    [hub]        radius, moment_of_inertia
    [beam]       length, area, second_moment, depth_ratio, width_ratio, shear_factor
                 | properties = "FILE.csv" (a property table; replaces the section keys
                   and [material]), length, axial_stiffness_ratio
    [material]   density, youngs_modulus, poisson_ratio[, shear_modulus]
                 | kind = "power-law", index, root = {...}, tip = {...}
                 | kind = "polynomial", density, youngs_modulus, density_coefficients,
                   modulus_coefficients, poisson_ratio
    [model]      theory, modes (an integer | "auto"), accuracy, max_modes, check (with "auto"), basis,
                 rotary_inertia, elements, points, root_grading
    [motion]     start = "steady" | "rest" (every kind but slew),
                 kind = "spin-up" (omega, ramp_time) | "constant" (omega)
                 | "slew" (angle, slew_time, start_time, profile, accel_fraction)
                 | "table" (time, angle) | "free" (torque, initial_speed, initial_angle)
                 | "pd" (target, kp, kd, ki, torque_limit, strain_gain, slew_time, profile, shaper, ...)
    [simulation] duration, output_step, rtol, atol_slope, atol_strain, method, engine, max_step
    [dimensionless]  a dimensionless vibration case (samtb.analysis.vibration)
    [vibration]  speeds (rad/s) for the frequency analysis of a dimensional case
    [damping]    retardation_time (s) | ratio, mode: Kelvin–Voigt structural damping
    [[point_mass]]  position, mass, moment_of_inertia, offset: point masses on the beam (an array of tables)
    [loads]      gravity, tip_force, tip_force_frame, tip_moment, distributed_force and their
                 *_table = "FILE.csv" (t, factor): gravity and external loads (docs/model.md §3.9)
    [root]       kind = "clamped" | "hinged", stiffness (N m/rad), damping (N m s/rad)
"""

from __future__ import annotations

import math
import stat
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from samtb.common.errors import MISSING, CaseError

from samtb.model.attachments import PointMass
from samtb.model.beam import Beam, Hub
from samtb.model.materials import Homogeneous, Polynomial, PowerLaw
from samtb.model.bases import BASES
from samtb.model.equations import THEORIES, ModelOptions
from samtb.analysis.convergence import DEFAULT_ACCURACY, DEFAULT_MAX_MODES, AutoModes
from samtb.model.shaping import SHAPERS, shaper
from samtb.model.motion import SLEW_PROFILES, ConstantSpeed, FreeHub, PDHub, Slew, SpinUp, TabulatedMotion
from samtb.solve.integrate import ENGINES, STARTS, Tolerances
from samtb.model.sections import TaperedSection
from samtb.model.root import ROOT_KINDS, RootCondition
from samtb.io.properties import read_properties
from samtb.io.load_tables import read_load_table
from samtb.model.loads import FRAMES, TABLE_NAMES, Loads

__all__ = ["CaseError", "MISSING", "Case", "Damping", "SimulationSettings", "load_case", "case_from_dict", "read_toml"]

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


_MISSING = MISSING   # the private name older modules used


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class HubIn(_Strict):
    radius: NonNegative = 0.0
    moment_of_inertia: NonNegative = 0.0


class BeamIn(_Strict):
    length: Optional[Positive] = None          # required unless ``properties`` gives it
    area: Optional[Positive] = None
    second_moment: Optional[Positive] = None
    depth_ratio: Positive = 1.0
    width_ratio: Positive = 1.0
    shear_factor: Positive = 5.0 / 6.0
    properties: Optional[str] = None
    axial_stiffness_ratio: Optional[Positive] = None


#: The [beam] keys a property table replaces (with the whole [material] table).
_SECTION_KEYS = ("area", "second_moment", "depth_ratio", "width_ratio", "shear_factor")
#: Modes per field of a tabulated case whose [model] gives none (docs/case-files.md, tests/io/test_case_tabulated.py).
TABULATED_DEFAULT_MODES = 12


class PhaseIn(_Strict):
    density: Positive
    youngs_modulus: Positive
    poisson_ratio: Annotated[float, Field(gt=-1.0, lt=0.5)] = 0.3
    shear_modulus: Optional[Positive] = None


class HomogeneousIn(PhaseIn):
    kind: Literal["homogeneous"] = "homogeneous"


class PowerLawIn(_Strict):
    kind: Literal["power-law"]
    index: NonNegative
    root: PhaseIn
    tip: PhaseIn


class PolynomialIn(_Strict):
    kind: Literal["polynomial"]
    density: Positive = 1.0
    youngs_modulus: Positive = 1.0
    density_coefficients: list[float]
    modulus_coefficients: list[float]
    poisson_ratio: Annotated[float, Field(gt=-1.0, lt=0.5)] = 0.3


#: ``[model] modes`` when the case gives none: an integer (today's 5) or "auto" (docs/model.md §8.5).
#: Flipping the default to the automatic choice is this one line: ``MODES_DEFAULT = "auto"``.
MODES_DEFAULT = "auto"
#: the modes per field a case with ``modes = "auto"`` carries in ``Case.options`` until the choice is
#: made (TABULATED_DEFAULT_MODES with a property table); the damping ratio's and the shaper's frequencies,
#: found at load time, start their own convergence on the ladder from it (convergence.converged_value)
AUTO_PLACEHOLDER_MODES = 5


class ModelIn(_Strict):
    theory: Literal[THEORIES] = "timoshenko"
    modes: Union[Annotated[int, Field(ge=1, le=40)], Literal["auto"]] = MODES_DEFAULT
    accuracy: Annotated[float, Field(gt=0, lt=1)] = DEFAULT_ACCURACY
    max_modes: Annotated[int, Field(ge=4, le=40)] = DEFAULT_MAX_MODES
    check: bool = True
    basis: Literal[BASES] = "default"
    rotary_inertia: bool = False
    elements: Annotated[int, Field(ge=1, le=64)] = 4
    points: Optional[Annotated[int, Field(ge=2, le=40)]] = None
    root_grading: Positive = 1.0


class MotionIn(_Strict):
    """The keys of every motion kind: ``start``, the initial state (docs/case-files.md [motion]; None: the default
    of :func:`samtb.solve.integrate.default_start`). A new kind of motion subclasses it."""

    start: Optional[Literal[STARTS]] = None


#: Motion kinds without ``[motion] start`` (none: every kind takes it; a slew under gravity starts in its droop).
_NO_START_KINDS = ()


class SpinUpIn(MotionIn):
    kind: Literal["spin-up"]
    omega: float
    ramp_time: Positive


class ConstantIn(MotionIn):
    kind: Literal["constant"]
    omega: float
    angle: float = 0.0


class SlewIn(MotionIn):
    kind: Literal["slew"]
    angle: float
    slew_time: Positive
    start_time: NonNegative = 0.0
    profile: Literal[tuple(SLEW_PROFILES)] = "cycloidal"
    accel_fraction: Annotated[float, Field(gt=0, le=0.5)] = 1.0 / 3.0
    shaper: Optional[Literal[tuple(SHAPERS)]] = None
    shaper_frequency: Optional[Positive] = None
    shaper_damping: Annotated[float, Field(ge=0, lt=1)] = 0.0


class TableIn(MotionIn):
    kind: Literal["table"]
    time: list[float]
    angle: list[float]


class PulseIn(_Strict):
    kind: Literal["pulse"]
    amplitude: float
    duration: Positive


class TorqueTableIn(_Strict):
    time: list[float]
    value: list[float]


class FreeIn(MotionIn):
    kind: Literal["free"]
    # a number, or a table parsed in _motion as PulseIn (it has ``kind``) or TorqueTableIn: validating
    # the union here would report the other member's errors (``kind`` "unknown" for a bad pulse)
    torque: Union[float, dict[str, Any]] = 0.0
    initial_speed: float = 0.0
    initial_angle: float = 0.0


class PDIn(MotionIn):
    """``[motion] kind = "pd"``: a free hub under the PD/PID law of samtb.model.motion.PDHub (docs/control.md)."""

    kind: Literal["pd"]
    target: float
    kp: NonNegative
    kd: NonNegative
    ki: NonNegative = 0.0
    torque_limit: Optional[Positive] = None
    strain_gain: Annotated[float, Field(ge=0, lt=1)] = 0.0   # g >= 1 leaves the hub no net inertia (docs/control.md)
    slew_time: NonNegative = 0.0
    profile: Literal[tuple(SLEW_PROFILES)] = "cycloidal"
    accel_fraction: Annotated[float, Field(gt=0, le=0.5)] = 1.0 / 3.0
    shaper: Optional[Literal[tuple(SHAPERS)]] = None
    shaper_frequency: Optional[Positive] = None
    shaper_damping: Annotated[float, Field(ge=0, lt=1)] = 0.0
    initial_speed: float = 0.0
    initial_angle: float = 0.0


class SimulationIn(_Strict):
    duration: Positive
    output_step: Positive
    rtol: Annotated[float, Field(gt=0, lt=1)] = 1e-6
    atol_slope: Optional[Positive] = None
    atol_strain: Optional[Positive] = None
    method: Literal["Radau", "BDF"] = "Radau"
    engine: Literal[ENGINES] = "auto"
    max_step: Optional[Positive] = None


class DimensionlessIn(_Strict):
    mass: list[float] = [1.0]
    stiffness: list[float] = [1.0]
    hub_radius: NonNegative = 0.0
    speeds: list[Annotated[float, Field(ge=0)]] = [0.0]
    depth_ratio: Positive = 1.0
    width_ratio: Positive = 1.0
    slenderness: Optional[Positive] = None
    modulus_ratio: Optional[Positive] = None
    rotary_inertia: bool = False


class VibrationIn(_Strict):
    speeds: list[Annotated[float, Field(ge=0)]] = [0.0]


Pair = Annotated[list[float], Field(min_length=2, max_length=2)]


class LoadsIn(_Strict):
    gravity: Pair = [0.0, 0.0]
    tip_force: Pair = [0.0, 0.0]
    tip_force_frame: Literal[FRAMES] = "inertial"
    tip_moment: float = 0.0
    distributed_force: Pair = [0.0, 0.0]
    gravity_table: Optional[str] = None
    tip_force_table: Optional[str] = None
    tip_moment_table: Optional[str] = None
    distributed_force_table: Optional[str] = None


class DampingIn(_Strict):
    retardation_time: Optional[NonNegative] = None
    ratio: Optional[Annotated[float, Field(ge=0, lt=1)]] = None
    mode: Annotated[int, Field(ge=1)] = 1


class PointMassIn(_Strict):
    """One ``[[point_mass]]`` table (docs/case-files.md): m from the root, kg, kg m^2, m."""

    position: Positive
    mass: Positive
    moment_of_inertia: NonNegative = 0.0
    offset: NonNegative = 0.0
class RootIn(_Strict):
    """``[root]``: the root condition (docs/case-files.md, docs/model.md §3.10)."""

    kind: Literal[ROOT_KINDS] = "clamped"
    stiffness: NonNegative = 0.0
    damping: NonNegative = 0.0


@dataclass(frozen=True)
class Damping:
    """The structural damping of a case (docs/model.md §3.7): the Kelvin–Voigt retardation time
    ``retardation_time`` [s] the model uses and, when the case gave a damping ratio instead, that
    ``ratio`` [-], the ``mode`` it applies to and its frequency ``omega`` [rad/s] (the non-rotating
    bending problem of the case's theory): ``retardation_time = 2 ratio / omega``."""

    retardation_time: float
    ratio: float | None = None
    mode: int | None = None
    omega: float | None = None

    def metadata(self) -> dict:
        """The entries a result records (``retardation_time`` [s]; ``damping_ratio``, ``damping_mode``)."""
        out = {"retardation_time": self.retardation_time}
        if self.ratio is not None:
            out.update(damping_ratio=self.ratio, damping_mode=self.mode)
        return out

    def describe(self) -> str:
        """One line for a summary, e.g. ``eta = 0.0137 s (zeta = 0.02 in mode 1, omega = 2.91 rad/s)``."""
        text = f"eta = {self.retardation_time:.6g} s (Kelvin-Voigt)"
        if self.ratio is not None:
            text += f", from zeta = {self.ratio:g} in mode {self.mode} (omega = {self.omega:.6g} rad/s at rest)"
        return text


def _motion_start(table) -> str | None:
    """The validated ``[motion] start`` of a case (:func:`_motion` has parsed the table), None when not given:
    then :func:`samtb.solve.integrate.default_start` decides."""
    if not isinstance(table, dict) or table.get("kind") in _NO_START_KINDS:
        return None
    return table.get("start")


_MOTIONS = {"spin-up": SpinUpIn, "constant": ConstantIn, "slew": SlewIn, "table": TableIn, "free": FreeIn, "pd": PDIn}
_MATERIALS = {"homogeneous": HomogeneousIn, "power-law": PowerLawIn, "polynomial": PolynomialIn}
_TABLES = ("hub", "beam", "material", "model", "motion", "simulation", "dimensionless", "vibration", "damping",
           "point_mass", "loads", "root")


@dataclass(frozen=True)
class SimulationSettings:
    """Time span [s], output step [s], tolerances and method of a simulation."""

    duration: float
    output_step: float
    tolerances: Tolerances = Tolerances()
    method: str = "Radau"
    max_step: float = math.inf
    engine: str = "auto"


@dataclass(frozen=True)
class Case:
    """A validated case: the objects the library works with, and the raw data they came from."""

    name: str
    hub: Hub
    beam: Beam | None
    options: ModelOptions
    motion: Any = None
    simulation: SimulationSettings | None = None
    dimensionless: DimensionlessIn | None = None
    vibration: VibrationIn | None = None
    data: dict = field(default_factory=dict, repr=False)
    damping: Damping | None = None
    #: ``[motion] start`` ("steady" | "rest"), None when the case gives none (the default of simulate_model)
    start: str | None = None
    point_masses: tuple = ()        # PointMass, from the [[point_mass]] tables
    loads: Loads | None = None       # [loads] (docs/model.md §3.9); None: no table
    #: ``[model] modes = "auto"`` (accuracy, max_modes; docs/model.md §8.5), None for an integer ``modes``
    auto_modes: AutoModes | None = None


def _fmt_loc(prefix: str, loc) -> str:
    parts = [prefix] if prefix else []
    for p in loc:
        if isinstance(p, int):
            parts[-1] = f"{parts[-1]}[{p}]" if parts else f"[{p}]"
        elif p in ("float", "int", "str", "bool", "list[float]", "dict[str,any]") or "In" in str(p) and str(p)[0].isupper():
            continue   # pydantic's union-member labels carry no information for the user
        else:
            parts.append(str(p))
    return ".".join(parts)


def _reason(err: dict) -> str:
    kind = err["type"]
    ctx = err.get("ctx") or {}
    if kind == "extra_forbidden":
        return "unknown key (a typo?)"
    if kind == "missing":
        return "required key is missing"
    if kind == "finite_number":
        return "must be a finite number"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}[kind]
        return f"must be {op} {ctx.get(next(iter(ctx)))}" if ctx else err["msg"]
    if kind == "literal_error":
        return f"must be one of {ctx.get('expected', '')}"
    return err["msg"][0].lower() + err["msg"][1:]


def _parse(schema: type[_Strict], data: Any, prefix: str):
    if not isinstance(data, dict):
        raise CaseError(prefix, data, "must be a table")
    try:
        return schema.model_validate(data)
    except ValidationError as exc:
        err = min(exc.errors(), key=lambda e: (e["type"] != "extra_forbidden", len(e["loc"])))
        value = err.get("input", _MISSING) if err["type"] != "missing" else _MISSING
        return_key = _fmt_loc(prefix, err["loc"])
        raise CaseError(return_key, value, _reason(err)) from None


def _dispatch(table: dict, options: dict, prefix: str, default: str | None):
    if not isinstance(table, dict):
        raise CaseError(prefix, table, "must be a table")
    kind = table.get("kind", default)
    if not isinstance(kind, str) or kind not in options:   # a list or table is unhashable: no TypeError
        raise CaseError(f"{prefix}.kind", table.get("kind", _MISSING), f"must be one of {tuple(options)}")
    data = dict(table)
    if kind == "homogeneous":
        data.pop("kind", None)
        return _parse(PhaseIn, data, prefix), kind
    return _parse(options[kind], data, prefix), kind


def _phase(p: PhaseIn) -> Homogeneous:
    return Homogeneous(p.density, p.youngs_modulus, p.poisson_ratio, p.shear_modulus)


def _material(table: dict):
    m, kind = _dispatch(table, _MATERIALS, "material", "homogeneous")
    if kind == "homogeneous":
        return _phase(m)
    if kind == "power-law":
        return PowerLaw(_phase(m.root), _phase(m.tip), m.index)
    if not m.density_coefficients or not m.modulus_coefficients:
        raise CaseError("material.density_coefficients", m.density_coefficients, "needs at least one coefficient")
    return Polynomial(tuple(m.density_coefficients), tuple(m.modulus_coefficients), m.density, m.youngs_modulus,
                      2.0 * (1.0 + m.poisson_ratio))


def _motion(table: dict):
    m, kind = _dispatch(table, _MOTIONS, "motion", None)
    if kind == "spin-up":
        return SpinUp(m.omega, m.ramp_time)
    if kind == "constant":
        return ConstantSpeed(m.omega, m.angle, m.start != "rest")
    if kind == "slew":
        if "accel_fraction" in m.model_fields_set and m.profile != "trapezoidal":
            raise CaseError("motion.accel_fraction", m.accel_fraction,
                            f"applies only to profile = \"trapezoidal\" (profile is {m.profile!r})")
        for key in ("shaper_frequency", "shaper_damping"):
            if key in m.model_fields_set and m.shaper is None:
                raise CaseError(f"motion.{key}", getattr(m, key), "applies only with motion.shaper")
        return Slew(m.angle, m.slew_time, m.start_time, m.profile, m.accel_fraction)
    if kind == "table":
        try:
            return TabulatedMotion(tuple(m.time), tuple(m.angle))
        except ValueError as exc:
            raise CaseError("motion.time", m.time, str(exc)) from None
    if kind == "pd":
        return _pd(m)
    kw = dict(initial_speed=m.initial_speed, initial_angle=m.initial_angle)
    if isinstance(m.torque, float):
        return FreeHub.constant(m.torque, **kw)
    torque = _parse(PulseIn if "kind" in m.torque else TorqueTableIn, m.torque, "motion.torque")
    if isinstance(torque, PulseIn):
        return FreeHub.pulse(torque.amplitude, torque.duration, **kw)
    try:
        return FreeHub.table(torque.time, torque.value, **kw)
    except ValueError as exc:
        raise CaseError("motion.torque.time", torque.time, str(exc)) from None


def _pd(m: PDIn) -> PDHub:
    """The PDHub of ``[motion] kind = "pd"``; keys that need another one are errors naming them."""
    if m.kp == 0.0 and m.kd == 0.0 and m.ki == 0.0:
        raise CaseError("motion.kp", m.kp, "a pd hub needs a gain: kp, kd or ki > 0")
    if m.slew_time == 0.0:
        for key in ("profile", "accel_fraction", "shaper"):
            if key in m.model_fields_set:
                raise CaseError(f"motion.{key}", getattr(m, key),
                                "needs motion.slew_time > 0 (without it the reference is a step)")
    if "accel_fraction" in m.model_fields_set and m.profile != "trapezoidal":
        raise CaseError("motion.accel_fraction", m.accel_fraction,
                        f"applies only to profile = \"trapezoidal\" (profile is {m.profile!r})")
    for key in ("shaper_frequency", "shaper_damping"):
        if key in m.model_fields_set and m.shaper is None:
            raise CaseError(f"motion.{key}", getattr(m, key), "applies only with motion.shaper")
    return PDHub(target=m.target, kp=m.kp, kd=m.kd, ki=m.ki,
                 torque_limit=math.inf if m.torque_limit is None else m.torque_limit, strain_gain=m.strain_gain,
                 slew_time=m.slew_time, profile=m.profile, accel_fraction=m.accel_fraction,
                 initial_speed=m.initial_speed, initial_angle=m.initial_angle)


def _tabulated_beam(beam_in: BeamIn, data: dict, base_dir) -> Beam:
    """The beam of ``[beam] properties = "FILE.csv"`` (the path relative to ``base_dir``)."""
    given = [f"beam.{k}" for k in _SECTION_KEYS if k in beam_in.model_fields_set]
    if "material" in data:
        given.append("[material]")
    if given:
        raise CaseError("beam.properties", beam_in.properties,
                        f"a property table replaces {', '.join(given)}: give one or the other")
    path = Path(beam_in.properties)
    if not path.is_absolute():
        path = Path(base_dir if base_dir is not None else Path.cwd()) / path
    kw = {} if beam_in.axial_stiffness_ratio is None else {"axial_stiffness_ratio": beam_in.axial_stiffness_ratio}
    section = read_properties(path, "beam.properties", **kw)
    if beam_in.axial_stiffness_ratio is not None and section.axial_stiffness is not None:
        raise CaseError("beam.axial_stiffness_ratio", beam_in.axial_stiffness_ratio,
                        f"{path.name} has an axial_stiffness column: the ratio would not be used")
    if beam_in.length is not None and abs(beam_in.length - section.length) > 1e-9 * section.length:
        raise CaseError("beam.length", beam_in.length,
                        f"must equal the last span of {path.name} ({section.length!r} m), or be left out")
    return Beam(section.length, section)


def _tabulated_options(model_in: "ModelIn", options: ModelOptions, beam: Beam, keep_modes: bool = False) -> ModelOptions:
    """The [model] defaults a table changes: Euler–Bernoulli without shear_stiffness, more modes.

    ``keep_modes``: ``modes = "auto"`` (chosen later); TABULATED_DEFAULT_MODES is then the placeholder
    ``Case.options`` carries until the choice."""
    given = model_in.model_fields_set
    section = beam.section
    if "modes" not in given or keep_modes:   # "auto": the placeholder until the choice (a table converges slowly)
        options = replace(options, modes=TABULATED_DEFAULT_MODES)
    if section.shear_stiffness is None:
        if "theory" not in given:
            options = replace(options, theory="euler-bernoulli")
        elif options.theory == "timoshenko":
            raise CaseError("model.theory", options.theory, "the property table has no shear_stiffness column: "
                            "add one (kappa G A, N) or use 'euler-bernoulli'")
    if options.rotary_inertia and section.rotary_inertia is None:
        raise CaseError("model.rotary_inertia", True, "the property table has no rotary_inertia column (rho I, kg m)")
    return options


def case_from_dict(data: dict, name: str = "case", base_dir=None) -> Case:
    """Validate a case given as nested dictionaries (the parsed TOML).

    ``base_dir``: the directory that relative file names in the case (``[beam] properties``) are
    relative to; default the current working directory (:func:`load_case` passes the case file's).
    """
    if not isinstance(data, dict):
        raise CaseError("", data, "a case must be a table of tables")
    for key in data:
        if key not in _TABLES:
            if key in ("base", "axes", "sweep") and not any(k in data for k in _TABLES):
                raise CaseError("", None, "this is a study file: use samtb sweep (a case file has the tables "
                                          "[hub], [beam], [material], ...)")
            raise CaseError(key, data[key], f"unknown table (expected one of {_TABLES})")
    hub_in = _parse(HubIn, data.get("hub", {}), "hub")
    hub = Hub(hub_in.radius, hub_in.moment_of_inertia)
    _check_modes(data.get("model", {}))
    model_in = _parse(ModelIn, data.get("model", {}), "model")
    auto_modes = _auto_modes(model_in, data.get("model", {}))
    options = ModelOptions(
        theory=model_in.theory, modes=AUTO_PLACEHOLDER_MODES if auto_modes else model_in.modes, basis=model_in.basis,
        rotary_inertia=model_in.rotary_inertia, elements=model_in.elements,
        points=model_in.points, root_grading=model_in.root_grading,
    )
    dimensionless = _parse(DimensionlessIn, data["dimensionless"], "dimensionless") if "dimensionless" in data else None
    vibration = _parse(VibrationIn, data["vibration"], "vibration") if "vibration" in data else None
    beam = motion = sim = None
    if "beam" in data or dimensionless is None:
        beam_in = _parse(BeamIn, data.get("beam", {}), "beam")
        if beam_in.properties is not None:
            beam = _tabulated_beam(beam_in, data, base_dir)
            options = _tabulated_options(model_in, options, beam) if auto_modes is None else \
                _tabulated_options(model_in, options, beam, keep_modes=True)
        else:
            for key in ("length", "area", "second_moment"):
                if getattr(beam_in, key) is None:
                    raise CaseError(f"beam.{key}", _MISSING, "required key is missing")
            if beam_in.axial_stiffness_ratio is not None:
                raise CaseError("beam.axial_stiffness_ratio", beam_in.axial_stiffness_ratio,
                                "only a property table (beam.properties) without axial_stiffness uses it")
            if "material" not in data:
                raise CaseError("material", _MISSING, "required table is missing")
            material = _material(data["material"])
            section = TaperedSection(beam_in.area, beam_in.second_moment, beam_in.depth_ratio, beam_in.width_ratio)
            beam = Beam(beam_in.length, section, material, beam_in.shear_factor)
            try:
                beam.properties(_probe_points())
            except ValueError as exc:
                raise CaseError("material", data["material"], str(exc)) from None
        _check_totals(beam)
    point_masses = _point_masses(data["point_mass"], beam, dimensionless) if "point_mass" in data else ()
    if "root" in data:
        options = _root(_parse(RootIn, data["root"], "root"), beam, options)
    damping = None
    if "damping" in data:
        damping = _damping(_parse(DampingIn, data["damping"], "damping"), beam, hub, options, point_masses,
                           auto=auto_modes)
        options = replace(options, retardation_time=damping.retardation_time)
    start = None
    if "motion" in data:
        motion = _motion(data["motion"])
        start = _motion_start(data["motion"])
        if isinstance(motion, (Slew, PDHub)) and data["motion"].get("shaper") is not None:
            motion = _shaped(motion, data["motion"], beam, hub, options, point_masses, auto=auto_modes)
    if isinstance(motion, (SpinUp, ConstantSpeed)) and beam is not None and not beam.tabulated:
        _check_speed(motion.omega, beam, hub)
    if "simulation" in data:
        s = _parse(SimulationIn, data["simulation"], "simulation")
        if s.output_step > s.duration:
            raise CaseError("simulation.output_step", s.output_step, f"must be <= simulation.duration ({s.duration})")
        _check_simulation_size(s)
        if s.engine == "compiled":   # a contradiction of the case, not a failed run (exit 2, not 3)
            from samtb.solve import kernels

            if s.method != "Radau":
                raise CaseError("simulation.engine", s.engine, f"needs simulation.method = \"Radau\" (not {s.method!r})")
            if motion is not None and not kernels.supported(motion):
                raise CaseError("simulation.engine", s.engine,
                                f"cannot run motion.kind = {data['motion'].get('kind')!r}{' (this torque)' if data['motion'].get('kind') == 'free' else ''}: "
                                "use engine = \"scipy\" or \"auto\"")
        tol = Tolerances(rtol=s.rtol, atol_slope=s.atol_slope, atol_strain=s.atol_strain)
        sim = SimulationSettings(s.duration, s.output_step, tol, s.method, s.max_step or math.inf, s.engine)
    loads = _loads(_parse(LoadsIn, data["loads"], "loads"), beam, base_dir) if "loads" in data else None
    return Case(name=name, hub=hub, beam=beam, options=options, motion=motion, simulation=sim,
                dimensionless=dimensionless, vibration=vibration, data=data, damping=damping, start=start,
                point_masses=point_masses, loads=loads, auto_modes=auto_modes)


def _check_modes(table) -> None:
    """``model.modes``: an integer or "auto", one message (pydantic would report each member of the union)."""
    if not isinstance(table, dict) or "modes" not in table:
        return
    m = table["modes"]
    if m == "auto":
        return
    if isinstance(m, int) and not isinstance(m, bool):
        if m < 1:
            raise CaseError("model.modes", m, "must be >= 1")
        if m > 40:
            raise CaseError("model.modes", m, "must be <= 40")
        return
    raise CaseError("model.modes", m, 'must be an integer 1..40 or "auto"')


def _auto_modes(model_in: "ModelIn", table) -> AutoModes | None:
    """The ``modes = "auto"`` request, or None; ``accuracy``/``max_modes`` only with it (they would be ignored)."""
    if model_in.modes == "auto":
        return AutoModes(float(model_in.accuracy), int(model_in.max_modes), bool(model_in.check))
    for key in ("accuracy", "max_modes", "check"):
        if isinstance(table, dict) and key in table:
            raise CaseError(f"model.{key}", table[key], 'only applies with model.modes = "auto"')
    return None


def _check_totals(beam) -> None:
    """Refuse a beam whose own totals overflow: ``l * max_x(rho A, EA, EI, kappa G A)`` must be finite.

    These totals (the beam's mass and its integrated stiffnesses, ``int_0^l f dx <= l max f``) are the
    case's own magnitudes, before any product the model forms: ``beam.length = 1e308`` makes them
    infinite and is a bad input (exit 2). A beam whose totals are finite but whose matrices (``l^2``,
    ``l^3`` terms) overflow, ``beam.length = 1e300``, is left to the run, which fails (exit 3,
    tests/cli/test_cli.py::test_no_nan_ever_written).
    """
    props = beam.properties(_probe_points())
    names = ("mass", "axial_stiffness", "bending_stiffness") + (
        ("shear_stiffness",) if beam.has_shear_stiffness else ())
    with np.errstate(all="ignore"):
        for name in names:
            total = np.float64(beam.length) * np.max(getattr(props, name))
            if not np.isfinite(total):
                raise CaseError("beam.length", beam.length,
                                f"makes the beam's total {name.replace('_', ' ')} (length x its largest value "
                                f"along the beam) overflow: no structure is this large")


#: The fastest prescribed hub speed [rad/s] (about 10 million rpm, beyond any rotor): a bound that
#: needs no beam, so that ``omega = 1e300`` is refused as a number rather than run.
MAX_HUB_SPEED = 1.0e6
#: The largest centrifugal strain rho/E (omega (R + L))^2 a prescribed hub speed may give (twice the
#: root strain of a uniform beam): beyond 1 no material holds and the small-strain model means nothing.
MAX_CENTRIFUGAL_STRAIN = 1.0


def _check_speed(omega: float, beam, hub) -> None:
    """Refuse a ``motion.omega`` that would tear any beam apart (a number, not a speed: ``omega = 1e300``).

    A beam so long that ``(R + L)^2`` itself overflows is left to the run, which fails on the overflow
    (exit 3: the magnitude is the beam's, not the speed's).
    """
    if not abs(omega) <= MAX_HUB_SPEED:
        raise CaseError("motion.omega", omega, f"must be at most {MAX_HUB_SPEED:g} rad/s in magnitude")
    props = beam.properties(_probe_points())
    with np.errstate(all="ignore"):
        reach = np.float64(hub.radius + beam.length) ** 2
        strain = float(np.max(props.mass / props.axial_stiffness) * np.float64(omega) ** 2 * reach)
    if np.isfinite(reach) and not strain <= MAX_CENTRIFUGAL_STRAIN:
        raise CaseError("motion.omega", omega, f"gives a centrifugal strain rho/E (omega (R + L))^2 = {strain:.3g}, "
                                               f"more than {MAX_CENTRIFUGAL_STRAIN:g}: no beam survives this speed")


#: The most output samples a simulation writes (duration / output_step + 1): 10 million rows of the
#: ~20 CSV columns are ~2 GB in memory and on disk already.
MAX_OUTPUT_SAMPLES = 10_000_000
#: The longest simulated time [s] (about 11.6 days): beyond it a run takes hours without a limit.
MAX_DURATION = 1.0e6
#: The most time steps ``simulation.max_step`` may force (duration / max_step).
MAX_FORCED_STEPS = 10_000_000


def _check_simulation_size(s: SimulationIn) -> None:
    """Refuse a simulation whose output grid or forced step count would exhaust memory or time."""
    if s.duration > MAX_DURATION:
        raise CaseError("simulation.duration", s.duration, f"must be <= {MAX_DURATION:g} s")
    samples = s.duration / s.output_step + 1.0
    if not samples <= MAX_OUTPUT_SAMPLES:
        raise CaseError("simulation.output_step", s.output_step,
                        f"gives {samples:.3g} output samples over simulation.duration = {s.duration:g} s, "
                        f"more than the {MAX_OUTPUT_SAMPLES:,} allowed: make it >= "
                        f"{s.duration / (MAX_OUTPUT_SAMPLES - 1):.3g} s")
    if s.max_step is not None and not s.duration / s.max_step <= MAX_FORCED_STEPS:
        raise CaseError("simulation.max_step", s.max_step,
                        f"forces {s.duration / s.max_step:.3g} time steps, more than the {MAX_FORCED_STEPS:,} "
                        f"allowed: make it >= {s.duration / MAX_FORCED_STEPS:.3g} s")


def _loads(d: LoadsIn, beam, base_dir) -> Loads:
    """The :class:`~samtb.model.loads.Loads` of ``[loads]``, the tables read relative to ``base_dir``."""
    if beam is None:
        raise CaseError("loads", "[loads]", "needs a dimensional case ([beam] and [material])")
    tables = {}
    for name in TABLE_NAMES:
        key = f"{name}_table"
        file = getattr(d, key)
        if file is None:
            continue
        path = Path(file)
        if not path.is_absolute():
            path = Path(base_dir if base_dir is not None else Path.cwd()) / path
        tables[key] = read_load_table(path, f"loads.{key}")
    for key in tables:
        name = key[: -len("_table")]
        value = getattr(d, name)
        if not (value if isinstance(value, float) else any(value)):
            raise CaseError(f"loads.{key}", getattr(d, key), f"scales loads.{name}, which is not given (or zero)")
    if d.tip_force_frame != "inertial" and not any(d.tip_force):
        raise CaseError("loads.tip_force_frame", d.tip_force_frame, "applies to loads.tip_force, which is not given")
    return Loads(gravity=tuple(d.gravity), tip_force=tuple(d.tip_force), tip_force_frame=d.tip_force_frame,
                 tip_moment=d.tip_moment, distributed_force=tuple(d.distributed_force), **tables)


def _point_masses(tables, beam, dimensionless) -> tuple:
    """The :class:`~samtb.model.attachments.PointMass` objects of the ``[[point_mass]]`` array (keys ``point_mass[i]``,
    i from 0 in file order), each checked on the beam: 0 < position <= beam.length."""
    if not isinstance(tables, list):
        raise CaseError("point_mass", tables, "must be an array of tables ([[point_mass]])")
    if dimensionless is not None or beam is None:
        raise CaseError("point_mass", "[[point_mass]]", "needs a dimensional case ([beam] and [material], "
                        "no [dimensionless])")
    out = []
    for i, table in enumerate(tables):
        key = f"point_mass[{i}]"
        p = _parse(PointMassIn, table, key)
        if p.position > beam.length:
            raise CaseError(f"{key}.position", p.position, f"must be <= beam.length ({beam.length}): "
                            "the point lies beyond the tip")
        out.append(PointMass(p.position, p.mass, p.moment_of_inertia, p.offset))
    return tuple(out)


def _root(r: RootIn, beam, options: ModelOptions) -> ModelOptions:
    """The options with the root condition of ``[root]`` (checks that name the key; docs/model.md §3.10)."""
    if r.kind == "clamped":
        for key in ("stiffness", "damping"):
            if getattr(r, key):
                raise CaseError(f"root.{key}", getattr(r, key), "applies only to a hinged root (root.kind = \"hinged\")")
        return options
    if beam is None:
        raise CaseError("root.kind", r.kind, "a hinged root needs a dimensional case ([beam] and [material])")
    if options.basis != "default":
        raise CaseError("root.kind", r.kind, f"needs model.basis = \"default\" (model.basis is {options.basis!r}: "
                        "the paper's sines vanish at the root and cannot rotate about the hinge)")
    if r.damping and options.theory == "timoshenko" and not options.rotary_inertia:
        raise CaseError("root.damping", r.damping, "a hinge damper on a Timoshenko beam needs model.rotary_inertia = "
                        "true, or model.theory = \"euler-bernoulli\" (the condensed section rotation cannot carry "
                        "a damper, docs/model.md §3.10)")
    return replace(options, root=RootCondition(r.kind, float(r.stiffness), float(r.damping)))


def _damping(d: DampingIn, beam, hub, options: ModelOptions, point_masses=(), auto: AutoModes | None = None) -> Damping:
    """The retardation time of ``[damping]``: given, or eta = 2 zeta / omega_k (stiffness-proportional damping
    gives mode k the ratio zeta_k = eta omega_k / 2) with omega_k of the non-rotating bending problem.

    ``auto`` (``modes = "auto"``): omega_k converged to ``[model] accuracy`` on the ladder of sizes
    (:func:`samtb.analysis.convergence.converged_value`), not taken at the placeholder size."""
    if beam is None:
        raise CaseError("damping", "[damping]", "needs a dimensional case ([beam] and [material])")
    if d.retardation_time is not None and d.ratio is not None:
        raise CaseError("damping.ratio", d.ratio, "give either damping.retardation_time or damping.ratio, not both")
    if d.ratio is None:
        if "mode" in d.model_fields_set:
            raise CaseError("damping.mode", d.mode, "applies to damping.ratio only")
        if d.retardation_time and options.root.hinged and options.root.stiffness \
                and options.theory == "timoshenko" and not options.rotary_inertia:
            raise CaseError("damping.retardation_time", d.retardation_time, "structural damping with a hinge spring "
                            "on a Timoshenko beam needs model.rotary_inertia = true or model.theory = "
                            "\"euler-bernoulli\" (docs/model.md §3.10)")
        return Damping(float(d.retardation_time or 0.0))
    from samtb.analysis.bending import bending_problem_from_model   # io comes after analysis
    from samtb.model.equations import build_model

    # the bending of the case's discretisation; the comparison kinematics bend as Euler–Bernoulli beams
    theory = options.theory if options.theory in ("timoshenko", "euler-bernoulli") else "euler-bernoulli"
    problem = bending_problem_from_model(build_model(beam, hub, replace(options, theory=theory),
                                                     point_masses=point_masses))
    if d.mode > problem.size:
        raise CaseError("damping.mode", d.mode, f"must lie in 1..{problem.size} (the bending modes of the basis; "
                        "raise [model] modes for more)")
    omega = float(problem.solve(0.0, d.mode).frequencies[d.mode - 1])
    if auto is not None:
        from samtb.analysis.convergence import converged_value

        def omega_at(n):
            p = bending_problem_from_model(build_model(beam, hub, replace(options, theory=theory, modes=n),
                                                       point_masses=point_masses))
            return p.solve(0.0, d.mode).frequencies[d.mode - 1] if d.mode <= p.size else math.inf
        omega = converged_value(omega_at, auto, smallest=options.modes)[1] if omega > 0 else omega
    if options.root.hinged and not omega > 1e-9 * float(problem.solve(0.0, problem.size).frequencies[-1]):
        raise CaseError("damping.mode", d.mode, "that mode of the beam at rest has no frequency (the rigid rotation "
                        "about a hinge without spring): choose another mode or give damping.retardation_time")
    if options.root.hinged and options.root.stiffness and options.theory == "timoshenko" \
            and not options.rotary_inertia:
        raise CaseError("damping.ratio", d.ratio, "structural damping with a hinge spring on a Timoshenko beam "
                        "needs model.rotary_inertia = true or model.theory = \"euler-bernoulli\" (docs/model.md §3.10)")
    return Damping(2.0 * d.ratio / omega, float(d.ratio), int(d.mode), omega)


def _shaped(motion, table: dict, beam, hub, options: ModelOptions, point_masses=(), auto: AutoModes | None = None):
    """The slew with its ``[motion] shaper``: at ``shaper_frequency``, or else at the natural frequency of the
    case's first flexible mode, the model linearised at rest (hub held, speed 0; docs/model.md §5); with
    ``auto`` (``modes = "auto"``) that frequency converged to ``[model] accuracy`` on the ladder of sizes."""
    name, zeta = table["shaper"], float(table.get("shaper_damping", 0.0))
    omega = table.get("shaper_frequency")
    if omega is None:
        if beam is None:
            raise CaseError("motion.shaper_frequency", _MISSING, "is required without [beam]")
        from samtb.analysis.coupled import coupled_modes, linearise   # io comes after analysis
        from samtb.model.equations import build_model

        def first(n):
            m = build_model(beam, hub, replace(options, modes=n), point_masses=point_masses)
            return float(coupled_modes(linearise(m, 0.0, reference="undeformed"), 1).natural_frequencies[0])
        if auto is None:
            omega = first(options.modes)
        else:
            from samtb.analysis.convergence import converged_value

            omega = converged_value(first, auto, smallest=options.modes)[1]
    try:
        return replace(motion, shaper=shaper(name, float(omega), zeta))
    except ValueError as exc:
        raise CaseError("motion.shaper_damping", zeta, str(exc)) from None


def _probe_points():
    import numpy as np

    return np.linspace(0.0, 1.0, 101)


#: The largest case or study file read [bytes]: a real one is a few kB; /dev/zero would read forever.
MAX_FILE_BYTES = 16 * 1024 * 1024
#: The deepest nesting of tables and arrays accepted (a case needs 3: ``[material] root = {...}``).
MAX_DEPTH = 32


def read_toml(path) -> dict:
    """Parse a TOML file; a syntax error becomes a one-line :class:`CaseError`.

    Only a regular file is read (a FIFO would block, a device would read forever), at most
    :data:`MAX_FILE_BYTES`; tables and arrays nested deeper than :data:`MAX_DEPTH` are refused.
    """
    path = Path(path)
    try:
        info = path.stat()
        if stat.S_ISDIR(info.st_mode):
            raise IsADirectoryError
        if not stat.S_ISREG(info.st_mode):
            raise CaseError("", None, f"case file is not a regular file: {path}")
        if info.st_size > MAX_FILE_BYTES:
            raise CaseError("", None, f"case file is larger than {MAX_FILE_BYTES // 2**20} MB: {path}")
        with path.open("rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
        if len(raw) > MAX_FILE_BYTES:
            raise CaseError("", None, f"case file is larger than {MAX_FILE_BYTES // 2**20} MB: {path}")
        data = tomllib.loads(raw.decode("utf-8"))
    except FileNotFoundError:
        raise CaseError("", None, f"case file not found: {path}") from None
    except IsADirectoryError:
        raise CaseError("", None, f"case file is a directory: {path}") from None
    except OSError as exc:
        raise CaseError("", None, f"case file cannot be read: {path} ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise CaseError("", None, f"{path}: not valid TOML (not UTF-8 text: byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseError("", None, f"{path}: not valid TOML ({exc})") from None
    except RecursionError:
        raise CaseError("", None, f"{path}: arrays or tables nested too deeply (at most {MAX_DEPTH} levels)") from None
    check_depth(data)
    return data


def check_depth(data, limit: int = MAX_DEPTH) -> None:
    """Refuse tables and arrays nested deeper than ``limit``, naming the dotted key where (iteratively: no recursion)."""
    stack = [(data, "", 0)]
    while stack:
        value, key, depth = stack.pop()
        if depth > limit:
            raise CaseError(key, _excerpt_marker, f"nested deeper than {limit} levels")
        if isinstance(value, dict):
            stack.extend((v, f"{key}.{k}" if key else str(k), depth + 1) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, f"{key}[{i}]", depth + 1) for i, v in enumerate(value))


class _ExcerptMarker:
    def __repr__(self) -> str:
        return "..."


_excerpt_marker = _ExcerptMarker()


def load_case(path) -> Case:
    """Read and validate the TOML case file at ``path``."""
    return case_from_dict(read_toml(path), name=Path(path).stem, base_dir=Path(path).parent)


# --------------------------------------------------------------------------- the schema, for the stages after io
# What the parameter studies (samtb.sweep) need to know about case files, without reaching into the
# pydantic models above: which tables exist, which kinds a table has, whether a dotted key is in the
# schema and which keys its table has.

#: The tables of a case file.
CASE_TABLES: tuple[str, ...] = _TABLES
#: The ``kind`` values of the tables that have several kinds.
TABLE_KINDS: dict[str, tuple[str, ...]] = {"material": tuple(_MATERIALS), "motion": tuple(_MOTIONS)}
#: The ``kind`` a table of :data:`TABLE_KINDS` has when it names none (None: ``kind`` is required).
DEFAULT_KINDS: dict[str, str | None] = {"material": "homogeneous", "motion": None}

_SINGLE_TABLES = {"hub": HubIn, "beam": BeamIn, "model": ModelIn, "simulation": SimulationIn,
                  "dimensionless": DimensionlessIn, "vibration": VibrationIn, "damping": DampingIn,
                  "point_mass": PointMassIn, "loads": LoadsIn, "root": RootIn}
_KIND_MODELS = {"material": _MATERIALS, "motion": _MOTIONS}
#: Free-form tables validated later with one of these models (``motion.torque``: see :func:`_motion`).
_LATE_MODELS = {"torque": (PulseIn, TorqueTableIn)}


def table_models(table: str, kinds=None) -> tuple[type[BaseModel], ...]:
    """The pydantic models that validate the case table ``[table]``.

    For a table with kinds (:data:`TABLE_KINDS`) the models of ``kinds`` when all of them are
    known, else of every kind. Raises :class:`CaseError` for a table not in :data:`CASE_TABLES`.
    """
    if table not in CASE_TABLES:
        raise CaseError(table, MISSING, f"unknown table (expected one of {CASE_TABLES})")
    variants = _KIND_MODELS.get(table)
    if variants is None:
        return (_SINGLE_TABLES[table],)
    if kinds and all(k in variants for k in kinds):
        return tuple(variants[k] for k in kinds)
    return tuple(variants.values())


def _submodels(annotation) -> list[type[BaseModel]]:
    """The pydantic models that may appear inside ``annotation`` (Optional, Union, Annotated, list...)."""
    from typing import get_args

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found = []
    for arg in get_args(annotation):
        found.extend(_submodels(arg))
    return found


def _open_mapping(annotation) -> bool:
    """Whether ``annotation`` admits a free-form table (``dict[...]``) whose keys nothing checks."""
    from typing import get_args

    if annotation is dict or getattr(annotation, "__origin__", None) is dict:
        return True
    return any(_open_mapping(a) for a in get_args(annotation))


def _field_models(fld, name: str) -> list[type[BaseModel]]:
    models = _submodels(fld.annotation)
    return models + [m for m in _LATE_MODELS.get(name, ()) if m not in models]


def _schema_has(models, parts: list[str]) -> bool:
    if not parts:
        return True
    for model in models:
        fld = model.model_fields.get(parts[0])
        if fld is None:
            continue
        if len(parts) == 1:
            return True
        sub = _field_models(fld, parts[0])
        if _schema_has(sub, parts[1:]) or (not sub and _open_mapping(fld.annotation)):
            return True
    return False


def is_case_key(key: str, kinds=None) -> bool:
    """Whether the dotted ``key`` (``"material.root.density"``, or a whole table ``"motion"``) is in the schema.

    ``kinds`` restricts a table with kinds to those kinds (see :func:`table_models`), so that
    ``material.index`` is a key of a ``"power-law"`` material but not of a homogeneous one.
    """
    table, *parts = key.split(".")
    return _schema_has(table_models(table, kinds), parts)


def case_table_keys(key: str, kinds=None) -> tuple[str, ...]:
    """The keys of the table that holds the dotted ``key`` (empty when that is not a table of the schema).

    ``case_table_keys("material.indx", {"power-law"})`` is ``("kind", "index", "root", "tip")``.
    """
    table, *parts = key.split(".")
    models = list(table_models(table, kinds))
    for part in parts[:-1]:
        models = [m for model in models if (fld := model.model_fields.get(part)) is not None
                  for m in _field_models(fld, part)]
    names: list[str] = []
    for model in models:
        names += [n for n in model.model_fields if n not in names]
    return tuple(names)


def parse_table(schema: type[BaseModel], data, key: str):
    """Validate ``data`` with the strict pydantic ``schema``; a failure is a one-line :class:`CaseError`.

    The error names the offending key under ``key`` (``sweep.combine``), as case files' errors do.
    """
    return _parse(schema, data, key)


__all__ += ["CASE_TABLES", "TABLE_KINDS", "DEFAULT_KINDS", "table_models", "is_case_key", "case_table_keys",
            "parse_table"]


# --------------------------------------------------------------------------- units of the case keys
#: The SI units of the dimensional case keys (as docs/case-files.md gives them; "1": a pure number),
#: for the stages after io: a study axis coordinate carries its key's units, a plot labels them.
KEY_UNITS: dict[str, str] = {
    "hub.radius": "m", "hub.moment_of_inertia": "kg m2",
    "beam.length": "m", "beam.area": "m2", "beam.second_moment": "m4", "beam.depth_ratio": "1",
    "beam.width_ratio": "1", "beam.shear_factor": "1", "beam.axial_stiffness_ratio": "1",
    "material.density": "kg/m3", "material.youngs_modulus": "Pa", "material.poisson_ratio": "1",
    "material.shear_modulus": "Pa", "material.index": "1",
    "motion.omega": "rad/s", "motion.ramp_time": "s", "motion.angle": "rad", "motion.slew_time": "s",
    "motion.start_time": "s", "motion.accel_fraction": "1", "motion.shaper_frequency": "rad/s",
    "motion.shaper_damping": "1", "motion.initial_speed": "rad/s", "motion.initial_angle": "rad",
    "motion.target": "rad", "motion.kp": "N m/rad", "motion.kd": "N m s/rad", "motion.ki": "N m/(rad s)",
    "motion.torque_limit": "N m", "motion.strain_gain": "1", "motion.torque": "N m",
    "motion.torque.amplitude": "N m", "motion.torque.duration": "s",
    "simulation.duration": "s", "simulation.output_step": "s", "simulation.rtol": "1",
    "simulation.atol_slope": "rad", "simulation.max_step": "s",
    "model.accuracy": "1", "model.root_grading": "1",
    "damping.retardation_time": "s", "damping.ratio": "1",
    "root.stiffness": "N m/rad", "root.damping": "N m s/rad",
    "loads.tip_moment": "N m",
}


def key_units(key: str) -> str:
    """The units of the dotted case ``key`` ("" when it has none: a kind, a flag, a count, or unknown).

    ``material.root.density`` and ``material.tip.density`` have those of ``material.density``;
    ``point_mass[i].mass`` (or ``point_mass.i.mass``) those of a point mass's keys.
    """
    if key in KEY_UNITS:
        return KEY_UNITS[key]
    parts = key.replace("[", ".").replace("]", "").split(".")
    if parts[0] == "material" and len(parts) == 3 and parts[1] in ("root", "tip"):
        return KEY_UNITS.get(f"material.{parts[2]}", "")
    if parts[0] == "point_mass":
        return {"position": "m", "mass": "kg", "moment_of_inertia": "kg m2", "offset": "m"}.get(parts[-1], "")
    return ""
