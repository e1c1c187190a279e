"""The a-posteriori check of ``[model] modes = "auto"`` (issue 14 item 1; docs/model.md §8.5 "After the run").

The a-posteriori estimate of a run's discretisation error (:func:`samtb.analysis.aposteriori.residual_check`:
the next size's residual at the run's state, its linearised correction integrated on the samples) against the true history error
max_t |v_N - v_ref| / max_t |v_ref| of a refined run (the same case at a larger size; spectral convergence,
docs/model.md §8.3, puts it orders of magnitude closer to the limit), both at a tight rtol (1e-10) so the
time-integration error lies far below the discretisation error measured. Honest: the estimate within a factor
3 of the true error and never below a tenth of it. Short runs keep the file fast.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from samtb import api
from samtb.analysis.aposteriori import SAMPLES, embed, residual_check
from samtb.analysis.convergence import next_size, smooth_model
from samtb.io.case import CaseError, case_from_dict
from samtb.model.equations import build_model

from tests.conftest import EXAMPLES, dump_toml, load_example

RTOL = 1e-10


def _case(example, modes, model=None, rtol=RTOL, **tables):
    data = copy.deepcopy(load_example(example))
    data["model"]["modes"] = modes
    data["model"].update(model or {})
    for table, values in tables.items():
        data.setdefault(table, {}).update(values)
    data["simulation"]["rtol"] = rtol
    return case_from_dict(data, base_dir=EXAMPLES)


def _estimate_and_true(example, modes, ref_modes, rtol, **tables):
    case = _case(example, modes, rtol=rtol, **tables)
    run = api.simulate(case)
    ref = api.simulate(_case(example, ref_modes, rtol=rtol, **tables)).v_tip
    true = float(np.max(np.abs(run.v_tip - ref)) / np.max(np.abs(ref)))
    check = residual_check(run, lambda o: api._build(case, o), case.options,
                           smooth=smooth_model(case.beam, case.point_masses))
    return check, true


def _honest(check, true):
    """Within a factor 3 of the true error, never below a tenth of it (the factor 3 implies it)."""
    assert check.error / 3 <= true <= 3 * check.error, (check, true)
    assert check.error >= true / 10


# (example, modes, reference modes, rtol, table overrides). The sizes are those whose error lies well above the
# time integration's floor at that rtol (measured: about 1e-11 at 1e-10); measured 2026-12-16 (estimate, true)
CASES = {
    # Kane spin-up at 4 rad/s, the first 8 s of the 15 s ramp (smooth, quasi-static): see VALIDATION.md
    "kane-4": ("kane.toml", 4, 10, 1e-9, {"simulation": {"duration": 8.0}}),
    # the robot arm: 0.5 kg tip mass, gravity, 2 % damping, a 2 s slew then ringing (vibration-dominated)
    "tip-mass": ("robot_arm.toml", 4, 10, 1e-10, {"simulation": {"duration": 3.0}}),
    # the lag-hinged blade, spun up to 20 rad/s in 3 s
    "hinged": ("articulated_blade.toml", 4, 10, 1e-10, {}),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_estimate_is_honest(name):
    example, modes, ref_modes, rtol, tables = CASES[name]
    check, true = _estimate_and_true(example, modes, ref_modes, rtol, **tables)
    print(f"{name}: {modes} modes, estimate {check.error:.3g} (against {check.check_size}), true {true:.3g}, "
          f"ratio {check.error / true:.2f}, {check.samples} samples")
    assert check.check_size == next_size(modes)
    _honest(check, true)


def test_embedding_is_exact():
    """The bases are hierarchical: a state of N modes embedded in N' modes has the same axis (x, y at the nodes
    of the N'-model's quadrature, evaluated once through each model's own shape functions)."""
    case = _case("kane.toml", 5)
    small = build_model(case.beam, case.hub, case.options)
    big = build_model(case.beam, case.hub, type(case.options)(**{**case.options.__dict__, "modes": 8}))
    q = np.random.default_rng(1).normal(scale=1e-3, size=small.n)
    qb = np.zeros(big.n)
    qb[embed(small, big)] = q
    xi = np.linspace(0.0, 1.0, 7)
    _, xs, ys = small.shape(q, xi)
    _, xb, yb = big.shape(qb, xi)
    np.testing.assert_allclose(xb, xs, rtol=0, atol=1e-14)
    np.testing.assert_allclose(yb, ys, rtol=0, atol=1e-14)


