r"""Compiled (numba) right-hand side of the SAMTB equations of motion.

The same equations as :meth:`samtb.model.equations.Model.mass_and_bias` — the mass
matrix :math:`\int\rho A\,L^TL\,ds` and bias :math:`\int\rho A\,L^Tb\,ds + Kq`
assembled from the cumulative-integration operator — written as one
compiled function, so that a compiled integrator (:mod:`samtb.solve.radau`) can call
it without returning to Python. The arithmetic is identical to the numpy
path; ``tests/test_kernels.py`` checks that both agree to round-off.

Hub motions and torques known to the kernel (others use the numpy path):

* prescribed: spin-up (paper eq. 23) and constant speed;
* free hub: constant torque and the smooth sin^2 pulse.

``pack(model, motion)`` flattens a model and a motion into the tuple of
arrays and numbers the kernels take; the state layout is the one of
:mod:`samtb.solve.integrate` (prescribed ``[q, q_dot]``, free ``[theta, q, theta_dot, q_dot]``).
"""

from __future__ import annotations

import math

import numpy as np

from samtb.model.equations import Model
from samtb.model.motion import ConstantSpeed, FreeHub, SpinUp, _Constant, _SinePulse

try:  # numba is optional: without it samtb keeps its numpy/scipy path
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    HAVE_NUMBA = False

    def njit(*args, **kwargs):
        def wrap(f):
            return f
        return wrap if not (args and callable(args[0])) else args[0]

__all__ = ["HAVE_NUMBA", "supported", "pack", "rhs", "check", "mass_and_bias", "outputs", "compiled_cache_present"]

_KIND = {"exact": 0, "hybrid": 1, "linear": 2}


def compiled_cache_present() -> bool:
    """Whether numba's on-disk cache of the kernels exists (else the next compiled run compiles, ~30 s)."""
    from pathlib import Path

    cache = Path(__file__).with_name("__pycache__")
    return any(cache.glob("radau._radau_core-*.nbi")) and any(cache.glob("kernels.rhs-*.nbi"))


def supported(motion) -> bool:
    """Whether the compiled kernel knows this hub motion."""
    if isinstance(motion, (SpinUp, ConstantSpeed)):
        return True
    if isinstance(motion, FreeHub):
        return isinstance(motion.torque, (_Constant, _SinePulse))
    return False


def pack(model: Model, motion, max_slope: float = math.pi):
    """The kernel arguments of ``model`` under ``motion``: a tuple of arrays and floats."""
    if isinstance(motion, SpinUp):
        mode, p = 0, (motion.omega, motion.ramp_time, 0.0)
    elif isinstance(motion, ConstantSpeed):
        mode, p = 1, (motion.omega, motion.angle, 0.0)
    elif isinstance(motion, FreeHub) and isinstance(motion.torque, _Constant):
        mode, p = 2, (motion.torque.value, 0.0, 0.0)
    elif isinstance(motion, FreeHub) and isinstance(motion.torque, _SinePulse):
        mode, p = 3, (motion.torque.amplitude, motion.torque.duration, 0.0)
    else:
        raise ValueError(f"the compiled kernel does not support the motion {motion!r}")
    c = np.ascontiguousarray
    ints = np.array([_KIND[model.kinematics_kind], model.n_alpha, model.n_epsilon, model.n, mode], dtype=np.int64)
    floats = np.array([model.hub.radius, model.hub.moment_of_inertia, model.rot_hub, max_slope, *p])
    # The cumulative operator is block lower triangular: a dense product wastes (elements - 1)/elements
    # of its flops. Keep the diagonal blocks (E, p, p) and the element weights (E, p) instead.
    e, pts = model.options.elements, model.options.quadrature_points
    cum = model.cumulative
    blocks = np.stack([cum[i * pts : (i + 1) * pts, i * pts : (i + 1) * pts] for i in range(e)])
    weights = cum[-1].reshape(e, pts)
    return (
        ints, floats, c(model.phi_alpha), c(model.phi_epsilon), c(blocks), c(weights), c(model.node_mass),
        c(model.stiffness), c(model.rot_mass), c(model.rot_coupling),
    )


