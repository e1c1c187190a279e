"""Exudyn cross-checks of gravity, tip loads, a hinged root and the PID hub with strain feedback
(issues 10 and 11).

The reference is Exudyn's geometrically exact 2D beam (:mod:`samtb.analysis.crosscheck`): gravity is the
consistent nodal load rho A h g / 2 (+ a point mass's weight) on every node, the start the loaded
equilibrium from Exudyn's own static solve (samtb's ``start = "steady"``), a hinge a rotational
spring-damper on the root node's rotation relative to the prescribed hub angle, the PID law a
user-function torque with an ODE1 integral state and the root moment extrapolated from the first two
element curvatures. Gates are about three times the measured agreement, which is the Exudyn mesh's
and time step's own O(h^2) error (refinements quoted in each docstring). Modes are set explicitly.
"""

from __future__ import annotations

import math

import pytest

import samtb
from samtb.analysis.crosscheck import compare, exudyn_available, exudyn_history
from samtb.common.errors import CaseError
from samtb.model.loads import Loads
from samtb.model.motion import PDHub, Slew
from samtb.model.root import RootCondition
from samtb.solve.integrate import Tolerances

needs_exudyn = pytest.mark.skipif(not exudyn_available(), reason="exudyn is not installed (pip install samtb[crosscheck])")

# the arm of examples/robot_arm.toml (without its damping): 1 m aluminium, 5 mm x 20 mm on edge, r0 = 5 cm
ROBOT = samtb.Beam(1.0, samtb.TaperedSection(1.0e-4, 3.333e-9), samtb.Homogeneous(2700.0, 70e9, 0.33),
                   shear_factor=5.0 / 6.0)
ROBOT_HUB = samtb.Hub(0.05, 0.02)
PAYLOAD = (samtb.PointMass(1.0, 0.5),)
GRAVITY = Loads(gravity=(0.0, -9.81))
# the arm of examples/slew.toml, J = 0.01 kg m^2 (tests/analysis/test_crosscheck_payload_slew_pd.py)
ARM = samtb.Beam(1.0, samtb.TaperedSection(6.0e-5, 4.5e-11), samtb.Homogeneous(2700.0, 70e9, 0.33),
                 shear_factor=5.0 / 6.0)
ARM_HUB = samtb.Hub(0.05, 0.01)
SLEW = Slew(math.pi / 2, 1.0)          # horizontal to vertical in 1 s, cycloidal
TOL = Tolerances(atol_strain=1e-11)    # as in examples/robot_arm.toml: the stretch is ~1e-7 here
#: the arm as a case file (6 modes, a 0.5 kg tip payload, the 90° slew in 1 s, 0.5 s simulated) for the CLI tests
ARM_TOML = """
[hub]
radius = 0.05
moment_of_inertia = 0.02
[beam]
length = 1.0
area = 1.0e-4
second_moment = 3.333e-9
[material]
density = 2700.0
youngs_modulus = 70.0e9
poisson_ratio = 0.33
[model]
modes = 6
[[point_mass]]
position = 1.0
mass = 0.5
[motion]
kind = "slew"
angle = 1.5707963267948966
slew_time = 1.0
[simulation]
duration = 0.5
output_step = 0.005
atol_strain = 1e-11
"""


def crosscheck_cli(case_text: str, tmp_path, step: float, name: str = "arm"):
    """``samtb crosscheck`` on ``case_text`` with 8 Exudyn elements at ``step`` [s], no refinement: the click
    result (exit status 0 asserted) and the printed ``v_tip diff`` (max |Δv_tip| / max |v_tip|)."""
    from click.testing import CliRunner

    from samtb.cli import main

    case = tmp_path / f"{name}.toml"
    case.write_text(case_text)
    res = CliRunner().invoke(main, ["crosscheck", str(case), "-o", str(tmp_path / f"xc-{name}"), "--elements", "8",
                                    "--step", str(step), "--no-refine"])
    assert res.exit_code == 0, res.output
    line = next(ln for ln in res.output.splitlines() if ln.startswith("v_tip diff"))
    return res, float(line.split("=")[1].split()[0])


def _pair(beam, hub, motion, duration, modes, *, elements, step, point_masses=(), loads=Loads(), root=None,
          start="rest", rotary_inertia=False):
    model = samtb.build_model(beam, hub, samtb.ModelOptions(theory="timoshenko", modes=modes,
                                                            rotary_inertia=rotary_inertia),
                              point_masses=point_masses, loads=loads, root=root)
    res = samtb.simulate_model(model, motion, duration, 0.005, start=start, tolerances=TOL)
    ref = exudyn_history(beam, hub, motion, duration, 0.005, elements=elements, step=step,
                         rotary_inertia=rotary_inertia, point_masses=point_masses, loads=loads, root=root,
                         start=start)
    return ref, res


