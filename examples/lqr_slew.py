"""An LQR designed on samtb's linear model, run on the NONLINEAR model through the controller hook.

The arm: the 1 m aluminium arm of examples/slew.toml (20 mm x 3 mm, hub radius 5 cm, hub inertia
0.01 kg m^2, `[model] modes = 3`: 3 bending modes, 36.8, 108 and 527 rad/s on the free hub), here on a
FREE hub driven by the controller (docs/control.md "Linear models", "A controller with a state").

The design, all on `samtb.linearise(case, about="rest", modes=...)`:

* the regulator: an LQR on the rigid-body mode and the case's 3 bending modes (modes=3, 8 states), the
  weights of examples/statespace.py but a tighter angle (Bryson's rule: 0.02 rad of hub angle, 2 mm of tip deflection, 2 rad/s of
  hub rate, 1 N m of torque), u = -K (x_c - x_target);
* the states it feeds back are not measured: a Kalman observer estimates them from the COLLOCATED sensors
  only — hub angle, hub rate and the root bending moment (a strain gauge at the root) — designed on the
  same 3 bending modes, i.e. on every bending mode of the case: no unmodelled bending mode is left to
  spill over into the estimate (the case's axial modes are decoupled from the hub torque about rest).
  An observer on fewer modes than the plant has (a tip sensor and 2 modes) was found unstable from
  spillover into the next mode; a regulator on 2 modes only (`REGULATOR_MODES = 2`) leaves the third
  mode undamped — closed-loop eigenvalue 526.6i rad/s, the open loop's: check 1 below fails on it;
* the observer is the controller's state, integrated with the beam: a
  `samtb.solve.control.StatefulController` (initial_state, derivative, torque).

Checks (the script asserts them):

1. the linear closed loop — the FULL linear model (modes=None: every coordinate of the case, 16 states)
   with the observer and the regulator — is stable: every eigenvalue has a negative real part, except
   the undamped axial modes, which the torque neither reaches nor the sensors see (their eigenvalues are
   the open loop's);
2. a small slew (0.1 rad, `SMALL`, the cycloidal reference in 1 s, `SLEW_TIME`) and half of it: the nonlinear
   samtb run through the hook agrees with the linear closed-loop prediction (scipy.signal.lsim of the same
   loop, its input sampled `LSIM_REFINE` times finer than the output) to 1e-4 of the peaks of the hub angle
   and of the tip deflection, and the difference is the nonlinear remainder: the terms the linear model
   drops (theta_dot^2 q, theta_dot q_dot) are cubic in the amplitude a, the response linear, so the relative
   difference goes as a^2 and halving the slew divides it by 4 (asserted within 3.4 … 4.6). Measured:
   2.16e-5 / 5.39e-6 of the tip's peak (ratio 4.01), 2.70e-6 / 6.76e-7 of the hub angle's (3.99); at 1 mrad
   the remainder (~2e-9) is below the time integration's floor (~3e-8 at rtol 1e-7), and lsim on the
   output grid alone adds a linear-level 7.9e-5 (the input held linear between 5 ms samples);
3. a large slew (90 degrees, `LARGE`): the two part — measured 5.3e-3 of the tip's peak (53 mm), at
   t = 0.54 s, the fastest part of the slew — and the nonlinear run stays stable and ends within 2 % of
   the target. tests/test_examples.py runs the script.

    pip install 'samtb[control]'
    python examples/lqr_slew.py
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.signal

import samtb
import samtb.io.case
from samtb.solve.control import StatefulController

HERE = Path(__file__).resolve().parent
CASE = HERE / "slew.toml"
#: modes per field of the arm: the design model. The regulator and the observer act on EVERY bending mode of
#: the plant (no unmodelled mode to spill over), and the checks compare the nonlinear run with the linear loop
#: of the same model, so the size is part of the design, set here rather than taken from slew.toml (whose
#: default, "auto", takes 6 modes for its converged slew)
CASE_MODES = 3
SMALL = 0.1                # rad: the small slew (and SMALL / 2): the nonlinear remainder ~ a^2 well above the
                           # time integration's floor (~3e-8 relative at rtol 1e-7, ~3e-7 at 1e-6)
LARGE = np.pi / 2          # rad: 90 degrees
SLEW_TIME = 1.0            # s: the reference's cycloidal rest-to-rest profile (no torque jump: a step of the
                           # set-point would ring the stiff high modes, which the integrator would then resolve)
DURATION = 2.0             # s
SMALL_TOLERANCE = 1e-4     # relative to the peaks, at the small slew (module docstring, check 2)
RTOL = {"small": 1e-6, "half": 1e-6, "large": 1e-5}   # the runs' rtol: 1e-7 costs 20x more and moves no
                           # printed digit (measured: 0.05 rad 5.3863e-6 vs 5.3864e-6; 90 deg 5.2918e-3 both)
REGULATOR_MODES = 3       # flexible modes of the LQR's model
OBSERVER_MODES = 3        # flexible modes of the observer's model (>= REGULATOR_MODES)
MEASURED = ("theta", "theta_dot", "root_bending_moment_elastic")   # the collocated sensors
LSIM_REFINE = 50           # input samples of the linear prediction per output step (compare())


@dataclass(frozen=True)
class Design:
    """The regulator and observer, and the linear closed loop they make with the full linear model."""

    K: np.ndarray          # (1, 2 + 2 REGULATOR_MODES) LQR gain [N m per state unit]
    L: np.ndarray          # (2 + 2 OBSERVER_MODES, 3) Kalman gain of the observer
    A_o: np.ndarray        # the observer's model
    B_o: np.ndarray
    C_o: np.ndarray        # its measured rows (MEASURED)
    select: np.ndarray     # the regulator's states among the observer's (0/1)
    rigid_gain: float      # theta per unit eta_rigid [rad / (kg^0.5 m)]
    rigid_rate: int        # index of eta_rigid_dot among the regulator's states
    full: samtb.analysis.statespace.StateSpaceModel

    @property
    def reference_gains(self) -> np.ndarray:
        """(k_theta, k_rate): u = -K S xhat + k_theta theta_ref + k_rate theta_ref_dot (x_target the rigid motion)."""
        return np.array([self.K[0, 0], self.K[0, self.rigid_rate]]) / self.rigid_gain

    def loop(self):
        """The linear closed loop (plant = full model, then observer); inputs theta_ref, theta_ref_dot;
        outputs the full model's, then the torque."""
        full, k, sel = self.full, self.K, self.select
        b = full.B[:, [full.input_index("torque")]]
        c_meas = full.C[[full.output_index(n) for n in MEASURED]]
        kr = self.reference_gains[None, :]
        ks = k @ sel                                   # u = -ks xhat + kr r
        n_p, n_o = full.n_states, self.A_o.shape[0]
        a = np.zeros((n_p + n_o, n_p + n_o))
        a[:n_p, :n_p] = full.A
        a[:n_p, n_p:] = -b @ ks
        a[n_p:, :n_p] = self.L @ c_meas
        a[n_p:, n_p:] = self.A_o - self.B_o @ ks - self.L @ self.C_o
        bb = np.vstack([b @ kr, self.B_o @ kr])
        c = np.hstack([full.C, np.zeros((full.C.shape[0], n_o))])
        u_row = np.hstack([np.zeros((1, n_p)), -ks])
        return a, bb, np.vstack([c, u_row]), np.vstack([np.zeros((c.shape[0], 2)), kr])


