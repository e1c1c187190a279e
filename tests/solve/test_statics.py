"""Static analyses (samtb.solve.statics) against closed forms and an independent BVP solver.

These also carry the convergence study that justifies the default basis:
the polynomial basis converges spectrally, the paper's sine basis (eq. 8)
algebraically, and for the stretch it does not converge at all because it
forces eps(0) = 0 where the centrifugal strain is largest (docs/model.md §8).
"""

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from samtb import Beam, Homogeneous, Hub, ModelOptions, PowerLaw, TaperedSection, build_model
from samtb.solve.statics import steady_state, tip_load


def _graded_wedge(area=3.255e-3, inertia=2.768e-5):
    return Beam(4.0, TaperedSection(area, inertia, depth_ratio=0.4, width_ratio=0.2),
                PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))


def _timoshenko_tip_deflection(beam, force):
    """Unit-load (Castigliano) closed form for a cantilever with a tip force, any EI(s), kGA(s):
    v = F int_0^l (l - s)^2 / EI ds + F int_0^l 1 / (kappa G A) ds (Timoshenko & Gere)."""
    l = beam.length
    p = lambda s: beam.properties(np.array([s / l]))  # noqa: E731
    bend = quad(lambda s: (l - s) ** 2 / p(s).bending_stiffness[0], 0, l, epsabs=0, epsrel=1e-13)[0]
    shear = quad(lambda s: 1.0 / p(s).shear_stiffness[0], 0, l, epsabs=0, epsrel=1e-13)[0]
    return force * bend, force * shear


def test_uniform_timoshenko_tip_load_is_exact():
    """Uniform cantilever: v = F l^3/(3EI) + F l/(kappa G A). The default basis holds the exact
    solution (alpha quadratic + constant, psi quadratic) from 2 modes on: agreement to round-off (1e-10)."""
    beam = Beam(2.0, TaperedSection(1e-2, 8.33e-6), Homogeneous(7800.0, 210e9, 0.3))
    e, i, a = 210e9, 8.33e-6, 1e-2
    g = 210e9 / 2.6
    exact = 1e3 * 2.0**3 / (3 * e * i) + 1e3 * 2.0 / (5 / 6 * g * a)
    for n in (2, 3, 6):
        _, _, v = tip_load(build_model(beam, Hub(), ModelOptions(modes=n)), (0.0, 1e3))
        assert abs(v - exact) <= 1e-10 * exact
    _, _, v_eb = tip_load(build_model(beam, Hub(), ModelOptions(theory="euler-bernoulli", modes=3)), (0.0, 1e3))
    assert abs(v_eb - 1e3 * 2.0**3 / (3 * e * i)) <= 1e-10 * exact


def test_tapered_graded_tip_load_converges_spectrally_default_algebraically_paper():
    """Deep graded wedge (Fig. 5 section (2)): the shear part is 5.5 % of the deflection.

    Default basis: error < 1e-8 at 12 modes and falls > 100x from 5 to 8 modes (spectral).
    Paper basis: error still > 1e-5 at 12 modes, falling ~n^-3 (algebraic).
    """
    beam = _graded_wedge()
    bend, shear = _timoshenko_tip_deflection(beam, 100.0)
    ref = bend + shear
    assert 3e-3 < shear / ref < 1e-2
    err = {}
    for basis in ("default", "paper"):
        for n in (5, 8, 12):
            _, _, v = tip_load(build_model(beam, Hub(), ModelOptions(modes=n, basis=basis)), (0.0, 100.0))
            err[basis, n] = abs(v - ref) / ref
    assert err["default", 12] < 1e-8
    assert err["default", 8] < 1e-2 * err["default", 5]
    assert err["paper", 12] > 1e-5
    ratio = err["paper", 8] / err["paper", 12]
    assert 2.0 < ratio < 8.0            # (12/8)^3 = 3.4: algebraic, ~n^-3
    assert err["default", 8] < err["paper", 8] / 10


def test_timoshenko_tends_to_euler_bernoulli():
    """kappa -> infinity removes the shear compliance: the Timoshenko deflection approaches the
    Euler-Bernoulli one linearly in 1/kappa (difference = F int 1/(kappa G A) exactly)."""
    base = _graded_wedge()
    _, _, v_eb = tip_load(build_model(base, Hub(), ModelOptions(theory="euler-bernoulli", modes=10)), (0, 100.0))
    diffs = []
    for kappa in (1.0, 10.0, 100.0):
        beam = Beam(base.length, base.section, base.material, kappa)
        _, _, v = tip_load(build_model(beam, Hub(), ModelOptions(modes=10)), (0, 100.0))
        _, shear = _timoshenko_tip_deflection(beam, 100.0)
        diffs.append(v - v_eb)
        assert abs((v - v_eb) - shear) <= 1e-4 * shear
    assert diffs[1] / diffs[0] == pytest.approx(0.1, rel=1e-3)
    assert diffs[2] / diffs[1] == pytest.approx(0.1, rel=1e-3)


def _stretch_closed_form(l, r0, k):
    """Uniform bar in steady rotation: u'' + k^2 (r0 + s + u) = 0, u(0) = 0, u'(l) = 0, k^2 = rho Omega^2 / E.
    u(s) = r0 cos ks + C sin ks - (r0 + s), C = (1 + r0 k sin kl) / (k cos kl)."""
    c = (1 + r0 * k * np.sin(k * l)) / (k * np.cos(k * l))
    return r0 * np.cos(k * l) + c * np.sin(k * l) - (r0 + l)


