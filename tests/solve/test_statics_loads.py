"""Static equilibrium under gravity and tip loads (samtb.solve.statics.steady_state with Model.loads,
docs/model.md §3.9) against closed forms: the cantilever's droop with shear, and the large deflection of
the extensible elastica under a dead and a follower end load."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

from samtb import Beam, Homogeneous, Hub, Loads, ModelOptions, TaperedSection, build_model
from samtb.solve.statics import steady_state

# a uniform aluminium bar 1 m long, 20 x 100 mm^2 on edge... bending about the weak axis: EI = 4667 N m^2
AREA, INERTIA, LENGTH = 2e-3, 6.667e-8, 1.0
BEAM = Beam(LENGTH, TaperedSection(AREA, INERTIA, 1.0, 1.0), Homogeneous(2700.0, 70e9))
PROPS = BEAM.properties(np.zeros(1))
EI, KGA, EA, RHOA = (float(PROPS.bending_stiffness[0]), float(PROPS.shear_stiffness[0]),
                     float(PROPS.axial_stiffness[0]), float(PROPS.mass[0]))


def _tip(model, q):
    _, x, y = model.shape(q, [1.0])
    return x[0] - LENGTH, y[0]


@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli"])
def test_droop_under_own_weight_and_tip_load(theory):
    """Small deflections: w = q l^4/(8EI) + q l^2/(2 kGA) under the weight q = rho A g, w = F l^3/(3EI) + F l/(kGA)
    under a tip force (shear terms for Timoshenko only). The solution is geometrically exact, so it differs
    from the linear closed form by O((w/l)^2) ~ 2e-6 here (w/l = 1.4e-3 under the weight: measured 1.6e-6, tip force 2.1e-8); tolerance 1e-5."""
    g, force = 9.81, -2.0
    shear = theory == "timoshenko"
    model = build_model(BEAM, Hub(), ModelOptions(theory=theory, modes=5), loads=Loads(gravity=(0.0, -g)))
    w = _tip(model, steady_state(model, 0.0))[1]
    load = RHOA * g
    ref = -(load * LENGTH**4 / (8 * EI) + (load * LENGTH**2 / (2 * KGA) if shear else 0.0))
    assert abs(w / ref - 1) < 1e-5
    model = build_model(BEAM, Hub(), ModelOptions(theory=theory, modes=5), loads=Loads(tip_force=(0.0, force)))
    w = _tip(model, steady_state(model, 0.0))[1]
    ref = force * LENGTH**3 / (3 * EI) + (force * LENGTH / KGA if shear else 0.0)
    assert abs(w / ref - 1) < 1e-5


def test_gravity_at_an_angle_and_a_tip_moment():
    """Gravity rotates with the hub angle: at theta = pi/2, g = (0, -g) lies along -x (pure compression,
    no droop), at theta = pi along +y of the floating frame (droop of opposite sign). A tip moment M bends
    the Euler–Bernoulli cantilever into w = M l^2/(2EI), psi(l) = M l/EI (small deflection, O((w/l)^2))."""
    g = 9.81
    model = build_model(BEAM, Hub(), ModelOptions(theory="euler-bernoulli", modes=5), loads=Loads(gravity=(0.0, -g)))
    down = _tip(model, steady_state(model, 0.0))[1]
    assert abs(_tip(model, steady_state(model, 0.0, theta=math.pi / 2))[1]) < 1e-12
    assert abs(_tip(model, steady_state(model, 0.0, theta=math.pi))[1] / down + 1) < 1e-5
    m = 3.0
    model = build_model(BEAM, Hub(), ModelOptions(theory="euler-bernoulli", modes=5), loads=Loads(tip_moment=m))
    q = steady_state(model, 0.0)
    assert abs(_tip(model, q)[1] / (m * LENGTH**2 / (2 * EI)) - 1) < 1e-5


def _elastica(p_of_tip_angle, shear=False):
    """Tip position and slope of the extensible cantilever elastica under an end force P (constant along the
    beam: P(alpha_l) for a follower load), by shooting on M(0): alpha' = M/EI, M' = -(1+eps)(cos a P_y - sin a P_x),
    eps = (P_x cos a + P_y sin a)/EA, x' = (1+eps) cos a, y' = (1+eps) sin a; M(l) = 0 (free end)."""

    def shoot(m0, px, py):
        def f(_s, z):
            a, m, _x, _y = z
            eps = (px * math.cos(a) + py * math.sin(a)) / EA
            return [m / EI, -(1 + eps) * (math.cos(a) * py - math.sin(a) * px), (1 + eps) * math.cos(a),
                    (1 + eps) * math.sin(a)]
        return solve_ivp(f, (0.0, LENGTH), [0.0, m0, 0.0, 0.0], rtol=1e-12, atol=1e-14).y[:, -1]

    def solve_for(px, py):
        scale = LENGTH * math.hypot(px, py)
        m0 = brentq(lambda m: shoot(m, px, py)[1], -1.5 * scale, 1.5 * scale, xtol=1e-14 * scale)
        return shoot(m0, px, py)

    def tip_angle_residual(al):
        px, py = p_of_tip_angle(al[0])
        return [solve_for(px, py)[0] - al[0]]

    al = fsolve(tip_angle_residual, [0.5], xtol=1e-13)[0]
    z = solve_for(*p_of_tip_angle(al))
    return z[2] - LENGTH, z[3], z[0]


@pytest.mark.parametrize("frame", ["inertial", "follower"])
def test_large_deflection_against_the_elastica(frame):
    """A tip force F2 = 2 EI/l^2 normal to the beam: dead (inertial frame, the classic elastica: tip slope
    0.78 rad, v/l = 0.49) and follower (always normal to the tip section: tip slope 0.97 rad, v/l = 0.57).
    Reference: the extensible Euler–Bernoulli elastica by shooting (rtol 1e-12). With 10 modes the
    polynomial basis is converged (6 modes: 2e-8, 8: 1e-12, 10: measured worst 1.6e-13 of the tip
    displacement); tolerance 1e-10, and the two frames differ by 16 % in v, so a frame mix-up or a 0.5 %
    force error fails."""
    f2 = 2.0 * EI / LENGTH**2
    if frame == "inertial":
        ref = _elastica(lambda al: (0.0, f2))
    else:
        ref = _elastica(lambda al: (-math.sin(al) * f2, math.cos(al) * f2))
    model = build_model(BEAM, Hub(), ModelOptions(theory="euler-bernoulli", modes=10),
                        loads=Loads(tip_force=(0.0, f2), tip_force_frame=frame))
    q = steady_state(model, 0.0)
    u, v = _tip(model, q)
    assert abs(u - ref[0]) <= 1e-10 * abs(ref[0])
    assert abs(v - ref[1]) <= 1e-10 * abs(ref[1])
    dead = _elastica(lambda al: (0.0, f2))
    assert frame == "inertial" or abs(ref[1] - dead[1]) > 0.1 * abs(dead[1])
