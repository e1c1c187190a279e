"""The feedback-controlled free hub (samtb.model.motion.PDHub) and the Python controller hook
(samtb.solve.control) through the integrator.

References, independent of the integrated equations:

* the rigid arm (EI x 1e4): J theta_ddot = tau with J = J_h + int rho A (r0 + s)^2 ds, so a step of the
  reference under PD is the second-order step response of kp / (J s^2 + kd s + kp) (omega_n^2 = kp / J,
  zeta = kd / (2 sqrt(kp J)); no derivative kick: the step's theta_ref_dot is 0), under PID the step
  response of (kp s + ki) / (J s^3 + kd s^2 + kp s + ki) (scipy.signal, an LTI solver), and under a
  saturated law theta = tau_max t^2 / (2 J) while saturated;
* the closed-loop eigenvalue of the first flexible mode of the linearised model at rest (hub row of the
  mass matrix, K, and the law's gains) for the decay rate under strain feedback;
* the work-energy theorem int tau theta_dot dt = E(t) - E(0) + D(t).
"""

import math
import time

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
from scipy.integrate import cumulative_simpson

from samtb import Beam, Homogeneous, Hub, ModelOptions, TaperedSection, Tolerances, build_model, simulate_model
from samtb.model.motion import FreeHub, PDHub, pd_law
from samtb.model.shaping import zv
from samtb.solve.control import ControllerError, Sensors
from samtb.solve.integrate import _System

kernels = pytest.importorskip("samtb.solve.kernels")
needs_numba = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")

# 1 m aluminium arm, 20 mm x 3 mm (examples/slew.toml): first clamped frequency 15.5 rad/s
A, I, RHO, E, L, R0, JH = 6e-5, 4.5e-11, 2700.0, 70e9, 1.0, 0.05, 0.01
J_RIGID = JH + RHO * A * ((R0 + L) ** 3 - R0**3) / 3.0
TOL = Tolerances(rtol=1e-8, atol_strain=1e-14)
#: the rigid arm's tolerances: its slopes are ~1e-7 rad, which the default scaling would resolve to 1e-15
RIGID_TOL = Tolerances(rtol=1e-8, atol_slope=1e-10, atol_strain=1e-12, atol_angle=1e-10)


def arm(stiffening=1.0, **options):
    return build_model(Beam(L, TaperedSection(A, I), Homogeneous(RHO, E * stiffening)), Hub(R0, JH),
                       ModelOptions(modes=3, **options))


def rigid():
    """EI x 1e4 (first mode 1550 rad/s) with Kelvin-Voigt damping eta = 2 ms (zeta = 1.5 in that mode): the
    step's torque jump rings the stiff modes, which undamped would hold the integrator to ~1e5 steps/s; the
    damping acts on q_dot only, so the rigid-body response is unchanged."""
    return arm(1e4, theory="euler-bernoulli", retardation_time=2e-3)


LAWS = {
    "step": PDHub(target=0.3, kp=2.0, kd=0.4),
    "pid-slew": PDHub(target=-0.5, kp=3.0, kd=0.5, ki=1.5, slew_time=1.2, initial_angle=0.1, initial_speed=0.2),
    "saturated-bang": PDHub(target=1.0, kp=50.0, kd=3.0, torque_limit=0.7, slew_time=1.0, profile="bang-bang"),
    "shaped-strain": PDHub(target=1.0, kp=5.0, kd=1.0, strain_gain=0.4, slew_time=1.0, profile="trapezoidal",
                           accel_fraction=0.2, shaper=zv(15.5, 0.02)),
}


