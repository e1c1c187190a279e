"""``[model] modes = "auto"`` is the default (issue 14; docs/model.md §8.5, docs/case-files.md [model]).

References: converged refinements (the same model at 24 modes per field; the default basis converges
spectrally, docs/model.md §8.3, so 24 modes are orders of magnitude closer to the limit than the sizes
tested) and the 5-mode Kane run at omega0 = 4 rad/s, itself within 1.7e-6 of the 24-mode run
(docs/model.md §8.5).
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pytest

from samtb import api
from samtb.analysis.bending import bending_problem_from_model
from samtb.analysis.convergence import AutoModes, converged_value
from samtb.analysis.coupled import coupled_modes, linearise
from samtb.io.case import case_from_dict
from samtb.model.equations import build_model

from tests.conftest import load_example


def kane(omega: float = 4.0, drop_modes: bool = True, **model) -> dict:
    data = copy.deepcopy(load_example("kane.toml"))
    data["motion"]["omega"] = omega
    if drop_modes:
        data["model"].pop("modes")
    data["model"].update(model)
    return data


@pytest.mark.parametrize("omega, modes", [(4.0, 5), (50.0, 16)])
def test_a_case_without_modes_is_auto(omega, modes):
    """No ``modes``: exactly the case ``modes = "auto"`` gives (request, options, choice): the runs of
    tests/analysis/test_convergence_auto.py (omega0 = 50 within 1e-3 of 24 modes) are the default's."""
    default = case_from_dict(kane(omega))
    auto = case_from_dict(kane(omega, modes="auto"))
    assert default.auto_modes == auto.auto_modes == AutoModes(1e-4, 24)
    assert default.options == auto.options
    chosen = api.case_modes(default)
    assert chosen.choice.modes == api.case_modes(auto).choice.modes == modes
    assert chosen.choice.reached and chosen.options.modes == modes


def test_integer_modes_is_kept():
    case = case_from_dict(kane(drop_modes=False))
    assert case.auto_modes is None and case.options.modes == 5


def test_kane4_default_within_1e5_of_5_modes():
    """Kane spin-up at omega0 = 4 rad/s with the defaults: the history within 1e-5 of the 5-mode run
    (max |v - v_5| / max |v_5|; 5 modes are within 1.7e-6 of 24, so the default changes nothing a user
    could see), and the result says which modes it took and their estimated error."""
    default = api.simulate(case_from_dict(kane()))
    five = api.simulate(case_from_dict(kane(drop_modes=False)))
    err = np.max(np.abs(default.v_tip - five.v_tip)) / np.max(np.abs(five.v_tip))
    assert err <= 1e-5, err
    meta = default.metadata
    assert meta["modes_choice"] == "auto" and meta["modes"] == default.model.options.modes == 5
    assert meta["modes_reached"] == 1 and meta["modes_estimated_error"] <= 1e-4


def test_choice_is_cached_per_model():
    """Cases that differ only in what the choice does not read (the solver tolerance, the output step of a
    spin-up, whose time scale is its ramp) share one choice; another peak speed is another choice."""
    a = kane()
    b = kane()
    b["simulation"]["output_step"] = 0.02
    b["simulation"]["rtol"] = 1e-7
    ca, cb = api.case_modes(case_from_dict(a)).choice, api.case_modes(case_from_dict(b)).choice
    assert ca is cb
    cc = api.case_modes(case_from_dict(kane(8.0))).choice
    assert cc is not ca and cc.speed == pytest.approx(8.0)


def test_damping_ratio_frequency_is_converged():
    """``[damping] ratio`` under the default: omega_k of eta = 2 zeta / omega_k converged to the accuracy
    (against 24 modes), on a tip-mass beam whose mode 3 is not converged at the placeholder's 5 modes."""
    data = kane()
    data["point_mass"] = [{"position": 8.0, "mass": 0.5}]
    data["damping"] = {"ratio": 0.02, "mode": 3}
    case = case_from_dict(data)
    ref_model = build_model(case.beam, case.hub, replace(case.options, modes=24, retardation_time=0.0),
                            point_masses=case.point_masses)
    ref = bending_problem_from_model(ref_model).solve(0.0, 3).frequencies[2]
    assert case.damping.omega == pytest.approx(ref, rel=1e-4)
    assert case.options.retardation_time == pytest.approx(2 * 0.02 / case.damping.omega, rel=1e-14)
    data["model"]["modes"] = 5       # an integer: the frequency of that basis, as always
    five = case_from_dict(data)
    five_model = build_model(five.beam, five.hub, replace(five.options, retardation_time=0.0),
                             point_masses=five.point_masses)
    assert five.damping.omega == bending_problem_from_model(five_model).solve(0.0, 3).frequencies[2]


def test_shaper_frequency_is_converged():
    """A shaped slew under the default: the shaper's frequency (first flexible mode at rest) converged to the
    accuracy against 24 modes."""
    data = copy.deepcopy(load_example("slew.toml"))
    data["model"].pop("modes")
    data["motion"]["shaper"] = "zv"
    case = case_from_dict(data)
    m = build_model(case.beam, case.hub, replace(case.options, modes=24), point_masses=case.point_masses)
    ref = coupled_modes(linearise(m, 0.0, reference="undeformed"), 1).natural_frequencies[0]
    assert case.motion.shaper.frequency == pytest.approx(ref, rel=1e-4)


def test_converged_value_walks_the_ladder():
    """A sequence converging like 2^-N reaches 1e-4 at the pair (16, 20): the finer value is returned."""
    n, v = converged_value(lambda k: 1.0 + 2.0 ** -k, AutoModes(1e-4, 24), smallest=5)
    assert n == 20 and v == 1.0 + 2.0 ** -20
    n, v = converged_value(lambda k: 1.0 + 1.0 / k, AutoModes(1e-4, 24))
    assert n == 24   # not reached: the last size
