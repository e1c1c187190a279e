"""Gravity on point masses in statics and time simulations (docs/model.md §3.8, §3.9): the static droop of a
nearly massless cantilever with a tip mass against the closed form with shear, and a stiff arm with a tip mass
swinging as a pendulum on a free hub, whose T + U + V is conserved."""

import math

import numpy as np
import pytest

from samtb import (Beam, FreeHub, Homogeneous, Hub, Loads, ModelOptions, PointMass, TaperedSection, Tolerances,
                   build_model, simulate_model)
from samtb.solve.statics import steady_state

G = 9.81
AREA, INERTIA, LENGTH = 2e-3, 6.667e-8, 1.0
# the aluminium bar of tests/solve/test_statics_loads.py with a density 1e-6 of aluminium's: its weight is
# 1e-5 of the tip mass's, and is kept in the reference anyway
BEAM = Beam(LENGTH, TaperedSection(AREA, INERTIA, 1.0, 1.0), Homogeneous(2.7e-3, 70e9))
PROPS = BEAM.properties(np.zeros(1))
EI, KGA, RHOA = float(PROPS.bending_stiffness[0]), float(PROPS.shear_stiffness[0]), float(PROPS.mass[0])


@pytest.mark.parametrize("theory,rot,offset", [
    ("timoshenko", False, 0.0), ("timoshenko", True, 0.0), ("timoshenko", True, 0.05),
    ("euler-bernoulli", False, 0.0), ("euler-bernoulli", False, 0.05),
])
def test_droop_of_a_cantilever_with_a_tip_mass(theory, rot, offset):
    """A tip mass m (centre d beyond the tip along the axis) on a nearly massless cantilever under gravity (0, -g):
    the weight F = m g at the centre is a tip force F and a tip moment F d, so (Timoshenko; no kGA term for
    Euler–Bernoulli) w(l) = F l^3/(3EI) + F d l^2/(2EI) + F l/(kGA), psi(l) = F l^2/(2EI) + F d l/EI, and the
    centre drops by w(l) + d psi(l); with d = 0, w = m g l^3/(3EI) + m g l/(kGA). The beam's own weight
    q = rho A g adds q l^4/(8EI) + q l^2/(2kGA) (and q l^3/(6EI) to psi). The statics are geometrically exact,
    so they differ from the linear closed form by O((w/l)^2) ~ 7e-7 (w/l = 8e-4; measured 5.1e-7 and, with the
    offset, 6.1e-7); tolerance 5e-6, 1000 times tighter than a 0.5 % error. The offset case with shear takes the
    dynamic shear field (rotary inertia on, no effect on statics): the exact condensation C = R A of the default
    model has no generalised force on C, so a moment on the section (here F d) is off by 2e-5 to 5e-5 there."""
    mass = 1.0
    shear = theory == "timoshenko"
    model = build_model(BEAM, Hub(), ModelOptions(theory=theory, modes=5, rotary_inertia=rot),
                        point_masses=(PointMass(LENGTH, mass, offset=offset),), loads=Loads(gravity=(0.0, -G)))
    q = steady_state(model, 0.0)
    pk = model.point_mass_kinematics(q)
    f, d, w_beam = mass * G, offset, RHOA * G
    w_tip = f * LENGTH**3 / (3 * EI) + f * d * LENGTH**2 / (2 * EI) + w_beam * LENGTH**4 / (8 * EI)
    if shear:
        w_tip += f * LENGTH / KGA + w_beam * LENGTH**2 / (2 * KGA)
    psi_tip = f * LENGTH**2 / (2 * EI) + f * d * LENGTH / EI + w_beam * LENGTH**3 / (6 * EI)
    ref = -(w_tip + d * psi_tip)
    assert abs(pk.y[0] / ref - 1) < 5e-6
    if not shear and d == 0.0:   # the shear term (2.7e-4 of w) is 50 times the tolerance: the check sees it
        assert f * LENGTH / KGA / w_tip > 1e-5 * 10


def test_pendulum_energy_of_a_stiff_arm_with_a_tip_mass():
    """A stiff arm (EI 100 times the bar's) on a free hub with a 2 kg tip mass (J = 0.01 kg m^2, offset 0.05 m),
    horizontal and in its static equilibrium (start "steady"), falls under gravity (0, -g) and swings as a
    pendulum for 0.6 s (the hub turns by 1.7 rad). No torque, so T + U + V + D is constant; a small
    Kelvin–Voigt damping (eta = 1e-4 s) removes the axial ringing that would otherwise take 1e5 steps, and D
    (1.4e-5 of max T at the end) is in the balance. Held to 1e-7 of max T (measured 1.2e-8; rtol 1e-8): a 0.5 %
    error in the point mass's potential would show as 5e-3. The swing is the rigid pendulum's to 1e-4 in theta
    (J_tot theta'' = -g S cos theta, S the first mass moment about the axis; the arm's static droop is 1e-5 of
    the length): the point mass's weight really drives it (the bar alone has 1/4 of its moment)."""
    from scipy.integrate import solve_ivp

    beam = Beam(LENGTH, TaperedSection(AREA, 1e2 * INERTIA, 1.0, 1.0), Homogeneous(2700.0, 70e9))
    tip = PointMass(LENGTH, 2.0, moment_of_inertia=0.01, offset=0.05)
    hub = Hub(0.1, 0.05)
    model = build_model(beam, hub, ModelOptions(modes=3, retardation_time=1e-4), point_masses=(tip,),
                        loads=Loads(gravity=(0.0, -G)))
    tol = Tolerances(rtol=1e-8, atol_slope=1e-9, atol_strain=1e-11, atol_angle=1e-9, rate=10.0)
    r = simulate_model(model, FreeHub.constant(0.0), 0.6, 0.01, tolerances=tol, start="steady")
    e = r.kinetic_energy + r.strain_energy + r.potential_energy + r.dissipated_energy
    assert np.max(np.abs(e - e[0])) <= 1e-7 * np.max(r.kinetic_energy)
    assert r.theta[-1] < -1.5
    rho_a = 2700.0 * AREA
    r0, arm = hub.radius, hub.radius + LENGTH + tip.offset
    inertia = (hub.moment_of_inertia + tip.mass * arm**2 + tip.moment_of_inertia
               + rho_a * ((r0 + LENGTH) ** 3 - r0**3) / 3)
    moment = tip.mass * arm + rho_a * ((r0 + LENGTH) ** 2 - r0**2) / 2
    sol = solve_ivp(lambda _t, z: [z[1], -G * moment * math.cos(z[0]) / inertia], (0.0, 0.6), [0.0, 0.0],
                    t_eval=r.t, rtol=1e-11, atol=1e-12)
    assert np.max(np.abs(r.theta - sol.y[0])) <= 1e-4 * np.max(np.abs(sol.y[0]))
