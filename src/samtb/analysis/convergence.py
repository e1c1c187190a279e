r"""``[model] modes = "auto"``: the number of assumed modes per field chosen for a stated accuracy.

The choice (docs/model.md §8.5) is made from cheap eigen-analyses, never from trial time runs:
at a speed :math:`\Omega` the coupled model (:func:`samtb.analysis.coupled.linearise` about the
steady state, with the case's point masses, hinge, loads and tables, through ``build``) is solved
for the sizes :data:`LADDER` (up to ``max_modes``). The *response-carrying* modes are

* every coupled mode whose frequency lies below the cutoff :math:`\omega_c = 10\cdot 2\pi/\tau`,
  :math:`\tau` the motion's time scale (:func:`motion_time_scale`): a smooth input of duration
  :math:`\tau` has negligible spectral content above ten times its fundamental, so the modes
  above it respond quasi-statically and only their static share matters, which the modes below
  and the axial mode carry; at least the lowest mode is always kept;
* plus the first axial (stretch-dominated) mode, which carries the centrifugal stretch.

The size :math:`N_i` is chosen when the largest relative change of those frequencies to the next
size :math:`N_{i+1}`, :math:`e_i = \max_k |\omega_k(N_{i+1}) - \omega_k(N_i)|/\omega_k(N_{i+1})`,
is below ``accuracy``. :math:`e_i` is the estimated discretisation error of the chosen size: with
the spectral convergence of the default basis :math:`\omega(N_{i+1})` is far closer to the limit
than :math:`\omega(N_i)`, so :math:`e_i` estimates the error of :math:`N_i` itself (not of the
coarser size, as the change from the previous size would). When no size reaches ``accuracy``
the largest, ``max_modes``, is used and :attr:`ModeChoice.reached` is false.

A model whose properties are not smooth inside the span — a property table with interior stations
(piecewise-linear properties, kinks in :math:`EI(s)`) or a point mass inside the span (a jump in the
shear force) — converges algebraically, not spectrally: a polynomial basis approximates a mode shape
whose third derivative jumps with an error :math:`\sim N^{-p}`. There the change to the next size is
not an upper bound of the error (measured on examples/nrel5mw_blade.toml: 4.4 times below the true error
at 20 modes), so the estimate is the tail of the algebraic sequence,
:math:`e_i = \delta_i / (1 - (N_i/N_{i+1})^p)`, :math:`\delta_i` the change, with the conservative order
:data:`ALGEBRAIC_ORDER` (:math:`p = 2`; measured :math:`p \approx 3` on the NREL 5-MW blade's first
edgewise frequency, 12 … 48 modes): the geometric sum of the changes still to come.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

__all__ = ["LADDER", "DEFAULT_ACCURACY", "DEFAULT_MAX_MODES", "AutoModes", "ModeChoice", "motion_time_scale",
           "cutoff_frequency", "tail_factor", "next_size", "smooth_model", "choose_modes", "choose_modes_for_frequencies", "converged_value"]

#: the sizes (modes per field) tried, smallest first; ``max_modes`` truncates (and ends) the ladder
LADDER = (4, 6, 8, 10, 12, 16, 20, 24, 28, 32, 40)
#: relative accuracy of the response-carrying frequencies (docs/case-files.md [model] accuracy)
DEFAULT_ACCURACY = 1e-4
#: the algebraic convergence order assumed for a model with interior kinks (module docstring): the error of a
#: size is its change to the next times 1 / (1 - (N_i / N_{i+1})^p)
ALGEBRAIC_ORDER = 2.0
#: the largest size tried (docs/case-files.md [model] max_modes)
DEFAULT_MAX_MODES = 24
#: the cutoff is CUTOFF_FACTOR times the fundamental 2 pi / tau of the motion
CUTOFF_FACTOR = 10.0
#: a mode is axial when more than this share of its kinetic energy is axial translation
AXIAL_SHARE = 0.5


@dataclass(frozen=True)
class AutoModes:
    """A request for ``[model] modes = "auto"``: relative ``accuracy`` in (0, 1), at most ``max_modes`` per field."""

    accuracy: float = DEFAULT_ACCURACY
    max_modes: int = DEFAULT_MAX_MODES
    #: after a time simulation, check the run against the next size (``[model] check``;
    #: :mod:`samtb.analysis.aposteriori`, docs/model.md §8.5 "After the run")
    check: bool = True


@dataclass(frozen=True)
class ModeChoice:
    """The outcome of the choice: ``modes`` per field, the ``estimated_error`` (relative) of that size.

    ``reached``: whether ``estimated_error <= accuracy``; ``speed`` [rad/s] and ``cutoff`` [rad/s] the
    speed and frequency cutoff of the eigen-analyses (cutoff ``inf`` for a frequency analysis);
    ``tracked`` the number of frequencies compared; ``history`` (size, change to the next size) pairs;
    ``wall_time`` [s] of the eigen-analyses.
    """

    modes: int
    estimated_error: float
    accuracy: float
    reached: bool
    speed: float
    cutoff: float
    tracked: int
    history: tuple
    wall_time: float
    #: relative change of the quasi-static tip response to hub acceleration to the next size (:func:`static_tip`;
    #: NaN for a frequency analysis or where it does not exist): the estimated error of the response's
    #: quasi-static share, which the frequencies do not see
    static_error: float = math.nan
    #: that quasi-static tip deflection per unit hub acceleration at the finer size [m s^2/rad]
    static_tip: float = math.nan
    #: the phase error [rad] the change of the vibrating modes' frequencies (those below the cutoff) to the
    #: next size accumulates over the simulated duration, max_k |d omega_k| T: a relative error of the
    #: vibration it affects (NaN without a duration)
    phase_error: float = math.nan

    def metadata(self) -> dict:
        """Result metadata (CSV comments, NetCDF attributes)."""
        out = {"modes_choice": "auto", "modes": self.modes, "modes_accuracy": self.accuracy,
               "modes_estimated_error": self.estimated_error, "modes_reached": int(self.reached)}
        if math.isfinite(self.static_error):
            out["modes_static_error"] = self.static_error
        if math.isfinite(self.phase_error):
            out["modes_phase_error"] = self.phase_error
        if math.isfinite(self.static_error) or math.isfinite(self.phase_error):
            out["modes_response_error"] = self.response_error
        return out

    @property
    def response_error(self) -> float:
        """The estimated relative error of the tip response: ``max(estimated_error, static_error, phase_error)``.

        The frequencies' change and the phase it accumulates carry the error of the vibrating part, the
        quasi-static tip response's change that of the modes above the cutoff (docs/model.md §8.5). Measured against refined runs
        (benchmarks/bench_auto_modes.py): Kane spin-up 4 rad/s, 4 modes 1.6e-4 (true 1.5e-4), 50 rad/s,
        12 modes 9.8e-4 (true 1.5e-3), 16 modes 5.7e-6 (true 8.2e-6); FGM wedge 4 and 6 modes 3.1e-4 and
        2.8e-5 (true 3.4e-4, 3.0e-5).
        """
        return max([self.estimated_error] + [e for e in (self.static_error, self.phase_error) if math.isfinite(e)])

    def describe(self) -> str:
        state = "" if self.reached else f" (NOT reached within max_modes = {self.history[-1][0]})"
        return (f"auto: {self.modes} modes/field, estimated discretisation error {self.estimated_error:.2g} "
                f"(accuracy {self.accuracy:.2g}){state}")

    def warning(self) -> str | None:
        """The one-line warning when the accuracy was not reached, else None."""
        if self.reached:
            return None
        return (f"samtb: warning: [model] accuracy = {self.accuracy:.3g} not reached within max_modes = "
                f"{self.modes}: estimated discretisation error {self.estimated_error:.3g}")


def motion_time_scale(motion, output_step: float) -> float:
    """The time scale tau [s] of a motion: its ramp, slew or pulse time, else ``output_step``.

    Spin-up: ``ramp_time``; slew (and a pd hub with a reference slew): ``slew_time``; a free hub with a
    torque pulse: the pulse duration; otherwise (constant speed, tables, a bare pd law) the output step,
    the finest time scale the result resolves.
    """
    for name in ("ramp_time", "slew_time", "duration"):
        value = getattr(motion, name, None)
        if isinstance(value, (int, float)) and value > 0 and math.isfinite(value):
            return float(value)
    torque = getattr(motion, "torque", None)
    value = getattr(torque, "duration", None)
    if isinstance(value, (int, float)) and value > 0:
        return float(value)
    return float(output_step)


def cutoff_frequency(tau: float) -> float:
    """:math:`\\omega_c = 10\\cdot 2\\pi/\\tau` [rad/s]."""
    return CUTOFF_FACTOR * 2.0 * math.pi / float(tau)


def next_size(modes: int) -> int | None:
    """The ladder size after ``modes`` (the smallest of :data:`LADDER` above it), None above the ladder: the
    size the a-posteriori check of a run compares with (:mod:`samtb.analysis.aposteriori`)."""
    larger = [n for n in LADDER if n > int(modes)]
    return larger[0] if larger else None


def _ladder(max_modes: int) -> list[int]:
    sizes = [n for n in LADDER if n < max_modes]
    return sizes + [int(max_modes)]


def _coupled(build: Callable, options, modes: int, speed: float):
    """The coupled modes at ``speed`` and the quasi-static tip response (:func:`static_tip`) of ``modes``."""
    from samtb.analysis.coupled import coupled_modes, linearise

    model = build(replace(options, modes=modes))
    lin = linearise(model, speed)
    return coupled_modes(lin), static_tip(model, lin)


def static_tip(model, lin) -> float:
    r"""The quasi-static tip deflection per unit hub acceleration [m s^2/rad] about the linearisation ``lin``.

    :math:`y_{tip} = J_y K^{-1} f`, :math:`f = -\mathcal M_{q\theta}(q_{ref})` the generalised force of a unit
    :math:`\ddot\theta` (the inertial load :math:`-\rho A x\ddot\theta` of the hub acceleration, which
    drives a spin-up or a slew), :math:`K` the tangent stiffness at the peak speed, :math:`J_y` the tip's
    transverse Jacobian. The modes above the cutoff respond to the motion quasi-statically; this is
    their share, and its change with the size is the error the frequencies do not see (measured: it
    equals the history error of the FGM wedge spin-up at 4 and 5 modes, 3.4e-4 and 9.6e-5). NaN when
    :math:`K` is singular (a free hinge at rest).
    """
    mass, _ = model.mass_and_bias(lin.q_ref, np.zeros_like(lin.q_ref), lin.speed)
    try:
        x = np.linalg.solve(lin.stiffness, -np.asarray(mass)[1:, 0])
    except np.linalg.LinAlgError:
        return math.nan
    value = float(model.tip_jacobian(lin.q_ref)[1] @ x)
    return value if math.isfinite(value) else math.nan


def _static_change(fine: float, coarse: float) -> float:
    """Relative change of the quasi-static tip response; 0 where it does not exist (NaN) or vanishes."""
    if not (math.isfinite(fine) and math.isfinite(coarse)) or fine == 0.0:
        return 0.0
    return abs(coarse - fine) / abs(fine)


def _tracked(s, cutoff: float) -> np.ndarray:
    """Indices of the response-carrying modes of ``s`` (:class:`CoupledModes`): below ``cutoff`` + first axial."""
    f = s.frequencies
    idx = set(np.flatnonzero((f < cutoff) & (f > 0)).tolist()) or {int(np.argmax(f > 0))}
    axial = np.flatnonzero(s.axial_participation > AXIAL_SHARE)
    if axial.size:
        idx.add(int(axial[0]))
    return np.array(sorted(idx))


def _change(fine: np.ndarray, coarse: np.ndarray) -> float:
    """max relative change, inf when the coarse set lacks frequencies."""
    if coarse.size < fine.size:
        return math.inf
    return float(np.max(np.abs(coarse[:fine.size] - fine) / np.abs(fine)))


def tail_factor(n_coarse: int, n_fine: int, smooth: bool) -> float:
    """The factor from the change of size ``n_coarse`` to ``n_fine`` to the estimated error of ``n_coarse``:
    1 for a smooth model (spectral convergence), 1 / (1 - (n_coarse/n_fine)^p) with p = ALGEBRAIC_ORDER for a
    model with interior kinks (module docstring)."""
    if smooth:
        return 1.0
    return 1.0 / (1.0 - (n_coarse / n_fine) ** ALGEBRAIC_ORDER)


def choose_modes(build: Callable, options, speed: float, tau: float, request: AutoModes,
                 duration: float | None = None, smooth: bool = True) -> ModeChoice:
    """Choose the modes per field for a time simulation (module docstring; docs/model.md §8.5).

    ``build(options)`` returns the case's :class:`~samtb.model.equations.Model` for ``options`` (only
    ``modes`` changes); ``speed`` [rad/s] the largest hub speed of the motion; ``tau`` [s] its time scale.
    The tracked set is taken at the finer size of each pair (a coarse basis may lack a mode).
    ``duration`` [s]: the simulated time, over which the vibrating modes' frequency changes accumulate a
    phase error (:attr:`ModeChoice.phase_error`, also held to ``accuracy``); None: not checked.
    ``smooth``: False for a model with interior kinks (algebraic convergence: :func:`tail_factor`).
    """
    start = time.perf_counter()
    cutoff = cutoff_frequency(tau)
    sizes = _ladder(request.max_modes)
    prev, prev_static = _coupled(build, options, sizes[0], speed)
    history, tracked, static_err, static = [], 1, math.inf, prev_static
    for n_coarse, n_fine in zip(sizes, sizes[1:]):
        fine, static = _coupled(build, options, n_fine, speed)
        idx = _tracked(fine, cutoff)
        tracked = idx.size
        # the coarse set: the same modes by rank in the coarse basis (ranks agree below the cutoff and for
        # the first axial mode while the basis resolves them; otherwise the change is large and refines)
        ic = _tracked(prev, cutoff)
        coarse = prev.frequencies[ic] if ic.size == idx.size else np.full(idx.size, np.inf)
        tail = tail_factor(n_coarse, n_fine, smooth)
        err = tail * _change(fine.frequencies[idx], coarse)
        static_err = tail * _static_change(static, prev_static)
        phase = tail * _phase(fine, prev, cutoff, duration)
        history.append((n_coarse, err))
        if err <= request.accuracy and static_err <= request.accuracy and not phase > request.accuracy:
            return ModeChoice(n_coarse, err, request.accuracy, True, float(speed), cutoff, tracked,
                              tuple(history), time.perf_counter() - start, static_err, static, phase)
        prev, prev_static = fine, static
    last = history[-1][1] if history else math.inf
    history.append((sizes[-1], last))
    return ModeChoice(sizes[-1], last, request.accuracy, False, float(speed), cutoff, tracked, tuple(history),
                      time.perf_counter() - start, static_err if history[:-1] else math.nan, static,
                      phase if history[:-1] else math.nan)


def _phase(fine, coarse, cutoff: float, duration: float | None) -> float:
    """max_k |omega_k(fine) - omega_k(coarse)| * duration [rad] over the modes below ``cutoff`` (ranks agree);
    NaN without a duration, inf when the coarse basis lacks one of them."""
    if duration is None:
        return math.nan
    f = fine.frequencies
    idx = np.flatnonzero((f < cutoff) & (f > 0))
    if not idx.size:
        return 0.0
    c = coarse.frequencies
    ic = np.flatnonzero((c < cutoff) & (c > 0))
    if ic.size < idx.size:
        return math.inf
    return float(np.max(np.abs(c[ic[:idx.size]] - f[idx])) * float(duration))


def choose_modes_for_frequencies(solve: Callable, speeds, count: int, request: AutoModes,
                                 smallest: int = 1, smooth: bool = True) -> ModeChoice:
    """Choose the modes per field so that each of the lowest ``count`` frequencies at each speed converges.

    ``solve(modes, speed)`` returns the frequencies (ascending) of the analysed model with ``modes`` per
    field at ``speed``; the size chosen is the smallest on the ladder whose change to the next is below
    ``accuracy`` for every reported frequency at every speed (one basis for the whole table).
    ``smallest``: the least admissible size (a basis must hold ``count`` modes); ``smooth`` as in
    :func:`choose_modes`.
    """
    start = time.perf_counter()
    speeds = [float(w) for w in np.atleast_1d(speeds)]
    sizes = [n for n in _ladder(request.max_modes) if n >= smallest] or [int(request.max_modes)]
    prev = [np.asarray(solve(sizes[0], w), float) for w in speeds]
    history = []
    for n_coarse, n_fine in zip(sizes, sizes[1:]):
        fine = [np.asarray(solve(n_fine, w), float) for w in speeds]
        err = tail_factor(n_coarse, n_fine, smooth) * max(
            _change(f[:count], p[:count]) if p.size >= count else math.inf for f, p in zip(fine, prev))
        history.append((n_coarse, err))
        if err <= request.accuracy:
            return ModeChoice(n_coarse, err, request.accuracy, True, max(speeds), math.inf, count,
                              tuple(history), time.perf_counter() - start)
        prev = fine
    last = history[-1][1] if history else math.inf
    history.append((sizes[-1], last))
    return ModeChoice(sizes[-1], last, request.accuracy, False, max(speeds), math.inf, count, tuple(history),
                      time.perf_counter() - start)


def smooth_model(beam, point_masses=()) -> bool:
    """False when the properties have kinks or steps inside the span (a property table with interior stations)
    or a point mass sits inside it (a jump of the shear force): such models converge algebraically in the
    number of modes (module docstring)."""
    stations = getattr(beam, "stations", None)
    if stations is not None and np.any((np.asarray(stations) > 0.0) & (np.asarray(stations) < 1.0)):
        return False
    return not any(pm.position < beam.length * (1.0 - 1e-12) for pm in point_masses)


def peak_speed(motion, duration: float) -> float:
    """The largest |hub speed| [rad/s] of a motion over [0, duration].

    A prescribed motion (``motion(t)`` gives angle, speed, acceleration) is sampled on 4001 points of
    [0, duration]; a free or pd hub (its speed is an outcome) gives its ``initial_speed`` (a pd hub also
    its reference's peak speed).
    """
    t = np.linspace(0.0, float(duration), 4001)
    if hasattr(motion, "reference"):          # pd hub: the reference it follows
        speeds = [abs(float(motion.reference(x)[1])) for x in t]
        return max(max(speeds), abs(float(getattr(motion, "initial_speed", 0.0))))
    if hasattr(motion, "initial_speed"):      # a free hub
        return abs(float(motion.initial_speed))
    return max(abs(float(motion(x)[1])) for x in t)


def converged_value(evaluate: Callable, request: AutoModes, smallest: int = 1) -> tuple[int, float]:
    """A load-time frequency of an ``"auto"`` case (the damping ratio's omega_k, a shaper's frequency)
    converged on the ladder: ``evaluate(modes)`` [any unit] at successive sizes until the relative change
    to the next size is <= ``accuracy``; returns (that next size, its value), the finer of the pair (its
    error is below the change). The last size when none converges (docs/model.md §8.5, item 8).

    These quantities are fixed when the case is read, before the choice of modes of the run (which
    depends on them: the shaper changes the motion), so they are converged on their own.
    """
    sizes = [n for n in _ladder(request.max_modes) if n >= smallest] or [int(request.max_modes)]
    prev = float(evaluate(sizes[0]))
    for n in sizes[1:]:
        value = float(evaluate(n))
        if abs(value - prev) <= request.accuracy * abs(value):
            return n, value
        prev = value
    return sizes[-1], prev

