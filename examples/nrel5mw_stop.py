"""An emergency stop of the NREL 5-MW blade: run up to rated speed, hold, brake to rest in 3 s.

The blade, hub, gravity and model of examples/nrel5mw_blade.toml (the tabulated 61.5 m blade in its vertical
rotor plane, docs/blades.md); the hub motion is prescribed through the API as a
:class:`samtb.model.motion.CallableMotion` (any θ(t), θ̇(t), θ̈(t)): the case's spin-up to 12.1 rpm in 8 s,
rated speed until ``BRAKE_START``, then a rest-to-rest-style brake in ``BRAKE_TIME`` (speed
Ω(1 − τ + sin(2πτ)/(2π)), τ = (t − t_b)/T_b: the deceleration rises and falls smoothly, as a brake that is
applied and released without a jump), and at rest until ``DURATION``.

The output engineers look at is the root edgewise bending moment (`root_bending_moment`). The script prints
its 1P gravity cycle at rated speed, its extreme during the brake, and checks:

1. the quasi-static reference: a RIGID blade's root moment, M_rigid = −θ̈ ∫ρA x (r0 + x) dx − g cos θ ∫ρA x dx
   (the inertial moment of the hub's angular acceleration and the weight's; x from the root, r0 the hub
   radius), from the table's exact integrals — the elastic blade's moment oscillates about it, so its mean
   at rest over whole periods of the first mode (from the coupled analysis at rest) equals the rigid
   blade's static weight moment to 5e-3 (the remainder: the vibration's decay within the window and the
   droop's small change of the weight's arm);
2. convergence: the brake's extreme root moment with the case's 12 modes agrees with 16 modes to 1e-3
   (the table's algebraic convergence, docs/model.md §8.5 item 9).

    python examples/nrel5mw_stop.py
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

import samtb
import samtb.io.case
from samtb.model.motion import CallableMotion, spin_up_law

HERE = Path(__file__).resolve().parent
CASE = HERE / "nrel5mw_blade.toml"
RATED = 1.2671090369       # rad/s, 12.1 rpm
RAMP = 8.0                 # s, the case's run-up
BRAKE_START = 13.0         # s: a full 1P revolution (4.96 s) at rated speed first
BRAKE_TIME = 3.0           # s
DURATION = 19.0            # s


def speed_profile(t: float) -> tuple[float, float, float]:
    """(θ, θ̇, θ̈) of run-up, hold and brake."""
    theta_ramp, _, _ = spin_up_law(RATED, RAMP, RAMP)
    if t <= RAMP:
        return spin_up_law(RATED, RAMP, t)
    theta_b = theta_ramp + RATED * (BRAKE_START - RAMP)
    if t <= BRAKE_START:
        return theta_ramp + RATED * (t - RAMP), RATED, 0.0
    tau = min((t - BRAKE_START) / BRAKE_TIME, 1.0)
    two_pi = 2.0 * math.pi
    # integral of Omega (1 - tau + sin(2 pi tau)/(2 pi)) dt over [0, tau]
    angle = theta_b + RATED * BRAKE_TIME * (tau - 0.5 * tau**2 + (1.0 - math.cos(two_pi * tau)) / two_pi**2)
    if tau >= 1.0:
        return angle, 0.0, 0.0
    return (angle, RATED * (1.0 - tau + math.sin(two_pi * tau) / two_pi),
            RATED / BRAKE_TIME * (-1.0 + math.cos(two_pi * tau)))


MOTION = CallableMotion(lambda t: speed_profile(t)[0], lambda t: speed_profile(t)[1], lambda t: speed_profile(t)[2])


#: ElastoDyn's structural damping of the NREL 5-MW blade (BldFlDmp, BldEdDmp: 0.477465 % of critical), here on
#: the first edgewise mode at rest as `[damping] ratio` (Kelvin–Voigt, docs/model.md §3.10); it also damps the
#: stiff axial modes, which would otherwise ring undamped and make the time steps tiny
DAMPING = {"ratio": 0.00477465, "mode": 1}


def run(modes: int):
    data = samtb.io.case.read_toml(CASE)
    data["model"]["modes"] = modes
    data["model"].pop("accuracy", None)      # the case's accuracy is its automatic choice's; this is an integer
    data["damping"] = dict(DAMPING)
    data["simulation"]["duration"] = DURATION
    case = samtb.case_from_dict(data, name="nrel5mw_stop", base_dir=CASE.parent)
    case = replace(case, motion=MOTION)
    return case, samtb.simulate(case)


def rigid_moment(case, t):
    """M_rigid(t) [N m] of the module docstring. The integrals come from the model's axial quadrature,
    whose element boundaries are the table's stations (docs/model.md §4.1): exact for the piecewise-linear
    mass per length times x and x (r0 + x)."""
    model = samtb.model_of(case)
    x = model.quadrature.xi * case.beam.length
    first = float(model.node_mass @ x)
    second = float(model.node_mass @ (x * (case.hub.radius + x)))
    g = np.linalg.norm(case.loads.gravity)
    theta, _, acc = np.array([speed_profile(float(s)) for s in t]).T
    return -acc * second - g * np.cos(theta) * first


def main():
    case, res = run(12)
    m = res.root_bending_moment
    t = res.t
    rigid = rigid_moment(case, t)
    hold = (t > RAMP) & (t < BRAKE_START)
    brake = (t >= BRAKE_START) & (t <= BRAKE_START + BRAKE_TIME + 1.0)
    # the mean at rest over whole periods of the first mode (the blade still vibrates, lightly damped)
    from samtb.analysis.coupled import coupled_modes, linearise
    period = 2.0 * math.pi / coupled_modes(linearise(samtb.model_of(case), 0.0)).frequencies[0]
    window = period * math.floor((DURATION - BRAKE_START - BRAKE_TIME - 0.5) / period)
    rest = t >= t[-1] - window
    extreme = float(m[brake][np.argmax(np.abs(m[brake]))])
    print(f"1P gravity cycle at rated speed: root edgewise moment {m[hold].min() / 1e6:.3f} .. {m[hold].max() / 1e6:.3f} MN m")
    print(f"brake ({BRAKE_TIME:g} s from {RATED * 60 / (2 * math.pi):.1f} rpm): extreme {extreme / 1e6:.3f} MN m "
          f"(rigid blade {rigid[brake][np.argmax(np.abs(rigid[brake]))] / 1e6:.3f} MN m)")
    mean_rest, static = float(np.mean(m[rest])), float(rigid[-1])
    print(f"at rest: mean root moment over {window / period:.0f} periods of the first mode ({period:.3f} s) "
          f"{mean_rest / 1e6:.4f} MN m, rigid static weight moment {static / 1e6:.4f} MN m")
    assert abs(mean_rest / static - 1.0) < 5e-3, (mean_rest, static)
    _, fine = run(16)
    extreme_fine = float(fine.root_bending_moment[brake][np.argmax(np.abs(fine.root_bending_moment[brake]))])
    print(f"brake extreme with 16 modes {extreme_fine / 1e6:.4f} MN m: change {abs(extreme / extreme_fine - 1):.1e}")
    assert abs(extreme / extreme_fine - 1.0) < 1e-3
    return res


if __name__ == "__main__":
    main()
