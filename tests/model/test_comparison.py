"""The comparison models (theory = "linear", "hybrid", "euler-bernoulli") against independent references.

References:

* the static cantilever under the Euler load of a hub acceleration a at zero speed, q(s) = -rho A a (r0 + s)
  (closed form, Timoshenko shear term included);
* the quasi-static in-plane deflection under the Euler load at constant speed Omega, from the beam ODE
  EI w'''' - (N w')' - rho A Omega^2 w = -rho A a (r0 + s) solved by scipy's collocation BVP solver, with the
  centrifugal tension N(s) (stiffened models) or N = 0 (the linear model has no dynamic stiffening);
* the chordwise natural frequencies of the rotating uniform beam: omega_c^2 = omega_f^2 - lambda^2 with the
  flapwise values of Wright et al. (1982) for the stiffened models (docs/model.md §7), and
  omega_c^2 = 3.51602^2 - lambda^2 for the linear model, which is unstable (a real eigenvalue
  sqrt(lambda^2 - 3.51602^2)) above lambda = 3.51602: the divergence threshold of the Kane spin-up;
* SAMTB itself where the hybrid model must agree with it (small deflection), and the size of the terms the
  hybrid kinematics truncate where they must not.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from samtb import (Beam, CallableMotion, Homogeneous, Hub, ModelOptions, SimulationError, SpinUp, TaperedSection,
                   build_model, simulate_model, steady_state)
from samtb.solve.integrate import Tolerances

BETA1 = 3.516015      # first root of 1 + cos(b) cosh(b) = 0, squared: 1.8751041^2
KANE = Beam(8.0, TaperedSection(7.297e-5, 8.219e-9), Homogeneous(2767.0, 6.895e10, 0.3), 5 / 6)
STOCKY = Beam(1.0, TaperedSection(0.01, 0.1**4 / 12), Homogeneous(7800.0, 2.1e11, 0.3), 5 / 6)   # l/r = 34.6
#: flapwise first frequencies of the uniform rotating EB cantilever, sigma = 0 (Wright et al. 1982)
WRIGHT = {1.0: 3.6816, 2.0: 4.1373, 4.0: 5.5850}
STIFFENED = ("timoshenko", "euler-bernoulli", "hybrid")


def _props(beam):
    p = beam.properties(np.zeros(1))
    return p.mass[0], p.bending_stiffness[0], p.shear_stiffness[0]


def _ramp(t1):
    """r(t) = t/t1 - sin(2 pi t/t1)/(2 pi) up to t1, then 1: r, r' and r'' are continuous."""
    def r(t):
        return 1.0 if t >= t1 else t / t1 - math.sin(2 * math.pi * t / t1) / (2 * math.pi)
    return r


def _euler_load_run(beam, hub, theory, a, omega, t1, modes=6):
    """Simulate a hub held at speed ``omega`` (0 allowed) whose angular acceleration ramps to ``a``.

    The motion is deliberately not integrable (theta_dot stays at omega while theta_ddot = a r(t)): it applies
    the Euler load alone, on top of the steady state at omega. The smooth ramp over t1 leaves a residual
    oscillation of relative amplitude about 2 (2 pi)^2 / (omega_1 t1)^3 (SDOF estimate: r''' jumps by
    (2 pi)^2/t1^3 at both ends of the ramp), below 1e-4 here.
    """
    model = build_model(beam, hub, ModelOptions(theory=theory, modes=modes))
    r = _ramp(t1)
    motion = CallableMotion(lambda t: omega * t, lambda t: omega, lambda t: a * r(t))
    q0 = steady_state(model, omega) if omega else None
    res = simulate_model(model, motion, t1 + 5.0, 0.5, initial_q=q0, tolerances=Tolerances(rtol=1e-8))
    return res