def reference(t, angle: float, slew_time: float = SLEW_TIME):
    """The cycloidal rest-to-rest reference theta_ref = angle (tau - sin(2 pi tau) / (2 pi)), tau = t / Ts, and its rate."""
    tau = np.clip(np.asarray(t, float) / slew_time, 0.0, 1.0)
    return (angle * (tau - np.sin(2 * np.pi * tau) / (2 * np.pi)),
            angle / slew_time * (1.0 - np.cos(2 * np.pi * tau)))


def design(case_file=CASE) -> Design:
    import control

    data = samtb.io.case.read_toml(case_file)
    data["model"]["modes"] = CASE_MODES
    case = samtb.case_from_dict(data, name=Path(case_file).stem, base_dir=Path(case_file).parent)
    reg = samtb.linearise(case, about="rest", modes=REGULATOR_MODES)
    obs = samtb.linearise(case, about="rest", modes=OBSERVER_MODES)
    full = samtb.linearise(case, about="rest")
    c = reg.C
    rows = [c[reg.output_index(n)] for n in ("theta", "v_tip", "theta_dot")]
    q = sum(np.outer(r, r) / s**2 for r, s in zip(rows, (0.02, 2e-3, 2.0)))
    k, _, _ = control.lqr(reg.A, reg.B[:, [reg.input_index("torque")]], q, np.eye(1))
    # Kalman observer: process noise through the torque (1 N m^2 s), sensor noise 1 mrad, 1 rad/s (a noisy rate
    # signal keeps the observer's poles below 700 rad/s: a stiff estimate costs the implicit integrator), 10 mN m
    b_o = obs.B[:, [obs.input_index("torque")]]
    c_o = obs.C[[obs.output_index(n) for n in MEASURED]]
    l, _, _ = control.lqe(obs.A, b_o, c_o, np.eye(1), np.diag([1e-3, 1.0, 1e-2]) ** 2)
    sel = np.zeros((reg.n_states, obs.n_states))
    for i, name in enumerate(reg.state_names):
        sel[i, obs.state_names.index(name)] = 1.0
    rigid = reg.C[reg.output_index("theta"), reg.state_names.index("eta_rigid")]
    return Design(K=np.asarray(k), L=np.asarray(l), A_o=obs.A, B_o=b_o, C_o=c_o, select=sel,
                  rigid_gain=float(rigid), rigid_rate=reg.state_names.index("eta_rigid_dot"), full=full)


