"""Time integration (samtb.solve.integrate): conservation laws, work-energy balance, convergence, failures."""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from samtb import (Beam, FreeHub, Homogeneous, Hub, ModelOptions, SimulationError, SpinUp, TaperedSection,
                   Tolerances, build_model, simulate_model)
from samtb.solve.statics import steady_state
from samtb.model.motion import ConstantSpeed

TIGHT = Tolerances(rtol=1e-9, atol_slope=1e-11, atol_strain=1e-14, rate=100.0)


def kane_beam(shear_factor=5 / 6):
    """Kane, Ryan & Banerjee (1987) beam: l = 8 m, A = 7.297e-5 m^2, I = 8.219e-9 m^4, rho = 2767, E = 6.895e10."""
    return Beam(8.0, TaperedSection(7.297e-5, 8.219e-9), Homogeneous(2767.0, 6.895e10, 0.3), shear_factor)


@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli"])
def test_free_hub_conserves_energy_and_angular_momentum(theory):
    """Free hub (J = 5 kg m^2, r0 = 0.5 m) spun up by a smooth sin^2 torque pulse (20 N m, 1.5 s), then
    released: from release on, T + U and the angular momentum about the axis are constants of motion.
    Required (issue): drift <= 1e-6 relative over 10 s at tight tolerances; ~1e-9 is seen at rtol 1e-9."""
    model = build_model(kane_beam(), Hub(0.5, 5.0), ModelOptions(theory=theory, modes=4))
    r = simulate_model(model, FreeHub.pulse(20.0, 1.5), 11.5, 0.01, tolerances=TIGHT)
    after = r.t >= 1.5
    e, h = r.total_energy[after], r.angular_momentum[after]
    assert np.ptp(e) <= 1e-6 * e.mean()
    assert np.ptp(h) <= 1e-6 * h.mean()
    # the beam really moves: the check is not of a rigid rotation
    assert np.ptp(r.v_tip[after]) > 1e-3 and r.strain_energy[after].max() > 1e-4 * e.mean()
    # and during the pulse the applied work equals the energy gained (Simpson on the 10 ms samples)
    work = cumulative_simpson(r.torque * r.theta_dot, x=r.t, initial=0.0)
    assert np.max(np.abs(work - (r.total_energy - r.total_energy[0]))) <= 1e-6 * r.total_energy.max()


def test_prescribed_hub_work_energy_balance():
    """Kane spin-up (omega0 = 4, T = 15 s): the work of the driving torque equals the change of the
    total energy, int tau theta_dot dt = E(t) - E(0). Simpson's rule on 5 ms samples is accurate to
    ~1e-9 of E here; 1e-6 relative covers the integrator error at rtol 1e-9."""
    model = build_model(kane_beam(), Hub(), ModelOptions(modes=5))
    r = simulate_model(model, SpinUp(4.0, 15.0), 20.0, 0.005, tolerances=TIGHT)
    e = r.total_energy
    work = cumulative_simpson(r.torque * r.theta_dot, x=r.t, initial=0.0)
    assert np.max(np.abs(work - (e - e[0]))) <= 1e-6 * e.max()
    assert e.max() > 100.0


def _kane_tip(modes, theory="timoshenko", basis="default", shear_factor=5 / 6, omega=4.0, duration=30.0):
    model = build_model(kane_beam(shear_factor), Hub(), ModelOptions(theory=theory, modes=modes, basis=basis))
    tol = Tolerances(rtol=1e-8, atol_slope=1e-10, atol_strain=1e-13, rate=100.0)
    return simulate_model(model, SpinUp(omega, 15.0), duration, 0.02, tolerances=tol)


def test_kane_convergence_in_modes():
    """Kane spin-up at omega0 = 4: v_tip with 3, 5 and 10 modes (default basis). Errors against the
    10-mode run must fall (spectral convergence: 3 -> 5 modes gains > 10x) and 5 modes be within
    1e-4 of max |v_tip|. The paper's sine basis converges far more slowly: with 5 modes its error is
    over 10x that of the default basis (seen: 1.7e-3 at 3 default modes, 1.6e-3 at 5 paper modes)."""
    ref = _kane_tip(10)
    scale = np.abs(ref.v_tip).max()
    err = {n: np.abs(_kane_tip(n).v_tip - ref.v_tip).max() / scale for n in (3, 5)}
    assert err[5] < 1e-4
    assert err[5] < err[3] / 10
    err_paper5 = np.abs(_kane_tip(5, basis="paper").v_tip - ref.v_tip).max() / scale
    assert err_paper5 > 10 * err[5]


def test_timoshenko_tends_to_euler_bernoulli_in_time():
    """Stiffening the shear (kappa x 1e4) makes the Timoshenko history equal the Euler-Bernoulli one
    (paper: SAMTB reduces to the EB slope-angle model as gamma -> 0); the residual difference scales
    with EI/(kappa G A l^2) ~ 1e-10 here, so 1e-6 of max |v| is a generous bound. For the slender
    Kane beam even the real kappa = 5/6 changes v_tip by < 1e-4 relative (paper's Fig. 3 claim)."""
    eb = _kane_tip(5, theory="euler-bernoulli", duration=15.0)
    stiff = _kane_tip(5, shear_factor=5 / 6 * 1e4, duration=15.0)
    real = _kane_tip(5, duration=15.0)
    scale = np.abs(eb.v_tip).max()
    assert np.abs(stiff.v_tip - eb.v_tip).max() <= 1e-6 * scale
    assert np.abs(real.v_tip - eb.v_tip).max() <= 1e-4 * scale


