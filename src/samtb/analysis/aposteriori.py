r"""A-posteriori check of ``[model] modes = "auto"``: the residual of the run in the next size's equations.

After the run with N modes per field (docs/model.md §8.5, "After the run") the run's own state is put into
the model of the size N is compared with, N' (:func:`samtb.analysis.convergence.next_size`), and the N'-model's
equations of motion are evaluated there. The default and paper bases are hierarchical (the shape functions of
size N are the first N of size N', :mod:`samtb.model.bases`), so the N-mode fields are represented exactly by
padding each field's coefficients with zeros (:func:`embed`). At a subsample of the output times the residual

.. math::

    r = \mathcal M'_{q\theta}\ddot\theta + \mathcal M'_{qq}\ddot q + h'_q - Q'_q

(the flexible rows of :meth:`Model.mass_and_bias` of the N'-model, the numpy source of the equations;
``Q'`` the load forces; :math:`\ddot q` the N-model's accelerations at the output state with the run's hub
acceleration, embedded) is the generalised force the N-mode solution leaves unbalanced in the larger basis:
in the new coordinates the force the truncated modes would feel, in the old ones the change of the discrete
operators (condensed shear stiffness, quadrature). The N'-solution is the embedded N-solution plus a
correction :math:`\delta` that, to first order, obeys the linearised N'-equations driven by that force,

.. math::

    M'\ddot\delta + D'\dot\delta + K_T(t)\,\delta = -r(t), \qquad
    \Delta v_{tip} = J_y\,\delta,

:math:`K_T(t)` the tangent stiffness of the N'-model
(:func:`samtb.solve.statics.relative_rest_tangent`; with loads :func:`~samtb.solve.statics.loaded_rest_tangent`):
the elastic (and load) stiffness plus the centrifugal one, taken exactly at the run's states of its slowest and
its fastest output and linear in :math:`\dot\theta(t)^2` between them (:func:`_tangent_history`: the steady
stretch changes the elastic part in proportion to :math:`\dot\theta^2` too); :math:`M'` the N'-mass at each
sample, :math:`D'` its damping. It is integrated on the samples by the trapezoidal rule (Newmark, :func:`_perturbation`) from the
quasi-static start :math:`\delta(0) = -K_T^{-1}r(0)`: the modes far above the sampling answer
quasi-statically (the mode-acceleration limit, the share of the truncated modes), the vibrating modes the
samples resolve answer dynamically, so the resonant growth a vibrating mode's frequency error forces — a
phase drift that a purely quasi-static correction misses (measured on examples/robot_arm.toml: 150 times
too small) — is in the estimate. The samples (where the residual is evaluated, two assemblies each: the
check's cost): evenly spaced, :math:`\omega_v h \le` :data:`RESOLUTION` (the residual's cubic spline is then
within 0.3 % of it), with
:math:`\omega_v` the highest frequency whose free vibration matters (the choice's
:attr:`~samtb.analysis.convergence.ModeChoice.vibration_frequency`, when it knows it) or else the lowest frequency
of the N'-model at the fastest output, between :data:`SAMPLES` and :data:`MAX_SAMPLES`, plus the time of the peak.
The steps of the trapezoidal rule (a solve each): so many that its phase error on :math:`\omega_v` over the run is
at most :data:`PHASE` (:func:`_steps`: a ringing mode's error is a phase drift that grows with the time it rings,
and a detuned correction misses its resonant growth), substeps between the samples (:math:`M'`, :math:`K_T`
linear and the residual's cubic spline). The estimate is

.. math::

    e = f_{tail}(N, N')\,\frac{\max_t|\Delta v_{tip}|}{\max_t|v_{tip}|},

with the tail rule of the a-priori estimate (:func:`samtb.analysis.convergence.tail_factor`). The hub is held
at the run's motion (a free hub's response to the correction is not included) and the gyroscopic coupling of
the correction is left out (adding :math:`\dot\theta(t)G_1` to :math:`D'` moved the Kane 20 rad/s estimate by
0.5 %: in the plane it couples bending only to the far higher axial modes).

After a run of the compiled engine the residual is evaluated by its compiled twin
:func:`samtb.solve.kernels.embedded_residuals` and the correction integrated by :func:`samtb.solve.kernels.newmark`
(the same arithmetic; when that pays their load, :func:`_compiled_ready`); otherwise by the numpy source here.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded
from scipy.linalg.lapack import dgesv as _dgesv

from samtb.analysis.convergence import next_size, tail_factor

__all__ = ["ResidualCheck", "residual_check", "embed", "SAMPLES"]

#: the fewest output times the check evaluates (evenly spaced, plus the time of the peak |v_tip|)
SAMPLES = 60
#: the most output times evaluated
MAX_SAMPLES = 1000
#: the sampling resolves the lowest vibration: omega_1 h <= RESOLUTION (h the sample spacing)
RESOLUTION = 1.0
#: the most phase [rad] the trapezoidal rule may lose on the vibration over the run (:func:`_steps`): the
#: resonant growth it keeps is about sin(PHASE/2)/(PHASE/2) = 0.96 of the exact one (measured: 2 rad took 0.7 of
#: the samples and left the slew's 5-mode estimate at 0.03 of the true error, not 0.08)
PHASE = 1.0
#: the most trapezoidal steps per sample interval (:func:`_steps`): each costs a linear solve, not a residual
MAX_SUBSTEPS = 8
#: Newmark's gamma of the correction's integration (1/2: the trapezoidal rule, no numerical damping)
NEWMARK_GAMMA = 0.5


@dataclass(frozen=True)
class ResidualCheck:
    """The a-posteriori estimate of a run's discretisation error.

    ``modes``: the run's size; ``check_size``: the size N' checked against; ``error``: the estimate e (module
    docstring); ``tip_correction`` [m]: max_t |Delta v_tip|; ``samples``: output times evaluated;
    ``wall_time`` [s] of the check.
    """

    modes: int
    check_size: int
    error: float
    tip_correction: float
    samples: int
    wall_time: float

    def metadata(self) -> dict:
        """Result metadata (CSV comments, NetCDF attributes): ``modes_checked_error``, ``modes_check_size``."""
        return {"modes_checked_error": self.error, "modes_check_size": self.check_size}


def embed(small, large) -> np.ndarray:
    """Index array ``idx`` with ``q_large[idx] = q_small`` (other entries zero): the coordinates of each field
    of ``small`` are the first ones of the same field of ``large`` (hierarchical bases, module docstring)."""
    idx = []
    for name, sl in small.slices.items():
        big = large.slices[name]
        if sl.stop - sl.start > big.stop - big.start:
            raise ValueError(f"field {name}: {sl.stop - sl.start} coordinates do not fit in {big.stop - big.start}")
        idx.extend(range(big.start, big.start + sl.stop - sl.start))
    return np.asarray(idx, int)


def _perturbation_loop(mass, damping, stiffness, force, t, rate=None, substeps: int = 1) -> np.ndarray:
    r"""The source of :func:`_perturbation` (the same arguments and result; ``rate`` (S, n) the force's time
    derivative at the samples, read only with substeps): one step after the other, a linear solve per step.

    Each step (length h) forms Newmark's predictor :math:`p = c_m x + c_v\dot x + c_a\ddot x`
    (:math:`c_m = 1/(\beta h^2)`, :math:`c_v = 1/(\beta h)`, :math:`c_a = 1/(2\beta) - 1`), solves
    :math:`(K + \tfrac{\gamma}{\beta h}D + c_mM)x_{new} = f + Mp + D(\tfrac{\gamma}{\beta h}x
    + (\tfrac\gamma\beta - 1)\dot x + h(\tfrac{\gamma}{2\beta} - 1)\ddot x)`, and then
    :math:`\ddot x_{new} = c_m(x_{new} - x) - c_v\dot x - c_a\ddot x = c_mx_{new} - p`,
    :math:`\dot x_{new} = \dot x + h((1-\gamma)\ddot x + \gamma\ddot x_{new})` (Hughes 1987 §9.1). Per
    interval its substeps' matrices (M, K linear in between) and forces (the cubic Hermite of the ends' f and
    rate) are formed at once: the loop holds only what depends on the previous step."""
    g = NEWMARK_GAMMA
    b = 0.25 * (g + 0.5) ** 2
    count, n = force.shape
    damped = damping is not None
    d_mat = np.asarray(damping) if damped else None
    rate = np.zeros_like(force) if rate is None else rate
    out = np.zeros_like(force)
    x = _solve(stiffness[0], force[0])
    xd, xdd = np.zeros(n), np.zeros(n)
    out[0] = x
    if count < 2:
        return out
    s = np.arange(1, substeps + 1) / substeps
    # the cubic Hermite weights of (f, H f', f, H f') at both ends, at each substep's end s (the same every interval)
    hermite = np.stack([(1.0 + 2.0 * s) * (1.0 - s) ** 2, s * (1.0 - s) ** 2, s * s * (3.0 - 2.0 * s),
                        -s * s * (1.0 - s)], axis=1)
    span = np.diff(t)
    forcing = hermite @ np.stack([force[:-1], span[:, None] * rate[:-1], force[1:], span[:, None] * rate[1:]], axis=1)
    along = s[:, None, None]
    c_a = 0.5 / b - 1.0
    for i in range(1, count):
        h = float(span[i - 1]) / substeps
        c_m, c_v = 1.0 / (b * h * h), 1.0 / (b * h)      # Newmark's predictor weights
        m0, dm = mass[i - 1], mass[i] - mass[i - 1]
        a0 = stiffness[i - 1] + c_m * m0
        if damped:
            a0 = a0 + g / (b * h) * d_mat
            d_x, d_v, d_a = g / (b * h), g / b - 1.0, h * (0.5 * g / b - 1.0)
        steps_a = a0 + along * (stiffness[i] - stiffness[i - 1] + c_m * dm)
        steps_m = m0 + along * dm
        f = forcing[i - 1]
        for j in range(substeps):
            p = c_m * x + c_v * xd + c_a * xdd
            rhs = f[j] + steps_m[j] @ p
            if damped:
                rhs += d_mat @ (d_x * x + d_v * xd + d_a * xdd)
            x = _solve(steps_a[j], rhs)
            xdd_new = c_m * x - p
            xd = xd + h * ((1.0 - g) * xdd + g * xdd_new)
            xdd = xdd_new
        out[i] = x
    return out


def spline_slopes(x, y) -> np.ndarray:
    r"""The slopes at the knots ``x`` (increasing) of the not-a-knot cubic spline through ``y`` (knots first), as
    :class:`scipy.interpolate.CubicSpline` ``(x, y, axis=0)(x, 1)`` gives them (tests/analysis/
    test_aposteriori_fast.py holds them equal): the C² conditions
    :math:`\Delta x_i s_{i-1} + 2(\Delta x_{i-1} + \Delta x_i)s_i + \Delta x_{i-1}s_{i+1}
    = 3(\Delta x_i\delta_{i-1} + \Delta x_{i-1}\delta_i)`, :math:`\delta_i` the chords' slopes, closed by a
    continuous third derivative at the second and the last but one knot (de Boor 1978, ch. IV), a banded
    solve. Written out because importing :mod:`scipy.interpolate` costs a ``samtb simulate`` of an ``"auto"``
    case 0.1-0.4 s, more than the whole check (docs/benchmarks.md)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    n = x.size
    dx = np.diff(x)
    dxr = dx.reshape((n - 1,) + (1,) * (y.ndim - 1))
    slope = np.diff(y, axis=0) / dxr
    if n == 2:
        return np.stack([slope[0], slope[0]])
    if n == 3:   # the parabola through the three points
        a = np.array([[1.0, 1.0, 0.0], [dx[1], 2.0 * (dx[0] + dx[1]), dx[0]], [0.0, 1.0, 1.0]])
        b = np.stack([2.0 * slope[0], 3.0 * (dxr[0] * slope[1] + dxr[1] * slope[0]), 2.0 * slope[1]])
        return np.linalg.solve(a, b.reshape(3, -1)).reshape(y.shape)
    ab = np.zeros((3, n))
    b = np.empty_like(y)
    ab[1, 1:-1] = 2.0 * (dx[:-1] + dx[1:])
    ab[0, 2:] = dx[:-1]
    ab[-1, :-2] = dx[1:]
    b[1:-1] = 3.0 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
    d = x[2] - x[0]
    ab[1, 0], ab[0, 1] = dx[1], d
    b[0] = ((dxr[0] + 2.0 * d) * dxr[1] * slope[0] + dxr[0] ** 2 * slope[1]) / d
    d = x[-1] - x[-3]
    ab[1, -1], ab[-1, -2] = dx[-2], d
    b[-1] = (dxr[-1] ** 2 * slope[-2] + (2.0 * d + dxr[-1]) * dxr[-2] * slope[-1]) / d
    return solve_banded((1, 1), ab, b, overwrite_ab=True, overwrite_b=True, check_finite=False)


