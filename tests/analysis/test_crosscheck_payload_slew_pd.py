"""Exudyn cross-checks of a tip mass, the cycloidal slew and the PD-controlled hub (issues 10 and 11).

The reference is Exudyn's geometrically exact 2D beam (:mod:`samtb.analysis.crosscheck`): a point
mass is a rigid body (mass and moment of inertia) on a node, the slew is the prescribed hub angle
of the spin-up check, the PD law a user-function torque on the free hub's angle and rate.
Gates are about three times the measured agreement, which is the Exudyn mesh's own O(h^2) error
(shown by the refinement quoted in each docstring), and at most 1e-3 of the peak.
"""

from __future__ import annotations

import math

import pytest

import samtb
from samtb.analysis.crosscheck import compare, exudyn_available, exudyn_history
from samtb.common.errors import CaseError
from samtb.model.motion import PDHub, Slew
from samtb.solve.integrate import Tolerances

from tests.analysis.test_crosscheck_gravity_hinge import crosscheck_cli

needs_exudyn = pytest.mark.skipif(not exudyn_available(), reason="exudyn is not installed (pip install samtb[crosscheck])")

# Kane, Ryan & Banerjee (1987) beam (docs/model.md §5)
KANE = samtb.Beam(8.0, samtb.TaperedSection(7.297e-5, 8.219e-9),
                  samtb.Homogeneous(2767.0, 6.895e10, 0.3), shear_factor=5.0 / 6.0)
KANE_MASS = 2767.0 * 7.297e-5 * 8.0                     # beam mass [kg]
# the arm of examples/slew.toml: 1 m aluminium, 20 mm x 3 mm, hub radius 5 cm, J = 0.01 kg m^2
ARM = samtb.Beam(1.0, samtb.TaperedSection(6.0e-5, 4.5e-11), samtb.Homogeneous(2700.0, 70e9, 0.33),
                 shear_factor=5.0 / 6.0)
ARM_HUB = samtb.Hub(0.05, 0.01)


def _samtb(beam, hub, motion, duration, modes, point_masses=(), tolerances=Tolerances()):
    model = samtb.build_model(beam, hub, samtb.ModelOptions(theory="timoshenko", modes=modes),
                              point_masses=point_masses)
    return samtb.simulate_model(model, motion, duration, 0.005, tolerances=tolerances)


@needs_exudyn
def test_refuses_what_it_does_not_model():
    with pytest.raises(CaseError, match="offset"):
        exudyn_history(ARM, ARM_HUB, samtb.SpinUp(1.0, 1.0), 0.01, 0.005, elements=2,
                       point_masses=(samtb.PointMass(1.0, 0.1, offset=0.01),))
    # ki and strain_gain are modelled now (tests/analysis/test_crosscheck_gravity_hinge.py)


@needs_exudyn
@pytest.mark.slow
def test_spinup_with_tip_mass_against_exudyn():
    """Kane beam with a tip mass of 0.2 beam masses (0.323 kg), spin-up to 4 rad/s in 5 s, 6 s simulated.

    A large deflection: peak |v_tip| = 3.67 m on the 8 m beam. Exudyn refinement (elements / step):
    8/4 ms -> 16/2 ms -> 32/1 ms -> 64/0.5 ms changes v_tip by 2.5e-3, 6.5e-4, 1.6e-4 of the peak
    (clean O(h^2)); samtb (8 modes) differs from those levels by 3.4e-3, 8.6e-4, 2.1e-4, 5.0e-5:
    it converges to the reference. Here at 32 elements / 1 ms the measured difference is 2.1e-4
    (v) and 3.8e-4 (u), the reference's own error; gates 6.5e-4 and 1.2e-3 (3x). A tip mass 0.5 %
    too heavy in samtb moves v to 3.3e-3: the gate catches it fivefold.
    """
    pm = (samtb.PointMass(8.0, 0.2 * KANE_MASS),)
    motion = samtb.SpinUp(4.0, 5.0)
    ref = exudyn_history(KANE, samtb.Hub(0.0, 0.0), motion, 6.0, 0.005, elements=32, step=1e-3,
                         rotary_inertia=False, point_masses=pm)
    res = _samtb(KANE, samtb.Hub(0.0, 0.0), motion, 6.0, 8, point_masses=pm)
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    cu = compare(ref.t, ref.u_tip, res.t, res.u_tip)
    assert 3.6 < cv["max_ref"] < 3.7
    assert cv["rel_max"] <= 6.5e-4, cv              # measured 2.1e-4
    assert cu["rel_max"] <= 1.2e-3, cu              # measured 3.8e-4