@needs_exudyn
def test_crosscheck_refuses_the_loads_it_does_not_model():
    with pytest.raises(CaseError, match="distributed_force"):
        exudyn_history(ARM, ARM_HUB, SLEW, 0.01, 0.005, elements=2, loads=Loads(distributed_force=(0.0, 1.0)))
    with pytest.raises(CaseError, match="tip_force_frame"):
        exudyn_history(ARM, ARM_HUB, SLEW, 0.01, 0.005, elements=2,
                       loads=Loads(tip_force=(0.0, 1.0), tip_force_frame="follower"))
    with pytest.raises(CaseError, match="gravity_table"):
        exudyn_history(ARM, ARM_HUB, SLEW, 0.01, 0.005, elements=2,
                       loads=Loads(gravity=(0.0, -9.81), gravity_table=((0.0, 1.0), (1.0, 0.0))))
    with pytest.raises(CaseError, match="root.kind"):
        exudyn_history(ARM, ARM_HUB, PDHub(target=1.0, kp=1.0, kd=1.0), 0.01, 0.005, elements=2,
                       root=RootCondition("hinged", 1.0))
    with pytest.raises(CaseError, match="motion.start"):
        exudyn_history(ARM, ARM_HUB, samtb.ConstantSpeed(1.0), 0.01, 0.005, elements=2, start="steady")


@needs_exudyn
@pytest.mark.slow
def test_gravity_slew_with_payload_from_the_loaded_equilibrium():
    """The robot arm with its 0.5 kg payload, raised 90 degrees from horizontal in 1 s under g = 9.81 m/s^2,
    from the loaded equilibrium (samtb steady start; Exudyn's static solve), 1.5 s, samtb 6 modes.

    Peak |v_tip| 18.06 mm; initial droop 8.429 mm (closed form m g l^3/(3EI) + rho A g l^4/(8EI) =
    8.427 mm without shear). Exudyn 16 el / 2 ms -> 32 el / 1 ms: samtb differs by 8.6e-4, 2.2e-4 of the
    peak (O(h^2)); gate 6.5e-4 (3x). The initial droops agree to 2e-4 (Exudyn 32 el: 8.4275 mm).
    """
    ref, res = _pair(ROBOT, ROBOT_HUB, SLEW, 1.5, 6, elements=32, step=1e-3, point_masses=PAYLOAD,
                     loads=GRAVITY, start="steady")
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    assert 0.0180 < cv["max_ref"] < 0.0181
    assert abs(res.v_tip[0] / ref.v_tip[0] - 1.0) < 6e-4, (res.v_tip[0], ref.v_tip[0])   # measured 2e-4
    assert cv["rel_max"] <= 6.5e-4, cv              # measured 2.2e-4


@needs_exudyn
@pytest.mark.slow
def test_gravity_slew_without_payload():
    """The same slew of the bare arm under gravity (peak |v_tip| 2.59 mm, the initial droop 1.420 mm),
    samtb 8 modes. The bare arm's first mode (16 Hz) needs a fine step: at 0.25 ms, 16 -> 32 -> 64
    elements give 2.2e-3, 3.3e-4, 1.6e-4 of the peak; at 32 el, 1 ms -> 0.5 ms -> 0.25 ms give
    4.2e-3, 5.7e-4, 3.3e-4. Here 32 el / 0.25 ms, gate 1e-3 (3x)."""
    ref, res = _pair(ROBOT, ROBOT_HUB, SLEW, 1.5, 8, elements=32, step=2.5e-4, loads=GRAVITY, start="steady")
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    assert 0.00258 < cv["max_ref"] < 0.00260
    assert abs(res.v_tip[0] / ref.v_tip[0] - 1.0) < 1e-4       # the droops: 1.41969 mm both
    assert cv["rel_max"] <= 1e-3, cv                # measured 3.3e-4


@needs_exudyn
@pytest.mark.slow
def test_tip_force_and_moment_under_gravity():
    """The bare arm under gravity, an inertial tip force (0, -3) N and a tip moment 0.5 N m (Exudyn
    LoadForceVector / LoadTorqueVector on the tip node), the same slew from the loaded equilibrium,
    samtb 6 modes, Exudyn 32 el / 0.25 ms (at 1 ms: 1.8e-3, time-step limited as the bare arm above).
    Peak |v_tip| 5.78 mm; measured 2.3e-4 (gate 1e-3, as the bare arm's)."""
    loads = Loads(gravity=(0.0, -9.81), tip_force=(0.0, -3.0), tip_moment=0.5)
    ref, res = _pair(ROBOT, ROBOT_HUB, SLEW, 1.5, 6, elements=32, step=2.5e-4, loads=loads, start="steady")
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    assert 0.0057 < cv["max_ref"] < 0.0059
    assert cv["rel_max"] <= 1e-3, cv                # measured 2.3e-4