@njit(cache=True)
def _hub(mode, fl, t):
    """(theta, theta_dot, theta_ddot) of a prescribed motion; torque (in slot 0) for a free hub."""
    if mode == 0:
        w, T = fl[4], fl[5]
        if t <= T:
            c = 2.0 * math.pi / T
            th = w * t * t / (2.0 * T) + w * T / (4.0 * math.pi**2) * (math.cos(c * t) - 1.0)
            return th, w * t / T - w / (2.0 * math.pi) * math.sin(c * t), w / T * (1.0 - math.cos(c * t))
        return w * T / 2.0 + w * (t - T), w, 0.0
    if mode == 1:
        return fl[5] + fl[4] * t, fl[4], 0.0
    if mode == 2:
        return fl[4], 0.0, 0.0
    if 0.0 <= t <= fl[5]:
        s = math.sin(math.pi * t / fl[5])
        return fl[4] * s * s, 0.0, 0.0
    return 0.0, 0.0, 0.0


@njit(cache=True)
def _cumulate(blocks, weights, g):
    """``cumulative @ g`` for the block lower-triangular operator of :mod:`samtb.model.quadrature`
    (a (p x p) @ (p x k) product per element: large enough for BLAS to pay)."""
    e, p = weights.shape
    k = g.shape[1]
    out = np.empty((e * p + 1, k))
    offset = np.zeros(k)
    for i in range(e):
        gi = np.ascontiguousarray(g[i * p : (i + 1) * p])
        out[i * p : (i + 1) * p] = blocks[i] @ gi + offset
        offset += weights[i] @ gi
    out[e * p] = offset
    return out


@njit(cache=True)
def _assemble(args, q, qd, theta_dot):
    """Mass matrix, bias and the kinematics they came from: (mass, h, x, y, jx, jy, xd, yd, xc, yc, tip)."""
    ints, fl, pa, pe, blocks, weights, mw, stiff, rot_mass, rot_coupling = args
    kind, na, ne, n = ints[0], ints[1], ints[2], ints[3]
    nt = na + ne
    m = pa.shape[0]
    k = 4 + 2 * nt
    g = np.empty((m, k))
    for i in range(m):
        a = 0.0
        e = 0.0
        ad = 0.0
        ed = 0.0
        for j in range(na):
            a += pa[i, j] * q[j]
            ad += pa[i, j] * qd[j]
        for j in range(ne):
            e += pe[i, j] * q[na + j]
            ed += pe[i, j] * qd[na + j]
        if kind == 0:
            ca, sa = math.cos(a), math.sin(a)
            st = 1.0 + e
            fx, fy, fxa, fxe, fya, fye = st * ca, st * sa, -st * sa, ca, st * ca, sa
            fxaa, fxae, fyaa, fyae = -st * ca, -sa, -st * sa, ca
        elif kind == 1:
            fx, fy, fxa, fxe, fya, fye = 1.0 + e - 0.5 * a * a, a, -a, 1.0, 1.0, 0.0
            fxaa, fxae, fyaa, fyae = -1.0, 0.0, 0.0, 0.0
        else:
            fx, fy, fxa, fxe, fya, fye = 1.0 + e, a, 0.0, 1.0, 1.0, 0.0
            fxaa, fxae, fyaa, fyae = 0.0, 0.0, 0.0, 0.0
        g[i, 0] = fx
        g[i, 1] = fy
        g[i, 2] = (fxaa * ad + 2.0 * fxae * ed) * ad
        g[i, 3] = (fyaa * ad + 2.0 * fyae * ed) * ad
        for j in range(na):
            g[i, 4 + j] = fxa * pa[i, j]
            g[i, 4 + nt + j] = fya * pa[i, j]
        for j in range(ne):
            g[i, 4 + na + j] = fxe * pe[i, j]
            g[i, 4 + nt + na + j] = fye * pe[i, j]
    ig = _cumulate(blocks, weights, g)
    r0 = fl[0]
    w = theta_dot
    x = np.empty(m)
    y = np.empty(m)
    xc = np.empty(m)
    yc = np.empty(m)
    xd = np.empty(m)
    yd = np.empty(m)
    jx = np.empty((m, nt))
    jy = np.empty((m, nt))
    for i in range(m):
        x[i] = r0 + ig[i, 0]
        y[i] = ig[i, 1]
        xc[i] = ig[i, 2]
        yc[i] = ig[i, 3]
        sx = 0.0
        sy = 0.0
        for j in range(nt):
            jx[i, j] = ig[i, 4 + j]
            jy[i, j] = ig[i, 4 + nt + j]
            sx += jx[i, j] * qd[j]
            sy += jy[i, j] * qd[j]
        xd[i] = sx
        yd[i] = sy
    mass = np.zeros((n + 1, n + 1))
    h = np.zeros(n + 1)
    m00 = fl[1] + fl[2]
    h0 = 0.0
    for i in range(m):
        wi = mw[i]
        xi, yi = x[i], y[i]
        bx = xc[i] - 2.0 * w * yd[i] - w * w * xi
        by = yc[i] + 2.0 * w * xd[i] - w * w * yi
        m00 += wi * (xi * xi + yi * yi)
        h0 += wi * (xi * by - yi * bx)
        for a in range(nt):
            ja, ka = wi * jx[i, a], wi * jy[i, a]
            mass[0, 1 + a] += xi * ka - yi * ja
            h[1 + a] += bx * ja + by * ka
            for b in range(a, nt):
                mass[1 + a, 1 + b] += ja * jx[i, b] + ka * jy[i, b]
    mass[0, 0] = m00
    h[0] = h0
    for a in range(nt):
        mass[1 + a, 0] = mass[0, 1 + a]
        for b in range(a + 1, nt):
            mass[1 + b, 1 + a] = mass[1 + a, 1 + b]
    if fl[2] != 0.0:
        mass[1:, 1:] += rot_mass
        mass[0, 1:] += rot_coupling
        mass[1:, 0] += rot_coupling
    for a in range(n):
        s = 0.0
        for b in range(n):
            s += stiff[a, b] * q[b]
        h[1 + a] += s
    tip = (r0 + ig[m, 0], ig[m, 1])
    return mass, h, x, y, jx, jy, xd, yd, xc, yc, tip


