r"""Building blocks of the figure studies: run specifications, curves, claims, thresholds.

A figure study (:mod:`samtb.reproduce.kane`, :mod:`samtb.reproduce.fgm`) is pure
computation: it builds the beams of the paper's figure, runs the simulations
(:func:`run`), and returns a :class:`Study` holding every curve, the summary
tables, and the paper's claims with verdicts *computed from the curves*
(:class:`Claim`). Drawing and writing are :mod:`samtb.reproduce.report`'s job.

Thresholds for the paper's qualitative words (module constants, used by every study):

* :data:`AGREE` = 1 %: two histories "agree" (are "basically the same") when
  :math:`\max_t|v_a - v_b| \le 0.01\,\max_t|v_b|`. On a printed figure of the
  paper's size a line is about 0.5–1 % of the axis range thick, so a smaller
  difference cannot be seen; this is what "the curves coincide" can mean.
* :data:`CLEAR` = 5 %: two histories are "clearly different" when the largest
  difference reaches 5 % of the peak (several line widths).
* :data:`CONVERGED` = 1e-3: a modal solution is converged when adding modes
  changes the tip history by at most 0.1 % of its peak (ten times below :data:`AGREE`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from samtb.common.errors import CaseError
from samtb.model.beam import Beam, Hub
from samtb.model.equations import ModelOptions, build_model
from samtb.model.materials import Homogeneous, PowerLaw
from samtb.model.sections import TaperedSection
from samtb.reproduce.texts import fmt, pct, texts
from samtb.solve.integrate import SimulationError, Tolerances, simulate_model

__all__ = [
    "AGREE", "CLEAR", "CONVERGED", "RunSpec", "Curve", "Claim", "Table", "Panel", "Study", "StudyOptions",
    "run", "max_rel_diff", "peak", "kane_beam", "wedge_beam", "ALUMINIUM", "CERAMIC", "Recorder",
    "Crosscheck", "exudyn_crosscheck", "crosscheck_table", "fmt", "pct", "converged_modes",
]

AGREE = 0.01
CLEAR = 0.05
CONVERGED = 1e-3

#: Paper section 2.1: aluminium (rho_a as printed: 2027 kg/m^3; aluminium is usually 2700) and ceramic.
ALUMINIUM = Homogeneous(density=2027.0, youngs_modulus=70e9, poisson_ratio=0.3)
CERAMIC = Homogeneous(density=5700.0, youngs_modulus=200e9, poisson_ratio=0.3)


def kane_beam() -> Beam:
    """The slender uniform beam of Fig. 3 (Kane, Ryan & Banerjee 1987): l = 8 m, A = 7.297e-5 m², I = 8.219e-9 m⁴,
    ρ = 2767 kg/m³, E = 68.95 GPa (ν = 0.3, κ = 5/6)."""
    return Beam(8.0, TaperedSection(7.297e-5, 8.219e-9), Homogeneous(2767.0, 6.895e10, 0.3), 5.0 / 6.0)


def wedge_beam(area: float, second_moment: float, *, rh: float = 0.4, rb: float = 0.2, in_plane: str = "Rh",
               case: int = 2, index: float = 1.0, aluminium: Homogeneous = ALUMINIUM,
               length: float = 4.0) -> Beam:
    """The FGM wedge of Figs. 4–9: l = 4 m, root section (A0, I0), taper ratios Rh (height), Rb (width).

    ``in_plane`` names the paper's ratio whose dimension lies in the plane of bending (cubed in I):
    "Rh" gives ``depth_ratio = Rh, width_ratio = Rb``; "Rb" the reverse (docs/model.md §4).
    ``case`` 1: aluminium root, ceramic tip; case 2: ceramic root, aluminium tip (eq. 24 as printed);
    power-law index N = ``index``.
    """
    if in_plane not in ("Rh", "Rb"):
        raise CaseError("in_plane", in_plane, "must be 'Rh' or 'Rb'")
    depth, width = (rh, rb) if in_plane == "Rh" else (rb, rh)
    root, tip = (aluminium, CERAMIC) if case == 1 else (CERAMIC, aluminium)
    return Beam(length, TaperedSection(area, second_moment, depth, width), PowerLaw(root, tip, index), 5.0 / 6.0)


@dataclass(frozen=True)
class StudyOptions:
    """How much of a study to compute.

    ``quick``: a coarse output step (``quick_step``), no mode-convergence scans, no
    sensitivity runs and no Exudyn cross-check: for CI and a first look.
    ``crosscheck``: run the Exudyn truth model where a study has one (needs ``exudyn``).
    ``output_step`` [s]: sampling of every history (default 0.05 s, 0.2 s when quick).
    """

    quick: bool = False
    crosscheck: bool = True
    output_step: float | None = None
    quick_step: float = 0.2

    @property
    def step(self) -> float:
        if self.output_step is not None:
            return float(self.output_step)
        return self.quick_step if self.quick else 0.05

    @property
    def sensitivity(self) -> bool:
        return not self.quick

    @property
    def exudyn(self) -> bool:
        return self.crosscheck and not self.quick


@dataclass(frozen=True)
class RunSpec:
    """One simulation of a study: beam, hub, model options, motion, duration [s]; ``params`` are reported."""

    key: str
    label: str
    beam: Beam
    options: ModelOptions
    motion: object
    duration: float
    hub: Hub = Hub()
    params: dict = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Curve:
    """A computed tip history: ``t`` [s], ``v_tip``, ``u_tip`` [m] (floating frame, docs/model.md §1).

    ``status`` is "ok" or "diverged" (then the history stops at ``t[-1]`` and
    ``message`` says why); ``source`` is "samtb" or "exudyn".
    """

    key: str
    label: str
    t: np.ndarray
    v_tip: np.ndarray
    u_tip: np.ndarray
    params: dict
    status: str = "ok"
    message: str = ""
    wall_time: float = 0.0
    steps: int = 0
    source: str = "samtb"

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def peak_v(self) -> float:
        """max_t |v_tip| [m]."""
        return float(np.max(np.abs(self.v_tip))) if self.v_tip.size else math.nan

    @property
    def peak_u(self) -> float:
        """max_t |u_tip| [m]."""
        return float(np.max(np.abs(self.u_tip))) if self.u_tip.size else math.nan

    @property
    def t_peak(self) -> float:
        return float(self.t[int(np.argmax(np.abs(self.v_tip)))]) if self.v_tip.size else math.nan

    def summary(self) -> dict:
        row = {"curve": self.key, "label": self.label, "source": self.source, "status": self.status}
        row.update(self.params)
        row.update(peak_v=self.peak_v, t_peak=self.t_peak, v_at_peak=float(self.v_tip[np.argmax(np.abs(self.v_tip))])
                   if self.v_tip.size else math.nan,
                   peak_u=self.peak_u, t_end=float(self.t[-1]) if self.t.size else math.nan,
                   wall_time=self.wall_time, steps=self.steps, message=self.message)
        return row


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and what our numbers say about it.

    ``verdict``: "holds", "partly holds", "does not hold" or "not checked";
    ``evidence``: one markdown paragraph with the measured numbers; ``numbers``: the same, machine-readable.
    """

    figure: str
    statement: str
    verdict: str
    evidence: str
    numbers: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Table:
    """A summary table of a study: ``rows`` are dicts with the keys of ``columns``."""

    title: str
    columns: tuple[str, ...]
    rows: tuple[dict, ...]
    note: str = ""