@needs_numba
@pytest.mark.parametrize("motion", LAWS.values(), ids=LAWS.keys())
def test_compiled_pd_law_equals_the_motion_object(motion):
    """The kernel's PD law is samtb.model.motion.pd_law compiled and its reference pd_reference compiled:
    bit for bit (a stale numba cache after an edit of motion.py would show here); the torque from a state
    equals the numpy path's to 1e-14 (the root moment's dot product is summed in another order), and the
    compiled rhs the numpy one to 1e-10 (as tests/solve/test_kernels.py: Cholesky vs LU)."""
    model = arm()
    args = kernels.pack(model, motion)
    assert args.law.kind == kernels.PD and kernels.supported(motion)
    law = args.law
    rng = np.random.default_rng(5)
    for t in np.concatenate([np.linspace(0.0, 3.0, 301), [1.0, 0.2, 1.2]]):
        assert kernels._pd_reference(law, t) == motion.reference(t)
        e, ed, z, m = rng.standard_normal(4)
        assert kernels._pd_law(law.kp, law.kd, law.ki, law.torque_limit, law.strain_gain, e, ed, z, m) == \
            pd_law(motion.kp, motion.kd, motion.ki, motion.torque_limit, motion.strain_gain, e, ed, z, m)
    system = _System(model, motion)
    size = 2 * model.n + 2 + (1 if motion.integral else 0)
    for t in (0.0, 0.5, 1.1, 2.5):
        y = 0.05 * rng.standard_normal(size)
        tau_k = kernels._pd_torque(args, t, y, y[1 : model.n + 1].copy())
        assert tau_k == pytest.approx(system.torque(t, y), rel=1e-14, abs=1e-14)
        ref, got = system(t, y), kernels.rhs(t, y, args)
        assert np.max(np.abs(got - ref)) <= 1e-10 * np.max(np.abs(ref))
        if motion.integral:
            assert got[-1] == ref[-1] == motion.reference(t)[0] - y[0]


def second_order_step(t, change, kp, kd, j):
    wn, zeta = math.sqrt(kp / j), kd / (2.0 * math.sqrt(kp * j))
    wd = wn * math.sqrt(1.0 - zeta**2)
    return change * (1.0 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t)))


@pytest.mark.parametrize("engine", ["compiled", "scipy"])
def test_rigid_arm_pd_step_is_the_second_order_response(engine):
    """Rigid arm (EI x 1e4, first mode 1550 rad/s), step of 0.2 rad, kp = 1 (omega_n = 3.7 rad/s),
    zeta = 0.3, over 4 s (2.4 periods). theta(t) equals the closed form to 2e-5 of the step (the beam's
    residual flexibility shifts omega_n by O((omega_n/omega_1)^2) = 6e-6; seen ~3e-6). A 0.5 % error in J
    shifts omega_n by 0.25 %, theta by ~1e-2 of the step at t ~ 2 s: caught."""
    if engine == "compiled" and not kernels.HAVE_NUMBA:
        pytest.skip("numba not installed")
    kp, zeta = 1.0, 0.3
    kd = 2.0 * zeta * math.sqrt(kp * J_RIGID)
    r = simulate_model(rigid(), PDHub(target=0.2, kp=kp, kd=kd), 4.0, 0.01, tolerances=RIGID_TOL, engine=engine)
    assert r.stats.method == ("Radau (compiled)" if engine == "compiled" else "Radau")
    ref = second_order_step(r.t, 0.2, kp, kd, J_RIGID)
    assert np.max(np.abs(r.theta - ref)) <= 2e-5 * 0.2
    # the torque column is the law's torque
    assert np.allclose(r.torque, kp * (0.2 - r.theta) - kd * r.theta_dot, rtol=0, atol=1e-12)


def test_rigid_arm_pid_step_is_the_third_order_response():
    """PID on the rigid arm, step 0.2 rad from 0.05 rad: theta(t) equals the step response of
    (kp s + ki)/(J s^3 + kd s^2 + kp s + ki) from scipy.signal to 2e-5 of the step (as the PD test; the
    integral's slow pole, -0.4 1/s, is in the closed form: a wrong integral state would not match)."""
    kp, kd, ki = 1.0, 0.25, 0.3
    motion = PDHub(target=0.25, kp=kp, kd=kd, ki=ki, initial_angle=0.05)
    r = simulate_model(rigid(), motion, 12.0, 0.01, tolerances=RIGID_TOL)
    _, ref = scipy.signal.step(scipy.signal.lti([kp, ki], [J_RIGID, kd, kp, ki]), T=r.t)
    assert np.max(np.abs(r.theta - (0.05 + 0.2 * ref))) <= 2e-5 * 0.2


