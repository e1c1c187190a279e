r"""A-posteriori check of ``[model] modes = "auto"``: the static-residual (mode-acceleration) estimate.

After the run with N modes per field (docs/model.md §8.5, "After the run") the run's own state is put into
the model of the next ladder size N' (:func:`samtb.analysis.convergence.next_size`) and the N'-model's
equations of motion are evaluated there. The default and paper bases are hierarchical (the shape functions of
size N are the first N of size N', :mod:`samtb.model.bases`), so the N-mode fields are represented exactly by
padding each field's coefficients with zeros (:func:`embed`). At a subsample of the output times the residual

.. math::

    r = \mathcal M'_{q\theta}\ddot\theta + \mathcal M'_{qq}\ddot q + h'_q - Q'_q

(the flexible rows of ``Model.mass_and_bias`` of the N'-model, ``Q'`` the load forces; :math:`\ddot q` the
N-model's accelerations at the output state, embedded) is the generalised force the N-mode solution leaves
unbalanced in the larger basis: in the new coordinates the force the truncated modes would feel, in the old
ones the change of the discrete operators (condensed shear stiffness, quadrature). The modes it excites lie
far above the response's frequencies, so they answer quasi-statically (mode acceleration):

.. math::

    \Delta q = -K_T^{-1} r, \qquad \Delta v_{tip} = J_y\,\Delta q,

with :math:`K_T = \partial h'_q/\partial q - \partial Q'_q/\partial q` the tangent stiffness of the N'-model at
the instantaneous state and hub speed (:func:`samtb.solve.statics.relative_rest_tangent`, with the loads
:func:`~samtb.solve.statics.loaded_rest_tangent`: elastic plus centrifugal stiffness at
:math:`\dot\theta(t)^2`, the same tangent as the steady-state Newton solve). The estimate is

.. math::

    e = f_{tail}(N, N')\,\frac{\max_t|\Delta v_{tip}|}{\max_t|v_{tip}|},

with the tail rule of the a-priori estimate (:func:`samtb.analysis.convergence.tail_factor`). The hub is held
at the run's motion (a free hub's response to the correction is not included).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from samtb.analysis.convergence import next_size, tail_factor

__all__ = ["ResidualCheck", "residual_check", "embed", "SAMPLES"]

#: the most output times the check evaluates (evenly spaced, plus the time of the peak |v_tip|)
SAMPLES = 100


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


def sample_indices(v_tip: np.ndarray, count: int = SAMPLES) -> np.ndarray:
    """At most ``count`` evenly spaced output indices plus the index of the peak |v_tip|."""
    n = int(np.size(v_tip))
    idx = np.unique(np.linspace(0, n - 1, min(count, n)).round().astype(int))
    return np.union1d(idx, [int(np.argmax(np.abs(v_tip)))])


def residual_check(result, build, options, smooth: bool = True) -> ResidualCheck | None:
    """The static-residual estimate of ``result`` (a :class:`~samtb.solve.results.SimulationResult` of N modes).

    ``build(options)`` returns the case's model for ``options`` (only ``modes`` changes); ``smooth`` as in
    :func:`samtb.analysis.convergence.choose_modes`. None when there is no next size on the ladder or the
    run's peak tip deflection is zero.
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
    k = sample_indices(v)
    q, qd = np.asarray(result.q, float)[k], np.asarray(result.q_dot, float)[k]
    theta = np.asarray(result.theta, float)[k]
    w, wd, t = (np.asarray(result.theta_dot, float)[k], np.asarray(result.theta_ddot, float)[k],
                np.asarray(result.t, float)[k])
    loaded = small.loads.active
    # the N-model's accelerations at the output states (flexible rows with the run's hub acceleration)
    mass, h = small.mass_and_bias(q, qd, w)
    rhs = -h[:, 1:] - mass[:, 1:, 0] * wd[:, None]
    if loaded:
        rhs += np.array([small.load_forces(q[i], theta[i], t[i])[1:] for i in range(k.size)])
    qdd = np.linalg.solve(mass[:, 1:, 1:], rhs[..., None])[..., 0]
    # embedded in the N'-model: the residual of its flexible rows
    Q, Qd, Qdd = (np.zeros((k.size, big.n)) for _ in range(3))
    Q[:, idx], Qd[:, idx], Qdd[:, idx] = q, qd, qdd
    mass, h = big.mass_and_bias(Q, Qd, w)
    r = (mass[:, 1:, 0] * wd[:, None] + (mass[:, 1:, 1:] @ Qdd[..., None])[..., 0] + h[:, 1:])
    if loaded:
        r -= np.array([big.load_forces(Q[i], theta[i], t[i])[1:] for i in range(k.size)])
    # the tangent K_T(t) = T_0 + theta_dot(t)^2 (T_1 - K): the elastic (and load) stiffness plus the centrifugal
    # one, which is exactly quadratic in the hub speed at a given q; both taken once, at the state of the peak
    # |v_tip| (the deflection changes the centrifugal stiffness only at second order)
    i_peak = int(np.argmax(np.abs(v[k])))
    ref = Q[i_peak]
    t0 = (loaded_rest_tangent(big, ref, 0.0, theta[i_peak], t[i_peak])[1] if loaded
          else relative_rest_tangent(big, ref, 0.0)[1])
    centrifugal = relative_rest_tangent(big, ref, 1.0)[1] - relative_rest_tangent(big, ref, 0.0)[1]
    kt = t0[None] + (w * w)[:, None, None] * centrifugal[None]
    try:
        dq = -np.linalg.solve(kt, r[..., None])[..., 0]
    except np.linalg.LinAlgError:   # a free hinge at rest: the least-squares correction of each sample
        dq = -np.stack([np.linalg.lstsq(kt[i], r[i], rcond=None)[0] for i in range(k.size)])
    dv = dq @ big.tip_jacobian(ref)[1]
    correction = float(np.max(np.abs(dv)))
    error = tail_factor(n, n_big, smooth) * correction / peak
    if not math.isfinite(error):
        error = math.inf
    return ResidualCheck(n, n_big, error, correction, int(k.size), time.perf_counter() - start)
