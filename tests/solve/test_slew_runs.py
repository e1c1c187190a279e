"""Slews of a flexible arm (samtb.model.motion.Slew) through the integrator.

References, independent of the integrated equations:

* the rigid arm: as EI -> infinity the driving torque is (J_hub + int rho A (r0 + s)^2 ds [+ int rho I ds])
  theta_ddot, and its impulse up to mid-slew the angular momentum J theta_dot(Ts/2);
* the residual vibration of the first mode: linearised about rest, the clamped-beam mode
  eta'' + w^2 eta = -G theta_ddot(t) (G = phi^T M_q,theta, phi^T M_qq phi = 1) leaves after the slew the
  amplitude |eta| = G |F(w)| / w, F(w) = int_0^Ts theta_ddot e^{-i w t} dt, which for the cycloidal law is
  F = (2 pi D / Ts^2) W (1 - e^{-i w Ts}) / (W^2 - w^2), W = 2 pi / Ts (Duhamel's integral, worked out
  in closed form): zero at w Ts = 2 pi n, n >= 2;
* the work-energy theorem int tau theta_dot dt = E(t) - E(0).
"""

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import cumulative_simpson

from samtb import Beam, Homogeneous, Hub, ModelOptions, TaperedSection, Tolerances, build_model, simulate_model
from samtb.model.motion import Slew

kernels = pytest.importorskip("samtb.solve.kernels")

# 1 m aluminium arm, 20 mm x 3 mm (examples/slew.toml): first clamped frequency 15.5 rad/s
A, I, RHO, E, L, R0, JH = 6e-5, 4.5e-11, 2700.0, 70e9, 1.0, 0.05, 0.01
#: the strain coefficients' own scale (~1e-9 here) makes the default atol_strain ~3e-16, which costs
#: 40x the steps on the stiff axial modes for nothing the bending response can see
TOL = Tolerances(rtol=1e-7, atol_strain=1e-14)


def arm(stiffening=1.0, **options):
    return build_model(Beam(L, TaperedSection(A, I), Homogeneous(RHO, E * stiffening)), Hub(R0, JH),
                       ModelOptions(modes=3, **options))


@pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("motion", [Slew(1.5, 2.0, 0.3), Slew(-0.7, 0.4), Slew(1.5, 2.0, 0.3, "bang-bang"),
                                    Slew(1.5, 2.0, 0.0, "trapezoidal"), Slew(1.0, 1.0, 0.1, "trapezoidal", 0.1)],
                         ids=["cycloidal", "cycloidal-short", "bang-bang", "trapezoidal", "trapezoidal-0.1"])
def test_compiled_slew_law_equals_the_motion_object(motion):
    """The kernel's SLEW law is samtb.model.motion.slew_law compiled: bit for bit (a stale numba cache after
    an edit of motion.py would show here), and the compiled engine runs slews."""
    assert kernels.supported(motion)
    args = kernels.pack(arm(), motion)
    assert args.law.kind == kernels.SLEW
    t = np.concatenate([np.linspace(0.0, 3.0, 3001), motion.breakpoints])
    assert np.array_equal(kernels.hub_history(args, t), np.array([motion(ti) for ti in t]))


@pytest.mark.parametrize("rot", [False, True])
def test_stiff_arm_torque_is_rigid_inertia_times_acceleration(rot):
    """EI x 1e4 (first frequency 1550 rad/s), cycloidal slew 0.5 rad in 1 s, first half. The impulse
    int_0^{Ts/2} tau dt equals J theta_dot(Ts/2) to 1e-5 (seen 9e-7; a 0.5 % error in the beam's inertia
    would be 4e-3). The torque itself carries the first mode rung by the cycloid's jerk jump at the start,
    of relative size ~ (2 pi / Ts) / w1 = 4e-3 (seen 3.4e-3; 1.1e-2 at EI x 1e3): bound 5e-3."""
    model = arm(1e4, theory="euler-bernoulli", rotary_inertia=rot)
    j_rigid = JH + RHO * A * ((R0 + L) ** 3 - R0**3) / 3.0 + (RHO * I * L if rot else 0.0)
    r = simulate_model(model, Slew(0.5, 1.0), 0.5, 0.0005, tolerances=TOL)
    ref = j_rigid * r.theta_ddot
    assert np.max(np.abs(r.torque - ref)) <= 5e-3 * np.max(np.abs(ref))
    impulse = cumulative_simpson(r.torque, x=r.t)[-1]
    assert impulse == pytest.approx(j_rigid * r.theta_dot[-1], rel=1e-5)
    assert r.theta_dot[-1] == pytest.approx(2 * 0.5 / 1.0, rel=1e-12)