@dataclass(frozen=True)
class Panel:
    """One axes of the figure: the curves it shows (keys), the quantity ("v_tip" or "u_tip"), a title."""

    title: str
    curves: tuple[str, ...]
    quantity: str = "v_tip"
    styles: dict = field(default_factory=dict)     # curve key -> matplotlib keyword dict
    ylim_from: tuple[str, ...] = ()                # curves that set the y range (others may leave it)


@dataclass
class Study:
    """Everything a figure study computed: curves, panels (layout), tables, claims, cross-checks, notes."""

    name: str
    title: str
    paper: str                        # what the paper shows and claims (one paragraph)
    parameters: list[str]             # markdown bullets: the parameters used
    choices: list[str]                # markdown bullets: what the paper leaves out, our choice and why
    curves: dict[str, Curve] = field(default_factory=dict)
    panels: list[Panel] = field(default_factory=list)
    layout: tuple[int, int] = (1, 1)
    sharey: bool = False
    tables: list[Table] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    crosschecks: list = field(default_factory=list)
    wall_time: float = 0.0
    quick: bool = False

    def add(self, curve: Curve) -> Curve:
        self.curves[curve.key] = curve
        return curve


class Recorder:
    """Runs specs for one study, adds the curves and reports progress (``progress(text)``)."""

    def __init__(self, study: Study, options: StudyOptions, progress: Callable[[str], None] | None = None):
        self.study, self.options = study, options
        self.progress = progress
        self.start = time.perf_counter()

    def say(self, text: str) -> None:
        if self.progress is not None:
            self.progress(f"{self.study.name}: {text} [{time.perf_counter() - self.start:.0f} s]")

    def run(self, spec: RunSpec) -> Curve:
        curve = run(spec, self.options.step)
        self.study.add(curve)
        state = "" if curve.ok else f" - {curve.status} at t = {curve.t[-1]:.3g} s"
        self.say(f"{spec.label}: {curve.wall_time:.1f} s{state}")
        return curve

    def finish(self) -> Study:
        self.study.wall_time = time.perf_counter() - self.start
        self.study.quick = self.options.quick
        return self.study