def _perturbation(mass, damping, stiffness, force, t, compiled: bool = False, substeps: int = 1) -> np.ndarray:
    r"""The correction :math:`\delta(t)` of :math:`M\ddot\delta + D\dot\delta + K_T(t)\delta = f(t)` at the times ``t``.

    Newmark's trapezoidal rule (:math:`\gamma` = :data:`NEWMARK_GAMMA` = 1/2, :math:`\beta = (\gamma + 1/2)^2/4`
    = 1/4: no numerical damping, unconditionally stable; Newmark 1959, Hughes 1987 §9.1): the modes the samples
    resolve (:math:`\omega h \lesssim 1`) answer dynamically, with the resonant growth a vibrating mode's
    frequency error forces; the modes far above follow the quasi-static solution (mode acceleration). Starts from
    the quasi-static state :math:`\delta(0) = K_T^{-1}f(0)`, :math:`\dot\delta(0) = 0`.
    ``mass``, ``stiffness``: (S, n, n) per sample; ``damping`` (n, n) or None; ``force`` (S, n).
    ``substeps``: steps per sample interval, :math:`M` and :math:`K_T` linear in between and :math:`f` the
    not-a-knot cubic spline through the samples (:func:`spline_slopes`; its slopes at the
    samples, the Hermite form, reproduce it): the rule's own frequency error :math:`(\omega h)^2/12` falls with the
    step while the residual, whose evaluation is the check's cost, is evaluated only at the samples
    (:func:`_steps`).
    ``compiled``: by :func:`samtb.solve.kernels.newmark`, the compiled twin of the source
    :func:`_perturbation_loop` (tests/analysis/test_aposteriori_fast.py holds them equal).
    """
    # one step a sample never reads the slopes (their Hermite weights vanish at s = 1)
    rate = np.zeros_like(force) if force.shape[0] < 2 or substeps == 1 else spline_slopes(t, force)
    if not compiled or force.shape[0] == 1:
        return _perturbation_loop(mass, damping, stiffness, force, t, rate, substeps)
    from samtb.solve import kernels

    n = force.shape[1]
    g = NEWMARK_GAMMA
    c = np.ascontiguousarray
    # a writable copy: the model's damping matrix is read-only, and numba compiles a read-only array anew
    d_mat = np.zeros((n, n)) if damping is None else np.array(damping, dtype=float)
    try:
        return kernels.newmark(c(mass, dtype=float), c(d_mat), c(stiffness, dtype=float), c(force, dtype=float),
                               c(rate, dtype=float), c(t, dtype=float), c(_solve(stiffness[0], force[0])), g,
                               0.25 * (g + 0.5) ** 2, int(substeps))
    except np.linalg.LinAlgError:   # a singular step (none seen): the source's least-squares fallback
        return _perturbation_loop(mass, damping, stiffness, force, t, rate, substeps)


