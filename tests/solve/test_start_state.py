"""The starting state of a run (simulate_model(..., start=...), issue 10 part 7): "steady", the equilibrium of
relative rest at the initial hub speed, and "rest", the undeformed beam; the default; the result's metadata.

References: the steady state of statics must be an equilibrium of the dynamics (nothing moves); a free hub
without torque then turns uniformly, theta = Omega t; the rotational energy of the undeformed beam in closed
form, E = J Omega^2 / 2 with J = J_hub + rho A ((r0 + l)^3 - r0^3) / 3; the Jacobi integral T + U - Omega H of
a constant-speed run (conserved), whose drop from the undeformed to the steady start is the energy of the
axial transient, equal to the steady state's strain energy to first order in (Omega / omega_axial)^2."""

import numpy as np
import pytest

from samtb import Beam, FreeHub, Homogeneous, Hub, ModelOptions, SpinUp, TaperedSection, build_model, simulate_model
from samtb.model.motion import ConstantSpeed, Slew, TabulatedMotion
from samtb.solve.integrate import default_start, initial_hub_speed, response_scales, starting_state
from samtb.solve.statics import steady_state

RHO, E, AREA, SECOND, LENGTH = 2767.0, 6.895e10, 7.297e-5, 8.219e-9, 8.0
HUB = Hub(0.5, 5.0)
OMEGA = 0.5       # rad/s, the free-hub initial speed


def kane_model(modes=4):
    """Kane, Ryan & Banerjee (1987) beam (l = 8 m, A = 7.297e-5 m^2, I = 8.219e-9 m^4, rho = 2767, E = 6.895e10)
    on a hub of radius 0.5 m and inertia 5 kg m^2."""
    beam = Beam(LENGTH, TaperedSection(AREA, SECOND), Homogeneous(RHO, E, 0.3))
    return build_model(beam, HUB, ModelOptions(modes=modes))


def rigid_inertia():
    """J_hub + rho A ((r0 + l)^3 - r0^3) / 3 [kg m^2]: hub and undeformed uniform beam about the axis."""
    r0 = HUB.radius
    return HUB.moment_of_inertia + RHO * AREA * ((r0 + LENGTH) ** 3 - r0**3) / 3.0


def test_default_start():
    """"steady" exactly when the undeformed beam is not an equilibrium at theta_dot(0): any nonzero speed."""
    model = kane_model(3)
    table = TabulatedMotion((0.0, 1.0, 2.0, 3.0), (0.0, 0.1, 0.3, 0.6))      # natural spline: theta_dot(0) != 0
    assert initial_hub_speed(table) > 0.0
    steady = [ConstantSpeed(3.0), FreeHub(initial_speed=OMEGA), FreeHub.pulse(5.0, 2.0, initial_speed=-0.2), table]
    rest = [SpinUp(4.0, 15.0), ConstantSpeed(0.0), ConstantSpeed(3.0, steady_start=False), FreeHub.constant(2.0),
            FreeHub.pulse(5.0, 2.0), Slew(1.0, 2.0)]
    assert [default_start(model, m) for m in steady] == ["steady"] * len(steady)
    assert [default_start(model, m) for m in rest] == ["rest"] * len(rest)
    q, qd = starting_state(model, FreeHub(initial_speed=OMEGA), "steady")
    assert np.array_equal(q, steady_state(model, OMEGA)) and not qd.any()
    q, qd = starting_state(model, FreeHub(initial_speed=OMEGA), "rest")
    assert not q.any() and not qd.any()
    with pytest.raises(ValueError, match="start must be one of"):
        starting_state(model, SpinUp(4.0, 15.0), "moving")


def test_spin_up_default_is_rest_bit_for_bit():
    """The spin-up from rest keeps its numbers: the default equals start="rest" and the explicit undeformed
    initial state (the code path of every run before the start existed), bit for bit."""
    model = kane_model(3)
    motion = SpinUp(4.0, 15.0)
    a = simulate_model(model, motion, 3.0, 0.1)
    b = simulate_model(model, motion, 3.0, 0.1, start="rest")
    c = simulate_model(model, motion, 3.0, 0.1, initial_q=np.zeros(model.n), initial_q_dot=np.zeros(model.n))
    assert a.metadata["start"] == b.metadata["start"] == "rest" and c.metadata["start"] == "given"
    for key in ("q", "q_dot", "v_tip", "u_tip", "torque"):
        assert np.array_equal(getattr(a, key), getattr(b, key)) and np.array_equal(getattr(a, key), getattr(c, key))
    with pytest.raises(ValueError, match="either start"):
        simulate_model(model, motion, 1.0, 0.1, start="rest", initial_q=np.zeros(model.n))


@pytest.mark.parametrize("start", [None, "steady"])
def test_constant_speed_steady_start_is_an_equilibrium(start):
    """Started "steady" at 6 rad/s, nothing moves: q stays at the statics solution to 1e-9 of its size and
    q_dot stays ~0 (both bound the integrator's rtol 1e-6 x fraction 0.1 with margin), v_tip constant."""
    model = kane_model()
    r = simulate_model(model, ConstantSpeed(6.0), 2.0, 0.1, start=start)
    q0 = steady_state(model, 6.0)
    assert r.metadata == {"start": "steady", "start_speed": 6.0}
    assert np.max(np.abs(r.q - q0)) <= 1e-9 * np.abs(q0).max()
    assert np.max(np.abs(r.q_dot)) <= 1e-9 * np.abs(q0).max()
    assert np.ptp(r.u_tip) <= 1e-9 * abs(r.u_tip[0]) and np.max(np.abs(r.v_tip)) < 1e-12