def test_constant_speed_from_steady_state_stays_steady():
    """Starting at the steady stretched state at constant speed, nothing moves (relative equilibrium)."""
    model = build_model(kane_beam(), Hub(0.2), ModelOptions(modes=4))
    q0 = steady_state(model, 6.0)
    r = simulate_model(model, ConstantSpeed(6.0), 2.0, 0.1, initial_q=q0)
    assert np.max(np.abs(r.q - q0)) <= 1e-9 * np.abs(q0).max()
    assert np.max(np.abs(r.v_tip)) < 1e-12


def test_linear_model_diverges_and_keeps_partial_result():
    """The zero-order linear model has no dynamic stiffening: above its first bending frequency
    (2.91 rad/s for the Kane beam) the centrifugal softening makes it unstable (Kane et al. 1987).
    The run must stop with a clear error naming the time, and keep the samples computed so far."""
    model = build_model(kane_beam(), Hub(), ModelOptions(theory="linear", modes=4))
    with pytest.raises(SimulationError) as info:
        simulate_model(model, SpinUp(10.0, 15.0), 30.0, 0.05)
    err = info.value
    assert "diverged" in str(err) and f"t = {err.time:.6g} s" in str(err)
    assert 3.0 < err.time < 15.0
    part = err.result
    assert part.t.size > 10 and part.t[-1] <= err.time
    assert np.all(np.isfinite(part.v_tip)) and np.all(np.isfinite(part.kinetic_energy))
    # the stiffened models stay bounded on the same manoeuvre
    assert np.abs(_kane_tip(6, omega=10.0, duration=20.0).v_tip).max() < 2.0


def test_invalid_arguments():
    model = build_model(kane_beam(), Hub(), ModelOptions(modes=2))
    with pytest.raises(ValueError, match="duration"):
        simulate_model(model, SpinUp(4.0, 15.0), -1.0, 0.1)
    with pytest.raises(ValueError, match="output_step"):
        simulate_model(model, SpinUp(4.0, 15.0), 1.0, 0.0)
    with pytest.raises(ValueError, match="method"):
        simulate_model(model, SpinUp(4.0, 15.0), 1.0, 0.1, method="Euler")


@pytest.mark.parametrize("case", ["kane", "wedge", "free"])
def test_compiled_engine_agrees_with_scipy(case):
    """The compiled Radau (samtb.solve.radau over samtb.solve.kernels) and scipy's Radau integrate the same
    equations with the same method, error control and Jacobian: the step sequences match to a few
    per cent and the histories to a few tolerance units (here 1e-5 of max |v_tip| at rtol 1e-7)."""
    from samtb.solve import kernels

    if not kernels.HAVE_NUMBA:
        pytest.skip("numba not installed")
    if case == "kane":
        model, motion, duration = build_model(kane_beam(), Hub(), ModelOptions(modes=5)), SpinUp(4.0, 15.0), 30.0
    elif case == "wedge":
        from samtb import PowerLaw

        beam = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2),
                    PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))
        model, motion, duration = build_model(beam, Hub(), ModelOptions(modes=5)), SpinUp(6.0, 15.0), 20.0
    else:
        model, motion, duration = build_model(kane_beam(), Hub(0.5, 5.0), ModelOptions(modes=4)), FreeHub.pulse(20.0, 1.5), 6.0
    tol = Tolerances(rtol=1e-7)
    a = simulate_model(model, motion, duration, 0.05, tolerances=tol, engine="compiled")
    b = simulate_model(model, motion, duration, 0.05, tolerances=tol, engine="scipy")
    assert "compiled" in a.stats.method and "compiled" not in b.stats.method
    assert abs(a.stats.steps - b.stats.steps) <= 0.05 * b.stats.steps + 5
    scale = np.abs(b.v_tip).max()
    assert np.abs(a.v_tip - b.v_tip).max() <= 1e-5 * scale
    assert np.abs(a.theta - b.theta).max() <= 1e-6 * max(1.0, np.abs(b.theta).max())


def test_compiled_engine_reports_divergence_like_scipy():
    from samtb.solve import kernels

    if not kernels.HAVE_NUMBA:
        pytest.skip("numba not installed")
    model = build_model(kane_beam(), Hub(), ModelOptions(theory="linear", modes=4))
    errs = []
    for engine in ("compiled", "scipy"):
        with pytest.raises(SimulationError) as info:
            simulate_model(model, SpinUp(10.0, 15.0), 30.0, 0.05, engine=engine)
        errs.append(info.value)
    assert all("diverged" in str(e) for e in errs)
    assert errs[0].time == pytest.approx(errs[1].time, rel=1e-2)
    assert errs[0].result.t.size == pytest.approx(errs[1].result.t.size, abs=2)
    with pytest.raises(ValueError, match="engine"):
        simulate_model(model, SpinUp(1.0, 1.0), 1.0, 0.1, engine="fortran")


@pytest.mark.parametrize("engine", ["compiled", "scipy"])
def test_output_grid_ends_at_the_duration(engine):
    """A duration that is a whole number of output steps in decimals but not in binary: 35 steps of 0.01 s
    make 0.35000000000000003 > 0.35. The grid ends at the duration itself (the engines refused a time past it,
    "t_eval must be sorted and within [t0, t_end]": found by a sweep of durations over examples/nrel5mw_blade.toml)."""
    model = build_model(kane_beam(), Hub(0.2), ModelOptions(modes=3))
    r = simulate_model(model, SpinUp(4.0, 15.0), 0.35, 0.01, engine=engine)
    assert r.t.size == 36 and r.t[-1] == 0.35
    assert np.all(np.diff(r.t) > 0)
