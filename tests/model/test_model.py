"""The equations of motion of samtb.model.equations against an independent evaluation of the energies.

The reference here shares nothing with the model's assembly but the shape
functions: positions are integrated on a fine grid with Simpson's rule
(scipy.integrate.cumulative_simpson, 4001 points), velocities are exact
directional derivatives by the complex step, and Lagrange's expression

    h = d/dt(dT/dv) - dT/dq + dU/dq   (at zero accelerations)

is formed by central differences of those energies. Tolerances: the fine
grid's Simpson error is ~1e-12 relative; the outer differences (step 1e-5)
add ~1e-9; 1e-7 leaves a wide margin while any wrong term (a factor 2 in the
Coriolis term, a missing convective term) is an O(1) error.
"""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson, simpson

from samtb import Beam, Homogeneous, Hub, ModelOptions, PowerLaw, TaperedSection, build_model

CASES = [
    ("timoshenko", "default", False),
    ("timoshenko", "default", True),
    ("timoshenko", "paper", False),
    ("timoshenko", "paper", True),
    ("euler-bernoulli", "default", False),
    ("euler-bernoulli", "paper", True),
    ("hybrid", "default", False),
    ("linear", "default", False),
]


def _beam():
    section = TaperedSection(3.255e-3, 2.768e-5, depth_ratio=0.4, width_ratio=0.2)
    return Beam(4.0, section, PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 2.0))


class Reference:
    """Energies of the hub-beam system evaluated on a fine grid, independently of samtb.model.equations."""

    def __init__(self, model):
        self.m = model
        self.s = np.linspace(0.0, model.beam.length, 4001)
        xi = self.s / model.beam.length
        b = model.bases
        self.pa, self.dpa = b.alpha.evaluate(xi)
        self.pe, _ = b.epsilon.evaluate(xi)
        if b.condensed is not None:
            self.pc, self.dpc = b.condensed.evaluate(xi)
        p = model.beam.properties(xi)
        self.p = p
        self.na, self.ne = model.n_alpha, model.n_epsilon

    def coefficients(self, q):
        m = self.m
        a, b = q[: self.na], q[self.na : self.na + self.ne]
        if m.n_condensed == 0:
            c = None
        elif m.condensed_dynamic:
            c = q[self.na + self.ne :]
        else:
            c = m.recovery @ a
        return a, b, c

    def position(self, q):
        a, b, _ = self.coefficients(q)
        alpha, eps = self.pa @ a, self.pe @ b
        kind = self.m.kinematics_kind
        if kind == "exact":
            fx, fy = (1 + eps) * np.cos(alpha), (1 + eps) * np.sin(alpha)
        elif kind == "hybrid":
            fx, fy = 1 + eps - alpha**2 / 2, alpha
        else:
            fx, fy = 1 + eps, alpha
        x = self.m.hub.radius + cumulative_simpson(fx, x=self.s, initial=0.0)
        return x, cumulative_simpson(fy, x=self.s, initial=0.0)

    def psi_gamma(self, q):
        a, _, c = self.coefficients(q)
        alpha, dalpha = self.pa @ a, self.dpa @ a / self.m.beam.length
        if c is None:
            return alpha, dalpha, np.zeros_like(alpha)
        z, dz = self.pc @ c, self.dpc @ c / self.m.beam.length
        if self.m.bases.condensed_field == "psi":
            return z, dz, alpha - z
        return alpha - z, dalpha - dz, z

    def kinetic(self, q, v):
        """T(q, v), v = [theta_dot, q_dot]; velocities by the complex step (exact)."""
        thd, qd = v[0], v[1:]
        h = 1e-30
        xc, yc = self.position(q + 1j * h * qd)
        x, y, xd, yd = xc.real, yc.real, xc.imag / h, yc.imag / h
        t = 0.5 * self.m.hub.moment_of_inertia * thd**2
        t += 0.5 * simpson(self.p.mass * ((xd - thd * y) ** 2 + (yd + thd * x) ** 2), x=self.s)
        if self.m.options.rotary_inertia:
            psi_c = self.psi_gamma(q + 1j * h * qd)[0]
            t += 0.5 * simpson(self.p.rotary_inertia * (thd + psi_c.imag / h) ** 2, x=self.s)
        return t

    def strain(self, q):
        _, b, _ = self.coefficients(q)
        _, dpsi, gam = self.psi_gamma(q)
        eps = self.pe @ b
        p = self.p
        return 0.5 * simpson(p.axial_stiffness * eps**2 + p.bending_stiffness * dpsi**2 + p.shear_stiffness * gam**2, x=self.s)


def _state(model, seed=0):
    rng = np.random.default_rng(seed)
    q = np.zeros(model.n)
    sl = model.slices
    q[sl["alpha"]] = 0.15 * rng.standard_normal(model.n_alpha)
    q[sl["epsilon"]] = 2e-4 * rng.standard_normal(model.n_epsilon)
    if "condensed" in sl:
        q[sl["condensed"]] = 0.15 * rng.standard_normal(model.n_condensed)
    qd = 5.0 * q[::-1].copy() + 0.1 * rng.standard_normal(model.n) * (np.abs(q) > 0)
    return q, qd, 1.7