def run(spec: RunSpec, output_step: float, tolerances: Tolerances = Tolerances()) -> Curve:
    """Simulate ``spec`` sampled every ``output_step`` s; a diverging run gives a curve with status "diverged"."""
    start = time.perf_counter()
    model = build_model(spec.beam, spec.hub, spec.options)
    params = dict(spec.params)
    params.setdefault("theory", spec.options.theory)
    params.setdefault("modes", spec.options.modes)
    params.setdefault("basis", spec.options.basis)
    params.setdefault("rotary_inertia", int(spec.options.rotary_inertia))
    status, message = "ok", ""
    try:
        with np.errstate(all="ignore"):
            result = simulate_model(model, spec.motion, spec.duration, output_step, tolerances=tolerances)
    except SimulationError as exc:
        result = exc.result
        status, message = "diverged", str(exc)
        if result is None or result.t.size == 0:
            raise
        good = result.finite_length()
        result = result.head(good)
    return Curve(spec.key, spec.label, np.asarray(result.t), np.asarray(result.v_tip), np.asarray(result.u_tip),
                 params, status, message, time.perf_counter() - start, result.stats.steps)


#: the choices of :func:`converged_modes` made in this process (eigen-analyses only, but a figure asks for the
#: same model many times: once per comparison model and again in the tests)
_CONVERGED: dict = {}


def converged_modes(beam: Beam, hub: Hub, options: ModelOptions, motion, duration: float, output_step: float):
    """The automatic choice of modes (``[model] modes = "auto"``, default accuracy 1e-4; docs/model.md §8.5) for a run.

    :func:`samtb.analysis.convergence.choose_modes` on ``build_model(beam, hub, options)`` at the motion's peak
    speed over ``duration``, with the cutoff of its time scale and the phase check over ``duration``: the size
    whose estimated error of the tip response (frequencies, quasi-static share, accumulated phase) is below
    the accuracy. Returns the :class:`~samtb.analysis.convergence.ModeChoice` (``.modes``, ``.response_error``);
    cached per process on its inputs. Every reproduced figure runs on this choice unless it reproduces the
    paper's own choice of modes (Fig. 7's 3, 5 and 10, Fig. 3's 3 sine modes; issue 14 item 4).
    """
    import pickle

    from samtb.analysis.convergence import AutoModes, choose_run_modes, smooth_model

    key = pickle.dumps((beam, hub, replace(options, modes=1), motion, float(duration), float(output_step)), protocol=4)
    if key not in _CONVERGED:   # the reproduced runs have no loads and start from rest: hub-driven only
        _CONVERGED[key] = choose_run_modes(lambda o: build_model(beam, hub, o), options, motion, duration,
                                           output_step, AutoModes(), smooth=smooth_model(beam))
    return _CONVERGED[key]


def max_rel_diff(a: Curve, b: Curve, quantity: str = "v_tip") -> float:
    r""":math:`\max_t |a - b| / \max_t |b|` over the times both curves cover (``b`` is the reference)."""
    n = min(a.t.size, b.t.size)
    if n == 0:
        return math.nan
    if not np.allclose(a.t[:n], b.t[:n]):
        raise CaseError("b", b.key, f"is not sampled at the times of curve {a.key!r}")
    x, y = getattr(a, quantity)[:n], getattr(b, quantity)[:n]
    ref = float(np.max(np.abs(y)))
    return float(np.max(np.abs(x - y))) / ref if ref > 0 else math.inf