def test_auto_run_reports_the_check_and_integer_does_not():
    """modes = "auto": ``modes_checked_error`` and ``modes_check_size`` in the metadata, CSV comments; an integer
    modes: none of them; ``check = false``: skipped."""
    case = _case("kane.toml", "auto", rtol=1e-6, simulation={"duration": 1.0})
    auto = api.simulate(case)
    m = auto.metadata
    assert m["modes_check_size"] == next_size(m["modes"]) and np.isfinite(m["modes_checked_error"])
    fixed = api.simulate(_case("kane.toml", 5, rtol=1e-6, simulation={"duration": 1.0}))
    assert not any(k.startswith("modes") for k in fixed.metadata)
    off = api.simulate(_case("kane.toml", "auto", {"check": False}, rtol=1e-6, simulation={"duration": 1.0}))
    assert "modes_checked_error" not in off.metadata and off.metadata["modes"] == m["modes"]
    np.testing.assert_array_equal(off.v_tip, auto.v_tip)


def test_check_key_needs_auto():
    with pytest.raises(CaseError, match="model.check"):
        _case("kane.toml", 5, {"check": False})


def test_cli_reports_the_check(tmp_path, invoke):
    """``samtb simulate`` on an auto case: the summary line and the CSV carry the a-posteriori estimate; the
    warning, when it exceeds the accuracy, is one line naming the size to try."""
    from samtb.cli.simulate import checked_warning

    data = copy.deepcopy(load_example("kane.toml"))
    data["model"]["modes"] = "auto"
    data["simulation"]["duration"] = 1.0
    case = tmp_path / "k.toml"
    case.write_text(dump_toml(data))
    out = tmp_path / "k.csv"
    result = invoke("simulate", case, "-o", out, "--no-plot")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    assert "after the run" in result.output
    text = out.read_text()
    assert "# modes_checked_error = " in text and "# modes_check_size = " in text
    line = checked_warning({"modes": 4, "modes_checked_error": 3e-4, "modes_accuracy": 1e-4, "modes_check_size": 6})
    assert "\n" not in line and "try [model] modes = 6" in line and "0.0003" in line


def test_quasi_static_run_is_checked_on_few_samples(monkeypatch):
    """examples/fgm_wedge.toml under the default: the a-priori choice finds no mode whose free vibration reaches
    the accuracy (the 15 s spin-up leaves 7.6e-6 of its quasi-static size in the 152 rad/s first mode), so the
    check resolves no vibration (vibration_frequency 0) and takes SAMPLES evenly spaced output times plus the
    peak, not the 1000 the lowest frequency would ask for. Its estimate stays honest against a 16-mode run
    (measured 9.4e-5 vs 9.7e-5, the same estimate as on 1001 samples)."""
    from samtb.analysis import aposteriori

    # both checks below on the numpy path (which one a check takes depends on the process's history; the two
    # agree to round-off of the correction, tests/analysis/test_aposteriori_fast.py)
    monkeypatch.setattr(aposteriori, "_compiled_ready", lambda result, samples: False)
    data = copy.deepcopy(load_example("fgm_wedge.toml"))
    data["model"]["modes"] = "auto"
    case = case_from_dict(data, base_dir=EXAMPLES)
    chosen = api.case_modes(case)
    assert chosen.choice.vibration_frequency == 0.0
    run = api.simulate(case)
    data["model"]["modes"] = 16
    ref = api.simulate(case_from_dict(data, base_dir=EXAMPLES)).v_tip
    true = float(np.max(np.abs(run.v_tip - ref)) / np.max(np.abs(ref)))
    check = residual_check(run, lambda o: api._build(case, o), chosen.options, vibration=0.0)
    assert check.samples <= SAMPLES + 1
    assert check.error == pytest.approx(run.metadata["modes_checked_error"], rel=1e-12)
    _honest(check, true)


