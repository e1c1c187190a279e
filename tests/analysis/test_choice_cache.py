"""The eigen-analyses of the automatic choice are made once per model and speed in a process
(:data:`samtb.analysis.convergence._ANALYSES`; issue 14: "cache them per case in sweeps").

Two cases that differ only in what the eigen-analyses do not read (here the spin-up's ramp time, which moves the
cutoff and the weights of the phase bound, not the linearisation at the peak speed) linearise each size once;
their choices equal the ones made from scratch (the cache changes no number); a different peak speed
linearises anew.
"""

from __future__ import annotations

import copy

import pytest

from samtb import api
from samtb.analysis import convergence
from samtb.analysis import coupled
from samtb.io.case import case_from_dict

from tests.conftest import EXAMPLES, load_example


def _case(ramp_time=None, omega=None):
    data = copy.deepcopy(load_example("kane.toml"))
    data["model"]["modes"] = "auto"
    if ramp_time is not None:
        data["motion"]["ramp_time"] = ramp_time
    if omega is not None:
        data["motion"]["omega"] = omega
    return case_from_dict(data, base_dir=EXAMPLES)


@pytest.fixture
def counted(monkeypatch):
    """The number of linearisations made, from fresh caches."""
    calls = []
    real = coupled.linearise

    def linearise(model, speed, *args, **kw):
        calls.append((model.options.modes, float(speed)))
        return real(model, speed, *args, **kw)

    monkeypatch.setattr(coupled, "linearise", linearise)
    monkeypatch.setattr(api, "_CHOICES", type(api._CHOICES)())
    convergence._ANALYSES.clear()
    return calls


def test_a_sweep_of_the_ramp_time_linearises_once(counted):
    api.case_modes(_case(ramp_time=15.0))
    made = len(counted)
    assert made >= 2 and made == len(set(counted))          # each size once
    second = api.case_modes(_case(ramp_time=12.0)).choice
    assert len(counted) == len(set(counted))                # no size linearised twice at the same speed
    assert len(counted) - made < len(second.history) + 1    # the second choice took sizes from the first
    convergence._ANALYSES.clear()
    api._CHOICES.clear()
    fresh = api.case_modes(_case(ramp_time=12.0)).choice
    assert (fresh.modes, fresh.history, fresh.phase_error, fresh.static_error) == (
        second.modes, second.history, second.phase_error, second.static_error)


def test_another_speed_linearises_anew(counted):
    api.case_modes(_case(omega=4.0))
    made = len(counted)
    api.case_modes(_case(omega=5.0))
    assert len(counted) > made and all(s == 5.0 for _, s in counted[made:])