def _mass_and_bias(model, q, qd, w):
    """Batched (M, h) of ``model`` at the states (:meth:`Model.mass_and_bias`, the numpy source)."""
    return model.mass_and_bias(q, qd, w, model.kinematics(q, qd))


def _residuals_numpy(small, big, idx, t, theta, q, qd, w, wd):
    r"""The residual r (S, n') of the N'-model's flexible rows at the embedded N-model states, and the N'-mass
    blocks :math:`\mathcal M'_{qq}` (S, n', n') (module docstring): the numpy source, from
    :meth:`Model.mass_and_bias` and :meth:`Model.load_forces` (both batched: one call a model). ``t``,
    ``theta``, ``q``, ``qd``, ``w`` (:math:`\dot\theta`), ``wd`` (:math:`\ddot\theta`): the samples, one row
    each; ``idx``: :func:`embed`. :func:`samtb.solve.kernels.embedded_residuals` is the compiled twin."""
    count = t.size
    loaded = small.loads.active
    # the N-model's accelerations at the output states (flexible rows with the run's hub acceleration)
    mass, h = _mass_and_bias(small, q, qd, w)
    rhs = -h[:, 1:] - mass[:, 1:, 0] * wd[:, None]
    if loaded:
        rhs += small.load_forces(q, theta, t)[:, 1:]
    qdd = np.linalg.solve(mass[:, 1:, 1:], rhs[..., None])[..., 0]
    # embedded in the N'-model: the residual of its flexible rows
    Q, Qd, Qdd = (np.zeros((count, big.n)) for _ in range(3))
    Q[:, idx], Qd[:, idx], Qdd[:, idx] = q, qd, qdd
    mass, h = _mass_and_bias(big, Q, Qd, w)
    r = (mass[:, 1:, 0] * wd[:, None] + (mass[:, 1:, 1:] @ Qdd[..., None])[..., 0] + h[:, 1:])
    if loaded:
        r -= big.load_forces(Q, theta, t)[:, 1:]
    return r, mass[:, 1:, 1:]


