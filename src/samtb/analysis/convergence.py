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

The size :math:`N_i` is chosen when the largest relative change of those frequencies to the size it is
compared with, :math:`N_{i+1}` = :func:`next_size` (the smallest ladder size at least two above), :math:`e_i = \max_k |\omega_k(N_{i+1}) - \omega_k(N_i)|/\omega_k(N_{i+1})`,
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

The phase bound. A vibrating mode whose frequency changes by :math:`\delta\omega_k` to the compared size
drifts in phase by :math:`\delta\omega_k T` over the duration :math:`T`; the tip error this causes is that phase
times the mode's *vibration* amplitude, not times the peak response. Unweighted (:func:`_phase`), the bound is
:math:`\max_k |\delta\omega_k| T` over the modes below the cutoff, as if each vibrated at the size of the peak.
For a prescribed hub motion that starts in equilibrium, with no loads or only constant ones, the hub
acceleration :math:`\ddot\theta(t)` and the loads turning with the hub angle (gravity, an inertial force: in the
floating frame :math:`Q_0 + A\cos\theta + B\sin\theta`, :func:`modal_forcing`) are the only excitations, and the
bound is weighted (:func:`_weighted_phase`): :math:`\max_k r_k w_k \min(2, |\delta\omega_k| T)` over every
undamped mode, :math:`r_k` the mode's share of the quasi-static tip response (:attr:`ModalForcing.participation`; with
loads, of its peak over the motion) and :math:`w_k` the free vibration the excitation leaves in a single mode of
that frequency over its quasi-static peak (:func:`vibration_share`, :meth:`Excitation.mode_shares`, from the
exact split of Duhamel's integral): small for a motion slow against the mode (Kane's 15 s spin-up on its
3.3 rad/s mode: :math:`w_1 \approx 0.016`; gravity on a blade turning at :math:`\Omega` in a mode at
:math:`\omega`: about :math:`\Omega^2/\omega^2`), about 1 for an abrupt one; a mode fully out of phase errs by
at most twice its amplitude. Anything else that excites vibration — a load with a time table, a feedback or
free hub, a start out of equilibrium — gets the unweighted bound. The after-run check
(:mod:`samtb.analysis.aposteriori`) measures the drift the run actually has.
"""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from samtb.model.motion import sample

__all__ = ["LADDER", "DEFAULT_ACCURACY", "DEFAULT_MAX_MODES", "AutoModes", "ModeChoice", "motion_time_scale", "hub_samples", "choose_run_modes",
           "cutoff_frequency", "tail_factor", "vibration_share", "Excitation", "next_size", "smooth_model", "choose_modes", "choose_modes_for_frequencies", "converged_value"]

#: the sizes (modes per field) tried, smallest first; ``max_modes`` truncates (and ends) the ladder. Every size
#: from 3 to 6: the examples' converged sizes lie there (3 for the robot arm, 5 for the Kane spin-up at 4 rad/s),
#: and a step of one mode costs a run less than the 20 % that skipping to the next even size would
LADDER = (3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 28, 32, 40)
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


@dataclass(frozen=True, eq=False)
class Excitation:
    """The hub acceleration ``accel`` [rad/s^2] of a prescribed ``motion`` at the evenly spaced times ``t`` [s]
    (from 0), and its angle ``angle`` [rad]: the excitations of a run that starts in equilibrium (module
    docstring, the phase bound) — the hub acceleration, and the constant loads (gravity, fixed forces), which
    turn with the angle in the floating frame. :meth:`shares` and :meth:`mode_shares` resample the motion where
    a frequency needs finer samples (:data:`FILON_MAX`), with at most :data:`MAX_MOTION_SAMPLES` samples: over
    the span where the acceleration is nonzero for the hub acceleration alone (the free vibration does not
    change after the input ends), over the whole duration with loads."""

    t: np.ndarray
    accel: np.ndarray
    motion: object = None
    #: the continuous derivatives of ``accel`` (the motion's ``acceleration_smoothness``; 0 unless it says)
    smoothness: int = 0
    #: the hub angle at ``t`` (None: not sampled; :meth:`mode_shares` needs it when loads act)
    angle: np.ndarray | None = None
    _resampled: dict = field(default_factory=dict, repr=False, compare=False)

    def _samples(self, omegas: np.ndarray, whole: bool = False):
        """(t, accel, angle) resampled for the highest of ``omegas`` the most samples resolve (module docstring
        of :class:`Excitation`); the given samples when they suffice or there is no motion to resample."""
        t, accel, angle = self.t, self.accel, self.angle
        if self.motion is None or not omegas.size or float(np.max(omegas)) * (t[1] - t[0]) <= FILON_MAX:
            return t, accel, angle
        nonzero = np.flatnonzero(accel != 0.0)
        if whole:
            end = float(t[-1])
        else:
            end = float(t[min(nonzero[-1] + 1, t.size - 1)]) if nonzero.size else float(t[-1])
        # resample for the frequencies the most samples resolve; the others keep the bound
        reach = omegas[omegas * end / (MAX_MOTION_SAMPLES - 1) <= FILON_MAX]
        count = int(math.ceil(float(np.max(reach)) * end / FILON_MAX)) + 1 if reach.size else 0
        if end > 0.0 and count > t.size * end / t[-1]:
            if count not in self._resampled:
                fine = np.linspace(0.0, end, count)
                hist = sample(self.motion, fine)
                self._resampled[count] = (fine, hist[:, 2].copy(), hist[:, 0].copy())
            return self._resampled[count]
        return t, accel, angle

    def shares(self, omegas) -> np.ndarray:
        """:func:`vibration_share` of this excitation at ``omegas`` [rad/s]."""
        omegas = np.asarray(omegas, float)
        t, accel, _ = self._samples(omegas)
        return vibration_share(t, accel, omegas, smoothness=self.smoothness)

    def bound(self, omegas) -> np.ndarray:
        """The bound of :func:`vibration_share` alone (cheaper; no integration)."""
        return vibration_share(self.t, self.accel, omegas, exact=False, smoothness=self.smoothness)

    def mode_shares(self, omegas, hub, load_cos, load_sin, exact: bool = True) -> np.ndarray:
        r"""The free vibration of each mode over its quasi-static peak, for the modal force
        :math:`F_k(t) = h_k\ddot\theta(t) + c_k\cos\theta(t) + s_k\sin\theta(t)` (``hub``, ``load_cos``,
        ``load_sin``: the modes' coefficients, one per frequency in ``omegas``) from a start in equilibrium
        under the loads:

        .. math::

            w_k = \frac{\max_t|a_k(t) - e^{i\omega_k t}L_k(0) - L_k''(t)/\omega_k^2|}{\max_t|F_k(t) - L_k(0)|},

        :math:`L_k = c_k\cos\theta + s_k\sin\theta` the load part (its value at the start is balanced by the
        initial state, :func:`samtb.solve.integrate.starting_state`; the hub acceleration's is not), :math:`a_k`
        the amplitude of :func:`vibration_share` (linear in F) and the load's slow part taken to second order,
        :math:`L_k - L_k''/\omega_k^2` (a load turning at the hub speed forces its mode there). ``exact``
        False: the bound alone, by the triangle inequality over the three histories, each with the bound of
        :func:`vibration_share` (the load histories without the start's term; they are as smooth as the hub
        acceleration, twice more, capped at 2). Without loads (``load_cos`` = ``load_sin`` = 0) this is
        :meth:`shares` (:meth:`bound`)."""
        omegas = np.asarray(omegas, float)
        hub, load_cos, load_sin = (np.asarray(x, float) for x in (hub, load_cos, load_sin))
        if not (np.any(load_cos) or np.any(load_sin)):
            return self.shares(omegas) if exact else self.bound(omegas)
        if self.angle is None:
            raise ValueError("Excitation.mode_shares: loads need the hub angle samples (angle=None)")
        t, accel, angle = self._samples(omegas, whole=True) if exact else (self.t, self.accel, self.angle)
        cos, sin = np.cos(angle), np.sin(angle)
        forcing = hub[:, None] * accel + load_cos[:, None] * cos + load_sin[:, None] * sin
        start = load_cos * cos[0] + load_sin * sin[0]
        peak = np.max(np.abs(forcing - start[:, None]), axis=1)
        smooth_load = min(self.smoothness + 2, 2)
        bound = (np.abs(hub) * _amplitude_bound(t, accel, omegas, self.smoothness)
                 + np.abs(load_cos) * _amplitude_bound(t, cos, omegas, smooth_load, equilibrium=True)
                 + np.abs(load_sin) * _amplitude_bound(t, sin, omegas, smooth_load, equilibrium=True))
        out = np.ones(omegas.size)
        good = peak > 0.0
        out[good] = bound[good] / peak[good]
        use = good & (omegas * (t[1] - t[0]) <= FILON_MAX) & (omegas > 0) & bool(exact)
        if np.any(use):
            w = omegas[use]
            # the loads' slow part to second order, L - L''/omega^2: a load that turns with the hub forces its
            # mode at the hub speed, and the first-order split would count a forced Omega^2/omega^2 as free
            curv_cos, curv_sin = np.gradient(np.gradient(cos, t), t), np.gradient(np.gradient(sin, t), t)
            curvature = load_cos[use, None] * curv_cos + load_sin[use, None] * curv_sin
            a = (hub[use, None] * _free_amplitude(t, accel, w) + load_cos[use, None] * _free_amplitude(t, cos, w)
                 + load_sin[use, None] * _free_amplitude(t, sin, w) - np.exp(1j * w[:, None] * t) * start[use, None]
                 - curvature / w[:, None] ** 2)
            out[use] = np.minimum(np.max(np.abs(a), axis=1) / peak[use], out[use])
        return out


#: Gauss-Legendre rule on [0, 1] for the Filon moments of :func:`vibration_share` (exact to round-off for
#: omega h <= FILON_MAX)
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(48)
_GL_NODES, _GL_WEIGHTS = 0.5 * (_GL_NODES + 1.0), 0.5 * _GL_WEIGHTS
#: the largest omega h (samples' step h) at which :func:`vibration_share` integrates; above, the bound. At 0.5 the
#: integrated share of a spin-up is within 0.2 % of the closed form (tests/analysis/test_vibration_share.py);
#: beyond, the interpolant smooths the jumps of F'' that ring the mode (1.5 % at omega h = 1, 25 % low at 3)
FILON_MAX = 0.5
#: the most samples :meth:`Excitation.shares` evaluates a motion on (about 6 ms)
MAX_MOTION_SAMPLES = 8001


def vibration_share(t, accel, omega, exact: bool = True, smoothness: int = 0) -> np.ndarray:
    r"""The free vibration a hub acceleration leaves in a mode of frequency ``omega``, over its quasi-static peak.

    For :math:`\ddot\eta + \omega^2\eta = -bF(t)` from rest, integration by parts of Duhamel's integral splits
    :math:`\eta` exactly into a slowly varying part, :math:`-(b/\omega^2)(F + \ldots)`, and a free vibration of
    amplitude :math:`(b/\omega^2)|a(t)|`,

    .. math::

        a(t) = F(t) - \tfrac{i}{\omega}F'(t) + i\omega e^{i\omega t}\int_0^t F e^{-i\omega s}ds
             = F(0) - \tfrac{i}{\omega}F'(0) - \tfrac{i}{\omega}e^{i\omega t}\int_0^t e^{-i\omega s}\,dF'(s)

    (the term :math:`-iF'/\omega` removes the first slow correction, which does not oscillate). Integrating
    by parts as often as F's ``smoothness`` s (its continuous derivatives) allows bounds it at any frequency,

    .. math::

        |a| \le \sum_{j<s}\frac{|F^{(j)}(0)|}{\omega^j} + \frac{|F^{(s)}(0)| + \mathrm{TV}(F^{(s)})}{\omega^s},
        \qquad s \le 2,

    :math:`\mathrm{TV}` the total variation (jumps included) from the samples' finite differences, reliable
    because :math:`F^{(s-1)}` is continuous: a spin-up (s = 2) leaves :math:`O(\omega^{-2})`, a cycloidal slew
    (s = 1, its rate jumps) :math:`O(\omega^{-1})`, a bang-bang slew (s = 0, F jumps) rings at full size.

    Returns :math:`w = \max_t|a|/\max_t|F|`. With ``exact`` the integral is Filon's: F between
    samples the cubic Hermite interpolant of F and F' (F' by finite differences), integrated against
    :math:`e^{-i\omega s}` exactly (moments by a 48-point Gauss rule), accurate to 0.2 % up to
    :math:`\omega h \le` :data:`FILON_MAX` (h the samples' step) — a slow input leaves a free vibration far
    below its quasi-static size, which this resolves (Kane's 15 s spin-up: :math:`w = 4.9\cdot10^{-5}` at
    60 rad/s, the asymptotic :math:`(2\pi/\tau)^2/\omega^2`); capped by the bound, which alone is used above.
    1 when :math:`F \equiv 0` (any vibration then comes from elsewhere: no weighting) or ``omega`` is not
    positive. It may exceed 1: a step of F rings at its quasi-static size. ``omega`` a float or an array (the
    result has its shape).
    """
    t = np.asarray(t, float)
    f = np.asarray(accel, float)
    w = np.atleast_1d(np.asarray(omega, float))
    out = np.ones(w.shape)
    peak = float(np.max(np.abs(f))) if f.size else 0.0
    if not peak > 0.0 or f.size < 3:
        return out if np.ndim(omega) else float(out[0])
    h = float(t[1] - t[0])
    good = (w > 0) & np.isfinite(w)
    out[good] = _amplitude_bound(t, f, w[good], smoothness) / peak
    use = good & (w * h <= FILON_MAX) & bool(exact)
    if np.any(use):
        a = np.abs(_free_amplitude(t, f, w[use]))
        out[use] = np.minimum(np.max(a, axis=1) / peak, out[use])
    return out if np.ndim(omega) else float(out[0])


def _amplitude_bound(t, f, omegas, smoothness: int, equilibrium: bool = False) -> np.ndarray:
    r"""The bound of :math:`\max_t|a|` of :func:`vibration_share` (not divided by the peak) at ``omegas`` > 0,
    :math:`\sum_{j<s}|F^{(j)}(0)|/\omega^j + (|F^{(s)}(0)| + \mathrm{TV}(F^{(s)}))/\omega^s`; ``equilibrium``:
    from a start in equilibrium under :math:`F(0)`, whose term :math:`|F(0)|` then drops (for s >= 1)."""
    order = min(max(int(smoothness), 0), 2)
    d1 = np.gradient(f, t)
    derivs = [f, d1, np.gradient(d1, t)][: order + 1]
    w = np.asarray(omegas, float)
    first = 1 if equilibrium and order >= 1 else 0
    bound = sum(abs(d[0]) / w**j for j, d in enumerate(derivs[:-1]) if j >= first)
    return bound + (abs(derivs[-1][0]) + float(np.sum(np.abs(np.diff(derivs[-1]))))) / w**order


def _free_amplitude(t, f, omegas) -> np.ndarray:
    r"""The complex amplitude :math:`a(t) = F - iF'/\omega + i\omega e^{i\omega t}\int_0^t F e^{-i\omega s}ds`
    of :func:`vibration_share` at the samples ``t`` (shape (omegas, t)): Filon's integral on the cubic Hermite
    interpolant of F and F' (F' by finite differences), exact moments by the 48-point Gauss rule; for
    :math:`\omega h \le` :data:`FILON_MAX`."""
    h = float(t[1] - t[0])
    d1 = np.gradient(f, t)
    we = np.asarray(omegas, float)[:, None]
    u = _GL_NODES
    e = np.exp(-1j * (we * h) * u) * _GL_WEIGHTS                  # (n_omega, 48)
    h00, h10 = e @ (2 * u**3 - 3 * u**2 + 1), e @ (u**3 - 2 * u**2 + u)
    h01, h11 = e @ (-2 * u**3 + 3 * u**2), e @ (u**3 - u**2)
    piece = (h * np.exp(-1j * we * t[:-1])
             * (f[:-1] * h00[:, None] + h * d1[:-1] * h10[:, None] + f[1:] * h01[:, None] + h * d1[1:] * h11[:, None]))
    integral = np.concatenate([np.zeros((we.shape[0], 1)), np.cumsum(piece, axis=1)], axis=1)
    return f - 1j * d1 / we + 1j * we * np.exp(1j * we * t) * integral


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
    #: the highest frequency [rad/s] of the finer size whose free vibration (share of the quasi-static tip
    #: response times :func:`vibration_share`) reaches ``accuracy`` in a hub-driven run, 0 if none (the response
    #: is quasi-static at that level); NaN where not known (loads, a pd or free hub): the samples of the
    #: after-run check resolve it (:func:`samtb.analysis.aposteriori.residual_check`)
    vibration_frequency: float = math.nan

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


#: a size is compared with the smallest ladder size at least this much larger (:func:`next_size`)
STEP = 2


def next_size(modes: int, sizes=None) -> int | None:
    """The size ``modes`` is compared with: the smallest of ``sizes`` (default :data:`LADDER`) at least
    :data:`STEP` = 2 above it, None if there is none. Two, not one: a field's polynomial basis refines a mode
    in pairs of shapes, and one more shape can leave a frequency on a plateau (measured on
    examples/articulated_blade.toml, the axial mode at 20 rad/s: 4.4e-8, 5.4e-8, 4.1e-8, 7.4e-9 off at 5, 6, 7
    and 8 modes, so 5 against 6 would claim 9e-9). Also the size the a-posteriori check of a run compares
    with (:mod:`samtb.analysis.aposteriori`)."""
    larger = [n for n in (LADDER if sizes is None else sizes) if n >= int(modes) + STEP]
    return larger[0] if larger else None


def _ladder(max_modes: int) -> list[int]:
    sizes = [n for n in LADDER if n < max_modes]
    return sizes + [int(max_modes)]


#: the eigen-analyses of :func:`_coupled` made in this process, per model (weakly: a model no one holds takes its
#: entries with it; ``api`` keeps the models it builds) and speed: the cases of a sweep that share the model and
#: the peak speed (a sweep of the ramp time, the duration, the tolerances, a PD gain; not of the damping, which
#: changes the model) make them once
_ANALYSES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _coupled(build: Callable, options, modes: int, speed: float):
    """The coupled modes at ``speed``, the quasi-static tip response (:func:`static_tip`) and the modal
    forcing of the undamped modes (:func:`modal_forcing`) of ``modes`` (remembered per model and speed,
    :data:`_ANALYSES`: they depend on nothing else)."""
    from samtb.analysis.coupled import coupled_modes, linearise

    model = build(replace(options, modes=modes))
    per_speed = _ANALYSES.setdefault(model, {})
    if float(speed) not in per_speed:
        lin = linearise(model, speed)
        per_speed[float(speed)] = coupled_modes(lin), static_tip(model, lin), modal_forcing(model, lin)
    return per_speed[float(speed)]


@dataclass(frozen=True)
class ModalForcing:
    r"""The undamped modes about a linearisation and what forces them (:func:`modal_forcing`).

    ``omega`` [rad/s] ascending; per mode (mass-normalised :math:`\phi_k`): ``tip`` :math:`J_y\phi_k`,
    ``hub`` :math:`\phi_k^T f` with :math:`f = -\mathcal M_{q\theta}` (per unit hub acceleration), and the
    constant loads turning with the hub angle, :math:`Q(\theta) = Q_0 + A\cos\theta + B\sin\theta` at the
    reference state: ``load_cos`` :math:`\phi_k^T A`, ``load_sin`` :math:`\phi_k^T B` (zero without loads);
    ``tip_ref`` [m] the tip deflection of the reference state (its loads taken at :math:`\theta = 0`).
    """

    omega: np.ndarray
    tip: np.ndarray
    hub: np.ndarray
    load_cos: np.ndarray
    load_sin: np.ndarray
    tip_ref: float = 0.0

    @property
    def participation(self) -> np.ndarray:
        r""":math:`p_k = (J_y\phi_k)(\phi_k^T f)/\omega_k^2` [m s^2/rad]: each mode's quasi-static tip deflection per
        unit hub acceleration, :math:`f = -\mathcal M_{q\theta}` as in :func:`static_tip`; the modal expansion of the
        quasi-static tip response, :math:`\sum_k p_k = J_y K^{-1} f`."""
        return self.tip * self.hub / self.omega**2

    @property
    def loaded(self) -> bool:
        return bool(np.any(self.load_cos) or np.any(self.load_sin))


def modal_forcing(model, lin) -> ModalForcing:
    r"""The undamped modes about the linearisation ``lin`` and their forcing (:class:`ModalForcing`).

    :math:`K\phi_k = \omega_k^2 M\phi_k` (``lin.stiffness`` symmetrised, the flexible mass block at the reference
    state; gyroscopic coupling left out). The loads (gravity, a tip force or moment, a distributed force,
    without time tables) at the reference q are exactly :math:`Q_0 + A\cos\theta + B\sin\theta`: gravity and
    an inertial force turn in the floating frame, the others do not; A and B from :meth:`Model.load_forces` at
    :math:`\theta = 0, \pi/2, \pi`. A model with load tables gets A = B = 0 here: its time-varying loads are
    not described (the caller does not weight its phase bound). Empty when the eigenproblem fails.
    """
    from scipy.linalg import eigh

    k = 0.5 * (lin.stiffness + lin.stiffness.T)
    empty = np.zeros(0)
    try:
        lam, phi = eigh(k, lin.mass)
    except (np.linalg.LinAlgError, ValueError):
        return ModalForcing(empty, empty, empty, empty, empty)
    keep = lam > 0.0
    lam, phi = lam[keep], phi[:, keep]
    tip = model.tip_jacobian(lin.q_ref)[1] @ phi
    hub = phi.T @ -_hub_coupling(model, lin)
    zero = np.zeros(lam.size)
    loads = model.loads
    if not loads.active or loads.varies_in_time:
        return ModalForcing(np.sqrt(lam), tip, hub, zero, zero)
    q = lin.q_ref
    at = [model.load_forces(q, angle, 0.0)[1:] for angle in (0.0, 0.5 * math.pi, math.pi)]
    constant = 0.5 * (at[0] + at[2])
    tip_ref = float(model.kinematics(q, np.zeros_like(q)).y[-1])
    return ModalForcing(np.sqrt(lam), tip, hub, phi.T @ (0.5 * (at[0] - at[2])), phi.T @ (at[1] - constant), tip_ref)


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
    try:
        x = np.linalg.solve(lin.stiffness, -_hub_coupling(model, lin))
    except np.linalg.LinAlgError:
        return math.nan
    value = float(model.tip_jacobian(lin.q_ref)[1] @ x)
    return value if math.isfinite(value) else math.nan


def _hub_coupling(model, lin) -> np.ndarray:
    r""":math:`\mathcal M_{q\theta}(q_{ref})` of the linearisation (computed when it does not carry it)."""
    if lin.hub_coupling is not None:
        return lin.hub_coupling
    mass, _ = model.mass_and_bias(lin.q_ref, np.zeros_like(lin.q_ref), lin.speed)
    return np.asarray(mass)[1:, 0]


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
                 duration: float | None = None, smooth: bool = True,
                 excitation: Excitation | None = None) -> ModeChoice:
    """Choose the modes per field for a time simulation (module docstring; docs/model.md §8.5).

    ``build(options)`` returns the case's :class:`~samtb.model.equations.Model` for ``options`` (only
    ``modes`` changes); ``speed`` [rad/s] the largest hub speed of the motion; ``tau`` [s] its time scale.
    The tracked set is taken at the finer size of each pair (a coarse basis may lack a mode).
    ``duration`` [s]: the simulated time, over which the vibrating modes' frequency changes accumulate a
    phase error (:attr:`ModeChoice.phase_error`, also held to ``accuracy``); None: not checked.
    ``smooth``: False for a model with interior kinks (algebraic convergence: :func:`tail_factor`).
    ``excitation``: the hub acceleration when it is the only excitation (module docstring, the phase bound):
    each mode's phase drift is weighted by its :func:`vibration_share`; None: weight 1.
    """
    start = time.perf_counter()
    cutoff = cutoff_frequency(tau)
    sizes = _ladder(request.max_modes)
    computed = {}

    def at(n):
        if n not in computed:
            computed[n] = _coupled(build, options, n, speed)
        return computed[n]

    history, tracked, static_err, static, phase, vibration = [], 1, math.nan, math.nan, math.nan, math.nan
    for n_coarse in sizes:
        n_fine = next_size(n_coarse, sizes)
        if n_fine is None:
            break
        prev, prev_static, prev_modal = at(n_coarse)
        fine, static, modal = at(n_fine)
        idx = _tracked(fine, cutoff)
        tracked = idx.size
        # the coarse set: the same modes by rank in the coarse basis (ranks agree below the cutoff and for
        # the first axial mode while the basis resolves them; otherwise the change is large and refines)
        ic = _tracked(prev, cutoff)
        coarse = prev.frequencies[ic] if ic.size == idx.size else np.full(idx.size, np.inf)
        tail = tail_factor(n_coarse, n_fine, smooth)
        err = tail * _change(fine.frequencies[idx], coarse)
        static_err = tail * _static_change(static, prev_static)
        if excitation is None:
            phase, vibration = tail * _phase(fine, prev, cutoff, duration), math.nan
        else:
            phase, vibration = _weighted_phase(modal, prev_modal, static, duration, excitation, request.accuracy / tail)
            phase *= tail
        history.append((n_coarse, err))
        if err <= request.accuracy and static_err <= request.accuracy and not phase > request.accuracy:
            return ModeChoice(n_coarse, err, request.accuracy, True, float(speed), cutoff, tracked,
                              tuple(history), time.perf_counter() - start, static_err, static, phase, vibration)
    if not history:    # max_modes below the ladder's second size: nothing to compare with
        at(sizes[-1])
    last = history[-1][1] if history else math.inf
    history.append((sizes[-1], last))
    return ModeChoice(sizes[-1], last, request.accuracy, False, float(speed), cutoff, tracked, tuple(history),
                      time.perf_counter() - start, static_err, static, phase, vibration)


def _weighted_phase(fine: ModalForcing, coarse: ModalForcing, static: float, duration: float | None,
                    excitation: Excitation, accuracy: float) -> tuple[float, float]:
    """The phase bound of a run that starts in equilibrium (module docstring): max_k r_k w_k min(2,
    |omega_k(fine) - omega_k(coarse)| T) over every undamped mode of the finer size, r_k = min(1, P_k / P) the
    mode's quasi-static tip peak P_k over that of the response P, w_k its free vibration over its quasi-static
    peak (:meth:`Excitation.mode_shares`; its bound first, the integrated share only for the modes whose bound
    exceeds ``accuracy`` / 10, or whose vibration r_k w_k reaches ``accuracy``); a mode the coarse basis lacks
    counts as fully out of phase (2). Driven by the hub acceleration alone, P_k = |p_k| max|theta_ddot| and
    P = |static| max|theta_ddot| (:attr:`ModalForcing.participation`, :func:`static_tip`); with constant loads P_k and P
    are the peaks over the motion of the modal and summed quasi-static tip deflections, the latter from the
    reference state's. Returns (the bound, the highest frequency [rad/s] whose vibration r_k w_k reaches
    ``accuracy``, 0 if none: :attr:`ModeChoice.vibration_frequency`); NaN without a duration."""
    if duration is None:
        return math.nan, math.nan
    omega = fine.omega
    if not omega.size:
        return math.inf, math.nan
    coarse_omega = coarse.omega
    drift = np.full(omega.size, 2.0)
    m = min(omega.size, coarse_omega.size)
    drift[:m] = np.minimum(2.0, np.abs(coarse_omega[:m] - omega[:m]) * float(duration))
    if fine.loaded:
        cos, sin = np.cos(excitation.angle), np.sin(excitation.angle)
        forcing = (fine.hub[:, None] * excitation.accel + fine.load_cos[:, None] * (cos - cos[0])
                   + fine.load_sin[:, None] * (sin - sin[0]))
        modal = (fine.tip / omega**2)[:, None] * forcing
        # the quasi-static tip about the reference state (loads at theta = 0)
        response = fine.tip_ref + np.sum(modal + (fine.tip / omega**2 * (fine.load_cos * (cos[0] - 1.0)
                                                                        + fine.load_sin * sin[0]))[:, None], axis=0)
        peak = float(np.max(np.abs(response)))
        share = np.minimum(1.0, np.max(np.abs(modal), axis=1) / peak) if peak > 0.0 else np.ones(omega.size)
    elif math.isfinite(static) and static != 0.0:
        share = np.minimum(1.0, np.abs(fine.participation / static))
    else:
        share = np.ones(omega.size)
    weight = share * excitation.mode_shares(omega, fine.hub, fine.load_cos, fine.load_sin, exact=False)
    sharpen = (weight * drift > 0.1 * accuracy) | (weight >= accuracy)
    if np.any(sharpen):
        weight[sharpen] = share[sharpen] * excitation.mode_shares(
            omega[sharpen], fine.hub[sharpen], fine.load_cos[sharpen], fine.load_sin[sharpen])
    vibrating = omega[weight >= accuracy]
    return float(np.max(weight * drift)), float(np.max(vibrating)) if vibrating.size else 0.0


def choose_run_modes(build: Callable, options, motion, duration: float, output_step: float, request: AutoModes,
                     smooth: bool = True, weighted: bool = True, samples=None) -> ModeChoice:
    """:func:`choose_modes` for a run of ``motion`` over ``duration`` [s]: at its peak hub speed, with the cutoff
    of its time scale (:func:`motion_time_scale`, else ``output_step``) and the phase bound over ``duration``.

    ``weighted``: the run starts in equilibrium and only the hub's motion and constant loads excite it; then the
    phase bound of a prescribed motion is weighted by each mode's free vibration (:meth:`Excitation.mode_shares`,
    module docstring).
    ``samples``: :func:`hub_samples` of ``motion`` when the caller has them. The one recipe of
    ``api.case_modes`` and the reproduction's runs.
    """
    speed, excitation = hub_samples(motion, duration) if samples is None else samples
    return choose_modes(build, options, speed, motion_time_scale(motion, output_step), request, float(duration),
                        smooth=smooth, excitation=excitation if weighted else None)


def _phase(fine, coarse, cutoff: float, duration: float | None) -> float:
    """The unweighted phase bound: max_k |omega_k(fine) - omega_k(coarse)| * duration [rad] over the modes below
    ``cutoff`` (ranks agree); NaN without a duration, inf when the coarse basis lacks one of them."""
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
    field at ``speed``; the size chosen is the smallest on the ladder whose change to the size it is compared
    with (:func:`next_size`) is below ``accuracy`` for every reported frequency at every speed (one basis for the whole table).
    ``smallest``: the least admissible size (a basis must hold ``count`` modes); ``smooth`` as in
    :func:`choose_modes`.
    """
    start = time.perf_counter()
    speeds = [float(w) for w in np.atleast_1d(speeds)]
    sizes = [n for n in _ladder(request.max_modes) if n >= smallest] or [int(request.max_modes)]
    computed = {}

    def at(n):
        if n not in computed:
            computed[n] = [np.asarray(solve(n, w), float) for w in speeds]
        return computed[n]

    history = []
    for n_coarse in sizes:
        n_fine = next_size(n_coarse, sizes)
        if n_fine is None:
            break
        prev, fine = at(n_coarse), at(n_fine)
        err = tail_factor(n_coarse, n_fine, smooth) * max(
            _change(f[:count], p[:count]) if p.size >= count else math.inf for f, p in zip(fine, prev))
        history.append((n_coarse, err))
        if err <= request.accuracy:
            return ModeChoice(n_coarse, err, request.accuracy, True, max(speeds), math.inf, count,
                              tuple(history), time.perf_counter() - start)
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