@needs_exudyn
@pytest.mark.slow
def test_cycloidal_slew_against_exudyn():
    """The arm of examples/slew.toml, slewed 90 degrees by the cycloidal profile in 1 s (1.5 s simulated).

    Peak |v_tip| = 80.9 mm. Exudyn 64 elements / 0.5 ms vs 128 / 0.25 ms: 1.6e-4 of the peak.
    samtb with 6 modes differs from 128/0.25 ms by 3.9e-5 and from 64/0.5 ms (used here, 1.4 s)
    by 2.0e-4 (8 modes the same; the gate is 6e-4, 3x). With the example's 3 modes samtb is
    2.6e-3 off (modal truncation under this fast slew): the check sees it.
    """
    motion = Slew(math.pi / 2, 1.0)
    ref = exudyn_history(ARM, ARM_HUB, motion, 1.5, 0.005, elements=64, step=5e-4)
    tol = Tolerances(atol_strain=1e-12)         # as in examples/slew.toml: the stretch is ~1e-9 here
    res = _samtb(ARM, ARM_HUB, motion, 1.5, 6, tolerances=tol)
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    assert 0.08 < cv["max_ref"] < 0.082
    assert cv["rel_max"] <= 6e-4, cv                # measured 2.0e-4
    ct = compare(ref.t, ref.theta, res.t, res.theta)
    assert ct["rel_max"] <= 1e-9, ct                # the prescribed angle itself
    coarse = _samtb(ARM, ARM_HUB, motion, 1.5, 3, tolerances=tol)
    assert compare(ref.t, ref.v_tip, coarse.t, coarse.v_tip)["rel_max"] > 2 * 6e-4


@needs_exudyn
@pytest.mark.slow
def test_pd_hub_against_exudyn():
    """The same arm as a free hub under PD (kp = 2 N m/rad, kd = 0.6 N m s/rad) to 90 degrees along a
    1 s cycloidal reference; 2 s simulated. Peak |v_tip| = 64.1 mm, peak angle 1.784 rad (overshoot).

    Exudyn refinement 8/4 ms -> 16/2 ms -> 32/1 ms -> 64/0.5 ms changes v_tip by 2.0e-3, 5.0e-4,
    1.2e-4 of the peak; samtb (3 modes) differs from those levels by 2.6e-3, 6.0e-4, 1.4e-4, 8.2e-5.
    Here at 32 elements / 1 ms: v 1.4e-4 (gate 4.5e-4), hub angle 4.7e-6 of its peak (gate 1.5e-5).
    """
    motion = PDHub(target=math.pi / 2, kp=2.0, kd=0.6, slew_time=1.0)
    ref = exudyn_history(ARM, ARM_HUB, motion, 2.0, 0.005, elements=32, step=1e-3)
    res = _samtb(ARM, ARM_HUB, motion, 2.0, 3)
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    ct = compare(ref.t, ref.theta, res.t, res.theta)
    assert 0.063 < cv["max_ref"] < 0.065 and 1.7 < ct["max_ref"] < 1.85
    assert cv["rel_max"] <= 4.5e-4, cv              # measured 1.4e-4
    assert ct["rel_max"] <= 1.5e-5, ct              # measured 4.7e-6


@needs_exudyn
def test_cli_crosscheck_takes_a_tip_mass(tmp_path):
    """`samtb crosscheck` runs a case with a [[point_mass]] (it refused them before): Kane, 1.5 s, 8 el / 5 ms."""
    from pathlib import Path

    from click.testing import CliRunner

    from samtb.cli import main

    text = (Path(__file__).resolve().parents[2] / "examples" / "kane.toml").read_text()
    text = text.replace("duration = 30.0", "duration = 1.5")
    assert "duration = 1.5" in text
    res, rel = crosscheck_cli(text + "\n[[point_mass]]\nposition = 8.0\nmass = 0.323\n", tmp_path, step=5e-3,
                              name="tip")
    assert rel <= 1e-2, res.output                  # 8 elements: Exudyn's own error dominates
    offset = tmp_path / "offset.toml"
    offset.write_text(text + "\n[[point_mass]]\nposition = 8.0\nmass = 0.323\noffset = 0.1\n")
    res = CliRunner().invoke(main, ["crosscheck", str(offset), "-o", str(tmp_path / "xo"), "--no-refine"])
    assert res.exit_code == 2 and "offset" in res.output, res.output