def first_mode(model):
    """w1 [rad/s], phi1 (mass-normalised) and G = phi1^T M_q,theta of the clamped arm at rest."""
    zero = np.zeros(model.n)
    mass, _ = model.mass_and_bias(zero, zero, 0.0)
    w2, phi = scipy.linalg.eigh(model.stiffness, mass[1:, 1:])
    return np.sqrt(w2[0]), phi[:, 0], phi[:, 0] @ mass[1:, 0], mass[1:, 1:]


def cycloidal_residual(w, gamma, angle, ts):
    """Closed-form residual amplitude of the first modal coordinate (module docstring)."""
    big = 2 * np.pi / ts
    f = (2 * np.pi * angle / ts**2) * big * (1 - np.exp(-1j * w * ts)) / (big**2 - w**2)
    return abs(gamma) * abs(f) / w


def test_residual_vibration_of_a_cycloidal_slew():
    """0.2 rad slews of the flexible arm. The residual amplitude of the first mode,
    sqrt(eta^2 + (eta'/w1)^2) with eta = phi1^T M q, is constant after the slew and equals the closed
    form to 1e-3 at Ts = 2.5 and 3.5 periods (seen 2.3e-4 and 2.3e-5: the centrifugal stiffening during
    the slew, O((theta_dot/w1)^2), is what the linear closed form leaves out); at Ts = 2 and 3 periods,
    its zeros, it is < 5e-3 of the half-integer one (seen 1.8e-3 and 8e-5)."""
    model = arm()
    w1, phi, gamma, mqq = first_mode(model)
    period = 2 * np.pi / w1
    amp = {}
    for n in (2.0, 2.5, 3.0, 3.5):
        ts = n * period
        r = simulate_model(model, Slew(0.2, ts), ts + 2 * period, 0.002, tolerances=TOL)
        after = r.t > ts
        eta, eta_dot = r.q[after] @ mqq @ phi, r.q_dot[after] @ mqq @ phi
        a = np.sqrt(eta**2 + (eta_dot / w1) ** 2)
        assert np.ptp(a) <= 1e-3 * a.mean() + 1e-12
        amp[n] = a.mean()
        if n % 1:
            assert amp[n] == pytest.approx(cycloidal_residual(w1, gamma, 0.2, ts), rel=1e-3)
    assert amp[2.0] < 5e-3 * amp[2.5] and amp[3.0] < 5e-3 * amp[2.5]


def test_slew_work_energy_balance():
    """Cycloidal 90 deg in 1 s from t = 0.1 s, 1.5 s in all: int tau theta_dot dt = E(t) - E(0)
    (Simpson on 1 ms samples, ~1e-9 of E here); bound 1e-6 of max E covers the integrator at rtol 1e-9."""
    model = arm()
    r = simulate_model(model, Slew(np.pi / 2, 1.0, 0.1), 1.5, 0.001,
                       tolerances=Tolerances(rtol=1e-9, atol_strain=1e-15))
    e = r.total_energy
    work = cumulative_simpson(r.torque * r.theta_dot, x=r.t, initial=0.0)
    assert np.max(np.abs(work - (e - e[0]))) <= 1e-6 * e.max()
    assert r.theta[-1] == pytest.approx(np.pi / 2, rel=1e-15) and r.theta_dot[-1] == 0.0


@pytest.mark.parametrize("profile", ["bang-bang", "trapezoidal"])
def test_discontinuous_profiles_run_and_stop_at_the_angle(profile):
    """The profiles with theta_ddot jumps run in the compiled engine (step bounded by Slew.max_step) and
    the hub stops at D at rest (a smoke test: the quantitative checks are the cycloidal ones above)."""
    motion = Slew(0.5, 1.0, 0.0, profile)
    r = simulate_model(arm(), motion, 1.2, 0.002, tolerances=Tolerances(atol_strain=1e-12))
    assert r.stats.status == "success"
    assert r.stats.method == "Radau (compiled)" or not kernels.HAVE_NUMBA
    assert r.theta[-1] == pytest.approx(0.5, rel=1e-15) and r.theta_dot[-1] == 0.0
    assert np.all(np.isfinite(r.torque)) and np.abs(r.v_tip).max() > 1e-3