def _residuals_compiled(small, big, idx, t, theta, q, qd, w, wd):
    """:func:`_residuals_numpy` by its compiled twin :func:`samtb.solve.kernels.embedded_residuals` (the same
    arguments and results, equal to round-off)."""
    from samtb.solve import kernels

    c = np.ascontiguousarray
    # the hub law is not read (strict=False: any motion); the record is the one the outputs kernel reads
    small_args = kernels.pack(small, None, strict=False)
    big_args = kernels.pack(big, None, strict=False)
    return kernels.embedded_residuals(small_args, big_args, c(idx, dtype=np.int64), c(t, dtype=float),
                                      c(theta, dtype=float), c(q, dtype=float), c(qd, dtype=float),
                                      c(w, dtype=float), c(wd, dtype=float))


#: the check's kernels in :mod:`samtb.solve.kernels`
_KERNELS = ("embedded_residuals", "newmark")
#: the samples from which loading the check's kernels from numba's cache pays in the first check of a process:
#: the load costs ~50 ms once (35 ms embedded_residuals, 13 ms newmark), the numpy path ~100 us a sample more
#: than the compiled one (idle machine, 1001 samples: fgm_wedge at 5 modes 158 ms against 60 ms, Kane 155 against
#: 60; robot_arm at 3 modes, loaded, 801 samples: 136 against 43)
BREAK_EVEN_SAMPLES = 500
#: the run's model size (nodes x coordinates) at which BREAK_EVEN_SAMPLES was measured (fgm_wedge at 5 modes: 52 x 11)
SAMPLE_WORK = 52 * 11


