"""``[model] modes = "auto"`` (docs/model.md §8.5): the choice, its error estimate, and the integer path unchanged.

References: converged refinements (the same model at 32 or 40 modes per field, whose spectral convergence,
docs/model.md §8.3, puts them orders of magnitude closer to the limit than the sizes tested).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from samtb import api
from samtb.analysis.convergence import AutoModes, choose_modes, cutoff_frequency, motion_time_scale, peak_speed
from samtb.analysis.coupled import coupled_modes, linearise
from samtb.analysis.frequencies import case_frequencies
from samtb.io.case import CaseError, case_from_dict
from samtb.model.equations import build_model
from samtb.solve.integrate import simulate_model

from tests.conftest import load_example


def kane(omega: float = 4.0, **model) -> dict:
    data = copy.deepcopy(load_example("kane.toml"))
    data["motion"]["omega"] = omega
    data["model"].update(model)
    return data


def test_integer_modes_is_bit_identical():
    """An integer ``modes`` builds exactly the model and run it always did (no choice, no new metadata)."""
    data = kane()
    data["simulation"]["duration"] = 0.5
    case = case_from_dict(data)
    assert case.auto_modes is None and case.options.modes == 5
    direct = build_model(case.beam, case.hub, case.options)
    via = api.model_of(case)
    assert np.array_equal(via.stiffness, direct.stiffness)
    r1 = api.simulate(case)
    r2 = simulate_model(direct, case.motion, 0.5, case.simulation.output_step,
                        tolerances=case.simulation.tolerances, method=case.simulation.method,
                        engine=case.simulation.engine)
    assert np.array_equal(r1.v_tip, r2.v_tip) and np.array_equal(r1.q, r2.q)
    assert not any(k.startswith("modes_") for k in r1.metadata)


@pytest.mark.parametrize("model, key, value", [
    ({"modes": "bogus"}, "model.modes", "'bogus'"),
    ({"modes": True}, "model.modes", "True"),
    ({"modes": 0}, "model.modes", "0"),
    ({"modes": "auto", "accuracy": 0.0}, "model.accuracy", "0.0"),
    ({"modes": "auto", "accuracy": -1e-3}, "model.accuracy", "-0.001"),
    ({"modes": "auto", "accuracy": 1.0}, "model.accuracy", "1.0"),
    ({"modes": "auto", "max_modes": 2}, "model.max_modes", "2"),
    ({"accuracy": 1e-3}, "model.accuracy", "0.001"),     # would be ignored with an integer modes
])
def test_bad_values_name_the_key(model, key, value):
    with pytest.raises(CaseError) as info:
        case_from_dict(kane(**model))
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"{key} = {value}:"), msg


def test_auto_request_defaults():
    case = case_from_dict(kane(modes="auto"))
    assert case.auto_modes == AutoModes(1e-4, 24)
    assert motion_time_scale(case.motion, 0.01) == 15.0
    assert peak_speed(case.motion, 30.0) == pytest.approx(4.0, rel=1e-12)
    assert cutoff_frequency(15.0) == pytest.approx(20 * math.pi / 15.0)


def _true_error(build, options, choice, speed, cutoff, ref_modes=40):
    """The largest relative error of the tracked frequencies of ``choice.modes`` against ``ref_modes``."""
    from samtb.analysis.convergence import _tracked
    from dataclasses import replace

    ref = coupled_modes(linearise(build(replace(options, modes=ref_modes)), speed))
    got = coupled_modes(linearise(build(replace(options, modes=choice.modes)), speed))
    i_ref, i_got = _tracked(ref, cutoff), _tracked(got, cutoff)
    assert i_ref.size == i_got.size
    return float(np.max(np.abs(got.frequencies[i_got] - ref.frequencies[i_ref]) / ref.frequencies[i_ref]))


@pytest.mark.parametrize("omega, accuracy, modes", [(50.0, 1e-4, 16), (50.0, 1e-3, 12), (4.0, 1e-4, 5)])
def test_kane_choice_and_honest_estimate(omega, accuracy, modes):
    """Kane spin-up: the size chosen and its estimate within a factor 3 of the true error (40-mode reference).

    The true error is floored at 1e-12 (round-off of the eigen-analyses) for the factor."""
    case = case_from_dict(kane(omega, modes="auto", accuracy=accuracy))
    chosen = api.case_modes(case)
    c = chosen.choice
    assert c.reached and c.modes == modes and c.estimated_error <= accuracy
    true = _true_error(lambda o: build_model(case.beam, case.hub, o), case.options, c, omega, c.cutoff)
    assert true <= accuracy
    assert c.estimated_error / 3 <= max(true, 1e-12) <= 3 * c.estimated_error or true < 1e-10, (c, true)


def test_tip_mass_estimate_is_honest():
    """Kane beam with a 0.5 kg tip mass at 30 rad/s: estimate within a factor 3 of the 40-mode true error."""
    data = kane(30.0, modes="auto")
    data["point_mass"] = [{"position": 8.0, "mass": 0.5}]
    case = case_from_dict(data)
    c = api.case_modes(case).choice
    assert c.reached
    build = lambda o: build_model(case.beam, case.hub, o, point_masses=case.point_masses)  # noqa: E731
    true = _true_error(build, case.options, c, 30.0, c.cutoff)
    assert c.estimated_error / 3 <= true <= 3 * c.estimated_error, (c, true)


def test_frequency_table_auto_converges_each_frequency():
    """examples/table2_timoshenko.toml (flapwise Timoshenko, S = 30) with modes = "auto": every reported
    frequency at every speed within the accuracy of a 40-mode table, the estimate within a factor 3 of the
    true error."""
    auto = copy.deepcopy(load_example("table2_timoshenko.toml"))
    auto["model"]["modes"] = "auto"
    ref = copy.deepcopy(auto)
    ref["model"]["modes"] = 40
    t = case_frequencies(case_from_dict(auto), model="bending", count=3)
    r = case_frequencies(case_from_dict(ref), model="bending", count=3)
    c = t.modes_choice
    assert c.reached and t.basis_size < r.basis_size
    true = float(np.max(np.abs(t.frequencies - r.frequencies) / r.frequencies))
    assert true <= 1e-4
    assert c.estimated_error / 3 <= true <= 3 * c.estimated_error, (c, true)
    assert any(line.startswith("modes = ") for line in t.comments)


def test_max_modes_not_reached_is_reported():
    case = case_from_dict(kane(50.0, modes="auto", accuracy=1e-9, max_modes=8))
    c = api.case_modes(case).choice
    assert not c.reached and c.modes == 8 and c.estimated_error > 1e-9
    w = c.warning()
    assert "\n" not in w and "max_modes = 8" in w


#: The Kane spin-up at omega0 = 50 rad/s with 24 modes per field (the converged refinement: ``samtb simulate``
#: of examples/kane.toml with omega = 50, modes = 24, 30 s, measured 2026-12-16; the issue's converged FE
#: result agrees with 20 modes to 3e-4): the peak |v_tip| [m] (at t = 3.86 s, still at low speed: 5 modes
#: already give it within 1e-5), the peak |v_tip| of the vibration after the ramp, 15 s < t <= 20 s (at
#: t = 16.51 s; 5 modes: 0.03987, 9 % off — the issue's 7.8 % is the history error of 5 modes, max
#: |v_5 - v_24| / peak), and v_tip at t = 20 s. 16 modes: 2.559185593, 0.04381541535, 0.00787585.
KANE50_PEAK_24 = 2.559185518
KANE50_LATE_PEAK_24 = 0.04381537046
KANE50_V20_24 = 0.00788524


@pytest.mark.slow
def test_kane50_auto_within_1e3_of_24_modes():
    """Kane spin-up at omega0 = 50 rad/s with modes = "auto": peaks within 1e-3 of the 24-mode run.

    Run to 20 s (the speed is 50 rad/s from 15 s on, so the choice is that of the 30 s case); the history up
    to then does not depend on the duration beyond the integrator's tolerance (rtol 1e-6). Checked: the
    peak (1e-3 relative), the peak of the vibration after the ramp (1e-3 relative: 5 modes are 9 % off) and
    v_tip at 20 s (1e-3 of the peak)."""
    data = kane(50.0, modes="auto")
    data["simulation"]["duration"] = 20.0
    case = case_from_dict(data)
    result = api.simulate(case)
    meta = result.metadata
    assert meta["modes_choice"] == "auto" and meta["modes"] == result.model.options.modes == 16, meta
    v = np.asarray(result.v_tip)
    late = np.asarray(result.t) > 15.0
    assert abs(np.abs(v).max() - KANE50_PEAK_24) <= 1e-3 * KANE50_PEAK_24
    assert abs(np.abs(v[late]).max() - KANE50_LATE_PEAK_24) <= 1e-3 * KANE50_LATE_PEAK_24
    assert abs(v[-1] - KANE50_V20_24) <= 1e-3 * KANE50_PEAK_24
