"""Linear state-space models of the free hub and beam (samtb.analysis.statespace, samtb.linearise).

References: the closed-form clamped cantilever roots and the pinned-with-hub-inertia characteristic
equation of a uniform Euler–Bernoulli beam (derived below), the coupled frequency analysis, python-control's
poles and zeros, finite differences of the nonlinear right-hand side (Model.mass_and_bias), and the
nonlinear time simulation (error O(amplitude^2)).
"""

from __future__ import annotations

import copy
import tomllib

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from scipy.optimize import brentq

import samtb
from samtb import FreeHub, Tolerances
from samtb.analysis.coupled import coupled_modes, linearise
from samtb.analysis.statespace import frequency_response, load_npz, state_space
from samtb.model.motion import sine_pulse_law
from conftest import EXAMPLES

# the 1 m aluminium arm of examples/slew.toml: 20 mm x 3 mm, E = 70 GPa, rho = 2700 kg/m^3
EI = 70.0e9 * 4.5e-11
RHO_A = 2700.0 * 6.0e-5
LENGTH = 1.0
J_HUB = 0.01
CANTILEVER_BETA_L = np.array([1.8751040687, 4.6940911330, 7.8547574382])


def arm_case(radius=0.0, modes=8, theory="euler-bernoulli", retardation_time=0.0):
    with open(EXAMPLES / "slew.toml", "rb") as fh:
        data = tomllib.load(fh)
    data.pop("motion")
    data.pop("simulation")
    data["hub"] = {"radius": radius, "moment_of_inertia": J_HUB}
    data["model"] = {"modes": modes, "theory": theory}
    if retardation_time:
        data["damping"] = {"retardation_time": retardation_time}
    return samtb.case_from_dict(copy.deepcopy(data), name="arm")


def pinned_hub_frequencies(radius: float, count: int) -> np.ndarray:
    r"""Free vibration of a uniform EB beam (x = r0..r0+l) on a free hub of inertia J_h, at rest.

    With the inertial transverse displacement w(s, t), s from the root, the Lagrangian
    1/2 J_h th'^2 + 1/2 int rho A w_t^2 - 1/2 int EI w''^2 and the rigid hub connection w(0) = r0 th,
    w'(0) = th give EI w'''' + rho A w_tt = 0, w''(l) = w'''(l) = 0 and, from the boundary terms of the
    variation at s = 0 (dw(0) = r0 dth, dw'(0) = dth): J_h th_tt = EI w''(0) - r0 EI w'''(0). Harmonic
    w = W(s) e^{i omega t}, omega^2 = beta^4 EI/(rho A), W = a cos + b sin + c cosh + d sinh (beta s):

        W(0) - r0 W'(0) = 0,   W''(0) - r0 W'''(0) + (J_h beta^4/(rho A)) W'(0) = 0,   W''(l) = W'''(l) = 0.

    J_h -> inf gives the clamped beam, J_h = r0 = 0 the pinned-free one. Roots of the 4x4 determinant by brentq.
    """

    def det(lam):
        b = lam / LENGTH

        def row(s, k):
            c, sn, ch, sh = np.cos(b * s), np.sin(b * s), np.cosh(b * s), np.sinh(b * s)
            return np.array([[c, sn, ch, sh], [-sn, c, sh, ch], [-c, -sn, ch, sh], [sn, -c, sh, ch]][k]) * b ** k

        mu = J_HUB * b ** 4 / RHO_A
        m = np.array([row(0, 0) - radius * row(0, 1), row(0, 2) - radius * row(0, 3) + mu * row(0, 1),
                      row(LENGTH, 2), row(LENGTH, 3)])
        return np.linalg.det(m) / np.cosh(lam) ** 2   # scaled: cosh^2 grows, the roots do not move

    grid = np.linspace(0.3, 12.0, 6000)
    v = np.array([det(g) for g in grid])
    roots = [brentq(det, grid[i], grid[i + 1], xtol=1e-14) for i in range(grid.size - 1) if v[i] * v[i + 1] < 0]
    return (np.array(roots[:count]) / LENGTH) ** 2 * np.sqrt(EI / RHO_A)


def clamped_frequencies() -> np.ndarray:
    return CANTILEVER_BETA_L ** 2 * np.sqrt(EI / (RHO_A * LENGTH ** 4))


def _positive_imag(values) -> np.ndarray:
    v = np.asarray(values)
    return np.sort(np.abs(v[v.imag > 1e-6].imag))