@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli"])
def test_steady_stretch_uniform_closed_form(theory):
    """Kane beam at 50 rad/s on a 0.5 m hub: tip stretch against the closed form to 1e-9 relative
    (the default Legendre strain basis converges spectrally; 8 modes are far past round-off)."""
    rho, e, l, r0, omega = 2767.0, 6.895e10, 8.0, 0.5, 50.0
    beam = Beam(l, TaperedSection(7.297e-5, 8.219e-9), Homogeneous(rho, e, 0.3))
    model = build_model(beam, Hub(r0), ModelOptions(theory=theory, modes=8))
    q = steady_state(model, omega)
    k = model.kinematics(q, 0 * q)
    u = k.x[-1] - r0 - l
    exact = _stretch_closed_form(l, r0, omega * np.sqrt(rho / e))
    assert abs(u - exact) <= 1e-9 * abs(exact)
    assert np.max(np.abs(k.y)) <= 1e-12 * l           # steady rotation leaves the beam straight


def test_steady_stretch_graded_wedge_against_bvp_and_paper_basis_defect():
    """Graded wedge at 20 rad/s: tip stretch against (EA u')' + rho A Omega^2 (r0+s+u) = 0, u(0) = 0,
    N(l) = EA u'(l) = 0, solved by linear shooting with DOP853 at rtol 1e-12 (an independent method).

    Default basis: < 1e-9 relative at 14 modes. Paper basis (eps(0) = 0 forced): the error stalls near 1e-2
    however many modes are used -- the defect docs/model.md §8 describes.
    """
    beam = _graded_wedge()
    r0, omega, l = 0.3, 20.0, beam.length

    def rhs(s, y):
        p = beam.properties(np.array([s / l]))
        return np.array([y[1] / p.axial_stiffness[0], -p.mass[0] * omega**2 * (r0 + s + y[0])])

    # linear ODE: y = y_particular (N(0) = 0) + c * y_homogeneous-part (N(0) = 1); pick c for N(l) = 0
    shoot = lambda n0: solve_ivp(rhs, (0, l), [0.0, n0], method="DOP853", rtol=1e-12, atol=1e-15).y[:, -1]  # noqa: E731
    y0, y1 = shoot(0.0), shoot(2e4)     # 2e4 N ~ the root tension: a well-conditioned superposition
    c = -y0[1] / (y1[1] - y0[1])
    u_ref = y0[0] + c * (y1[0] - y0[0])
    errs = {}
    for basis, n in (("default", 8), ("default", 14), ("paper", 5), ("paper", 10), ("paper", 20)):
        model = build_model(beam, Hub(r0), ModelOptions(modes=n, basis=basis))
        q = steady_state(model, omega)
        u = model.kinematics(q, 0 * q).x[-1] - r0 - l
        errs[basis, n] = abs(u - u_ref) / abs(u_ref)
    assert errs["default", 14] < 1e-9
    assert errs["default", 8] < 1e-6
    assert errs["default", 14] < 1e-3 * errs["default", 8]   # spectral: 1.3e-7 -> 1.6e-11 seen
    assert all(errs["paper", n] > 3e-3 for n in (5, 10, 20))


def _extensible_elastica(beam, force):
    """Tip deflection (u, v) of a uniform, extensible Euler-Bernoulli cantilever under a dead
    transverse tip force, by shooting on theta'(0): EI theta' = F (x_tip - x),
    (x, y)' = (1 + F sin(theta)/EA)(cos theta, sin theta), theta(0) = 0, theta'(l) = 0."""
    from scipy.optimize import brentq

    l = beam.length
    p = beam.properties(np.zeros(1))
    ei, ea = p.bending_stiffness[0], p.axial_stiffness[0]

    def shoot(k0):
        def f(s, z):
            th, k, x, y = z
            st = 1.0 + force * np.sin(th) / ea
            return [k, -force * st * np.cos(th) / ei, st * np.cos(th), st * np.sin(th)]
        return solve_ivp(f, (0.0, l), [0.0, k0, 0.0, 0.0], rtol=1e-12, atol=1e-14).y[:, -1]

    k0 = brentq(lambda k: shoot(k)[1], 0.0, force * l / ei, xtol=1e-15)
    end = shoot(k0)
    return end[2] - l, end[3]


def test_nonlinear_tip_load_small_is_linear_large_is_the_elastica():
    """tip_load(linear=False), Newton on the geometrically nonlinear balance with samtb's difference
    Jacobian: at a load of 1e-4 EI/l^2 it equals the linear solution to 1e-8 (seen 1.1e-9: the
    correction is second order in the load), and at F = EI/l^2 (tip deflection 0.3 l) it matches the
    extensible elastica by shooting in both tip coordinates (seen 2e-13 at 10 modes, bound 1e-10)."""
    beam = Beam(2.0, TaperedSection(1e-2, 8.33e-6), Homogeneous(7800.0, 210e9, 0.3))
    ei = beam.properties(np.zeros(1)).bending_stiffness[0]
    model = build_model(beam, Hub(), ModelOptions(theory="euler-bernoulli", modes=10))
    small = 1e-4 * ei / beam.length**2
    _, _, v_lin = tip_load(model, (0.0, small))
    _, _, v_non = tip_load(model, (0.0, small), linear=False)
    assert abs(v_non - v_lin) <= 1e-8 * abs(v_lin)
    large = ei / beam.length**2
    _, u, v = tip_load(model, (0.0, large), linear=False)
    u_ref, v_ref = _extensible_elastica(beam, large)
    assert abs(v - v_ref) <= 1e-10 * abs(v_ref) and abs(u - u_ref) <= 1e-10 * abs(u_ref)