def test_saturated_torque_is_bounded_and_gives_constant_acceleration():
    """Step 1 rad with kp = 20 and torque_limit = 0.1 N m: |tau| <= 0.1 exactly, tau = 0.1 at the start,
    and while saturated (t < 0.5 s here) the rigid arm accelerates at tau_max / J: theta = tau_max t^2 / (2 J)
    to 1e-5 of theta(0.5 s) (the beam's lag behind the torque jump, ~ms, as above; seen 2.5e-6)."""
    motion = PDHub(target=1.0, kp=20.0, kd=2.0, torque_limit=0.1)
    r = simulate_model(rigid(), motion, 3.0, 0.005, tolerances=RIGID_TOL)
    assert np.max(np.abs(r.torque)) <= 0.1 and r.torque[0] == 0.1
    early = (r.t > 0) & (r.t <= 0.5)
    assert np.all(r.torque[early] == 0.1)
    ref = 0.1 * r.t[early] ** 2 / (2 * J_RIGID)
    assert np.max(np.abs(r.theta[early] - ref)) <= 1e-5 * ref[-1]


def pd_controller(motion):
    """The built-in law as a Python controller (samtb.solve.control.Sensors)."""
    def f(t, s: Sensors):
        tau = (motion.kp * (s.reference_angle - s.hub_angle) + motion.kd * (s.reference_rate - s.hub_rate)
               - motion.strain_gain * s.root_bending_moment)
        return min(max(tau, -motion.torque_limit), motion.torque_limit)
    return f


@needs_numba
def test_python_controller_reproduces_the_compiled_pd_law():
    """Damped flexible arm, 0.5 rad cycloidal reference in 0.4 s with strain feedback and saturation, 0.5 s: the hook
    (scipy engine, the law written in Python from the sensors) and the compiled law agree on theta and v_tip
    to 1e-6 of their peaks at rtol 1e-8 (two integrations of the same equations with different steps: their
    difference is the integrators' error, ~1e-7 here). The cost is printed (docs/control.md)."""
    motion = PDHub(target=0.5, kp=4.0, kd=0.8, strain_gain=0.3, torque_limit=0.3, slew_time=0.4)
    model = arm(retardation_time=2e-3)   # damps the stiff axial modes the saturation corners ring
    tol = Tolerances(rtol=1e-8, atol_strain=1e-12)
    start = time.perf_counter()
    built_in = simulate_model(model, motion, 0.5, 0.005, tolerances=tol)
    t_built = time.perf_counter() - start
    start = time.perf_counter()
    hook = simulate_model(model, motion, 0.5, 0.005, tolerances=tol, controller=pd_controller(motion))
    t_hook = time.perf_counter() - start
    assert hook.stats.method == "Radau" and built_in.stats.method == "Radau (compiled)"
    for name in ("theta", "v_tip", "torque"):
        a, b = getattr(hook, name), getattr(built_in, name)
        assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(b)), name
    assert np.max(np.abs(built_in.torque)) == pytest.approx(0.3)   # the limit was reached
    print(f"\ncompiled PD {t_built:.3f} s ({built_in.stats.rhs_evaluations} RHS); Python controller "
          f"{t_hook:.3f} s ({hook.stats.rhs_evaluations} RHS, {1e6 * t_hook / hook.stats.rhs_evaluations:.0f} us each)")


def test_sensors_are_the_result_columns():
    """The sensors a controller sees at an output time equal the result's columns there (u_tip, v_tip,
    root_bending_moment_elastic; the rates as differences of the positions to 1e-4)."""
    seen = {}

    def record(t, s):
        seen[round(t, 9)] = s
        return 0.02 * math.sin(3.0 * t)

    model = arm(retardation_time=2e-3)
    r = simulate_model(model, FreeHub(), 0.5, 0.025, tolerances=TOL, controller=record)
    i = 10
    s = seen[round(float(r.t[i]), 9)]
    assert s.hub_angle == pytest.approx(r.theta[i], rel=1e-12)
    assert s.tip_v == pytest.approx(r.v_tip[i], rel=1e-12) and s.tip_u == pytest.approx(r.u_tip[i], rel=1e-9)
    assert s.root_bending_moment == pytest.approx(r.root_bending_moment_elastic[i], rel=1e-12)
    assert s.reference_angle == 0.0 and s.reference_rate == 0.0
    dt = 1e-5
    fine = simulate_model(model, FreeHub(), r.t[i] + dt, dt, t_eval=[r.t[i] - dt, r.t[i] + dt], tolerances=TOL,
                          controller=lambda t, s: 0.02 * math.sin(3.0 * t))
    assert s.tip_v_rate == pytest.approx((fine.v_tip[1] - fine.v_tip[0]) / (2 * dt), rel=1e-4)
    assert np.isfinite(s.root_shear_force) and s.root_shear_force != 0.0   # Timoshenko: measured
    with_eb = []
    simulate_model(arm(theory="euler-bernoulli"), FreeHub(), 0.01, 0.01,
                   controller=lambda t, s: with_eb.append(s.root_shear_force) or 0.0)
    assert all(np.isnan(with_eb))   # no shear strain under Euler-Bernoulli: NaN, documented


