"""Kelvin–Voigt structural damping in the time simulation (docs/model.md §3.7): the free decay of the first
mode against zeta = eta omega_1 / 2, the energy balance with the dissipated energy, eta = 0 unchanged."""

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import cumulative_simpson

from samtb import (Beam, FreeHub, Homogeneous, Hub, ModelOptions, SpinUp, TaperedSection, Tolerances, build_model,
                   simulate_model)
from samtb.model.motion import ConstantSpeed

TIGHT = Tolerances(rtol=1e-9, atol_slope=1e-11, atol_strain=1e-14, rate=100.0)


def kane_beam():
    """Kane, Ryan & Banerjee (1987) beam: l = 8 m, A = 7.297e-5 m^2, I = 8.219e-9 m^4, rho = 2767, E = 6.895e10."""
    return Beam(8.0, TaperedSection(7.297e-5, 8.219e-9), Homogeneous(2767.0, 6.895e10, 0.3))


def first_mode(model):
    """omega_1 [rad/s] and the first mode of the beam at rest, K phi = omega^2 M(0) phi (flexible coordinates)."""
    zero = np.zeros(model.n)
    mass, _ = model.mass_and_bias(zero, zero, 0.0)
    w2, vec = scipy.linalg.eigh(model.stiffness, mass[1:, 1:])
    return float(np.sqrt(w2[0])), vec[:, 0]


def peaks(v):
    """Maxima of a sampled history, refined by a parabola through the three samples around each."""
    i = np.flatnonzero((v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])) + 1
    a, b, c = v[i - 1], v[i], v[i + 1]
    return b - 0.125 * (a - c) ** 2 / (a - 2 * b + c)


@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli"])
def test_free_decay_of_the_first_mode_matches_zeta(theory):
    """Non-rotating Kane cantilever started in its first mode (1 cm at the tip), eta = 2 zeta / omega_1 with
    zeta = 0.02. Stiffness-proportional damping of a linear system keeps the mode uncoupled and gives it
    zeta_1 = eta omega_1 / 2 exactly, so the logarithmic decrement over the 5 cycles,
    delta = ln(v_0/v_5)/5 = 2 pi zeta / sqrt(1 - zeta^2), must return zeta. Errors: the parabolic peak
    refinement on 2 ms samples (period 2.16 s) and the O(v^2/l^2) = 2e-6 geometric nonlinearity: 1e-4
    relative is tight enough to catch a 0.5 % error in the damping force; seen 3.6e-7."""
    base = build_model(kane_beam(), Hub(), ModelOptions(theory=theory, modes=5))
    omega1, phi = first_mode(base)
    zeta = 0.02
    model = build_model(kane_beam(), Hub(), ModelOptions(theory=theory, modes=5, retardation_time=2 * zeta / omega1))
    q0 = phi * 0.01 / abs(model.tip_jacobian(np.zeros(model.n))[1] @ phi)
    r = simulate_model(model, ConstantSpeed(0.0), 14.0, 0.002, initial_q=q0, tolerances=TIGHT)
    p = peaks(r.v_tip if r.v_tip[0] > 0 else -r.v_tip)
    assert p.size >= 6
    cycles = p.size - 1
    delta = np.log(p[0] / p[-1]) / cycles
    measured = delta / np.sqrt(4 * np.pi**2 + delta**2)
    assert abs(measured / zeta - 1) < 1e-4
    # the energy balance of a free decay: T + U + D is constant (no work on the beam)
    e = r.kinetic_energy + r.strain_energy + r.dissipated_energy
    assert np.ptp(e) <= 1e-6 * e[0]
    assert r.dissipated_energy[-1] > 0.5 * e[0]      # most of the energy is gone: the check has teeth


def test_spin_up_energy_balance_with_damping():
    """Kane spin-up (omega0 = 4 rad/s, T = 15 s) with eta = 0.01 s: the work of the driving torque equals
    the change of T + U plus the dissipated energy, int tau theta_dot dt = E(t) - E(0) + D(t). D is integrated
    with the motion (the last state, docs/model.md §3.7), the hub work by Simpson on 5 ms samples as in
    tests/solve/test_integrate.py (accurate to ~1e-9 of E there); 1e-6 of max E is the tolerance of that
    undamped test. D (3.4e-3 J) is small beside E (276 J), so the balance is also held to 1e-3 of D: a D
    off by 0.5 % would fail. Seen: 1e-10 of E, 8e-6 of D."""
    model = build_model(kane_beam(), Hub(), ModelOptions(modes=5, retardation_time=0.01))
    r = simulate_model(model, SpinUp(4.0, 15.0), 20.0, 0.005, tolerances=TIGHT)
    e = r.total_energy
    work = cumulative_simpson(r.torque * r.theta_dot, x=r.t, initial=0.0)
    err = np.max(np.abs(work - (e - e[0] + r.dissipated_energy)))
    assert err <= 1e-6 * e.max()
    assert err <= 1e-3 * r.dissipated_energy[-1]
    assert np.all(np.diff(r.dissipated_energy) >= -1e-12 * e.max())


def test_free_hub_energy_balance_with_damping_scipy_engine():
    """Free hub (J = 5 kg m^2, r0 = 0.5 m) under a constant torque of 2 N m, eta = 0.02 s, numpy/scipy engine:
    the hub work is exactly tau (theta - theta_0), so T + U + D - tau (theta - theta_0) is constant to the
    integrator's tolerance (rtol 1e-9: 1e-7 of the kinetic energy, 1e-5 of D here). Seen: 4e-11."""
    model = build_model(kane_beam(), Hub(0.5, 5.0), ModelOptions(modes=3, retardation_time=0.02))
    r = simulate_model(model, FreeHub.constant(2.0), 3.0, 0.01, tolerances=TIGHT, engine="scipy")
    balance = r.kinetic_energy + r.strain_energy + r.dissipated_energy - 2.0 * (r.theta - r.theta[0])
    assert np.ptp(balance) <= 1e-7 * r.kinetic_energy.max()
    assert r.dissipated_energy[-1] > 1e-4 * r.kinetic_energy.max()


@pytest.mark.parametrize("engine", ["compiled", "scipy"])
def test_zero_retardation_time_is_the_undamped_model_bit_for_bit(engine):
    """eta = 0 takes the undamped arithmetic: the same state layout, the same numbers, D = 0."""
    motion = SpinUp(4.0, 15.0)
    a = simulate_model(build_model(kane_beam(), Hub(), ModelOptions(modes=3)), motion, 2.0, 0.1, engine=engine)
    b = simulate_model(build_model(kane_beam(), Hub(), ModelOptions(modes=3, retardation_time=0.0)), motion, 2.0, 0.1,
                       engine=engine)
    for name in ("q", "q_dot", "v_tip", "torque", "kinetic_energy", "root_bending_moment"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert a.stats.steps == b.stats.steps
    assert np.all(b.dissipated_energy == 0.0)