def test_estimate_is_honest_on_a_tabulated_blade():
    """examples/nrel5mw_blade.toml (a 49-station property table: algebraic convergence, the tail factor of
    docs/model.md §8.5 item 9 applies), 8 modes checked against 10, at the example's tolerance (its error, 6e-3,
    lies far above the time integration's): the estimate within a factor 3 of the true error against 24 modes
    (measured 5.25e-3 vs 5.96e-3, 0.88; 12 modes against 16: 5.5e-3 vs 3.3e-3, 1.66)."""
    data = copy.deepcopy(load_example("nrel5mw_blade.toml"))
    data["model"]["modes"] = 8
    del data["model"]["accuracy"]            # an integer size: no accuracy
    case = case_from_dict(data, base_dir=EXAMPLES)
    run = api.simulate(case)
    data["model"]["modes"] = 24
    ref = api.simulate(case_from_dict(data, base_dir=EXAMPLES)).v_tip
    true = float(np.max(np.abs(run.v_tip - ref)) / np.max(np.abs(ref)))
    check = residual_check(run, lambda o: api._build(case, o), case.options,
                           smooth=smooth_model(case.beam, case.point_masses))
    assert check.check_size == 10
    _honest(check, true)


def test_estimate_is_honest_at_speed():
    """Kane's beam spun up to 20 rad/s (examples/kane.toml, [motion] omega = 20), 6 modes checked against 8, at
    the default rtol (its error, 7.6e-3, lies far above the time integration's), against 20 modes: the error is
    the phase drift of the in-plane first mode (6.3 rad/s at full speed) over the 15 s at speed. Measured
    0.16 of the true error (1.24e-3 vs 7.61e-3) with the tangent frozen at the peak's state and the samples
    set by the lowest frequency there (100 samples: the trapezoidal rule detuned from the ringing); with the
    tangent linear in theta_dot^2 between the slowest and fastest states and the phase-error sampling
    (aposteriori._tangent_history, _steps): 6.73e-3, 0.88; the residual on ~1/3 of those samples and the rest
    of the steps as substeps: 6.76e-3, 0.89."""
    check, true = _estimate_and_true("kane.toml", 6, 20, 1e-6, motion={"omega": 20.0})
    print(f"estimate {check.error:.3g}, true {true:.3g}, ratio {check.error / true:.2f}, {check.samples} samples")
    assert check.check_size == 8
    _honest(check, true)


def test_estimate_is_honest_on_the_slew_as_auto_checks_it():
    """examples/slew.toml, 4 modes checked against 6, sampled for the vibration frequency its auto choice gives
    (97 rad/s, the second bending mode, which rings after the 2 s slew and carries the error), against 16 modes:
    777 samples (omega h <= 1 at 97 rad/s) and 8 substeps (aposteriori._steps), measured 1.42e-4 vs 1.56e-4,
    0.91 (0.06 before: 65 samples for the lowest frequency; 0.07 under vibration=None, which samples for the
    first mode)."""
    data = copy.deepcopy(load_example("slew.toml"))
    data["simulation"]["rtol"] = 1e-6
    data["model"]["modes"] = "auto"
    vibration = api.case_modes(case_from_dict(data, base_dir=EXAMPLES)).choice.vibration_frequency
    data["model"]["modes"] = 4
    case = case_from_dict(data, base_dir=EXAMPLES)
    run = api.simulate(case)
    data["model"]["modes"] = 16
    ref = api.simulate(case_from_dict(data, base_dir=EXAMPLES)).v_tip
    true = float(np.max(np.abs(run.v_tip - ref)) / np.max(np.abs(ref)))
    check = residual_check(run, lambda o: api._build(case, o), case.options, vibration=vibration,
                           smooth=smooth_model(case.beam, case.point_masses))
    print(f"vibration {vibration:.3g} rad/s: estimate {check.error:.3g}, true {true:.3g}, "
          f"ratio {check.error / true:.2f}, {check.samples} samples")
    assert vibration == pytest.approx(97.2, rel=0.01)
    _honest(check, true)