@pytest.mark.parametrize("radius", [0.0, 0.05])
def test_collocated_poles_and_zeros(radius):
    """Hub torque -> hub angle at rest: poles are the pinned-with-hub-inertia frequencies, zeros the clamped
    cantilever ones (beta l = 1.8751, 4.6941, 7.8548), for r0 = 0 and 0.05 m.

    Checked against the closed forms, against samtb's coupled analysis with the hub held (the zeros) and
    against python-control's poles()/zeros() of to_control(). Tolerance rtol 1e-7 on the first three
    (10 polynomial modes: spectral convergence, the third pole is off by 1.1e-6 with 8 modes, 2.0e-9 with 10,
    7e-13 with 12; worst seen here 2.0e-9), far tighter than the 0.5 % a wrong term would cause.
    """
    ss = samtb.linearise(arm_case(radius, modes=10))
    poles_ref = pinned_hub_frequencies(radius, 3)
    zeros_ref = clamped_frequencies()
    np.testing.assert_allclose(ss.natural_frequencies[1:4], poles_ref, rtol=1e-7)
    # the zeros of theta/tau are the frequencies of the beam with the hub held: samtb's coupled analysis
    held = coupled_modes(linearise(samtb.model_of(arm_case(radius, modes=10)), 0.0, reference="undeformed"))
    bending = held.frequencies[held.bending_participation > 0.5]
    np.testing.assert_allclose(bending[:3], zeros_ref, rtol=1e-7)
    sys = ss.to_control()[ss.output_index("theta"), ss.input_index("torque")]
    import control

    np.testing.assert_allclose(_positive_imag(control.poles(sys))[:3], poles_ref, rtol=1e-7)
    np.testing.assert_allclose(_positive_imag(control.zeros(sys))[:3], zeros_ref, rtol=1e-7)
    # the rigid-body mode: a double pole at 0 (theta and theta_dot), 1/(J_total s^2) at low frequency
    assert np.sum(np.abs(ss.poles()) < 1e-6) == 2
    assert 0.0 < poles_ref[0] - zeros_ref[0]          # the interlacing of a collocated pair


def _rhs(model, z, torque, force):
    """The nonlinear first-order right-hand side from Model.mass_and_bias, a free hub, a floating-y tip force."""
    n = model.n
    q, thd, qd = z[1 : n + 1], z[n + 1], z[n + 2 :]
    mass, h = model.mass_and_bias(q, qd, thd)
    gen = -h
    gen[0] += torque
    x_tip = model.kinematics(q, np.zeros(n)).x[-1]
    gen[0] += x_tip * force                      # the virtual work F (dy + x dtheta) of the tip force
    gen[1:] += model.tip_jacobian(q)[1] * force
    return np.concatenate([[thd], qd, np.linalg.solve(mass, gen)])


@pytest.mark.parametrize("eta", [0.0, 2e-4])
def test_steady_state_jacobian_against_finite_differences(eta):
    """A and B about the steady state at 8 rad/s (Timoshenko, r0 = 0.05 m, with and without damping) equal
    central differences of the nonlinear right-hand side.

    Central differences with the step 1e-4 (rad, rad/s; the stretch coordinates are ~1e-6 here, so this is
    a small perturbation of every state) have truncation and round-off errors of ~1e-10 of each column's
    norm (seen 2e-10 at 1e-4; 1e-9 steps lose 1e-8 to round-off against the 1e10 stiffness entries).
    Tolerance 1e-7 of each column's norm; the speed's own terms (centrifugal stiffening, Coriolis and the
    hub coupling) change some column by more than 1e-3 of its norm, 1e4 times the tolerance.
    """
    case = arm_case(0.05, modes=4, theory="timoshenko", retardation_time=eta)
    model = samtb.model_of(case)
    speed = 8.0
    ss = samtb.linearise(case, speed=speed, tip_force=True)
    assert ss.about == "steady"
    z0 = ss.reference_state
    steady = np.zeros(z0.size)
    steady[0] = speed                            # theta grows as Omega t; everything else is at rest
    np.testing.assert_allclose(_rhs(model, z0, 0.0, 0.0), steady, atol=1e-9)
    n2, step = z0.size, 1e-4
    fd = np.zeros((n2, n2))
    for j in range(n2):
        dz = np.zeros(n2)
        dz[j] = step
        fd[:, j] = (_rhs(model, z0 + dz, 0.0, 0.0) - _rhs(model, z0 - dz, 0.0, 0.0)) / (2 * step)
    norms = np.linalg.norm(fd, axis=0)
    assert norms[0] == 0.0                       # nothing depends on the hub angle
    norms[0] = 1.0
    rel = np.abs(ss.A - fd) / norms[None, :]
    assert rel.max() < 1e-7, rel.max()
    for k, (tau, f) in enumerate([(1.0, 0.0), (0.0, 1.0)]):
        col = (_rhs(model, z0, step * tau, step * f) - _rhs(model, z0, -step * tau, -step * f)) / (2 * step)
        np.testing.assert_allclose(ss.B[:, k], col, atol=1e-7 * np.linalg.norm(col))
    # the speed's terms are well above the tolerance: the check would see them missing
    rest = samtb.linearise(case, tip_force=True)
    assert (np.abs(ss.A - rest.A) / norms[None, :]).max() > 1e-3