@needs_exudyn
@pytest.mark.slow
def test_hinged_root_with_spring_and_damper():
    """The robot arm on a hinge at r0 with a spring k = 50 N m/rad and a damper c = 0.5 N m s/rad
    (rotary inertia on, as samtb needs for a damped Timoshenko hinge), slewed 90 degrees in 1 s.

    Without loads (peak |v_tip| 24.6 mm): 16 el / 1 ms -> 32 el / 0.5 ms give 3.7e-5, 9.4e-6 of the peak.
    With gravity and the payload from the loaded equilibrium (the hinge deflects: initial v_tip
    -131.5 mm, peak 401 mm): 32 el / 0.5 ms 3.8e-5. Gates 1.5e-4."""
    hinge = RootCondition("hinged", 50.0, 0.5)
    ref, res = _pair(ROBOT, ROBOT_HUB, SLEW, 1.5, 8, elements=16, step=1e-3, root=hinge, rotary_inertia=True)
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    assert 0.0245 < cv["max_ref"] < 0.0247
    assert cv["rel_max"] <= 1.5e-4, cv              # measured 3.7e-5
    ref, res = _pair(ROBOT, ROBOT_HUB, SLEW, 1.5, 8, elements=32, step=5e-4, root=hinge, rotary_inertia=True,
                     point_masses=PAYLOAD, loads=GRAVITY, start="steady")
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    assert 0.40 < cv["max_ref"] < 0.41
    assert cv["rel_max"] <= 1.5e-4, cv              # measured 3.8e-5
    assert compare(ref.t, ref.theta, res.t, res.theta)["rel_max"] <= 1e-9    # the prescribed angle


@needs_exudyn
@pytest.mark.slow
def test_pid_hub_with_strain_feedback():
    """The PD hub of test_crosscheck_payload_slew_pd.py (kp 2, kd 0.6, 90 degrees along a 1 s cycloidal
    reference, 2 s) with an integral gain ki = 1 N m/(rad s), then also strain feedback g = 0.5.

    PID, samtb 3 modes: 16 el / 2 ms -> 32 el / 1 ms: 6.1e-4, 1.4e-4 of the peak |v_tip| 65.0 mm; hub
    angle 4.5e-6. PID + strain feedback (peak 68.1 mm), samtb 6 modes: 32 el / 1 ms 1.8e-4, 64 el /
    0.5 ms 4.6e-5 (10 modes the same); with 3 modes samtb's root moment EI psi'(0), the feedback's
    sensor, is truncated and the history is 9.5e-3 off: the check sees it.
    """
    pid = PDHub(target=math.pi / 2, kp=2.0, kd=0.6, ki=1.0, slew_time=1.0)
    ref, res = _pair(ARM, ARM_HUB, pid, 2.0, 3, elements=32, step=1e-3)
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    ct = compare(ref.t, ref.theta, res.t, res.theta)
    assert 0.0649 < cv["max_ref"] < 0.0651
    assert cv["rel_max"] <= 4.5e-4, cv              # measured 1.4e-4
    assert ct["rel_max"] <= 1.5e-5, ct              # measured 4.5e-6
    fb = PDHub(target=math.pi / 2, kp=2.0, kd=0.6, ki=1.0, strain_gain=0.5, slew_time=1.0)
    ref, res = _pair(ARM, ARM_HUB, fb, 2.0, 6, elements=32, step=1e-3)
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    assert 0.0680 < cv["max_ref"] < 0.0682
    assert cv["rel_max"] <= 6e-4, cv                # measured 1.8e-4
    model = samtb.build_model(ARM, ARM_HUB, samtb.ModelOptions(theory="timoshenko", modes=3))
    coarse = samtb.simulate_model(model, fb, 2.0, 0.005, tolerances=TOL)
    assert compare(ref.t, ref.v_tip, coarse.t, coarse.v_tip)["rel_max"] > 3e-3


@needs_exudyn
def test_cli_crosscheck_runs_gravity_and_a_hinge(tmp_path):
    """`samtb crosscheck` runs a vertical-plane arm under gravity with a payload and a hinged root (it refused
    [loads] and a hinge before), 0.5 s, 8 el / 2 ms; a distributed force is refused naming the key (exit 2)."""
    from click.testing import CliRunner

    from samtb.cli import main

    res, rel = crosscheck_cli(ARM_TOML + "[loads]\ngravity = [0.0, -9.81]\n[root]\nkind = \"hinged\"\nstiffness = 50.0\n",
                              tmp_path, step=2e-3)
    assert rel <= 1e-2, res.output     # 8 elements: Exudyn's own error
    bad = tmp_path / "dist.toml"
    bad.write_text(ARM_TOML + "[loads]\ndistributed_force = [0.0, -1.0]\n")
    res = CliRunner().invoke(main, ["crosscheck", str(bad), "-o", str(tmp_path / "xd"), "--no-refine"])
    assert res.exit_code == 2 and "distributed_force" in res.output, res.output