@pytest.mark.parametrize("bad,match", [(lambda t, s: math.nan, "non-finite torque"),
                                       (lambda t, s: 1.0 / 0.0 if t > 0.2 else 0.0, "raised at t = 0.2"),
                                       (lambda t, s: math.inf, "non-finite torque")])
def test_controller_failures_name_the_time(bad, match):
    with pytest.raises(ControllerError, match=match) as info:
        simulate_model(arm(), FreeHub(), 1.0, 0.05, controller=bad)
    assert "at t = " in str(info.value) and info.value.time >= 0


def test_controller_needs_a_free_hub():
    from samtb.model.motion import Slew

    with pytest.raises(ValueError, match="free hub"):
        simulate_model(arm(), Slew(0.1, 1.0), 1.0, 0.1, controller=lambda t, s: 0.0)


def closed_loop_first_mode(model, kp, kd, g):
    """Eigenvalue of the first flexible mode of the PD loop linearised at rest: M x'' + C x' + K x = 0 with
    x = (theta, q), K = diag(kp, K_q) + g e_0 r^T (tau = -kp theta - kd theta_dot - g r q), C = kd e_0 e_0^T."""
    n = model.n
    zero = np.zeros(n)
    mass, _ = model.mass_and_bias(zero, zero, 0.0)
    k = np.zeros((n + 1, n + 1))
    k[1:, 1:] = model.stiffness
    k[0, 0] = kp
    k[0, 1:] = g * kernels.root_moment_row(model)
    c = np.zeros((n + 1, n + 1))
    c[0, 0] = kd
    minv = np.linalg.inv(mass)
    a = np.block([[np.zeros((n + 1, n + 1)), np.eye(n + 1)], [-minv @ k, -minv @ c]])
    lam, left = scipy.linalg.eig(a, left=True, right=False)
    bending = np.abs(lam.imag) > 5.0          # the hub pole pair is slow (omega_n ~ 2 rad/s here)
    i = np.flatnonzero(bending & (lam.imag > 0))[np.argmin(np.abs(lam[bending & (lam.imag > 0)]))]
    return lam[i], left[:, i]


def linear_closed_loop_first_mode(model, kp, kd, g):
    """The first flexible mode of the PD + strain-feedback loop from samtb's linear model at rest
    (samtb.analysis.statespace.state_space, the full model: x = (theta, q, theta_dot, q_dot)) closed by output
    feedback u = -K y, K = [kp, kd, 0, g] on y = (theta, theta_dot, v_tip, root moment): A_cl = A - B K C.
    Returns its eigenvalue and left eigenvector (the bending pair is fast: Im > 5 rad/s)."""
    from samtb.analysis.statespace import state_space

    ss = state_space(model, about="rest")
    gain = np.zeros((1, len(ss.output_names)))
    gain[0, ss.output_index("theta")] = kp
    gain[0, ss.output_index("theta_dot")] = kd
    gain[0, ss.output_index("root_bending_moment_elastic")] = g
    lam, left = scipy.linalg.eig(ss.A - ss.B[:, :1] @ gain @ ss.C, left=True, right=False)
    fast = np.flatnonzero(lam.imag > 5.0)
    i = fast[np.argmin(np.abs(lam[fast]))]
    return lam[i], left[:, i]