@pytest.fixture(params=CASES, ids=lambda c: "-".join(str(x) for x in c))
def model(request):
    theory, basis, rot = request.param
    return build_model(_beam(), Hub(0.5, 3.0), ModelOptions(theory=theory, modes=4, basis=basis, rotary_inertia=rot))


def test_mass_matrix_is_hessian_of_kinetic_energy(model):
    ref = Reference(model)
    q, _, _ = _state(model)
    mass, _ = model.mass_and_bias(q, np.zeros(model.n), 0.0)
    n1 = model.n + 1
    e = np.eye(n1)
    t = np.array([ref.kinetic(q, e[i]) for i in range(n1)])
    hess = np.array([[ref.kinetic(q, e[i] + e[j]) - t[i] - t[j] for j in range(n1)] for i in range(n1)])
    assert np.allclose(mass, mass.T, rtol=0, atol=1e-14 * np.abs(mass).max())
    assert np.linalg.eigvalsh(mass).min() > 0
    err = np.abs(mass - hess) / (1e-9 * np.abs(mass).max() + 1e-7 * np.abs(hess))
    assert err.max() <= 1.0


def test_bias_is_lagrange_expression(model):
    """h = (d^2T/dv dq) v - dT/dq + dU/dq at zero accelerations, by central differences."""
    ref = Reference(model)
    q, qd, thd = _state(model)
    v = np.concatenate([[thd], qd])
    n, n1 = model.n, model.n + 1
    d = 1e-5
    e = np.eye(n1)

    def grad_v(qq):  # T is exactly quadratic in v: central differences are exact up to round-off
        return np.array([(ref.kinetic(qq, v + e[i]) - ref.kinetic(qq, v - e[i])) / 2 for i in range(n1)])

    ddt = (grad_v(q + d * qd) - grad_v(q - d * qd)) / (2 * d)
    eq = np.eye(n)
    dtdq = np.array([(ref.kinetic(q + d * eq[k], v) - ref.kinetic(q - d * eq[k], v)) / (2 * d) for k in range(n)])
    dudq = np.array([(ref.strain(q + d * eq[k]) - ref.strain(q - d * eq[k])) / (2 * d) for k in range(n)])
    expected = ddt.copy()
    expected[1:] += -dtdq
    _, h = model.mass_and_bias(q, qd, thd)
    inertial = h.copy()
    inertial[1:] -= model.stiffness @ q
    scale = np.abs(expected).max()
    assert np.max(np.abs(inertial - expected)) <= 1e-7 * scale
    assert np.max(np.abs(model.stiffness @ q - dudq)) <= 1e-6 * np.abs(dudq).max()


def test_strain_energy_and_exact_condensation(model):
    """U = 1/2 q^T K q on the fine grid; with shear condensed, C = R A minimises U over C."""
    ref = Reference(model)
    q, _, _ = _state(model, seed=3)
    assert model.strain_energy(q) == pytest.approx(ref.strain(q), rel=1e-9)
    if model.n_condensed and not model.condensed_dynamic:
        a = q[: model.n_alpha]
        c = model.recovery @ a
        full = build_model(model.beam, model.hub, ModelOptions(
            theory=model.options.theory, modes=model.options.modes, basis=model.options.basis, rotary_inertia=True))
        qf = np.concatenate([q, c])
        base = full.strain_energy(qf)
        rng = np.random.default_rng(1)
        for _ in range(5):
            dc = np.concatenate([np.zeros(model.n), 1e-3 * rng.standard_normal(c.size) * np.abs(c).max()])
            assert full.strain_energy(qf + dc) > base
        grad = full.stiffness @ qf
        assert np.abs(grad[model.n :]).max() <= 1e-9 * np.abs(full.stiffness).max() * np.abs(qf).max()


def test_tip_jacobian_matches_differences(model):
    q, _, _ = _state(model, seed=5)
    jac = model.tip_jacobian(q)
    d = 1e-5   # truncation ~d^2 = 1e-10, round-off ~1e-16 * l / d ~ 1e-11 m
    for k in range(model.n):
        dq = np.zeros(model.n)
        dq[k] = d
        kp, km = model.kinematics(q + dq, 0 * q), model.kinematics(q - dq, 0 * q)
        fd = np.array([kp.x[-1] - km.x[-1], kp.y[-1] - km.y[-1]]) / (2 * d)
        assert np.allclose(jac[:, k], fd, rtol=1e-7, atol=1e-9 * model.beam.length)


def test_shape_tip_equals_kinematics(model):
    q, _, _ = _state(model, seed=7)
    s, x, y = model.shape(q, [0.3, 1.0])
    k = model.kinematics(q, 0 * q)
    ref = Reference(model)
    xr, yr = ref.position(q)
    assert x[-1] == pytest.approx(k.x[-1], rel=1e-12) and y[-1] == pytest.approx(k.y[-1], rel=1e-10, abs=1e-14)
    i = 1200  # s = 0.3 l on the 4001-point grid
    assert x[0] == pytest.approx(xr[i], rel=1e-10) and y[0] == pytest.approx(yr[i], rel=1e-8, abs=1e-12)
