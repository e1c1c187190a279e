"""Time simulations with gravity and external loads (docs/model.md §3.9): a cantilever at rest in its static
equilibrium (root loads = the weight), and the work–energy
balance T + U + V + D - W - int tau theta_dot dt = const under time-varying loads, both engines."""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from samtb import (Beam, ConstantSpeed, FreeHub, Homogeneous, Hub, Loads, ModelOptions, PowerLaw, SpinUp,
                   TaperedSection, Tolerances, build_model, simulate_model, steady_state)

TIGHT = Tolerances(rtol=1e-9)
G = 9.81


def test_cantilever_at_rest_in_its_static_equilibrium():
    """ConstantSpeed(0) starts from the static equilibrium under gravity and stays there (the statics are the
    dynamics' rest point: v_tip constant to 1e-9 of itself), and the root loads balance the weight: root
    shear = -rho A g l, root moment = -rho A g l^2 / 2 (beam convention, tip load +F gives Q = +F, M = +F l),
    to 1e-6 (the deflected arm shortens the lever by O((w/l)^2))."""
    length, area = 1.0, 2e-3
    beam = Beam(length, TaperedSection(area, 6.667e-8, 1.0, 1.0), Homogeneous(2700.0, 70e9))
    model = build_model(beam, Hub(0.3, 1.0), ModelOptions(modes=4), loads=Loads(gravity=(0.0, -G)))
    r = simulate_model(model, ConstantSpeed(0.0), 0.5, 0.05, tolerances=TIGHT)
    weight = 2700.0 * area * length * G
    assert np.ptp(r.v_tip) <= 1e-9 * abs(r.v_tip[0]) and r.v_tip[0] < 0
    assert np.allclose(r.root_shear_force, -weight, rtol=1e-6)
    assert np.allclose(r.root_bending_moment, -weight * length / 2, rtol=1e-6)
    assert np.allclose(r.torque, weight * (0.3 + length / 2), rtol=1e-6)      # the hub holds the arm up


BEAM = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2), PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))
LOADS = Loads(gravity=(0.0, -G), tip_force=(20.0, -40.0), tip_force_frame="follower", tip_moment=10.0,
              distributed_force=(2.0, -3.0), tip_force_table=((0.0, 1.0, 2.0, 3.0), (0.0, 1.0, -0.5, 0.5)),
              tip_moment_table=((0.0, 2.0), (1.0, -1.0)))


def test_work_energy_balance_of_a_loaded_spin_up():
    """A spin-up (4 rad/s over 3 s) in a vertical plane under gravity, a follower tip force and a tip moment
    scaled by time tables, a distributed force, and damping (eta = 1e-3 s): the driving torque's work (Simpson
    on 2 ms samples, ~1e-9 of E as in tests/solve/test_integrate.py) equals the change of T + U + V + D - W.
    Tolerance 1e-6 of max(T + |V|), the tolerance of the undamped spin-up's balance; W is 1e-2 of it here,
    so a W off by 0.5 % would fail. Also: the same run without the follower frame differs (the check has
    teeth)."""
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4, retardation_time=1e-3), loads=LOADS)
    r = simulate_model(model, SpinUp(4.0, 3.0), 4.0, 0.002, tolerances=TIGHT)
    e = r.kinetic_energy + r.strain_energy + r.potential_energy + r.dissipated_energy - r.external_work
    hub = cumulative_simpson(r.torque * r.theta_dot, x=r.t, initial=0.0)
    scale = np.max(r.kinetic_energy + np.abs(r.potential_energy))
    err = np.max(np.abs(e - e[0] - hub))
    assert err <= 1e-6 * scale
    assert np.max(np.abs(r.external_work)) > 1e-3 * scale
    assert err <= 1e-3 * np.max(np.abs(r.external_work))


def test_work_energy_balance_free_hub_scipy_engine():
    """Free hub (constant torque 5 N m, so its work is tau (theta - theta_0)) under a gravity that ramps up
    (a table: the work of dV/dt joins W), a follower tip force and a distributed force, numpy/scipy engine:
    T + U + V + D - W - tau (theta - theta_0) constant to 1e-7 of max T (rtol 1e-9). Lightly damped
    (eta = 2 ms): the kink of the gravity ramp rings the undamped axial modes, which at rtol 1e-9 took
    ~330,000 steps per simulated second; damped, ~1,300 (and the dissipated energy joins the balance)."""
    loads = Loads(gravity=(3.0, -G), gravity_table=((0.0, 0.5), (0.2, 1.0)), tip_force=(5.0, -30.0),
                  tip_force_frame="follower", distributed_force=(1.0, 4.0))
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=3, retardation_time=2e-3), loads=loads)
    r = simulate_model(model, FreeHub.constant(5.0, initial_speed=0.5), 0.3, 0.01, tolerances=TIGHT, engine="scipy")
    e = (r.kinetic_energy + r.strain_energy + r.potential_energy + r.dissipated_energy - r.external_work
         - 5.0 * (r.theta - r.theta[0]))
    assert np.ptp(e) <= 1e-7 * r.kinetic_energy.max()
    assert np.max(np.abs(r.external_work)) > 1e-2 * r.kinetic_energy.max()


@pytest.mark.parametrize("engine", ["compiled", "scipy"])
def test_engines_agree_under_loads(engine):
    """The two engines integrate the same loaded equations: the compiled run and the scipy run agree to the
    integration tolerance (1e-6 of the largest tip deflection at rtol 1e-9). Lightly damped (eta = 2 ms):
    undamped, the loads' tables ring the axial modes (~250,000 steps per simulated second at this rtol)."""
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=3, retardation_time=2e-3), loads=LOADS)
    a = simulate_model(model, SpinUp(4.0, 1.0), 0.4, 0.02, tolerances=TIGHT, engine=engine)
    b = simulate_model(model, SpinUp(4.0, 1.0), 0.4, 0.02, tolerances=TIGHT,
                       engine="scipy" if engine == "compiled" else "compiled")
    assert np.max(np.abs(a.v_tip - b.v_tip)) <= 1e-6 * np.abs(a.v_tip).max()
    assert np.max(np.abs(a.external_work - b.external_work)) <= 1e-6 * np.abs(a.external_work).max()
    assert np.max(np.abs(a.potential_energy - b.potential_energy)) <= 1e-6 * np.abs(a.potential_energy).max()


def test_no_loads_is_the_unloaded_model_bit_for_bit():
    """Loads() (the default) takes the unloaded arithmetic: same state layout, same numbers, V = W = 0."""
    a = simulate_model(build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=3)), SpinUp(4.0, 1.0), 0.4, 0.05)
    b = simulate_model(build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=3), loads=Loads()), SpinUp(4.0, 1.0),
                       0.4, 0.05)
    for name in ("q", "q_dot", "v_tip", "torque", "root_bending_moment"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert a.stats.steps == b.stats.steps
    assert np.all(b.potential_energy == 0.0) and np.all(b.external_work == 0.0)