@pytest.mark.parametrize("theory", ["linear", "hybrid", "euler-bernoulli", "timoshenko"])
def test_static_euler_load_at_zero_speed_closed_form(theory):
    """At zero speed every theory must give the static cantilever deflection under q = -rho A a (r0 + s):

    v_tip = -rho A a [ (11 l^5/120 + r0 l^4/8) / EI + (l^3/3 + r0 l^2/2) / (kappa G A) ],

    the shear term only for Timoshenko (on the Kane beam it is 2e-5 of the total). Hub radius 0.5 m.
    Tolerance 3e-4 relative: the ramp residual (< 1e-4, see _euler_load_run), the integration (rtol 1e-8) and
    the geometric nonlinearity at v/l = 1.4e-3 (relative O(alpha^2) ~ 1e-6); the polynomial slope basis
    holds the exact quartic slope of this load.
    """
    r0, a = 0.5, 0.01
    mass, ei, kga = _props(KANE)
    l = KANE.length
    shear = (l**3 / 3 + r0 * l**2 / 2) / kga if theory == "timoshenko" else 0.0
    exact = -mass * a * ((11 * l**5 / 120 + r0 * l**4 / 8) / ei + shear)
    res = _euler_load_run(KANE, Hub(radius=r0), theory, a, 0.0, 40.0)
    tail = res.v_tip[res.t >= 40.0]
    assert np.max(np.abs(tail / exact - 1)) < 3e-4


def test_static_euler_load_shear_term_stocky_timoshenko():
    """On a stocky beam (l/r = 34.6) the shear term is 0.95 % of the tip deflection: SAMTB must match the
    closed form with it to 3e-4 (i.e. the shear term to 3 %) and miss the Euler–Bernoulli value by > 0.8 %."""
    a = 1.0
    mass, ei, kga = _props(STOCKY)
    l = STOCKY.length
    bending = -mass * a * 11 * l**5 / 120 / ei
    exact = bending - mass * a * (l**3 / 3) / kga
    assert 0.009 < (exact - bending) / exact < 0.01
    res = _euler_load_run(STOCKY, Hub(), "timoshenko", a, 0.0, 2.0, modes=8)
    v = res.v_tip[-1]
    assert abs(v / exact - 1) < 3e-4
    assert abs(v / bending - 1) > 8e-3


def _bvp_tip(beam, omega, a, stiffened):
    """Tip deflection of EI w'''' - (N w')' - rho A omega^2 w = -rho A a s (uniform beam, r0 = 0), clamped-free."""
    mass, ei, _ = _props(beam)
    l = beam.length

    def n_of(s):
        return mass * omega**2 * (l**2 - s**2) / 2 if stiffened else 0.0 * s

    def dn(s):
        return -mass * omega**2 * s if stiffened else 0.0 * s

    def f(s, y):
        w, w1, w2, w3 = y
        w4 = (dn(s) * w1 + n_of(s) * w2 + mass * omega**2 * w - mass * a * s) / ei
        return np.vstack([w1, w2, w3, w4])

    def bc(ya, yb):
        return np.array([ya[0], ya[1], yb[2], yb[3]])

    s = np.linspace(0, l, 201)
    sol = solve_bvp(f, bc, s, np.zeros((4, s.size)), tol=1e-10, max_nodes=100000)
    assert sol.success
    return float(sol.sol(l)[0])


@pytest.mark.parametrize("theory", ["linear", "euler-bernoulli", "hybrid"])
def test_quasi_static_lag_at_constant_speed(theory):
    """At lambda = 1 (Omega = 0.828 rad/s) under a = 0.01 rad/s^2 the lag follows the in-plane beam ODE
    EI w'''' - (N w')' - rho A Omega^2 w = -rho A a s: with the centrifugal tension N for the stiffened models,
    with N = 0 for the linear one. The two references differ by 10 %; tolerance 3e-4 as in the static test."""
    mass, ei, _ = _props(KANE)
    omega = math.sqrt(ei / (mass * KANE.length**4))           # lambda = 1
    a = 0.01
    stiffened = theory != "linear"
    ref = _bvp_tip(KANE, omega, a, stiffened)
    other = _bvp_tip(KANE, omega, a, not stiffened)
    assert abs(other / ref - 1) > 0.05
    res = _euler_load_run(KANE, Hub(), theory, a, omega, 40.0, modes=8)
    tail = res.v_tip[res.t >= 40.0]
    assert np.max(np.abs(tail / ref - 1)) < 3e-4


