"""examples/nrel5mw_blade.toml: its frequency analyses and Campbell diagram work (the run itself is
tests/test_examples.py), and they are the converted blade's (tests/analysis/test_nrel5mw_frequencies.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import samtb
from samtb.analysis.campbell import campbell
from samtb.analysis.frequencies import case_frequencies

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "nrel5mw_blade.toml"


def test_example_frequencies_and_campbell(invoke, tmp_path):
    """Edge 1 and flap 1 at rest with the case's automatic modes (accuracy 1e-3: 20 modes edgewise, estimate
    2.7e-4; 16 flapwise, 8.2e-4): 1.09045 and 0.67725 Hz, 0.10 % and 0.13 % above pyBModes' 1.08936 and
    0.67634 Hz (docs/blades.md: samtb 24 modes +0.09 % and +0.11 %; 12 modes +0.26 % and +0.20 %; tolerance
    0.2 %, above pyBModes as a Ritz basis must be where the references agree)."""
    case = samtb.load_case(EXAMPLE)
    assert case.options.theory == "euler-bernoulli" and case.auto_modes.accuracy == 1e-3 and case.hub.radius == 1.5
    edges = case_frequencies(case, model="bending", count=2, speeds=[0.0])
    flaps = case_frequencies(case, model="flapwise", count=2, speeds=[0.0])
    assert edges.modes_choice.reached and flaps.modes_choice.reached
    edge, flap = edges.frequencies[0] / (2 * np.pi), flaps.frequencies[0] / (2 * np.pi)
    assert edge[0] == pytest.approx(1.08936, rel=2e-3) and edge[0] > 1.08936
    assert flap[0] == pytest.approx(0.67634, rel=2e-3) and flap[0] > 0.67634
    c = campbell(case, model="bending", count=3, speeds=np.linspace(0.0, 1.2671090369, 5))
    assert np.all(np.isfinite(np.asarray(c.frequencies)))
    out = tmp_path / "campbell.png"
    result = invoke("campbell", EXAMPLE, "--model", "flapwise", "--count", 3, "--speeds", "0:1.6:5", "-o", out)
    assert result.exit_code == 0, result.output
    assert out.exists()
    result = invoke("frequencies", EXAMPLE, "-o", tmp_path / "f.csv")
    assert result.exit_code == 0 and "6.851" in result.output, result.output   # edge 1 at rest, rad/s