#: the samples of a prescribed motion over the duration (peak speed, :class:`Excitation`)
MOTION_SAMPLES = 2001


def _motion_samples(motion, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, (S, 3) angle, speed, acceleration) of a prescribed motion on MOTION_SAMPLES points of [0, duration]."""
    t = np.linspace(0.0, float(duration), MOTION_SAMPLES)
    return t, sample(motion, t)


def peak_speed(motion, duration: float) -> float:
    """The largest |hub speed| [rad/s] of a motion over [0, duration].

    A prescribed motion (``motion(t)`` gives angle, speed, acceleration) is sampled on MOTION_SAMPLES points of
    [0, duration]; a free or pd hub (its speed is an outcome) gives its ``initial_speed`` (a pd hub also
    its reference's peak speed).
    """
    return hub_samples(motion, duration)[0]


def hub_samples(motion, duration: float) -> tuple[float, Excitation | None]:
    """The peak |hub speed| [rad/s] (:func:`peak_speed`) and, for a prescribed motion, its hub acceleration as
    an :class:`Excitation` (None for a free or pd hub), from one sampling of the motion."""
    if hasattr(motion, "reference"):          # pd hub: the reference it follows
        t = np.linspace(0.0, float(duration), MOTION_SAMPLES)
        speeds = np.abs(sample(motion, t)[:, 1])
        return max(float(np.max(speeds)), abs(float(getattr(motion, "initial_speed", 0.0)))), None
    if hasattr(motion, "initial_speed"):      # a free hub
        return abs(float(motion.initial_speed)), None
    t, hist = _motion_samples(motion, duration)
    return (float(np.max(np.abs(hist[:, 1]))),
            Excitation(t, hist[:, 2].copy(), motion, int(getattr(motion, "acceleration_smoothness", 0)),
                       hist[:, 0].copy()))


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

