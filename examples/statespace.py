"""LQR design for the 1 m aluminium arm of examples/slew.toml on its linear state-space model.

The arm (20 mm x 3 mm aluminium, 1 m, on a hub of radius 5 cm and inertia 0.01 kg m^2) is linearised
about rest on a FREE hub (samtb.linearise: states theta, the flexible coordinates and their rates;
docs/control.md "Linear models"), truncated to the rigid-body mode and the 2 lowest flexible modes, and an LQR is
designed with python-control to slew the hub by 90 degrees with little tip vibration. The script checks
the closed-loop poles (all in the left half-plane, equal to eig(A - B K)) and the linear closed-loop
response, and prints them.

    pip install 'samtb[control]'
    python examples/statespace.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.signal

import samtb

HERE = Path(__file__).resolve().parent


def design(case_file=HERE / "slew.toml", modes: int = 2, target: float = np.pi / 2):
    """The truncated linear model, the LQR gain and the closed-loop poles; checks them and returns all three."""
    import control

    case = samtb.load_case(case_file)
    ss = samtb.linearise(case, about="rest", modes=modes)
    sys = ss.to_control()
    a, b = ss.A, ss.B[:, [ss.input_index("torque")]]
    c = ss.C
    theta, v_tip = ss.output_index("theta"), ss.output_index("v_tip")
    # Bryson's rule: an angle error of 0.1 rad costs as much as a tip deflection of 2 mm, a hub rate of 2 rad/s
    # or a torque of 1 N m (the reference is a step of 90 degrees, so the peak torque is the angle gain times it)
    q = (c[theta][:, None] * c[theta][None, :] / 0.1 ** 2 + c[v_tip][:, None] * c[v_tip][None, :] / 2e-3 ** 2
         + c[ss.output_index("theta_dot")][:, None] * c[ss.output_index("theta_dot")][None, :] / 2.0 ** 2)
    k, _, poles = control.lqr(sys.A, sys.B[:, [0]], q, np.eye(1))
    closed = np.linalg.eigvals(a - b @ k)
    assert np.all(closed.real < 0), closed
    np.testing.assert_allclose(np.sort_complex(closed), np.sort_complex(np.asarray(poles)), rtol=1e-8)

    # the 90 degree slew, linear closed loop: u = -K (z - z_target), z_target the rigid-body state at the target
    # (the rigid-body modal coordinate alone, so theta = target with the beam undeformed and at rest)
    z_target = np.zeros(ss.n_states)
    z_target[ss.state_names.index("eta_rigid")] = target / c[theta, ss.state_names.index("eta_rigid")]
    loop = scipy.signal.StateSpace(a - b @ k, b @ k @ z_target[:, None], c, np.zeros((c.shape[0], 1)))
    t = np.linspace(0.0, 6.0, 3001)
    _, y, x = scipy.signal.lsim(loop, np.ones_like(t), t)
    torque = -(x - z_target[None, :]) @ k[0]
    settled = t > 5.0
    assert abs(y[-1, theta] - target) < 1e-3 * target
    print(f"model       {ss.n_states} states (rigid body + {modes} flexible modes, about {ss.about}), "
          f"free-hub frequencies {', '.join(f'{w:.4g}' for w in ss.natural_frequencies[1:])} rad/s")
    print("LQR gain    " + " ".join(f"{g:.4g}" for g in k.ravel()))
    print("closed loop " + ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" for p in closed[np.argsort(np.abs(closed))]))
    print(f"slew        theta(6 s) = {np.degrees(y[-1, theta]):.4f} deg, peak |v_tip| {1e3 * np.abs(y[:, v_tip]).max():.3f} mm, "
          f"after 5 s {1e3 * np.abs(y[settled, v_tip]).max():.4f} mm, peak torque "
          f"{np.abs(torque).max():.4g} N m")
    return ss, k, closed


if __name__ == "__main__":
    design()