def peak(curve: Curve, quantity: str = "v_tip") -> float:
    """max_t |quantity| of ``curve``."""
    return curve.peak_v if quantity == "v_tip" else curve.peak_u


@dataclass(frozen=True)
class Crosscheck:
    """A SAMTB curve against the converged Exudyn truth (:func:`samtb.analysis.crosscheck.converged_history`).

    ``max_abs`` [m], ``rms`` [m] and ``rel_max`` (= max_abs / max |v_samtb|) of v_tip (and of u_tip with
    ``u_``), the Exudyn refinement (``levels``: elements, step, change) and its estimated discretisation
    error (the last change / 3 for its O(h²) convergence).
    """

    samtb: str
    exudyn: str
    label: str
    max_abs: float
    rms: float
    rel_max: float
    u_max_abs: float
    u_rel_max: float
    converged: bool
    elements: int
    step: float
    exudyn_error: float
    refinement: str
    wall_time: float

    def row(self) -> dict:
        return {"case": self.label, "samtb_curve": self.samtb, "exudyn_curve": self.exudyn,
                "exudyn_elements": self.elements, "exudyn_step": self.step, "exudyn_converged": int(self.converged),
                "exudyn_error_estimate": self.exudyn_error, "max_abs_dv": self.max_abs, "rms_dv": self.rms,
                "rel_max_dv": self.rel_max, "max_abs_du": self.u_max_abs, "rel_max_du": self.u_rel_max,
                "exudyn_wall_time": self.wall_time}


def exudyn_crosscheck(rec: Recorder, reference: Curve, key: str, label: str, beam: Beam, hub: Hub, motion,
                      duration: float, *, elements: int = 16, step: float = 2e-3, tolerance: float = 5e-4,
                      max_levels: int = 4, rotary_inertia: bool = True) -> Crosscheck | None:
    """Run the converged Exudyn model of ``beam`` and compare it with ``reference`` (a SAMTB curve).

    Returns ``None`` (and records a note) when exudyn is not importable.
    """
    from samtb.analysis import crosscheck as xc

    if not xc.exudyn_available():
        rec.study.notes.append(f"Exudyn cross-check of {label} skipped: {xc.EXUDYN_MISSING}.")
        return None
    start = time.perf_counter()
    hist, record = xc.converged_history(beam, hub, motion, duration, rec.options.step, elements=elements, step=step,
                                        tolerance=tolerance, max_levels=max_levels, rotary_inertia=rotary_inertia)
    wall = time.perf_counter() - start
    curve = Curve(key, f"Exudyn GE beam ({hist.elements} el.)", np.asarray(hist.t), np.asarray(hist.v_tip),
                  np.asarray(hist.u_tip), {"elements": hist.elements, "step": hist.step,
                                           "rotary_inertia": int(rotary_inertia)},
                  wall_time=wall, steps=hist.steps, source="exudyn")
    rec.study.add(curve)
    cv = xc.compare(reference.t, reference.v_tip, hist.t, hist.v_tip)
    cu = xc.compare(reference.t, reference.u_tip, hist.t, hist.u_tip)
    last = record.levels[-1]
    err = last.change / 3.0 if math.isfinite(last.change) else math.nan
    rec.say(f"Exudyn {label}: {hist.elements} elements, step {hist.step:g} s, max|dv| = {cv['max_abs']:.3g} m "
            f"({wall:.1f} s)")
    check = Crosscheck(reference.key, key, label, cv["max_abs"], cv["rms"], cv["rel_max"], cu["max_abs"],
                       cu["rel_max"], record.converged, hist.elements, hist.step, err, record.table(), wall)
    rec.study.crosschecks.append(check)
    return check


def crosscheck_table(checks) -> Table:
    """The table of the Exudyn cross-checks ``checks`` (``None`` entries, checks not run, are left out)."""
    rows = tuple(c.row() for c in checks if c is not None)
    cols = ("case", "samtb_curve", "exudyn_curve", "exudyn_elements", "exudyn_step", "exudyn_converged",
            "exudyn_error_estimate", "max_abs_dv", "rms_dv", "rel_max_dv", "max_abs_du", "rel_max_du",
            "exudyn_wall_time")
    text = texts("common")
    return Table(text.fill("crosscheck.title"), cols, rows, text.fill("crosscheck.note"))
