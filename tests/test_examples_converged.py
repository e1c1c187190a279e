"""The examples' integer ``[model] modes`` are converged to the default accuracy (issue 14, "Done when").

Cheap: no refined time runs. For every example case file whose ``[model] modes`` is an integer N, the
a-priori estimate of the automatic choice (docs/model.md §8.5) is computed for the pair (N, next ladder size)
with the very functions ``modes = "auto"`` uses — :func:`samtb.api.case_modes` (frequencies, quasi-static tip
response and phase, for a time simulation) and :func:`samtb.analysis.frequencies.case_frequencies` (the
reported frequencies, for a frequency case) with the ladder narrowed to that pair — and must be within the
default accuracy 1e-4: the integer is one ``auto`` would accept. The estimate is the change to the next size
(times the algebraic tail for a model with kinks), checked against refined runs by
tests/analysis/test_convergence_auto.py and tests/analysis/test_convergence_honesty.py.

The measured errors against refined runs (history error max|v_N - v_ref| / max|v_ref|, v_ref 20 or 24 modes;
relative frequency error against 40 modes; benchmarks/bench_auto_modes.py --examples) are in the examples'
comments. Documented exceptions (:data:`EXCEPTIONS`) keep an integer the a-priori check cannot certify, each
with its reason. The examples on ``"auto"`` (examples/slew.toml; examples/nrel5mw_blade.toml at its stated
accuracy 1e-3) must reach their accuracy (:func:`test_auto_examples_reach_their_accuracy`). Not covered here:
the Python examples (examples/lqr_slew.py sets its design model's 3 modes itself; examples/nrel5mw_stop.py
checks its 12 modes against 16 itself) and the study examples/study_small.toml (a demonstration of the sweep
machinery at 3 modes and rtol 1e-4, not a converged study: see its comment).
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from samtb import api
from samtb.analysis import convergence
from samtb.analysis.frequencies import case_frequencies
from samtb.io.case import case_from_dict, read_toml

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples"
ACCURACY = convergence.DEFAULT_ACCURACY

#: the frequency analyses each frequency example is for (its comment's `samtb frequencies` / `samtb campbell`
#: commands): (model, count); the Campbell diagram's default count is 6
FREQUENCY_ANALYSES = {
    "campbell_veering.toml": [("coupled", 6)],
    "table2_timoshenko.toml": [("flapwise", 3)],
    "table3_dimensionless.toml": [("bending", 3)],
    "articulated_blade.toml": [("coupled", 3), ("bending", 3)],
    "nrel5mw_blade.toml": [("bending", 3), ("flapwise", 3)],
}

#: examples whose integer the a-priori estimate does not certify, and why they keep it
EXCEPTIONS = {
    "slew_pd.toml": "3 modes measured 4.2e-5 off 20 modes (within 1e-4); the a-priori phase bound of 3 -> 5 "
                    "(3.3e-3) assumes a vibration as large as the peak (a PD hub's acceleration is an outcome, so "
                    "the bound is not weighted by the motion's spectrum), while the PD loop leaves a small one; "
                    "docs/control.md quotes its 3-mode residuals",
}


def example_cases(integer: bool = True) -> list[Path]:
    """The example case files (not studies) whose ``[model] modes`` is an integer (``integer``) or ``"auto"``."""
    out = []
    for path in sorted(EXAMPLES.glob("*.toml")):
        data = read_toml(path)
        if "sweep" in data or "base" in data:
            continue
        if isinstance(data.get("model", {}).get("modes", "auto"), int) is integer:
            out.append(path)
    return out


INTEGER = example_cases()
AUTO = example_cases(integer=False)


def estimate(monkeypatch, path: Path, analysis=None):
    """The automatic choice restricted to the pair (N, next ladder size): its ModeChoice."""
    data = copy.deepcopy(read_toml(path))
    n = data["model"]["modes"]
    data["model"].update(modes="auto", max_modes=convergence.next_size(n))
    monkeypatch.setattr(convergence, "LADDER", (n, convergence.next_size(n)))
    case = case_from_dict(data, name=path.stem, base_dir=path.parent)
    if analysis is None:
        monkeypatch.setattr(api, "_CHOICES", type(api._CHOICES)())     # no choice cached under the full ladder
        return api.case_modes(case).choice
    model, count = analysis
    return case_frequencies(case, model=model, count=count).modes_choice


def checks(path: Path) -> list:
    data = read_toml(path)
    out = []
    if "beam" in data and "motion" in data and "simulation" in data:
        out.append(None)
    out += FREQUENCY_ANALYSES.get(path.name, [])
    return out


def test_every_frequency_example_names_its_analyses():
    for path in INTEGER:
        data = read_toml(path)
        if "dimensionless" in data or "vibration" in data:
            assert path.name in FREQUENCY_ANALYSES, path.name
        assert checks(path), path.name


def test_exceptions_are_example_cases():
    assert set(EXCEPTIONS) <= {p.name for p in INTEGER}


PAIRS = [(p, a) for p in INTEGER for a in checks(p)]


@pytest.mark.parametrize("path, analysis", PAIRS,
                         ids=[f"{p.stem}-{'simulate' if a is None else a[0]}" for p, a in PAIRS])
def test_integer_modes_are_converged(path, analysis, monkeypatch):
    """The estimate of the example's size (its change to the next ladder size, as auto computes it) is within
    the default accuracy 1e-4, unless the example is a documented exception (which must then indeed fail:
    an exception that passes should be removed)."""
    choice = estimate(monkeypatch, path, analysis)
    n = read_toml(path)["model"]["modes"]
    error = choice.response_error if analysis is None else choice.estimated_error
    if path.name in EXCEPTIONS:
        assert not (choice.reached and choice.modes == n), f"{path.name} is certified now: drop its exception"
        pytest.skip(f"documented exception: {EXCEPTIONS[path.name]}")
    assert choice.reached and choice.modes == n, (path.name, analysis, n, choice.history)
    assert error <= ACCURACY, (path.name, analysis, error)


AUTO_PAIRS = [(p, a) for p in AUTO for a in checks(p)]


@pytest.mark.parametrize("path, analysis", AUTO_PAIRS,
                         ids=[f"{p.stem}-{'simulate' if a is None else a[0]}" for p, a in AUTO_PAIRS])
def test_auto_examples_reach_their_accuracy(path, analysis):
    """An example on ``modes = "auto"`` reaches its ``[model] accuracy`` (the default 1e-4, or the one it states
    with its reason: examples/nrel5mw_blade.toml 1e-3, an algebraically converging property table) within
    ``max_modes``: no warning, the estimate within the accuracy (the estimates are checked against refined runs
    in the examples' comments and tests/analysis/test_convergence_honesty.py)."""
    case = case_from_dict(read_toml(path), name=path.stem, base_dir=path.parent)
    if analysis is None:
        choice = api.case_modes(case).choice
        error = choice.response_error
    else:
        model, count = analysis
        choice = case_frequencies(case, model=model, count=count).modes_choice
        error = choice.estimated_error
    assert choice.reached and choice.warning() is None, (path.name, analysis, choice.history)
    assert error <= case.auto_modes.accuracy, (path.name, analysis, error)