@pytest.mark.parametrize("g", [0.0, 0.3, 0.6])
def test_strain_feedback_damps_the_first_mode_as_the_linear_model_predicts(g):
    """Damped arm (Kelvin-Voigt eta = 2 ms) held at 0 (kp = 0.5, kd = 0.3) from a tip deflection of 1 mm in the
    first clamped mode, 0.6 s: the closed loop's first flexible mode amplitude w^H x(t) (w its left eigenvector
    in the linear closed loop, A - B K C of samtb.linearise's model) decays at Re(lambda) and turns at
    Im(lambda) of the linear model to 1e-4 (the amplitude is small: the nonlinear terms are O(1e-6) relative;
    seen < 1e-8). The strain gain acts mostly as a stiffness on this light hub (J_h = 0.01 kg m^2, the beam
    0.06): g = 0.6 lowers the mode from 34.7 to 23.1 rad/s and its decay rate from 10.8 to 9.6 1/s, so a
    0.5 % error in the strain term moves Im(lambda) by ~2e-3 relative: caught."""
    model = arm(retardation_time=2e-3)
    lam, w = linear_closed_loop_first_mode(model, 0.5, 0.3, g)
    zero = np.zeros(model.n)
    mass, _ = model.mass_and_bias(zero, zero, 0.0)
    _, phi = scipy.linalg.eigh(model.stiffness, mass[1:, 1:])
    shape = phi[:, 0]
    q0 = 1e-3 * shape / abs(model.tip_jacobian(zero)[1] @ shape)
    r = simulate_model(model, PDHub(target=0.0, kp=0.5, kd=0.3, strain_gain=g), 0.6, 0.005,
                       tolerances=Tolerances(rtol=1e-8, atol_strain=1e-12), initial_q=q0)
    x = np.column_stack([r.theta, r.q, r.theta_dot, r.q_dot])
    modal = x @ w.conj()
    keep = r.t > 0.05
    rate = np.polyfit(r.t[keep], np.log(np.abs(modal[keep])), 1)[0]
    turn = np.polyfit(r.t[keep], np.unwrap(np.angle(modal[keep])), 1)[0]
    assert rate == pytest.approx(lam.real, rel=1e-4)
    assert abs(turn) == pytest.approx(lam.imag, rel=1e-4)
    if g:
        assert lam.imag < linear_closed_loop_first_mode(model, 0.5, 0.3, 0.0)[0].imag
    # samtb.linearise's B and C closed by output feedback = the loop built by hand from the mass matrix's hub
    # row, K and the kernel's root-moment row (closed_loop_first_mode, undamped arm): to 1e-9
    undamped = arm()
    assert linear_closed_loop_first_mode(undamped, 0.5, 0.3, g)[0] == pytest.approx(
        closed_loop_first_mode(undamped, 0.5, 0.3, g)[0], rel=1e-9)
    print(f"\ng = {g}: decay rate {rate:.6f} 1/s, frequency {abs(turn):.6f} rad/s "
          f"(linear {lam.real:.6f}{lam.imag:+.6f}j)")


def test_pd_slew_work_energy_balance_with_damping():
    """PD slew (0.8 rad, cycloidal reference in 0.4 s, strain feedback, peak torque 2.0 N m, unsaturated) of the
    damped flexible arm (Kelvin-Voigt eta = 2 ms), 0.6 s: int tau theta_dot dt = E(t) - E(0) + D(t) to 1e-7 of
    max E (Simpson on 1 ms samples of a smooth torque; seen 5.3e-9). The dissipated energy is 2.4 % of max E,
    so a 0.5 % error in the damping's dissipation (1.2e-4 of max E) is caught 1000 times over. Unsaturated on
    purpose: a saturated law's torque has kinks that Simpson's rule on output samples integrates only to O(h^2)
    (measured with torque_limit = 0.5: 1.8e-5 of max E at 1 ms samples, 1.1e-6 at 0.25 ms, whatever the
    integrator's rtol: the quadrature's error, not the model's)."""
    model = arm(retardation_time=2e-3)
    motion = PDHub(target=0.8, kp=3.0, kd=0.6, strain_gain=0.3, slew_time=0.4)
    r = simulate_model(model, motion, 0.6, 0.001, tolerances=Tolerances(rtol=1e-9, atol_strain=1e-12))
    e = r.total_energy
    work = cumulative_simpson(r.torque * r.theta_dot, x=r.t, initial=0.0)
    assert r.dissipated_energy[-1] > 1e-2 * e.max()
    err = np.max(np.abs(work - (e - e[0] + r.dissipated_energy))) / e.max()
    print(f"\nwork-energy balance: {err:.2e} of max E; dissipated {r.dissipated_energy[-1] / e.max():.3e} of max E")
    assert err <= 1e-7
