"""A hinged root with a spring and a damper in the time simulation (docs/model.md §3.10): free decay against
the complex eigenvalue of the linearised model, the energy balance T + U + D (- the hub's work) = const,
the hinge moment output."""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from samtb import Beam, Homogeneous, Hub, ModelOptions, SpinUp, TaperedSection, Tolerances, build_model, simulate_model
from samtb.analysis.coupled import coupled_modes, linearise
from samtb.model.motion import ConstantSpeed
from samtb.model.root import RootCondition

TIGHT = Tolerances(rtol=1e-9, atol_slope=1e-12, atol_strain=1e-10, rate=100.0)
BEAM = Beam(2.0, TaperedSection(6e-4, 1.8e-7), Homogeneous(2700.0, 7e10, 0.33))
ROOT = RootCondition("hinged", 500.0, 4.0)


def peaks(v):
    """Maxima of a sampled history, refined by a parabola through the three samples around each: (times
    as fractional sample indices, values)."""
    i = np.flatnonzero((v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])) + 1
    a, b, c = v[i - 1], v[i], v[i + 1]
    return i + 0.5 * (a - c) / (a - 2 * b + c), b - 0.125 * (a - c) ** 2 / (a - 2 * b + c)


@pytest.mark.parametrize("rot", [False, True])
def test_free_decay_matches_the_complex_eigenvalue(rot):
    """Euler–Bernoulli (rot False) and Timoshenko with rotary inertia (rot True: psi dynamic, so the damper
    acts on it) blade on a lag spring k = 500 N m/rad and damper c = 4 N m s/rad, hub at rest. The reference
    is the lowest eigenvalue lambda = -zeta omega_n + i omega_d (and its complex mode x) of the linearised
    model with D = c g g^T (coupled analysis). The damping is non-proportional, so the run starts on the
    exact linear solution q = Re(x e^(lambda t)) (q0 = Re x, qdot0 = Re(lambda x), 1 mm at the tip), which
    excites no other mode but through the O(v^2/l^2) = 2.5e-7 geometric nonlinearity. The peak times give
    omega_d and the logarithmic decrement zeta (parabolic peak fit on 2 ms samples of the 0.59 s period).
    Seen: omega_d 1.8e-8 / 1.0e-9, zeta 7.5e-9 / 2.8e-8 (EB / Timoshenko); tolerances 1e-6 on both (a 0.5 %
    error in k or c shows). And T + U + D is
    constant (no work on the beam) to 1e-6 of the initial energy."""
    theory = "timoshenko" if rot else "euler-bernoulli"
    model = build_model(BEAM, Hub(0.1), ModelOptions(theory=theory, modes=6, rotary_inertia=rot), root=ROOT)
    mode = coupled_modes(linearise(model, 0.0, reference="undeformed"), 1)
    omega_d, zeta = mode.frequencies[0], mode.damping_ratios[0]
    assert 0.01 < zeta < 0.05
    lam, x = mode.real_parts[0] + 1j * omega_d, mode.vectors[:, 0]
    scale = 0.001 / abs(model.tip_jacobian(np.zeros(model.n))[1] @ x.real)
    dt = 0.002
    r = simulate_model(model, ConstantSpeed(0.0), 3.0, dt, initial_q=scale * x.real,
                       initial_q_dot=scale * (lam * x).real, tolerances=TIGHT)
    v = r.v_tip if r.v_tip[0] > 0 else -r.v_tip
    t_pk, p = peaks(v)
    assert p.size >= 4
    period = dt * np.mean(np.diff(t_pk))
    assert abs(2 * np.pi / period / omega_d - 1) < 1e-6
    delta = np.log(p[0] / p[-1]) / (p.size - 1)
    measured = delta / np.sqrt(4 * np.pi**2 + delta**2)
    assert abs(measured / zeta - 1) < 1e-6
    e = r.kinetic_energy + r.strain_energy + r.dissipated_energy
    assert np.ptp(e) <= 1e-6 * e[0]
    assert r.dissipated_energy[-1] > 0.3 * e[0]          # the damper did dissipate: the check has teeth
    # the hinge transmits its spring moment k psi(0) (the elastic root moment of a hinged root)
    moment = ROOT.stiffness * (r.q @ model.psi_root)
    assert np.allclose(r.root_bending_moment_elastic, moment, rtol=1e-12, atol=1e-12 * np.abs(moment).max())


def test_spin_up_energy_balance_with_the_hinge_damper():
    """A spin-up (paper eq. 23 law, 0 -> 20 rad/s in 2 s) of the hinged blade with spring and damper:
    T + U + D equals the work of the hub torque, int tau theta_dot dt (Simpson on the 1 ms samples),
    to 1e-5 of the final kinetic energy (integrator at rtol 1e-9, the quadrature of the work ~1e-7)."""
    model = build_model(BEAM, Hub(0.1), ModelOptions(theory="euler-bernoulli", modes=6), root=ROOT)
    r = simulate_model(model, SpinUp(20.0, 2.0), 2.5, 0.001, tolerances=TIGHT)
    work = cumulative_simpson(r.torque * r.theta_dot, x=r.t, initial=0.0)
    e = r.kinetic_energy + r.strain_energy + r.dissipated_energy
    assert np.max(np.abs(e - work)) <= 1e-5 * r.kinetic_energy[-1]
    assert r.dissipated_energy[-1] > 1e-4 * r.kinetic_energy[-1]