def _linearised_eigenvalues(model, omega):
    """Eigenvalues of M x'' + G x' + K x = 0, the model's equations (mass_and_bias) linearised about q = 0 by
    central differences at hub speed omega held constant."""
    n = model.n
    z = np.zeros(n)
    mass = model.mass_and_bias(z, z, omega)[0][1:, 1:]
    k, g = np.zeros((n, n)), np.zeros((n, n))
    h = 1e-6
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        k[:, j] = (model.mass_and_bias(e, z, omega)[1][1:] - model.mass_and_bias(-e, z, omega)[1][1:]) / (2 * h)
        g[:, j] = (model.mass_and_bias(z, e, omega)[1][1:] - model.mass_and_bias(z, -e, omega)[1][1:]) / (2 * h)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(mass, k), -np.linalg.solve(mass, g)]])
    return np.linalg.eigvals(a)


@pytest.mark.parametrize("lam", sorted(WRIGHT))
@pytest.mark.parametrize("theory", STIFFENED + ("linear",))
def test_rotating_chordwise_frequency(theory, lam):
    """First chordwise frequency of the spinning Kane beam (slenderness 754), dimensionless.

    Stiffened models: sqrt(omega_f^2 - lambda^2) with Wright et al.'s omega_f (4 decimals: <= 2e-5 relative
    after the subtraction); the Coriolis coupling to stretch and, for Timoshenko, shear change it by
    < 5e-5 on this slender beam: rtol 1e-4. Linear model: sqrt(3.51602^2 - lambda^2) (no stiffening, same mass),
    rtol 1e-5; above lambda = 3.51602 (lambda = 4) it has instead a real eigenvalue sqrt(lambda^2 - 3.51602^2),
    the divergence of the Kane spin-up, rtol 1e-4.
    """
    mass, ei, _ = _props(KANE)
    unit = math.sqrt(ei / (mass * KANE.length**4))
    model = build_model(KANE, Hub(), ModelOptions(theory=theory, modes=8))
    ev = _linearised_eigenvalues(model, lam * unit) / unit
    growth = float(np.max(ev.real))
    freqs = np.sort(np.abs(ev.imag[ev.imag > 1e-9]))
    if theory == "linear":
        if lam < BETA1:
            assert growth < 1e-8
            assert freqs[0] == pytest.approx(math.sqrt(BETA1**2 - lam**2), rel=1e-5)
        else:
            assert growth == pytest.approx(math.sqrt(lam**2 - BETA1**2), rel=1e-4)
    else:
        assert growth < 1e-8
        assert freqs[0] == pytest.approx(math.sqrt(WRIGHT[lam] ** 2 - lam**2), rel=1e-4)


def test_linear_model_diverges_just_above_its_bending_frequency():
    """Kane spin-up (eq. 23, T = 15 s, 30 s): the linear model stays bounded at omega0 = 0.9 omega_1 and diverges
    at 1.1 omega_1 (omega_1 = 3.51602 sqrt(EI/(rho A l^4)) = 2.9105 rad/s); SAMTB is bounded at both and far
    beyond (omega0 = 8)."""
    mass, ei, _ = _props(KANE)
    w1 = BETA1 * math.sqrt(ei / (mass * KANE.length**4))
    assert w1 == pytest.approx(2.9105, abs=1e-4)
    lin = build_model(KANE, Hub(), ModelOptions(theory="linear", modes=6))
    res = simulate_model(lin, SpinUp(0.9 * w1, 15.0), 30.0, 0.1)
    assert np.max(np.abs(res.v_tip)) < 1.0
    with pytest.raises(SimulationError) as info:
        simulate_model(lin, SpinUp(1.1 * w1, 15.0), 30.0, 0.1)
    assert info.value.result is not None and info.value.time > 10.0
    samtb = build_model(KANE, Hub(), ModelOptions(theory="timoshenko", modes=6))
    assert np.max(np.abs(simulate_model(samtb, SpinUp(8.0, 15.0), 30.0, 0.1).v_tip)) < 1.0


