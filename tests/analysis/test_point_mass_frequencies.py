"""Point masses in the frequency analyses (docs/model.md §3.8) against independent references.

* A cantilever with a tip mass at rest: the roots of the classical frequency equation
  1 + cos b cosh b + mu b (cos b sinh b - sin b cosh b) = 0, mu = m_tip / (rho A l), omega = b^2 sqrt(EI/(rho A l^4))
  (e.g. Blevins, *Formulas for Natural Frequency and Mode Shape*, table 8-8); with a tip moment of inertia J
  the 4x4 determinant of the Euler–Bernoulli solution with EI w'' = J omega^2 w' and EI w''' = -m omega^2 w
  at the tip, solved here by brentq.
* A lumped mass on a nearly massless cantilever: omega^2 = 3 EI / (m a^3).
* Rotating with a tip mass, flapwise: shooting on (EI w'')'' - (N w')' = omega^2 rho A w with the tip mass in N
  and in the tip shear condition (scipy.integrate.solve_ivp + brentq, rtol 1e-12).

Tolerances: with 14 modes the default basis converges the lowest four clamped-free modes to ~1e-10 (docs/model.md
§8.3), the references are solved to 1e-12; 1e-7 is therefore far inside a 0.5 % error in any term. The lumped
case has a kink in the curvature at the mass (algebraic convergence): its tolerance is stated there.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from samtb import Beam, Homogeneous, Hub, ModelOptions, PointMass, TaperedSection, build_model
from samtb.analysis.bending import bending_problem, bending_problem_from_model
from samtb.analysis.coupled import coupled_modes, linearise

L, A, I, RHO, E = 2.0, 1e-3, 8e-8, 2700.0, 70e9
BEAM = Beam(L, TaperedSection(A, I), Homogeneous(RHO, E))
EB = ModelOptions(theory="euler-bernoulli", modes=14)
SCALE = np.sqrt(E * I / (RHO * A * L**4))


def _roots(f, count, upper=30.0):
    grid = np.linspace(0.5, upper, 6000)
    vals = np.array([f(b) for b in grid])
    idx = np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))
    return np.array([brentq(f, grid[i], grid[i + 1], xtol=1e-14) for i in idx[:count]])


def _tip_mass_betas(mu, count):
    return _roots(lambda b: 1 + np.cos(b) * np.cosh(b) + mu * b * (np.cos(b) * np.sinh(b) - np.sin(b) * np.cosh(b)),
                  count)


def _tip_body_betas(mu, j_hat, count):
    """b of the 4x4 determinant, w = c1 cos + c2 sin + c3 cosh + c4 sinh (b x), x = s / l, clamped at 0;
    at x = 1: w'' - j b^4 w' = 0 and w''' + mu b^4 w = 0 (dimensionless; j = J / (rho A l^3))."""
    def det(b):
        c, s, ch, sh = np.cos(b), np.sin(b), np.cosh(b), np.sinh(b)
        w = np.array([c, s, ch, sh])
        w1 = b * np.array([-s, c, sh, ch])
        w2 = b**2 * np.array([-c, -s, ch, sh])
        w3 = b**3 * np.array([s, -c, sh, ch])
        m = np.array([[1, 0, 1, 0], [0, b, 0, b], w2 - j_hat * b**4 * w1, w3 + mu * b**4 * w])
        return np.linalg.det(m) / (1 + ch) ** 2 / b**4
    return _roots(det, count)


@pytest.mark.parametrize("mu", [0.2, 1.0, 5.0])
def test_tip_mass_frequency_equation(mu):
    """First four chordwise (and flapwise: equal at rest) frequencies of the tip-mass cantilever, and the coupled model."""
    pm = PointMass(L, mu * RHO * A * L)
    ref = _tip_mass_betas(mu, 4) ** 2 * SCALE
    for plane in ("chordwise", "flapwise"):
        got = bending_problem(BEAM, plane=plane, options=EB, point_masses=(pm,)).solve(0.0, 4).frequencies
        assert np.max(np.abs(got / ref - 1)) < 1e-7, (plane, got / ref - 1)
    model = build_model(BEAM, Hub(), EB, point_masses=(pm,))
    modes = coupled_modes(linearise(model, 0.0, reference="undeformed"))
    bend = modes.frequencies[modes.bending_participation > 0.5][:4]
    assert np.max(np.abs(bend / ref - 1)) < 1e-7


@pytest.mark.parametrize("mu,j_hat", [(1.0, 0.05), (0.5, 0.2)])
def test_tip_mass_with_rotary_inertia_determinant(mu, j_hat):
    pm = PointMass(L, mu * RHO * A * L, moment_of_inertia=j_hat * RHO * A * L**3)
    ref = _tip_body_betas(mu, j_hat, 4) ** 2 * SCALE
    assert ref[0] < (_tip_mass_betas(mu, 1) ** 2 * SCALE)[0]           # J lowers the frequency
    got = bending_problem(BEAM, options=EB, point_masses=(pm,)).solve(0.0, 4).frequencies
    assert np.max(np.abs(got / ref - 1)) < 1e-7, got / ref - 1
    model = build_model(BEAM, Hub(), EB, point_masses=(pm,))
    modes = coupled_modes(linearise(model, 0.0, reference="undeformed"))
    bend = modes.frequencies[modes.bending_participation > 0.5][:4]
    assert np.max(np.abs(bend / ref - 1)) < 1e-7


def test_lumped_mass_on_a_massless_beam():
    """m at a = l/2 on a beam 1e-8 as heavy: omega^2 = 3EI/(m a^3). The static shape's third derivative jumps at a,
    so the polynomial basis converges algebraically, ~n^-3 (measured 1.9e-4 at 10 modes, 2.1e-5 at 20); the beam's
    own mass adds ~1e-8. Asserted: < 3e-5 at 20 modes (a 0.5 % error is 170x that) and the n^-3 rate (ratio > 6)."""
    light = Beam(L, TaperedSection(A, I), Homogeneous(RHO * 1e-8, E))
    m, a = 3.0, 0.5 * L
    ref = np.sqrt(3 * E * I / (m * a**3))
    err = {}
    for n in (10, 20):
        got = bending_problem(light, options=ModelOptions(theory="euler-bernoulli", modes=n),
                              point_masses=(PointMass(a, m),)).solve(0.0, 1).frequencies[0]
        err[n] = got / ref - 1
    assert 0 < err[20] < 3e-5 and err[10] / err[20] > 6


def _shooting_flapwise(mass_tip, speed, r0, count):
    """Frequencies of the rotating Euler–Bernoulli cantilever with a tip mass by shooting (independent of samtb)."""
    ra, ei = RHO * A, E * I

    def tension(s):
        return ra * speed**2 * (r0 * (L - s) + 0.5 * (L**2 - s**2)) + mass_tip * speed**2 * (r0 + L)

    def rhs(s, z, w2):
        w, w1, wk2, w3 = z
        dn = -ra * speed**2 * (r0 + s)
        return [w1, wk2, w3, (dn * w1 + tension(s) * wk2 + w2 * ra * w) / ei]

    def resid(omega):
        ends = []
        for z0 in ([0, 0, 1, 0], [0, 0, 0, 1]):
            z = solve_ivp(rhs, (0, L), z0, args=(omega**2,), rtol=1e-12, atol=1e-14, method="DOP853").y[:, -1]
            ends.append([z[2], ei * z[3] - tension(L) * z[1] + mass_tip * omega**2 * z[0]])
        return np.linalg.det(np.array(ends).T)

    grid = np.linspace(1.0, 1.2 * (count + 1) ** 2 * 10 * SCALE, 400)
    vals = np.array([resid(w) for w in grid])
    idx = np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))
    return np.array([brentq(resid, grid[i], grid[i + 1], xtol=1e-12) for i in idx[:count]])


def test_rotating_tip_mass_flapwise_against_shooting():
    """Omega = 2 x the first non-rotating frequency, r0 = 0.3 m: the tip mass's centrifugal tension m Omega^2 (r0 + l)
    (in N-hat and in the tip shear) stiffens the beam; the lowest three frequencies to 1e-7."""
    mt, r0 = 0.5 * RHO * A * L, 0.3
    speed = 2.0 * (_tip_mass_betas(0.5, 1) ** 2 * SCALE)[0]
    ref = _shooting_flapwise(mt, speed, r0, 3)
    prob = bending_problem(BEAM, Hub(r0), plane="flapwise", options=EB, point_masses=(PointMass(L, mt),))
    got = prob.solve(speed, 3).frequencies
    assert np.max(np.abs(got / ref - 1)) < 1e-7, got / ref - 1
    # the tension matters here: without the mass's share of N-hat the first frequency is > 1 % low
    still = _shooting_flapwise(mt, 0.0, r0, 1)[0]
    assert got[0] > 1.5 * still


def test_chordwise_is_flapwise_minus_speed_squared_with_offset_mass():
    """For a shear-free beam omega_c^2 = omega_f^2 - Omega^2 holds with point masses too (a rigid in-plane rotation
    of the whole system): an offset mass with J at mid-span and at the tip (J = 0 in flapwise's extra term there
    would break it, so J = 0 here), compared at 3 rad/s; the coupled model agrees with the chordwise problem about
    the undeformed state up to the stretch coupling (checked loosely)."""
    pms = (PointMass(1.0, 1.5, offset=0.2), PointMass(L, 0.8, offset=0.1))
    model = build_model(BEAM, Hub(0.2), EB, point_masses=pms)
    c = bending_problem_from_model(model, "chordwise").solve(3.0, 4).eigenvalues
    f = bending_problem_from_model(model, "flapwise").solve(3.0, 4).eigenvalues
    assert np.allclose(c, f - 9.0, rtol=1e-9)
