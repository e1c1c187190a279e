r"""Gravity and external loads on the hub–beam system (docs/model.md §3.9).

A :class:`Loads` record names the loads of a case (SI units); :func:`generalised_forces` is the numpy
SOURCE of their generalised forces, from the potential of gravity and the virtual work of the explicit
loads; :func:`samtb.solve.kernels._external` is its compiled twin, held equal by
``tests/solve/test_kernels.py``.

Frames. The inertial frame O-XY has its X axis along the beam at :math:`\theta = 0`; the floating frame
turns with the hub, :math:`R(\theta) = [[\cos\theta, -\sin\theta], [\sin\theta, \cos\theta]]` maps floating
components to inertial ones, and a point of the axis sits at :math:`R(\theta)\,r(s)`,
:math:`r = (x, y)` (docs/model.md §1).

Gravity acts on a set of *mass points* (:class:`MassPoints`: floating positions ``r_i``, Jacobians
:math:`J_i = \partial r_i/\partial q`, masses ``m_i``; the beam's are its quadrature nodes with
:math:`m_i = \rho A w_i l`; a point mass (docs/model.md §3.8) is one more point, its centre
:math:`c_p = r(s_p) + d(\cos\psi_p, \sin\psi_p)` with the Jacobian of :meth:`Model.point_mass_kinematics`,
whose n columns include the section rotation's: :func:`_point_mass_gravity`). Its potential, with the datum the
undeformed beam at :math:`\theta = 0`,

.. math::

    V = -\sum_i m_i\,\big(g\cdot R(\theta)\,r_i - g\cdot r_i^0\big), \qquad r_i^0 = (r_0 + s_i, 0)
    \quad (\text{a point mass: } r_p^0 = (r_0 + s_p + d, 0)),

gives with :math:`g_f = R(\theta)^T g` (gravity in floating components)

.. math::

    Q_q = -\partial V/\partial q = \sum_i m_i J_i^T g_f, \qquad
    Q_\theta = -\partial V/\partial\theta = \sum_i m_i\,(x_i g_{f,y} - y_i g_{f,x}).

Explicit loads, by their virtual work :math:`\delta W`:

* tip force :math:`F` with floating components :math:`F_f`: :math:`\delta W = F_f\cdot(J_{tip}\delta q
  + (-y_l, x_l)\delta\theta)`, so :math:`Q_q = J_{tip}^TF_f`, :math:`Q_\theta = x_lF_{f,y} - y_lF_{f,x}`.
  ``tip_force_frame`` says what (F1, F2) are: ``"inertial"`` components along X, Y
  (:math:`F_f = R(\theta)^T F`); ``"floating"`` components along x, y (:math:`F_f = F`);
  ``"follower"`` components along the tip section's axis (the normal of the cross-section, at the
  section rotation :math:`\psi(l)` from x) and its in-plane normal: :math:`F_f = R(\psi(l))\,F`, in the
  inertial frame :math:`R(\theta + \psi(l))F`. A follower force is not conservative.
* tip moment :math:`M` on the tip section: :math:`\delta W = M\,\delta(\theta + \psi(l))`, so
  :math:`Q_\theta = M`, :math:`Q_q = M\,\partial\psi(l)/\partial q`.
* distributed force :math:`(q_1, q_2)` [N/m], floating components, uniform along the span:
  :math:`Q_q = \int_0^l J^T(q_1, q_2)\,ds`, :math:`Q_\theta = \int_0^l (x q_2 - y q_1)\,ds`.

Each load may be scaled by a time table of factors, linear between its rows and held beyond its ends
(:func:`table_factor`). The energy balance (docs/model.md §3.9):
:math:`T + U + V + D - W - \int\tau\dot\theta\,dt` is constant, with ``W`` the external work,
:math:`\dot W = Q_{expl}\cdot(\dot\theta, \dot q) + \partial V/\partial t`; the last term is the work of a
gravity that changes in time, :math:`\dot f_g(t)\,V_1` with :math:`V_1` the potential at factor 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = ["Loads", "FRAMES", "TABLE_NAMES", "MassPoints", "table_factor", "beam_mass_points",
           "psi_tip_row", "generalised_forces", "LoadTerms", "load_stiffness",
           "point_mass_centres_at_rest"]

#: ``tip_force_frame`` values, in the order of their kernel codes (0, 1, 2).
FRAMES = ("inertial", "floating", "follower")
#: The loads that a time table may scale, in the kernel's order.
TABLE_NAMES = ("gravity", "tip_force", "tip_moment", "distributed_force")


def _pair(value, name):
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair of numbers, got {value!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return (a, b)


def _table(value, name):
    """A time table as ((t...), (factor...)): at least one row, t strictly increasing, every cell finite."""
    if value is None:
        return None
    try:
        t, f = value
        t = tuple(float(v) for v in t)
        f = tuple(float(v) for v in f)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair of sequences (t, factor), got {value!r}") from None
    if len(t) != len(f) or not t:
        raise ValueError(f"{name} needs as many factors as times (at least one row)")
    if not all(math.isfinite(v) for v in t + f):
        raise ValueError(f"{name} has a non-finite cell")
    if any(b <= a for a, b in zip(t, t[1:])):
        raise ValueError(f"{name}: the times must increase strictly")
    return (t, f)


@dataclass(frozen=True)
class Loads:
    """Gravity and external loads (module docstring; docs/model.md §3.9). The default is no load.

    gravity : (gX, gY) [m/s^2], inertial frame (X along the beam at theta = 0).
    tip_force : (F1, F2) [N], components in ``tip_force_frame``: "inertial" (X, Y), "floating" (x, y) or
        "follower" (along the tip section's axis and its normal: turns with theta + psi(l)).
    tip_moment : M [N m] on the tip section, counter-clockwise (virtual work M delta(theta + psi(l))).
    distributed_force : (q1, q2) [N/m], floating frame, uniform along the span.
    *_table : optional time table ((t [s]...), (factor [-]...)) scaling that load: linear between rows,
        held beyond the ends.
    """

    gravity: tuple = (0.0, 0.0)
    tip_force: tuple = (0.0, 0.0)
    tip_force_frame: str = "inertial"
    tip_moment: float = 0.0
    distributed_force: tuple = (0.0, 0.0)
    gravity_table: tuple | None = None
    tip_force_table: tuple | None = None
    tip_moment_table: tuple | None = None
    distributed_force_table: tuple | None = None

    def __post_init__(self):
        for name in ("gravity", "tip_force", "distributed_force"):
            object.__setattr__(self, name, _pair(getattr(self, name), name))
        if self.tip_force_frame not in FRAMES:
            raise ValueError(f"tip_force_frame must be one of {FRAMES}, got {self.tip_force_frame!r}")
        m = self.tip_moment
        if not (isinstance(m, (int, float)) and math.isfinite(m)):
            raise ValueError(f"tip_moment must be a finite number [N m], got {m!r}")
        object.__setattr__(self, "tip_moment", float(m))
        for name in TABLE_NAMES:
            key = name + "_table"
            object.__setattr__(self, key, _table(getattr(self, key), key))

    @property
    def active(self) -> bool:
        """Whether any load is nonzero (a model without active loads takes the unloaded arithmetic)."""
        return any(v != 0.0 for v in self.gravity + self.tip_force + self.distributed_force) or self.tip_moment != 0.0

    @property
    def varies_in_time(self) -> bool:
        """Whether a load has a time table (its factor changes in time: not a constant load)."""
        return any(getattr(self, name + "_table") is not None for name in TABLE_NAMES)

    @property
    def has_gravity(self) -> bool:
        return any(v != 0.0 for v in self.gravity)

    def table_array(self, name: str) -> np.ndarray:
        """The table of load ``name`` as a (rows, 2) array [t, factor]; (0, 2) when there is none (factor 1)."""
        tab = getattr(self, name + "_table")
        if tab is None:
            return np.zeros((0, 2))
        return np.ascontiguousarray(np.column_stack(tab), dtype=float)

    def factors(self, t) -> tuple[np.ndarray, np.ndarray]:
        """(factor, d factor/dt) of every load of :data:`TABLE_NAMES` at time ``t`` [s]: shape (4,), or
        (4,) + t.shape for an array of times (the scalar :func:`table_factor` at each time, one load's table
        at a time; a load without a table has factor 1, slope 0 at every time)."""
        if np.ndim(t) == 0:
            out = np.array([table_factor(self.table_array(name), t) for name in TABLE_NAMES])
            return out[:, 0], out[:, 1]
        times = np.asarray(t, float)
        fac = np.ones((len(TABLE_NAMES),) + times.shape)
        rate = np.zeros_like(fac)
        for k, name in enumerate(TABLE_NAMES):
            table = self.table_array(name)
            if table.shape[0]:
                pairs = np.array([table_factor(table, ti) for ti in times.ravel().tolist()]).reshape(times.shape + (2,))
                fac[k], rate[k] = pairs[..., 0], pairs[..., 1]
        return fac, rate


def table_factor(table, t):
    """(factor, slope [1/s]) of a time table (rows [t, factor]) at ``t``: linear between rows, held
    beyond the ends (slope 0 there); at a row the slope is the one of the segment that starts there.
    No rows: (1, 0). Plain loops: compiled as it stands by :mod:`samtb.solve.kernels` (one source)."""
    k = table.shape[0]
    if k == 0:
        return 1.0, 0.0
    if t <= table[0, 0]:
        return table[0, 1], 0.0
    if t >= table[k - 1, 0]:
        return table[k - 1, 1], 0.0
    i = 0
    while table[i + 1, 0] <= t:
        i += 1
    slope = (table[i + 1, 1] - table[i, 1]) / (table[i + 1, 0] - table[i, 0])
    return table[i, 1] + slope * (t - table[i, 0]), slope


class MassPoints(NamedTuple):
    """Points gravity acts on: floating positions ``x, y`` [m] (p,), Jacobians ``jx, jy`` (p, n_translational)
    [m per coordinate], masses ``mass`` [kg] (p,), and their undeformed x at theta = 0 ``x0`` [m] (the datum)."""

    x: np.ndarray
    y: np.ndarray
    jx: np.ndarray
    jy: np.ndarray
    mass: np.ndarray
    x0: np.ndarray


def beam_mass_points(model, kin) -> MassPoints:
    """The beam's mass points: its quadrature nodes, rho A w l each (``kin``: :meth:`Model.kinematics`).

    The point masses are not among them (their Jacobians have all n columns): :func:`generalised_forces`
    adds their gravity itself."""
    m = model.node_mass.size
    x0 = model.hub.radius + model.beam.length * model.quadrature.xi
    return MassPoints(kin.x[..., :m], kin.y[..., :m], kin.jx, kin.jy, model.node_mass, x0)


def psi_tip_row(model) -> np.ndarray:
    """d psi(l)/dq, shape (n,): the section rotation at the tip is linear in the coordinates.

    psi = alpha without shear; psi = Phi_c C (condensed field "psi") or alpha - Phi_c C ("gamma") with
    shear, C recovered by the model (exact condensation or dynamic)."""
    eye = np.eye(model.n)
    a, _, c = model.full_coefficients(eye)
    one = np.ones(1)
    pa1 = model.bases.alpha.evaluate(one)[0][0]
    if model.bases.condensed is None:
        return a @ pa1
    pc1 = model.bases.condensed.evaluate(one)[0][0]
    if model.bases.condensed_field == "psi":
        return c @ pc1
    return a @ pa1 - c @ pc1


def _rotate(c, s, fx, fy):
    """(fx, fy) rotated by the angle whose cosine and sine are c, s."""
    return c * fx - s * fy, s * fx + c * fy


def _cos_sin(angle, batched):
    """(cos, sin) of an angle [rad] or an array of them (math's for one angle: the one-state arithmetic as it was)."""
    if batched:
        return np.cos(angle), np.sin(angle)
    return math.cos(angle), math.sin(angle)


def _col(v, batched):
    """``v`` with a trailing axis over a batch (to scale the rows of a (..., p) array by it); one state: ``v``."""
    return v[..., None] if batched else v


def _dot(a, b):
    """a . b over the last axis, batch axes leading (one state: the plain product)."""
    if b.ndim == 1:
        return a @ b
    return np.einsum("...i,...i->...", a, b)


def _stack(values, batched):
    """The values as the last axis: (k,) for one state (``np.array``, the cheaper call), (..., k) for a batch."""
    if not batched:
        return np.array(values)
    return np.stack(np.broadcast_arrays(*values), axis=-1)


def _nonzero(value, batched):
    """Whether ``value`` (a number, or an array over the batch) is nonzero anywhere."""
    return bool(np.any(value != 0.0)) if batched else value != 0.0


def _tvec(jac, v):
    """J^T v for J (..., k, n), v (..., k): (..., n), batch axes leading (one state: the plain product)."""
    if jac.ndim == 2 and v.ndim == 1:
        return jac.T @ v
    return (v[..., None, :] @ jac)[..., 0, :]


class LoadTerms(NamedTuple):
    """What :func:`generalised_forces` returns.

    gravity, explicit : generalised forces (n+1,) [N m on theta, N or N m on q] of gravity and of the
        explicit loads; resultant : (Fx, Fy, M) [N, N, N m] of all loads on the beam, floating frame, moment
        about the root point (r0, 0); potential : V [J]; potential_rate : dV/dt at fixed state [W].
        For a batch of states each field has the batch axes leading: (..., n+1), (..., 3), (...,) arrays
        (one state: floats for the potential and its rate).
    """

    gravity: np.ndarray
    explicit: np.ndarray
    resultant: np.ndarray
    potential: float | np.ndarray
    potential_rate: float | np.ndarray


def generalised_forces(model, q, theta, t, kin=None, points: MassPoints | None = None) -> LoadTerms:
    """Generalised forces of ``model.loads`` at the state (q, theta) and time t (module docstring).

    ``q`` (..., n) may carry leading batch axes (e.g. all the samples of a run at once), ``theta`` [rad] and
    ``t`` [s] scalars or arrays broadcastable to the batch shape; every field of the :class:`LoadTerms` then
    carries the batch axes (each state's numbers are the one-state call's, to round-off). ``kin`` (and
    ``points``), when given, are those of ``q`` (:meth:`Model.kinematics`, :func:`beam_mass_points`).

    The numpy source; :func:`samtb.solve.kernels._external` is the compiled twin (one state)."""
    loads = model.loads
    n, nt = model.n, model.n_translational
    q = np.asarray(q, float)
    # one state (the engine's call a step) skips the broadcasting's cost
    one = q.ndim == 1 and np.ndim(theta) == 0 and np.ndim(t) == 0
    batch = () if one else np.broadcast_shapes(q.shape[:-1], np.shape(theta), np.shape(t))
    if batch:
        q = np.broadcast_to(q, batch + (n,))
        theta = np.broadcast_to(np.asarray(theta, float), batch)
        t = np.broadcast_to(np.asarray(t, float), batch)
    if kin is None:
        kin = model.kinematics(q, np.zeros_like(q))
    if points is None:
        points = beam_mass_points(model, kin)
    fac, rate = loads.factors(t)
    c, s = _cos_sin(theta, batch)
    r0 = model.hub.radius
    grav = np.zeros(batch + (n + 1,))
    expl = np.zeros(batch + (n + 1,))
    res = np.zeros(batch + (3,))
    # gravity on the mass points, g_f = R(theta)^T g
    gx, gy = loads.gravity
    gfx, gfy = c * gx + s * gy, -s * gx + c * gy
    mx, my = points.mass * _col(gfx, batch), points.mass * _col(gfy, batch)
    grav[..., 1 : nt + 1] = _tvec(points.jx, mx) + _tvec(points.jy, my)
    grav[..., 0] = _dot(points.x, my) - _dot(points.y, mx)
    v1 = -(_dot(points.x, mx) + _dot(points.y, my)) + gx * (points.mass @ points.x0)   # V at factor 1, datum: undeformed, theta 0
    sums = _stack([mx.sum(axis=-1), my.sum(axis=-1), _dot(points.x - r0, my) - _dot(points.y, mx)], batch)
    if model.point_masses and (gx != 0.0 or gy != 0.0):
        pg, psums, pv1 = _point_mass_gravity(model, q, gx, gfx, gfy)
        grav += pg
        sums += psums
        v1 += pv1
    grav *= _col(fac[0], batch)
    res += _col(fac[0], batch) * sums
    # tip force and moment
    xl, yl = kin.x[..., -1], kin.y[..., -1]
    f1, f2 = fac[1] * loads.tip_force[0], fac[1] * loads.tip_force[1]
    moment = fac[2] * loads.tip_moment
    if _nonzero(f1, batch) or _nonzero(f2, batch) or _nonzero(moment, batch):
        jt = model.tip_jacobian(q)
        prow = psi_tip_row(model)
        frame = loads.tip_force_frame
        if frame == "inertial":
            ffx, ffy = _rotate(c, -s, f1, f2)
        elif frame == "floating":
            ffx, ffy = f1, f2
        else:
            ffx, ffy = _rotate(*_cos_sin(q @ prow, batch), f1, f2)    # psi(l) of each state
        expl[..., 1:] += _tvec(jt, _stack([ffx, ffy], batch)) + _col(moment, batch) * prow
        expl[..., 0] += xl * ffy - yl * ffx + moment
        res += _stack([ffx, ffy, (xl - r0) * ffy - yl * ffx + moment], batch)
    # distributed force, floating frame, on the quadrature nodes (weights w l)
    q1, q2 = fac[3] * loads.distributed_force[0], fac[3] * loads.distributed_force[1]
    if _nonzero(q1, batch) or _nonzero(q2, batch):
        wl = model.quadrature.weights * model.beam.length
        m = wl.size
        x, y = kin.x[..., :m], kin.y[..., :m]
        expl[..., 1 : nt + 1] += _tvec(kin.jx, _col(q1, batch) * wl) + _tvec(kin.jy, _col(q2, batch) * wl)
        expl[..., 0] += (x @ wl) * q2 - (y @ wl) * q1
        res += _stack([q1 * wl.sum(), q2 * wl.sum(), ((x - r0) @ wl) * q2 - (y @ wl) * q1], batch)
    potential, potential_rate = fac[0] * v1, rate[0] * v1
    if not batch:
        potential, potential_rate = float(potential), float(potential_rate)
    return LoadTerms(grav, expl, res, potential, potential_rate)


def point_mass_centres_at_rest(model) -> np.ndarray:
    r"""Undeformed x [m] at theta = 0 of the point masses' centres, :math:`x^0_p = r_0 + s_p + d` (the gravity
    datum, docs/model.md §3.9); :math:`s_p` as the kinematics integrate it (``point_mass_rows`` summed: the
    rule is exact for the undeformed integrand 1), so that V = 0 holds to round-off at the datum."""
    d = np.array([p.offset for p in model.point_masses], float)
    return model.hub.radius + model.point_mass_rows.sum(axis=1) + d


def _point_mass_gravity(model, q, gx, gfx, gfy):
    r"""Gravity on the point masses (docs/model.md §3.8, §3.9), at factor 1: (forces (n+1,), (Fx, Fy, M) on the
    beam about the root point, V_p), batch axes of ``q`` (and ``gfx``, ``gfy``) leading.

    With the centres :math:`c_p` and their Jacobians :math:`\partial c_p/\partial q` (n columns, the section
    rotation's condensed coordinates included: :meth:`Model.point_mass_kinematics`),
    :math:`V_p = -\sum m_p\,(g\cdot R(\theta)c_p - g_Xx^0_p)`, so
    :math:`Q_q = \sum m_p(\partial c_p/\partial q)^Tg_f`,
    :math:`Q_\theta = \sum m_p(x_pg_{f,y} - y_pg_{f,x})`."""
    pk = model.point_mass_kinematics(q)
    mp = np.array([p.mass for p in model.point_masses], float)
    mx, my = mp * _col(gfx, q.ndim > 1), mp * _col(gfy, q.ndim > 1)
    grav = np.zeros(q.shape[:-1] + (model.n + 1,))
    grav[..., 1:] = _tvec(pk.jx, mx) + _tvec(pk.jy, my)
    grav[..., 0] = _dot(pk.x, my) - _dot(pk.y, mx)
    sums = _stack([mx.sum(axis=-1), my.sum(axis=-1), _dot(pk.x - model.hub.radius, my) - _dot(pk.y, mx)], q.ndim > 1)
    v1 = -(_dot(pk.x, mx) + _dot(pk.y, my)) + gx * (mp @ point_mass_centres_at_rest(model))
    return grav, sums, v1


def load_stiffness(model, q, theta, t) -> np.ndarray:
    r"""The load stiffness :math:`-\partial Q_q/\partial q` (n, n) at fixed theta and t (added to the tangent).

    Gravity, the dead tip force and the distributed force act on points whose positions are
    :math:`r_i = (r_0, 0) + \sum_j\mathcal C_{ij}f(s_j)` (the cumulative operator), so with the force
    weights :math:`c^x = \mathcal C^T w_x`, :math:`c^y = \mathcal C^T w_y` of the nodal floating loads,
    :math:`\partial Q_q/\partial q = \sum_j (c^x_j\,\partial^2 f_x/\partial q^2 + c^y_j\,\partial^2 f_y/\partial q^2)|_j`
    (as the centrifugal Hessian of :func:`samtb.solve.statics.relative_rest_tangent`); a follower force adds
    :math:`J_{tip}^T\,\partial F_f/\partial\psi\;\partial\psi(l)/\partial q` (not symmetric: it is not conservative).
    Gravity on a point mass (docs/model.md §3.8) adds its weight :math:`m_pg_f` to the force weights through
    ``point_mass_rows`` and the offset's term
    :math:`-m_pd_p\,(g_{f,x}\cos\psi_p + g_{f,y}\sin\psi_p)\,\Psi_p^T\Psi_p`, from
    :math:`\partial^2 c/\partial q^2 = \sum_j R_{pj}\,\partial^2 f/\partial q^2|_j - d\,(\cos\psi_p, \sin\psi_p)\,\Psi_p^T\Psi_p`.
    """
    from samtb.model.equations import _integrands

    loads = model.loads
    na, nt, n = model.n_alpha, model.n_translational, model.n
    fac, _ = loads.factors(t)
    c, s = math.cos(theta), math.sin(theta)
    m = model.node_mass.size
    cum = model.cumulative
    wx = np.zeros(m + 1)     # nodal floating loads [N]: nodes, then the tip row
    wy = np.zeros(m + 1)
    gx, gy = loads.gravity
    wx[:m] += fac[0] * model.node_mass * (c * gx + s * gy)
    wy[:m] += fac[0] * model.node_mass * (-s * gx + c * gy)
    wl = model.quadrature.weights * model.beam.length
    wx[:m] += fac[3] * loads.distributed_force[0] * wl
    wy[:m] += fac[3] * loads.distributed_force[1] * wl
    f1, f2 = fac[1] * loads.tip_force[0], fac[1] * loads.tip_force[1]
    prow = psi_tip_row(model)
    frame = loads.tip_force_frame
    psi = float(prow @ q)
    if frame == "inertial":
        ffx, ffy = _rotate(c, -s, f1, f2)
    elif frame == "floating":
        ffx, ffy = f1, f2
    else:
        ffx, ffy = _rotate(math.cos(psi), math.sin(psi), f1, f2)
    wx[m] += ffx
    wy[m] += ffy
    cx, cy = cum.T @ wx, cum.T @ wy
    offset_term = np.zeros((n, n))
    if model.point_masses and (gx != 0.0 or gy != 0.0):
        mp = fac[0] * np.array([p.mass for p in model.point_masses], float)
        d = np.array([p.offset for p in model.point_masses], float)
        pgx, pgy = mp * (c * gx + s * gy), mp * (-s * gx + c * gy)
        cx = cx + pgx @ model.point_mass_rows
        cy = cy + pgy @ model.point_mass_rows
        ps = model.point_mass_psi
        psi_p = ps @ q
        offset_term = -ps.T @ ((d * (pgx * np.cos(psi_p) + pgy * np.sin(psi_p)))[:, None] * ps)
    pa, pe = model.phi_alpha, model.phi_epsilon
    alpha, eps = pa @ q[:na], pe @ q[na:nt]
    *_, fxaa, fxae, fyaa, fyae = _integrands(model.kinematics_kind, alpha, eps)
    dq = np.zeros((n, n))
    dq[:na, :na] = pa.T @ ((cx * fxaa + cy * fyaa)[:, None] * pa)
    cross = pa.T @ ((cx * fxae + cy * fyae)[:, None] * pe)
    dq[:na, na:nt] = cross
    dq[na:nt, :na] = cross.T
    dq += offset_term
    if frame == "follower" and (f1 != 0.0 or f2 != 0.0):
        dfx, dfy = _rotate(math.cos(psi), math.sin(psi), -f2, f1)     # dF_f/dpsi
        dq += np.outer(model.tip_jacobian(q).T @ np.array([dfx, dfy]), prow)
    return -dq