class ObserverLQR(StatefulController):
    """u = -K (S xhat - x_ref(t)), xhat' = A_o xhat + B_o u + L (y - C_o xhat), y the hook's sensors.

    x_ref(t) is the rigid-body motion along the cycloidal reference to ``angle`` (the beam undeformed)."""

    def __init__(self, d: Design, angle: float):
        self.d = d
        self.angle = angle
        self.initial_state = np.zeros(d.A_o.shape[0])
        self.state_atol = 1e-9    # the estimate's modal coordinates [kg^0.5 m]: theta ~ 3.7 eta_rigid

    def torque(self, t, s, xhat):
        ref, rate = reference(t, self.angle)
        return float(-self.d.K[0] @ (self.d.select @ xhat) + self.d.reference_gains @ (ref, rate))

    def derivative(self, t, s, xhat):
        y = np.array([s.hub_angle, s.hub_rate, s.root_bending_moment])
        d = self.d
        return d.A_o @ xhat + d.B_o[:, 0] * self.torque(t, s, xhat) + d.L @ (y - d.C_o @ xhat)


def closed_loop_poles(d: Design) -> np.ndarray:
    """Eigenvalues of the linear closed loop on the full model; checks stability (module docstring, check 1)."""
    a, *_ = d.loop()
    lam = np.linalg.eigvals(a)
    marginal = lam[lam.real > -1e-6]
    open_loop = d.full.poles()
    # what is not damped must be an open-loop pole the loop does not touch: the axial modes (above 5000 rad/s)
    for p in marginal:
        assert abs(p) > 5000.0 and np.min(np.abs(open_loop - p)) < 1e-6 * abs(p), p
    return lam