def _spin(theory, omega0, modes=8):
    return simulate_model(build_model(KANE, Hub(), ModelOptions(theory=theory, modes=modes)),
                          SpinUp(omega0, 15.0), 30.0, 0.05)


@pytest.fixture(scope="module")
def kane_pairs():
    """(hybrid, exact Euler–Bernoulli) Kane spin-ups; EB isolates the kinematics (shear is 2e-5 here)."""
    return {w: (_spin("hybrid", w, m), _spin("euler-bernoulli", w, m)) for w, m in ((0.6, 8), (2.0, 8), (8.0, 8),
                                                                                     (20.0, 12))}


def _rel(a, b):
    return float(np.max(np.abs(a.v_tip - b.v_tip)) / np.max(np.abs(b.v_tip)))


@pytest.mark.parametrize("omega0", [0.6, 2.0])
def test_hybrid_agrees_with_samtb_at_low_speed(kane_pairs, omega0):
    """At small deflection the hybrid kinematics (1 + eps - alpha^2/2, alpha) equal the exact ones up to terms of
    relative order alpha^2: max_t |v_h - v_exact| <= 2 (v_peak/l)^2 max|v| (v/l = 0.011 and 0.035 here; the
    factor 2 bounds the tip slope over v/l of the lag shape, 1.3, squared), and below 0.2 %. The SAMTB
    (Timoshenko) history is the same as EB's to 3e-5 here (tests of fig. 3)."""
    hyb, ex = kane_pairs[omega0]
    slope = np.max(np.abs(ex.v_tip)) / KANE.length
    assert _rel(hyb, ex) <= 2 * slope**2
    assert _rel(hyb, ex) < 2e-3


def test_hybrid_departs_at_high_speed_by_its_truncation(kane_pairs):
    """At omega0 = 8 and 20 rad/s (v/l = 0.12, 0.20) the hybrid model lags more than the exact one (its missing
    quartic terms soften the centrifugal stiffening) by a relative peak difference of order (v/l)^2: the ratio
    lies in [0.5, 3] at both speeds, and the difference grows at least tenfold from 2 to 20 rad/s."""
    ratios = {}
    for w in (8.0, 20.0):
        hyb, ex = kane_pairs[w]
        ph, pe = np.max(np.abs(hyb.v_tip)), np.max(np.abs(ex.v_tip))
        assert ph > pe
        ratios[w] = (ph / pe - 1) / (pe / KANE.length) ** 2
        assert 0.5 <= ratios[w] <= 3.0
    assert _rel(*kane_pairs[20.0]) > 10 * _rel(*kane_pairs[2.0])


def test_first_order_model_of_ref9():
    """samtb.reproduce.kane.first_order_history (the hybrid equations linearised in q about the undeformed beam,
    Liu & Hong's first-order approximate coupling model): at omega0 = 0.6 rad/s it equals the nonlinear
    hybrid model up to the neglected terms, max_t|dv| <= 2 (v/l)^2 max|v| as above; at omega0 = 50 rad/s it stays
    bounded (it is linear) with a peak within 5 % of SAMTB's converged 2.559 m (fig. 3), where the nonlinear
    hybrid model diverges (at t ~ 5.2 s, |v| ~ 8 m)."""
    from samtb.reproduce.kane import first_order_history

    model = build_model(KANE, Hub(), ModelOptions(theory="hybrid", modes=8))
    t, v, u = first_order_history(model, SpinUp(0.6, 15.0), 30.0, 0.05)
    hyb = _spin("hybrid", 0.6)
    np.testing.assert_allclose(t, hyb.t)
    peak = np.max(np.abs(hyb.v_tip))
    assert np.max(np.abs(v - hyb.v_tip)) <= 2 * (peak / KANE.length) ** 2 * peak
    t, v, u = first_order_history(model, SpinUp(50.0, 15.0), 30.0, 0.1)
    assert t[-1] == pytest.approx(30.0) and np.all(np.isfinite(v))
    assert abs(np.max(np.abs(v)) / 2.559 - 1) < 0.05
    with pytest.raises(SimulationError) as info:
        simulate_model(model, SpinUp(50.0, 15.0), 30.0, 0.1)
    assert 4.0 < info.value.time < 6.0