def test_free_hub_steady_start_turns_uniformly():
    """A free hub released at 0.5 rad/s with zero torque, started "steady" (the default): relative equilibrium,
    so theta = Omega t and the angular momentum is J(q_s) Omega over 4 s. Tolerances 1e-9 (angle relative to
    Omega t, momentum relative): the integrator's rtol is 1e-6; seen ~1e-15. The run takes a handful of steps
    (the issue's start from the undeformed beam took 1.47 million)."""
    model = kane_model()
    r = simulate_model(model, FreeHub.constant(0.0, initial_speed=OMEGA), 4.0, 0.05)
    assert r.metadata["start"] == "steady"
    assert np.max(np.abs(r.theta - OMEGA * r.t)) <= 1e-9 * OMEGA * r.t[-1]
    assert np.max(np.abs(r.theta_dot - OMEGA)) <= 1e-9 * OMEGA
    assert np.ptp(r.angular_momentum) <= 1e-9 * abs(r.angular_momentum[0])
    assert np.max(np.abs(r.q_dot)) <= 1e-9 * np.abs(r.q[0]).max()
    # the momentum exceeds the rigid undeformed one by the stretch: J(q_s) > J_rigid, by ~2 u_tip/l m l^2/3
    assert r.angular_momentum[0] > rigid_inertia() * OMEGA
    assert r.stats.steps < 100


def test_free_hub_rest_start_energy_closed_form():
    """Started "rest" at 0.5 rad/s, the undeformed beam turning rigidly has E = J Omega^2 / 2 and H = J Omega with
    the closed-form J (module docstring): both at t = 0 to 1e-12 (quadrature of a cubic, exact up to
    round-off) and conserved through the axial ringing to 1e-9 (rtol 1e-6 x fraction 0.1 on the state, the
    energy error of Radau is far below; seen ~6e-15)."""
    model = kane_model(3)
    r = simulate_model(model, FreeHub.constant(0.0, initial_speed=OMEGA), 0.05, 0.001, start="rest")
    j = rigid_inertia()
    e0, h0 = 0.5 * j * OMEGA**2, j * OMEGA
    assert r.metadata["start"] == "rest" and not r.q[0].any()
    assert abs(r.total_energy[0] - e0) <= 1e-12 * e0 and abs(r.angular_momentum[0] - h0) <= 1e-12 * h0
    assert np.max(np.abs(r.total_energy - e0)) <= 1e-9 * e0
    assert np.max(np.abs(r.angular_momentum - h0)) <= 1e-9 * h0
    assert np.abs(r.q_dot).max() > 0.0        # it rings: the start is not an equilibrium


def test_rest_and_steady_differ_by_the_axial_transient():
    """Prescribed constant speed 0.5 rad/s: the Jacobi integral E_J = T + U - Omega H (H the angular momentum
    about the axis) is conserved. Undeformed start: E_J = -J Omega^2 / 2 (closed form, 1e-12). Its drop to the
    steady start, the energy the axial transient rings with, equals the steady strain energy U_s: for a linear
    axial response the centrifugal work Omega^2 (J_s - J_0) / 2 is 2 U_s, the remainder is O((Omega /
    omega_axial)^2) = (0.5 / 980)^2 = 2.6e-7 relative. Tolerance 1e-5 relative to U_s (seen 2.6e-7);
    conservation of E_J over the ringing to 1e-3 of U_s (seen ~1e-8)."""
    model = kane_model(3)
    runs = {s: simulate_model(model, ConstantSpeed(OMEGA), 0.05, 0.001, start=s) for s in ("rest", "steady")}
    ej = {s: r.kinetic_energy + r.strain_energy - OMEGA * r.angular_momentum for s, r in runs.items()}
    u_s = runs["steady"].strain_energy[0]
    assert abs(ej["rest"][0] + 0.5 * rigid_inertia() * OMEGA**2) <= 1e-12 * rigid_inertia() * OMEGA**2
    assert abs((ej["rest"][0] - ej["steady"][0]) / u_s - 1.0) <= 1e-5
    assert np.ptp(ej["rest"]) <= 1e-3 * u_s and np.ptp(ej["steady"]) <= 1e-6 * u_s
    assert np.abs(runs["rest"].q_dot).max() > 1e3 * max(np.abs(runs["steady"].q_dot).max(), 1e-30)


def test_strain_tolerance_scale_fits_a_start_at_speed():
    """The automatic strain tolerance (response_scales) is rtol x fraction x the strain scale: for a free hub
    released at speed the scale is the linear centrifugal strain at that speed, which is the strain of the
    steady start to O((Omega/omega_axial)^2): within 1 % (seen ~1e-7)."""
    model = kane_model()
    motion = FreeHub.constant(0.0, initial_speed=OMEGA)
    _, strain, _ = response_scales(model, motion, 4.0)
    q_s = steady_state(model, OMEGA)
    actual = np.abs(model.phi_epsilon @ q_s[model.slices["epsilon"]]).max()
    assert abs(strain / actual - 1.0) <= 1e-2


def test_table_motion_at_speed_starts_steady():
    """A 4-point table (natural spline, theta_dot(0) = 0.08 rad/s) starts in the equilibrium at its initial
    speed by default: q(0) is the statics solution there, q_dot(0) = 0 (scipy engine: tables are Python)."""
    model = kane_model(3)
    table = TabulatedMotion((0.0, 1.0, 2.0, 3.0), (0.0, 0.1, 0.3, 0.6))
    r = simulate_model(model, table, 0.2, 0.1)
    w0 = table(0.0)[1]
    assert r.metadata == {"start": "steady", "start_speed": w0}
    assert np.array_equal(r.q[0], steady_state(model, w0)) and not r.q_dot[0].any()
