r"""Static analyses of the discretised model: steady rotation and tip loads.

Steady rotation at hub speed :math:`\Omega` (relative rest, :math:`\dot q = 0`,
:math:`\ddot\theta = 0`): the flexible equations of :mod:`samtb.model.equations` reduce to

.. math::

    h_q(q, 0, \Omega) = K q - \Omega^2 \int_0^l \rho A\, J(q)^T r(q)\, ds = 0,

the balance of elastic and centrifugal forces; solved by Newton's method.

Tip load: a force :math:`F = (F_x, F_y)` [N] at the tip, fixed in the floating
frame (a dead load), has the generalised force :math:`J_\mathrm{tip}(q)^T F`;
to first order :math:`K q = J_\mathrm{tip}(0)^T F`, which for a cantilever
gives the Timoshenko deflection
:math:`v = F_y\int_0^l (l-s)^2/EI\,ds + F_y\int_0^l 1/(\kappa GA)\,ds`.

Gravity and external loads (``Model.loads``, docs/model.md §3.9): the equilibrium at hub speed
:math:`\Omega`, hub angle :math:`\theta` and time ``t`` (the load tables' factors) solves
:math:`h_q(q, 0, \Omega) - Q_q(q, \theta, t) = 0` with the tangent
:math:`\partial h_q/\partial q + K_{load}` (:func:`samtb.model.loads.load_stiffness`). At rest it is the
static equilibrium; at speed under gravity it is quasi-static (gravity turns in the floating frame).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from samtb.model.equations import Model, _integrands
from samtb.model.loads import generalised_forces, load_stiffness
from samtb.solve.radau import difference_jacobian

__all__ = ["steady_state", "relative_rest_tangent", "loaded_rest_tangent", "tip_load", "StaticError"]


class StaticError(RuntimeError):
    """A static solution that did not converge."""


def _newton(residual, n: int, scale: np.ndarray, tol: float, max_iter: int, what: str) -> np.ndarray:
    q = np.zeros(n)
    r = residual(q)
    for _ in range(max_iter):
        # n <= ~60: samtb's difference Jacobian (the integrator's) is cheap and robust here
        jac = difference_jacobian(lambda _t, x: residual(x), 0.0, q, r, scale)
        step = np.linalg.solve(jac, -r)
        q = q + step
        r = residual(q)
        if np.all(np.abs(step) <= tol * np.maximum(np.abs(q), scale)):
            return q
    raise StaticError(f"{what} did not converge in {max_iter} Newton steps")


def _scales(model: Model) -> np.ndarray:
    s = np.full(model.n, 1e-6)
    s[model.slices["epsilon"]] = 1e-9
    return s


def relative_rest_tangent(model: Model, q: np.ndarray, speed: float):
    r"""Residual :math:`h_q(q, 0, \Omega)`, tangent :math:`\partial h_q/\partial q`, kinematics and mass at ``q``.

    With :math:`\dot q = 0`, :math:`h_q = Kq - \Omega^2\,\partial V/\partial q` with
    :math:`V = \tfrac12\int\rho A(x^2+y^2)ds` (the hub-speed part of :math:`T`). Its Hessian is

    .. math::

        \frac{\partial^2 V}{\partial q^2} = \int\rho A(J_x^TJ_x + J_y^TJ_y)\,ds
          + \sum_j \Big(c^x_j\,\frac{\partial^2 f_x}{\partial q^2}\Big|_j + c^y_j\,\frac{\partial^2 f_y}{\partial q^2}\Big|_j\Big),
        \qquad c^x = \mathcal C^T(m\odot x),\ c^y = \mathcal C^T(m\odot y),

    because :math:`x(s_i) = r_0 + \sum_j\mathcal C_{ij} f_x(s_j)` with the
    cumulative operator :math:`\mathcal C` and nodal masses :math:`m`;
    :math:`f_x, f_y` are the axial integrands of the model's kinematics (exact,
    hybrid or linear), whose second partials the model provides.
    """
    na, nt, n = model.n_alpha, model.n_translational, model.n
    zero = np.zeros(n)
    kin = model.kinematics(q, zero)
    mass, h = model.mass_and_bias(q, zero, speed, kin)
    mw = model.node_mass
    m = mw.size
    x, y = kin.x[:m], kin.y[:m]
    pa, pe = model.phi_alpha, model.phi_epsilon
    alpha, eps = pa @ q[:na], pe @ q[na:nt]
    *_, fxaa, fxae, fyaa, fyae = _integrands(model.kinematics_kind, alpha, eps)
    cum = model.cumulative[:m]
    cx, cy = cum.T @ (mw * x), cum.T @ (mw * y)
    jx, jy = kin.jx, kin.jy
    hess = jx.T @ (mw[:, None] * jx) + jy.T @ (mw[:, None] * jy)
    hess[:na, :na] += pa.T @ ((cx * fxaa + cy * fyaa)[:, None] * pa)
    cross = pa.T @ ((cx * fxae + cy * fyae)[:, None] * pe)
    hess[:na, na:nt] += cross
    hess[na:nt, :na] += cross.T
    tangent = np.array(model.stiffness, dtype=float)
    tangent[:nt, :nt] -= speed * speed * hess
    if model.point_masses:     # their share of V, 1/2 sum m |c|^2 (docs/model.md §3.8)
        tangent -= speed * speed * model.point_mass_centrifugal_hessian(q)
    return h[1:], tangent, kin, mass


def loaded_rest_tangent(model: Model, q: np.ndarray, speed: float, theta: float = 0.0, t: float = 0.0):
    r""":func:`relative_rest_tangent` with the loads of the model at hub angle ``theta`` [rad] and time ``t``
    [s]: residual :math:`h_q - Q_q`, tangent :math:`\partial h_q/\partial q - \partial Q_q/\partial q`
    (not symmetric for a follower force), kinematics and mass."""
    r, kt, kin, mass = relative_rest_tangent(model, q, speed)
    terms = generalised_forces(model, q, theta, t, kin)
    return r - (terms.gravity + terms.explicit)[1:], kt + load_stiffness(model, q, theta, t), kin, mass


def steady_state(model: Model, omega: float, *, q0=None, tol: float = 1e-13, max_iter: int = 30,
                 theta: float = 0.0, t: float = 0.0) -> np.ndarray:
    """Coordinates ``q`` of relative equilibrium at constant hub speed ``omega`` [rad/s].

    Newton's method with the analytic tangent (:func:`relative_rest_tangent`): quadratic
    convergence from ``q0`` (default: the undeformed beam; pass the previous speed's
    solution along a sweep). With loads (``model.loads``): the equilibrium under them at hub angle
    ``theta`` [rad] and time ``t`` [s] (:func:`loaded_rest_tangent`; module docstring).
    """
    q = np.zeros(model.n) if q0 is None else np.array(q0, float)
    scale = max(1.0, float(np.abs(model.stiffness).max()))
    loaded = model.loads.active
    for _ in range(max_iter):
        if loaded:
            r, kt, _, _ = loaded_rest_tangent(model, q, omega, theta, t)
            step = scipy.linalg.solve(kt, -r, check_finite=False)
        else:
            r, kt, _, _ = relative_rest_tangent(model, q, omega)
            step = scipy.linalg.solve(kt, -r, assume_a="sym", check_finite=False)
        q = q + step
        if np.linalg.norm(step) <= tol * max(1e-3, np.linalg.norm(q)) or np.linalg.norm(r) <= 1e-15 * scale:
            return q
    raise StaticError(f"steady state at hub speed {omega} rad/s did not converge in {max_iter} Newton steps")


def tip_load(model: Model, force, *, linear: bool = True, omega: float = 0.0,
             tol: float = 1e-12, max_iter: int = 50) -> tuple[np.ndarray, float, float]:
    """Static response to a tip force ``force = (Fx, Fy)`` [N] in the floating frame.

    ``linear=True`` solves :math:`Kq = J_{tip}(0)^T F` (``omega`` must be 0);
    otherwise the geometrically nonlinear balance with the centrifugal forces
    at ``omega`` [rad/s]. Returns ``(q, u_tip, v_tip)`` [-, m, m]; in the linear
    case the tip displacement is the first-order one, :math:`J_{tip}(0)q`.
    """
    f = np.asarray(force, float)
    if linear:
        if omega:
            raise ValueError("a linear tip-load solution is for a hub at rest (omega = 0)")
        jac = model.tip_jacobian(np.zeros(model.n))
        q = scipy.linalg.solve(model.stiffness, jac.T @ f, assume_a="pos")
        u, v = jac @ q          # first-order tip displacement, consistent with the linear balance
        return q, float(u), float(v)
    zero = np.zeros(model.n)
    res = lambda q: model.mass_and_bias(q, zero, omega)[1][1:] - model.tip_jacobian(q).T @ f  # noqa: E731
    q = _newton(res, model.n, _scales(model), tol, max_iter, "tip-load equilibrium")
    k = model.kinematics(q, np.zeros(model.n))
    return q, float(k.x[-1] - model.hub.radius - model.beam.length), float(k.y[-1])
