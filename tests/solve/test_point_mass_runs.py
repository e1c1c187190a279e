"""Time simulations with point masses (docs/model.md §3.8): conservation laws and a rigid closed form.

* Spin-up with a tip mass: the work of the driving torque equals the change of kinetic plus strain energy,
  int tau theta_dot dt = Delta T + Delta U (undamped), T and U from the outputs (which take them from the
  mass matrix, masses included); the integral by Simpson's rule on 2001 samples of a smooth history
  (~1e-9 of the work). The integrator holds rtol = 1e-8 (Tolerances), so 1e-5 of the work is wide for it and
  200x inside a 0.5 % error.
* Free hub with a tip mass driven by a sin^2 torque pulse: the angular momentum equals int tau dt at every
  output (exactly the time integral of the hub's equation; 1e-6 of the final value).
* A stiff beam (E x 1e3) carrying an offset tip body (m, J, d) on a prescribed spin-up: the torque and the root
  loads equal the rigid-arm closed forms tau = (J_h + int rho A x^2 + m R_c^2 + J) theta_ddot,
  root shear -(int rho A x + m R_c) theta_ddot, axial (int rho A x + m R_c) theta_dot^2, moment
  -(int rho A (x - r0) x + m (l + d) R_c + J) theta_ddot, R_c = r0 + l + d: the beam's elasticity changes them by
  ~(Omega/omega_1)^2 ~ 1e-6 here; 1e-4 of the peak catches a 0.5 % error (e.g. dropping the offset, d/l = 10 %).
"""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, simpson

from samtb import (Beam, FreeHub, Homogeneous, Hub, ModelOptions, PointMass, SpinUp, TaperedSection, Tolerances,
                   build_model, simulate_model)

L, A, I, RHO, E = 1.5, 1e-3, 8e-8, 2700.0, 70e9
BEAM = Beam(L, TaperedSection(A, I), Homogeneous(RHO, E))
TIP = PointMass(L, 1.2, moment_of_inertia=2e-3, offset=0.05)


def test_spin_up_energy_balance_with_tip_mass():
    model = build_model(BEAM, Hub(0.2, 1.0), ModelOptions(modes=4), point_masses=(TIP,))
    res = simulate_model(model, SpinUp(6.0, 2.0), 3.0, 0.0015, tolerances=Tolerances(rtol=1e-8))
    work = simpson(res.torque * res.theta_dot, x=res.t)
    gain = (res.kinetic_energy[-1] + res.strain_energy[-1]) - (res.kinetic_energy[0] + res.strain_energy[0])
    assert abs(work - gain) <= 1e-5 * abs(work)
    assert np.abs(res.v_tip).max() > 1e-4     # the beam really flexes (a rigid check would be trivial)
    # and the tip body's energy is in T: at the end more than its rigid share 1/2 (m R_c^2 + J) Omega^2
    assert res.kinetic_energy[-1] > 0.5 * (TIP.mass * (0.2 + L + TIP.offset) ** 2 + TIP.moment_of_inertia) * 36.0


def test_free_hub_with_tip_mass_angular_momentum():
    model = build_model(BEAM, Hub(0.2, 1.0), ModelOptions(modes=4), point_masses=(TIP,))
    motion = FreeHub.pulse(20.0, 0.5)
    res = simulate_model(model, motion, 2.0, 0.001, tolerances=Tolerances(rtol=1e-8))
    impulse = cumulative_trapezoid(res.torque, res.t, initial=0.0)
    exact_final = 20.0 * 0.5 / 2     # int a sin^2(pi t / d) dt = a d / 2
    assert impulse[-1] == pytest.approx(exact_final, rel=1e-5)
    assert np.max(np.abs(res.angular_momentum - impulse)) <= 1e-5 * exact_final
    after = res.t > 0.5
    assert np.ptp(res.angular_momentum[after]) <= 1e-6 * exact_final


@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli"])
def test_offset_tip_body_rigid_torque_and_root_loads(theory):
    stiff = Beam(L, TaperedSection(A, I), Homogeneous(RHO, E * 1e3))
    r0, jh = 0.2, 1.0
    model = build_model(stiff, Hub(r0, jh), ModelOptions(theory=theory, modes=4), point_masses=(TIP,))
    res = simulate_model(model, SpinUp(3.0, 1.0), 1.2, 0.01)
    rho_a = RHO * A
    m1 = rho_a * ((r0 + L) ** 2 - r0**2) / 2                    # int rho A x ds
    m2 = rho_a * ((r0 + L) ** 3 - r0**3) / 3                    # int rho A x^2 ds
    rc = r0 + L + TIP.offset
    inertia = jh + m2 + TIP.mass * rc**2 + TIP.moment_of_inertia
    tau = inertia * res.theta_ddot
    assert np.max(np.abs(res.torque - tau)) <= 1e-4 * np.abs(tau).max()
    first = m1 + TIP.mass * rc
    shear = -first * res.theta_ddot
    assert np.max(np.abs(res.root_shear_force - shear)) <= 1e-4 * np.abs(shear).max()
    axial = first * res.theta_dot**2
    assert np.max(np.abs(res.root_axial_force - axial)) <= 1e-4 * np.abs(axial).max()
    moment = -(m2 - r0 * m1 + TIP.mass * (L + TIP.offset) * rc + TIP.moment_of_inertia) * res.theta_ddot
    assert np.max(np.abs(res.root_bending_moment - moment)) <= 1e-4 * np.abs(moment).max()