def compare(d: Design, target: float, duration: float = DURATION, output_step: float = 0.005, rtol: float = 1e-7):
    """Nonlinear run (hook) and linear prediction of a slew to ``target``: (t, nonlinear, linear)."""
    data = samtb.io.case.read_toml(CASE)
    data["model"]["modes"] = CASE_MODES
    data["motion"] = {"kind": "free"}          # the hub at rest at 0, driven by the controller alone
    data["simulation"].update(duration=duration, output_step=output_step, rtol=rtol)
    case = samtb.case_from_dict(data, name="lqr_slew", base_dir=CASE.parent)
    result = samtb.simulate(case, controller=ObserverLQR(d, target))
    a, b, c, dd = d.loop()
    t = result.t
    # lsim holds the input linear between its samples: on the output grid that misrepresents the cycloidal
    # reference by ~ (dt 2 pi / Ts)^2 / 8 ~ 1e-4 of it, a linear-level error that would hide the nonlinear
    # remainder; LSIM_REFINE samples per output step make it ~ 1e-9
    fine = np.linspace(t[0], t[-1], (t.size - 1) * LSIM_REFINE + 1)
    _, y, _ = scipy.signal.lsim(scipy.signal.StateSpace(a, b, c, dd), np.column_stack(reference(fine, target)), fine)
    y = y[::LSIM_REFINE]
    full = d.full
    linear = {"theta": y[:, full.output_index("theta")], "v_tip": y[:, full.output_index("v_tip")],
              "torque": y[:, -1]}
    nonlinear = {"theta": result.theta, "v_tip": result.v_tip, "torque": result.torque}
    return t, nonlinear, linear


def differences(nonlinear, linear) -> dict:
    """max |nonlinear - linear| / max |linear| of each history."""
    return {k: float(np.max(np.abs(nonlinear[k] - linear[k])) / np.max(np.abs(linear[k]))) for k in linear}


def main():
    d = design()
    lam = closed_loop_poles(d)
    damped = lam[lam.real < -1e-6]
    slow = damped[np.argmax(damped.real)]
    print(f"closed loop (full linear model, {d.full.n_states} + {d.A_o.shape[0]} observer states): "
          f"{lam.size - damped.size} undamped axial poles untouched; least damped {slow.real:.3g}{slow.imag:+.6g}j, "
          f"slowest below 1000 rad/s {-damped[np.abs(damped) < 1e3].real.max():.3g} 1/s")
    diff = {}
    for label, target in (("small", SMALL), ("half", SMALL / 2), ("large", LARGE)):
        t, nl, li = compare(d, target, rtol=RTOL[label])
        diff[label] = differences(nl, li)
        worst = int(np.argmax(np.abs(nl["v_tip"] - li["v_tip"])))
        print(f"{label:5} slew {target:.4g} rad: nonlinear vs linear  theta {diff[label]['theta']:.2e}, "
              f"v_tip {diff[label]['v_tip']:.2e}, torque {diff[label]['torque']:.2e} of the peaks "
              f"(v_tip worst at t = {t[worst]:.3f} s); peak |v_tip| {1e3 * np.abs(nl['v_tip']).max():.4g} mm, "
              f"theta({t[-1]:.1f} s) = {nl['theta'][-1]:.6g} rad")
        assert abs(nl["theta"][-1] - target) < 2e-2 * abs(target)   # near the target at the end: stable (seen 0.8 %)
    # check 2: close agreement at the small slew, and the difference is the nonlinear remainder: relative
    # ~ a^2 (the dropped terms, theta_dot^2 q and theta_dot q_dot, are cubic in the amplitude, the linear
    # response is linear in it), so halving the slew divides it by 4 (measured 0.1 / 0.05 rad: 2.16e-5 /
    # 5.39e-6 of the tip's peak, 4.01; 2.70e-6 / 6.76e-7 of the hub angle's, 3.99)
    for name in ("theta", "v_tip"):
        assert diff["small"][name] < SMALL_TOLERANCE, (name, diff["small"])
        ratio = diff["small"][name] / diff["half"][name]
        print(f"{name}: relative difference small / half = {ratio:.3f} (4 for the second-order remainder)")
        assert 3.4 < ratio < 4.6, (name, ratio)
    return d, diff


if __name__ == "__main__":
    main()