def sample_weight(model) -> float:
    """What one sample of the check of a run of ``model`` counts against :data:`BREAK_EVEN_SAMPLES`: the numpy
    path's work a sample grows with the nodes of the axial rule times the coordinates (its kinematics integrate a
    (nodes x 2n) integrand a state, the compiled twin's per-element products far cheaper), so a sample of a
    model larger than the measured one's (:data:`SAMPLE_WORK`) counts in proportion: the NREL 5-MW blade at 20
    modes (1428 nodes x 40) counts 100, its 72-sample check taking 1.5 s on the numpy path and 0.17 s compiled
    (it ran numpy while the samples alone decided). Loads add nothing since their forces batch (one call a
    model): robot_arm at 3 modes, 143 samples, 118 us a sample more than compiled with its loads, 93 us without
    (under load); they counted 7 while they took one Python call a state (377 us)."""
    return max(1.0, model.node_mass.size * model.n / SAMPLE_WORK)


#: the one-off cost [s] of loading the check's kernels from numba's cache (above); a process whose numpy checks
#: have taken this long in all loads them for the next (the rent-or-buy rule: at most twice the cheaper of
#: the two for any number of checks, e.g. a sweep of short runs)
KERNEL_LOAD_SECONDS = 0.05
#: the wall time [s] this process has spent in checks on the numpy path (:func:`_compiled_ready`)
_NUMPY_SECONDS = [0.0]


