"""The tip-response estimate of ``[model] modes = "auto"`` (docs/model.md §8.5: frequencies, quasi-static
tip response, phase) against the true history error of refined runs.

References: converged refinements — the same case at 12 (Kane beam at 4 rad/s: 12 modes agree with 24 to
the time-integration floor, 3e-7) or 16 modes per field (the default basis converges spectrally,
docs/model.md §8.3). True error = max |v_tip - v_ref| / max |v_ref| over the run.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from samtb import api
from samtb.analysis.convergence import static_tip
from samtb.analysis.coupled import linearise
from samtb.io.case import case_from_dict

from tests.conftest import load_example


def example(name: str, **model) -> dict:
    data = copy.deepcopy(load_example(name))
    data["model"].pop("modes")
    data["model"].update(model)
    return data


def history_error(run, ref) -> float:
    return float(np.max(np.abs(run.v_tip - ref.v_tip)) / np.max(np.abs(ref.v_tip)))


@pytest.mark.parametrize("name, model, modes, ref_modes", [
    ("fgm_wedge.toml", {}, 5, 16),                      # the quasi-static check decides (frequencies alone: 4)
    ("fgm_wedge.toml", {"accuracy": 1e-3}, 3, 16),
    ("kane.toml", {}, 5, 12),
])
def test_response_estimate_is_honest(name, model, modes, ref_modes):
    """The estimate of the tip response within a factor 3 of the true error (never below a tenth of it), and
    the true error within the accuracy. Measured: FGM wedge 5 modes 9.4e-5 vs 9.7e-5, 3 modes (accuracy 1e-3)
    8.4e-4 vs 7.5e-4. Kane 4 rad/s, 5 modes: the phase bound's 6.6e-6 bounds a true 1.6e-6: it weights each
    mode's drift by its share of the quasi-static tip response and by the free vibration the spin-up leaves
    in it (docs/model.md §8.5), both bounds, so only the lower bound is asserted there."""
    data = example(name, **model)
    run = api.simulate(case_from_dict(data))
    meta = run.metadata
    assert meta["modes"] == modes
    data["model"] = {k: v for k, v in data["model"].items() if k not in ("accuracy", "max_modes")}
    data["model"]["modes"] = ref_modes
    true = history_error(run, api.simulate(case_from_dict(data)))
    accuracy = model.get("accuracy", 1e-4)
    assert true <= accuracy, true
    est = meta["modes_response_error"]
    assert true <= 10 * est, (est, true)
    if name != "kane.toml":
        assert est / 3 <= true <= 3 * est, (est, true)


def test_slew_phase_check_refines():
    """examples/slew.toml under the default: the frequencies and the quasi-static response are converged
    at 4 modes (1.7e-6), but the cycloidal profile's jerk steps ring the second bending mode (97 rad/s, above
    the cutoff), whose frequency 4 modes put 0.55 % high: over 4 s its weighted phase bound is 3.2e-4
    (measured history error of 4 modes 1.6e-4, at 97 rad/s): the phase bound refines (to 5 modes, 1.0e-5;
    true 9e-6), and the run is within the accuracy of a 16-mode run."""
    data = example("slew.toml")
    run = api.simulate(case_from_dict(data))
    meta = run.metadata
    assert meta["modes"] > 4 and meta["modes_phase_error"] <= 1e-4
    data["model"]["modes"] = 16
    true = history_error(run, api.simulate(case_from_dict(data)))
    assert true <= 1e-4, true


def test_static_tip_is_the_closed_form_cantilever_response():
    """At rest the quasi-static tip deflection per unit hub acceleration of a uniform Euler–Bernoulli
    cantilever (no hub radius) is that of the load q(x) = -rho A x: v = -11 rho A l^5 / (120 EI)
    (a linearly rising load, Roark's Formulas, 7th ed., Table 8.1 case 2e with w_a = 0, w_l = rho A l);
    10 modes give it to round-off (the load is a polynomial the basis holds)."""
    data = copy.deepcopy(load_example("kane.toml"))
    data["model"] = {"theory": "euler-bernoulli", "modes": 10}
    case = case_from_dict(data)
    model = api.model_of(case)
    got = static_tip(model, linearise(model, 0.0))
    rho_a = 2767.0 * 7.297e-5
    ei = 6.895e10 * 8.219e-9
    assert got == pytest.approx(-11.0 * rho_a * 8.0 ** 5 / (120.0 * ei), rel=1e-9)