@njit(cache=True)
def _spd_solve(a, b):
    """Solve a x = b for a symmetric positive definite ``a`` (Cholesky, explicit loops; n <= ~60)."""
    n = b.size
    c = np.zeros((n, n))
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= c[j, k] * c[j, k]
        if not s > 0.0:
            return np.linalg.solve(a, b)   # not positive definite (round-off): LU with pivoting
        d = math.sqrt(s)
        c[j, j] = d
        for i in range(j + 1, n):
            s = a[i, j]
            for k in range(j):
                s -= c[i, k] * c[j, k]
            c[i, j] = s / d
    z = np.empty(n)
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= c[i, k] * z[k]
        z[i] = s / c[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = z[i]
        for k in range(i + 1, n):
            s -= c[k, i] * x[k]
        x[i] = s / c[i, i]
    return x


@njit(cache=True)
def mass_and_bias(args, q, qd, theta_dot):
    """Compiled twin of :meth:`samtb.model.equations.Model.mass_and_bias` (single state)."""
    out = _assemble(args, q, qd, theta_dot)
    return out[0], out[1]


@njit(cache=True)
def rhs(t, y, args):
    """First-order right-hand side dy/dt for the state layout of :mod:`samtb.solve.integrate`."""
    ints, fl = args[0], args[1]
    n, mode = ints[3], ints[4]
    out = np.empty(y.size)
    if mode <= 1:
        q = y[:n].copy()
        qd = y[n:].copy()
        _, thd, thdd = _hub(mode, fl, t)
        mass, h = mass_and_bias(args, q, qd, thd)
        b = -h[1:] - mass[1:, 0] * thdd
        qdd = _spd_solve(np.ascontiguousarray(mass[1:, 1:]), b)
        out[:n] = qd
        out[n:] = qdd
        return out
    q = y[1 : n + 1].copy()
    thd = y[n + 1]
    qd = y[n + 2 :].copy()
    tau, _, _ = _hub(mode, fl, t)
    mass, h = mass_and_bias(args, q, qd, thd)
    b = -h
    b[0] += tau
    acc = _spd_solve(mass, b)
    out[0] = thd
    out[1 : n + 1] = qd
    out[n + 1 :] = acc
    return out


@njit(cache=True)
def check(t, y, args):
    """1 when the slope angle anywhere exceeds the limit (the beam has diverged), else 0."""
    ints, fl, pa = args[0], args[1], args[2]
    na, mode = ints[1], ints[4]
    start = 0 if mode <= 1 else 1
    alpha = pa @ np.ascontiguousarray(y[start : start + na])
    return 1 if np.max(np.abs(alpha)) > fl[3] else 0


#: Columns of :func:`outputs`, in order (the derived histories of :mod:`samtb.solve.results`).
OUTPUT_COLUMNS = ("theta", "theta_dot", "theta_ddot", "u_tip", "v_tip", "torque", "root_axial_force",
                  "root_shear_force", "root_bending_moment", "root_bending_moment_elastic",
                  "kinetic_energy", "strain_energy", "angular_momentum")


@njit(cache=True)
def outputs(args, t, states, rot_nodes, psi_map, psi_slope_root, ei0, length):
    """Derived histories at the output times ``t`` from the sampled ``states`` (one row per time).

    The same quantities as the numpy path of :func:`samtb.solve.integrate._outputs`: hub angle, speed
    and acceleration, tip deformation, torque, root loads by force summation, energies and the
    angular momentum; columns in :data:`OUTPUT_COLUMNS`.
    """
    ints, fl = args[0], args[1]
    na, ne, n, mode = ints[1], ints[2], ints[3], ints[4]
    nt = na + ne
    mw = args[6]
    stiff = args[7]
    m = mw.size
    r0 = fl[0]
    out = np.empty((t.size, 13))
    for i in range(t.size):
        y = states[i]
        if mode <= 1:
            q = y[:n].copy()
            qd = y[n:].copy()
            th, thd, thdd = _hub(mode, fl, t[i])
        else:
            th, q, thd, qd = y[0], y[1 : n + 1].copy(), y[n + 1], y[n + 2 :].copy()
            tau, _, _ = _hub(mode, fl, t[i])
        mass, h, x, yy, jx, jy, xd, yd, xc, yc, tip = _assemble(args, q, qd, thd)
        if mode <= 1:
            qdd = np.linalg.solve(mass[1:, 1:], -h[1:] - mass[1:, 0] * thdd)
            tau = mass[0, 0] * thdd + mass[0, 1:] @ qdd + h[0]
        else:
            b = -h
            b[0] += tau
            acc = np.linalg.solve(mass, b)
            thdd = acc[0]
            qdd = acc[1:].copy()
        qt = np.ascontiguousarray(qdd[:nt])
        ax = jx @ qt + xc - 2.0 * thd * yd - thdd * yy - thd * thd * x
        ay = jy @ qt + yc + 2.0 * thd * xd + thdd * x - thd * thd * yy
        moment = ((x - r0) * ay - yy * ax) @ mw
        if rot_nodes.size:
            moment += (thdd + psi_map @ qdd) @ rot_nodes
        v = np.empty(n + 1)
        v[0] = thd
        v[1:] = qd
        mv = mass @ v
        out[i, 0] = th
        out[i, 1] = thd
        out[i, 2] = thdd
        out[i, 3] = tip[0] - r0 - length
        out[i, 4] = tip[1]
        out[i, 5] = tau
        out[i, 6] = -(ax @ mw)
        out[i, 7] = -(ay @ mw)
        out[i, 8] = -moment
        out[i, 9] = ei0 * (psi_slope_root @ q)
        out[i, 10] = 0.5 * (v @ mv)
        out[i, 11] = 0.5 * (q @ (stiff @ q))
        out[i, 12] = mv[0]
    return out