def _kernels_loaded() -> bool:
    """Whether the check's kernels (:data:`_KERNELS`) have machine code in this process (numba loaded)."""
    from samtb.solve import kernels

    return all(getattr(kernels, name).signatures for name in _KERNELS)


def _compiled_ready(result, samples: int) -> bool:
    """Whether the check of ``samples`` output times runs compiled (both paths give the same numbers to round-off).

    Only after a run of the compiled engine (numba loaded; never the kernels' Python source, whose loops would be
    slower than the numpy path), and then: when the check's kernels (:data:`_KERNELS`:
    :func:`~samtb.solve.kernels.embedded_residuals`, :func:`~samtb.solve.kernels.newmark`) are loaded in this
    process already; else when the check is large enough to pay their one-off load (``samples``, each weighted
    by :func:`sample_weight`, at least :data:`BREAK_EVEN_SAMPLES`), or the process's numpy checks have
    taken :data:`KERNEL_LOAD_SECONDS` in all (a sweep of short runs), and they are in numba's on-disk cache,
    or the run itself compiled the engine (its ~40 s paid: the check's kernels add ~7 s and fill the cache).
    A check never compiles on a run that loaded the engine from the cache. (A cache index left by an older
    kernels.py would recompile, but an edit of kernels.py recompiles the engine in the run too: numba checks the
    file's time stamp.)"""
    stats = getattr(result, "stats", None)
    if stats is None or not str(stats.method).endswith("(compiled)"):
        return False
    from samtb.solve import kernels

    if not kernels.HAVE_NUMBA:
        return False
    if _kernels_loaded():
        return True
    weight = sample_weight(result.model)
    if samples * weight < BREAK_EVEN_SAMPLES and _NUMPY_SECONDS[0] < KERNEL_LOAD_SECONDS:
        return False
    if stats.compile_time > 0.0:
        return True
    from samtb.solve.warm import cache_directory

    try:
        cache = cache_directory()
        return all(any(cache.glob(f"kernels.{name}-*.nbi")) for name in _KERNELS)
    except OSError:
        return False


def _steps(omega: float, span: float) -> float:
    r"""The trapezoidal steps a check over ``span`` [s] whose correction rings at ``omega`` [rad/s] needs.

    Evenly spaced at :math:`h = T/N`: :math:`\omega h \le` :data:`RESOLUTION`, and the rule's phase error over
    the span, :math:`\omega T(\omega h)^2/12` (its relative frequency error :math:`(\omega h)^2/12`; Hughes 1987
    §9.3), at most :data:`PHASE`, so :math:`N \ge \max\bigl(\omega T/R,\ \sqrt{(\omega T)^3/(12\,\Phi)}\bigr)`:
    a ringing mode's error is a phase drift that grows with the time it rings, and a correction detuned by more
    than that misses the resonant growth (measured: Kane's beam spun up to 20 rad/s at 100 samples, 0.16 of the
    true error). The samples are at least :data:`SAMPLES`, at most :data:`MAX_SAMPLES` and the output times
    (:func:`sample_indices`); the steps the samples cannot give are substeps (:func:`_perturbation`), at most
    :data:`MAX_SUBSTEPS` a sample interval.
    """
    turns = span * omega
    return max(turns / RESOLUTION, math.sqrt(turns ** 3 / (12.0 * PHASE)))