def test_linear_response_matches_nonlinear_to_second_order():
    """A sin^2 torque pulse (0.2 s) on the free hub at rest: the nonlinear simulation minus the linear model's
    response (integrated by DOP853 at rtol 1e-12, exact input), relative to the response peak, is O(amplitude^2):
    halving the amplitude divides it by 4 (asserted 3.8..4.2; seen 3.999, 4.001, 3.999, 3.999 for
    theta, theta_dot, v_tip, root moment) and at 0.2 N m it is below 5e-4 (seen 4.2e-5 .. 4.0e-4). The
    simulation runs at rtol 1e-10, whose error (~1e-8 relative) is far below the smaller difference.
    """
    case = arm_case(0.05, modes=3)
    model = samtb.model_of(case)
    ss = samtb.linearise(case)
    pulse, duration, step = 0.2, 0.5, 0.005
    errors = []
    for amplitude in (0.4, 0.2):
        r = samtb.simulate_model(model, FreeHub.pulse(amplitude, pulse), duration, step,
                                 tolerances=Tolerances(rtol=1e-10))
        sol = scipy.integrate.solve_ivp(
            lambda t, z: ss.A @ z + ss.B[:, 0] * sine_pulse_law(amplitude, pulse, t), (0.0, duration),
            np.zeros(ss.n_states), method="DOP853", t_eval=r.t, rtol=1e-12, atol=1e-15, max_step=pulse / 50)
        y = ss.C @ sol.y
        got = [r.theta, r.theta_dot, r.v_tip, r.root_bending_moment_elastic]
        errors.append([np.max(np.abs(g - y[k])) / np.max(np.abs(y[k])) for k, g in enumerate(got)])
    ratio = np.array(errors[0]) / np.array(errors[1])
    assert np.all((ratio > 3.8) & (ratio < 4.2)), ratio
    assert max(errors[1]) < 5e-4, errors


@pytest.mark.parametrize("eta", [0.0, 1e-4])
def test_truncation_keeps_the_lowest_poles(eta):
    """Keeping the rigid-body mode and K flexible modes about rest: the 2(K+1) poles are the full model's
    2(K+1) lowest ones (the damping eta K is proportional, so the projection is exact for them): rtol 1e-9
    (round-off of eigh and eig; seen 9e-11). About a steady state the gyroscopic coupling to the dropped
    modes is lost: the retained first flexible pole agrees to rtol 1e-3 with K = 3 at 10 rad/s (seen 3.4e-7).
    """
    case = arm_case(0.05, modes=6, theory="timoshenko", retardation_time=eta)
    full = samtb.linearise(case)
    for k in (1, 3):
        red = samtb.linearise(case, modes=k)
        assert red.n_states == 2 * (k + 1)
        assert red.state_names[0] == "eta_rigid"
        p_full, p_red = full.poles()[2 : 2 * (k + 1)], red.poles()[2:]   # past the rigid-body double zero
        by_imag = lambda p: p[np.argsort(p.imag)]  # noqa: E731
        np.testing.assert_allclose(by_imag(p_red), by_imag(p_full), rtol=1e-9)
    spun_full = samtb.linearise(case, speed=10.0)
    spun = samtb.linearise(case, speed=10.0, modes=3)
    np.testing.assert_allclose(_positive_imag(spun.poles())[0], _positive_imag(spun_full.poles())[0], rtol=1e-3)


def test_round_trips(tmp_path):
    """to_control, to_scipy and save/load give the same frequency response as the model (rtol 1e-9: round-off)."""
    import control
    import scipy.signal

    ss = samtb.linearise(arm_case(0.05, modes=4), tip_force=True, modes=3)
    w = np.array([3.0, 20.0, 150.0])
    ref = ss.frequency_response(w)
    ctl = ss.to_control()
    assert list(ctl.input_labels) == ["torque", "tip_force"]
    assert list(ctl.output_labels) == ["theta", "theta_dot", "v_tip", "root_bending_moment_elastic"]
    np.testing.assert_allclose(np.moveaxis(ctl(1j * w), -1, 0), ref, rtol=1e-9)
    sp = ss.to_scipy()
    for k in range(2):
        _, h = scipy.signal.freqresp(scipy.signal.StateSpace(sp.A, sp.B[:, [k]], sp.C[[2]], sp.D[[2]][:, [k]]), w)
        np.testing.assert_allclose(h, ref[:, 2, k], rtol=1e-9)
    back = load_npz(ss.save(tmp_path / "m.npz"))
    assert back.state_names == ss.state_names and back.output_units == ss.output_units
    assert back.modes == 3 and back.about == "rest"
    np.testing.assert_allclose(frequency_response(back, w), ref, rtol=1e-12)


def test_bad_arguments_name_the_argument():
    model = samtb.model_of(arm_case(modes=3))
    for kw, key in [(dict(about="spin"), "about"), (dict(about="steady", speed=-1.0), "speed"),
                    (dict(about="rest", speed=2.0), "speed"), (dict(modes=0), "modes"), (dict(modes=99), "modes"),
                    (dict(speed=float("nan"), about="steady"), "speed")]:
        with pytest.raises(samtb.CaseError) as err:
            state_space(model, **kw)
        assert err.value.key == key
