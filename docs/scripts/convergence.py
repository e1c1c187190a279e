"""Convergence of samtb's two bases in the number of modes (numbers quoted in docs/model.md).

Run: python docs/scripts/convergence.py   (about a minute)

1. Static tip load on the deep graded wedge (paper Fig. 5 section (2)) against the unit-load closed form.
2. Steady centrifugal stretch of the same wedge at 20 rad/s against a shooting solution.
3. Kane spin-up (omega0 = 4 rad/s) tip history against a 14-mode default-basis run.
"""

import numpy as np
from scipy.integrate import quad, solve_ivp

from samtb import (Beam, Homogeneous, Hub, ModelOptions, PowerLaw, SpinUp, TaperedSection, Tolerances,
                   build_model, simulate_model)
from samtb.solve.statics import steady_state, tip_load

wedge = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2),
             PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))
l = wedge.length
p = lambda s: wedge.properties(np.array([s / l]))  # noqa: E731
F = 100.0
ref_tip = F * (quad(lambda s: (l - s) ** 2 / p(s).bending_stiffness[0], 0, l, epsrel=1e-13)[0]
               + quad(lambda s: 1 / p(s).shear_stiffness[0], 0, l, epsrel=1e-13)[0])

r0, om = 0.3, 20.0


def rhs(s, y):
    q = p(s)
    return np.array([y[1] / q.axial_stiffness[0], -q.mass[0] * om**2 * (r0 + s + y[0])])


shoot = lambda n0: solve_ivp(rhs, (0, l), [0.0, n0], method="DOP853", rtol=1e-13, atol=1e-20).y[:, -1]  # noqa: E731
y0, y1 = shoot(0.0), shoot(2e4)
ref_u = y0[0] - y0[1] / (y1[1] - y0[1]) * (y1[0] - y0[0])

kane = Beam(8.0, TaperedSection(7.297e-5, 8.219e-9), Homogeneous(2767.0, 6.895e10, 0.3))
tol = Tolerances(rtol=1e-9)


def kane_v(n, basis):
    m = build_model(kane, Hub(), ModelOptions(modes=n, basis=basis))
    return simulate_model(m, SpinUp(4.0, 15.0), 30.0, 0.02, tolerances=tol).v_tip


ref_v = kane_v(14, "default")
scale = np.abs(ref_v).max()
print("| modes | basis | tip load error | steady stretch error | Kane v_tip error |")
print("|---|---|---|---|---|")
for n in (3, 5, 8, 10):
    for basis in ("default", "paper"):
        m = build_model(wedge, Hub(), ModelOptions(modes=n, basis=basis))
        e1 = abs(tip_load(m, (0, F))[2] - ref_tip) / ref_tip
        m2 = build_model(wedge, Hub(r0), ModelOptions(modes=n, basis=basis))
        q = steady_state(m2, om)
        e2 = abs(m2.kinematics(q, 0 * q).x[-1] - r0 - l - ref_u) / ref_u
        e3 = np.abs(kane_v(n, basis) - ref_v).max() / scale
        print(f"| {n} | {basis} | {e1:.1e} | {e2:.1e} | {e3:.1e} |")