def _tangent_history(ends, w) -> np.ndarray:
    r"""The tangent :math:`K_T` (S, n', n') at the samples' hub speeds ``w``, linear in :math:`\dot\theta^2`:

    .. math::

        K_T(t) = K_a + \frac{\dot\theta(t)^2 - \dot\theta_a^2}{\dot\theta_b^2 - \dot\theta_a^2}(K_b - K_a),

    ``ends`` = ((:math:`\dot\theta_a^2`, :math:`K_a`), (:math:`\dot\theta_b^2`, :math:`K_b`)) the exact
    tangents at the run's states of its slowest and its fastest output: both the centrifugal stiffness and the
    steady stretch's change of the elastic one are (to first order) proportional to :math:`\dot\theta^2`, and a
    tangent frozen at one state misses the second — at 50 rad/s 1e-4 of :math:`K_T`, but the in-plane first
    mode's :math:`\omega^2` is a small difference of large terms there, and the frozen tangent's correction was
    0.24 of the true error where this one is 0.79. One pair (a run at one speed): that tangent at every sample.
    """
    if len(ends) == 1:
        return np.broadcast_to(ends[0][1], (np.size(w),) + ends[0][1].shape)
    (wa, ka), (wb, kb) = ends
    s = (np.asarray(w, float) ** 2 - wa) / (wb - wa)
    return ka[None] + s[:, None, None] * (kb - ka)[None]


def _lowest_frequency(mass, stiffness) -> float:
    """The lowest positive frequency [rad/s] of ``mass``, ``stiffness`` (undamped, without the gyroscopic
    coupling: it sets the sampling only); 0 if none."""
    try:
        lam = np.linalg.eigvals(np.linalg.solve(mass, stiffness)).real
    except np.linalg.LinAlgError:
        return 0.0
    lam = lam[lam > 1e-12 * max(1.0, float(np.max(np.abs(lam))))]
    return float(np.sqrt(lam.min())) if lam.size else 0.0


def _solve(a, b):
    """``a x = b`` by LAPACK's dgesv (LU with partial pivoting; the check's many small solves pay numpy's
    checks otherwise); least squares where ``a`` is singular."""
    _, _, x, info = _dgesv(a, b)
    if info == 0:
        return x
    return np.linalg.lstsq(a, b, rcond=None)[0]   # a free hinge at rest: the least-squares correction


def sample_indices(v_tip: np.ndarray, count: int | None = None) -> np.ndarray:
    """At most ``count`` (default :data:`SAMPLES`) evenly spaced output indices plus the index of the peak |v_tip|."""
    count = SAMPLES if count is None else int(count)
    n = int(np.size(v_tip))
    idx = np.unique(np.linspace(0, n - 1, min(count, n)).round().astype(int))
    return np.union1d(idx, [int(np.argmax(np.abs(v_tip)))])


