"""Exudyn cross-check of Kelvin–Voigt structural damping (issue 10: "the vertical-plane arm under gravity
with and without damping").

samtb's dissipation function ½∫η(EA ε̇² + EI ψ̇′² + κGA γ̇²) ds (docs/model.md §3.10) against Exudyn's
geometrically exact 2D beam with the element damping coefficients η EA, η EI, η κGA (its ``axialDamping``,
``bendingDamping``, ``shearDamping``: cut force η EA ε̇, moment η EI κ̇, shear η κGA γ̇;
:func:`samtb.analysis.crosscheck.exudyn_history`). The arm and the slew of
tests/analysis/test_crosscheck_gravity_hinge.py; modes set explicitly.
"""

from __future__ import annotations

import numpy as np
import pytest

import samtb
from samtb.analysis.crosscheck import compare, exudyn_available, exudyn_history

from tests.analysis.test_crosscheck_gravity_hinge import ARM_TOML, crosscheck_cli, GRAVITY, PAYLOAD, ROBOT, ROBOT_HUB, SLEW, TOL

needs_exudyn = pytest.mark.skipif(not exudyn_available(), reason="exudyn is not installed (pip install samtb[crosscheck])")

ETA = 2e-3      # s: the first bending mode with the payload (≈ 16 rad/s) gets ζ = ηω/2 ≈ 1.6 %


def _samtb(eta):
    model = samtb.build_model(ROBOT, ROBOT_HUB, samtb.ModelOptions(theory="timoshenko", modes=6, rotary_inertia=False,
                                                                   retardation_time=eta),
                              point_masses=PAYLOAD, loads=GRAVITY)
    return samtb.simulate_model(model, SLEW, 2.0, 0.005, start="steady", tolerances=TOL)


@needs_exudyn
@pytest.mark.slow
def test_damped_arm_under_gravity_with_payload():
    """The robot arm with its 0.5 kg payload raised 90° in 1 s under gravity from the loaded equilibrium, 2 s,
    Kelvin–Voigt η = 2 ms, samtb 6 modes, Exudyn 64 el / 0.5 ms.

    Measured: samtb vs Exudyn 5.3e-5 of the peak (17.62 mm); 32 el / 1 ms: 2.1e-4, 16 el / 2 ms: 8.5e-4 (the
    Exudyn mesh's and step's O(h²) error, fourfold per level, as in the undamped checks; undamped at 32 el /
    1 ms: 2.2e-4). Gate 1.6e-4 (3× measured). The damping changes the history by 13.5 % of its peak and the
    last 0.5 s's peak-to-peak from 6.09 mm to 1.94 mm; a 0.5 % error in η moves samtb by 2.8e-4 of the peak,
    and that run misses Exudyn by 2.7e-4, beyond the gate: the check catches a 0.5 % error in the damping
    term (asserted)."""
    res, bare, off = _samtb(ETA), _samtb(0.0), _samtb(1.005 * ETA)
    ref = exudyn_history(ROBOT, ROBOT_HUB, SLEW, 2.0, 0.005, elements=64, step=5e-4, rotary_inertia=False,
                         point_masses=PAYLOAD, loads=GRAVITY, start="steady", retardation_time=ETA)
    cv = compare(ref.t, ref.v_tip, res.t, res.v_tip)
    assert 0.0176 < cv["max_ref"] < 0.0177, cv
    assert cv["rel_max"] <= 1.6e-4, cv                       # measured 5.3e-5
    assert compare(ref.t, ref.v_tip, off.t, off.v_tip)["rel_max"] > 1.6e-4   # measured 2.7e-4
    effect = np.max(np.abs(res.v_tip - bare.v_tip)) / np.max(np.abs(bare.v_tip))
    assert effect > 0.1, effect                              # measured 0.135
    assert np.ptp(res.v_tip[-100:]) < 0.5 * np.ptp(bare.v_tip[-100:])


@needs_exudyn
def test_cli_crosscheck_runs_a_damped_case(tmp_path):
    """`samtb crosscheck` runs a case with [damping] (it refused it before): Exudyn gets the same η (the arm
    with its payload, tests/analysis/test_crosscheck_gravity_hinge.py ARM_TOML)."""
    res, rel = crosscheck_cli(ARM_TOML + "[damping]\nretardation_time = 2e-3\n", tmp_path, step=2e-3)
    assert rel <= 1e-2, res.output     # 8 elements: Exudyn's own error