def residual_check(result, build, options, smooth: bool = True, vibration: float | None = None) -> ResidualCheck | None:
    """The a-posteriori estimate (module docstring) of ``result`` (a :class:`~samtb.solve.results.SimulationResult` of N modes).

    ``build(options)`` returns the case's model for ``options`` (only ``modes`` changes); ``smooth`` as in
    :func:`samtb.analysis.convergence.choose_modes`. ``vibration`` [rad/s]: the highest frequency whose free
    vibration matters at the requested accuracy (:attr:`samtb.analysis.convergence.ModeChoice.
    vibration_frequency`, known for a hub-driven run): the samples resolve it (0: nothing vibrates at that
    level, :data:`SAMPLES` samples suffice for the quasi-static correction); None: the lowest frequency of the
    N'-model at the peak, as if it rang. None when there is no next size on the ladder or the run's peak tip
    deflection is zero.
    """
    from dataclasses import replace

    from samtb.solve.statics import loaded_rest_tangent, relative_rest_tangent

    start = time.perf_counter()
    small = result.model
    n = int(small.options.modes)
    n_big = next_size(n)
    if n_big is None:
        return None
    v = np.asarray(result.v_tip, float)
    peak = float(np.max(np.abs(v))) if v.size else 0.0
    if not peak > 0.0:
        return None
    big = build(replace(options, modes=n_big))
    idx = embed(small, big)
    loaded = small.loads.active
    i_peak = int(np.argmax(np.abs(v)))
    speed = np.asarray(result.theta_dot, float)

    def embedded(i):
        """The run's state of output ``i`` in the N'-model's coordinates."""
        state = np.zeros(big.n)
        state[idx] = np.asarray(result.q[i], float)
        return state

    def tangent(i):
        """The N'-tangent at the run's (embedded) state of output ``i``, at its hub speed (and load angle)."""
        state = embedded(i)
        if loaded:
            return loaded_rest_tangent(big, state, float(speed[i]), float(result.theta[i]), float(result.t[i]))[1]
        return relative_rest_tangent(big, state, float(speed[i]))[1]

    # K_T(theta_dot) at the states of the slowest and the fastest output, linear in theta_dot^2 between them
    # (_tangent_history): the steady stretch changes the elastic part with the speed, which one frozen state misses
    i_slow, i_fast = int(np.argmin(np.abs(speed))), int(np.argmax(np.abs(speed)))
    at = (i_peak,) if speed[i_slow] ** 2 == speed[i_fast] ** 2 else (i_slow, i_fast)
    ends = tuple((float(speed[i]) ** 2, tangent(i)) for i in at)
    # the steps resolve what vibrates (RESOLUTION, PHASE: _steps): the choice's vibration frequency, else the
    # lowest frequency of the N'-model at the fastest output's state, the last of ends (where the centrifugal
    # stiffening has raised it most)
    if vibration is not None and math.isfinite(vibration):
        omega = float(vibration)
    else:
        state = embedded(at[-1])
        omega = _lowest_frequency(big.mass_and_bias(state, np.zeros_like(state), float(speed[at[-1]]))[0][1:, 1:],
                                  ends[-1][1])
    # the residual, whose evaluation is the check's cost, on samples that resolve the vibration (omega h <= RESOLUTION:
    # its cubic spline is then within 0.3 % of it); the phase rule's further steps as substeps (a solve each)
    span = float(result.t[-1] - result.t[0])
    need = _steps(omega, span)
    k = sample_indices(v, min(MAX_SAMPLES, max(SAMPLES, int(math.ceil(span * omega / RESOLUTION)) + 1)))
    substeps = min(MAX_SUBSTEPS, max(1, int(math.ceil(need / max(1, k.size - 1)))))
    q, qd = np.asarray(result.q, float)[k], np.asarray(result.q_dot, float)[k]
    theta = np.asarray(result.theta, float)[k]
    w, wd, t = (np.asarray(result.theta_dot, float)[k], np.asarray(result.theta_ddot, float)[k],
                np.asarray(result.t, float)[k])
    compiled = _compiled_ready(result, int(k.size))
    residual = _residuals_compiled if compiled else _residuals_numpy
    started = time.perf_counter()
    r, mass_qq = residual(small, big, idx, t, theta, q, qd, w, wd)
    kt = _tangent_history(ends, w)
    dq = _perturbation(mass_qq, big.damping, kt, -r, t, compiled, substeps)
    if not compiled:
        _NUMPY_SECONDS[0] += time.perf_counter() - started
    dv = dq @ big.tip_jacobian(embedded(i_peak))[1]
    correction = float(np.max(np.abs(dv)))
    error = tail_factor(n, n_big, smooth) * correction / peak
    if not math.isfinite(error):
        error = math.inf
    return ResidualCheck(n, n_big, error, correction, int(k.size), time.perf_counter() - start)
