"""The reproduced figures run on converged modes (issue 14 item 4; docs/model.md §8.5).

Fig. 3 takes the automatic choice per speed (samtb.reproduce.common.converged_modes); the FGM figures 5, 6,
8 and 9 run every wedge at ``fgm.MODES`` = 8 modes, which must be at least what ``auto`` (accuracy 1e-4,
eigen-analyses only: cheap) chooses for each wedge, motion and model they run. Fig. 7 reproduces the paper's
own choice (3, 5 and 10 modes) and is exempt. Reference: the a-priori estimate of the choice, checked against
refined runs by tests/analysis/test_convergence_auto.py (the FGM wedge of examples/fgm_wedge.toml: 6 modes,
estimate 2.8e-5, history error 3.0e-5 against 20 modes).
"""

from __future__ import annotations

import pytest

from samtb.model.beam import Hub
from samtb.model.equations import ModelOptions
from samtb.model.materials import Homogeneous
from samtb.model.motion import SpinUp
from samtb.reproduce import fgm
from samtb.reproduce.common import converged_modes, kane_beam, wedge_beam


def wedges():
    """(label, beam kwargs, omega) of every wedge the FGM figures run (fgm.fig5, fig6, fig8, fig9 and their
    sensitivity variants), for both models they compare."""
    out = []
    for s, (a, i) in fgm.SECTIONS_FIG5.items():
        out.append((f"fig5 s{s}", dict(area=a, second_moment=i), fgm.OMEGA))
        for v in (dict(case=1, index=0.5), dict(case=1, index=1.0), dict(case=1, index=2.0),
                  dict(case=2, index=0.5), dict(case=2, index=2.0), dict(in_plane="Rb")):
            out.append((f"fig5 s{s} {v}", dict(area=a, second_moment=i, **v), fgm.OMEGA))
        out.append((f"fig5 s{s} omega 12", dict(area=a, second_moment=i), 12.0))
    a0, i0 = fgm.SECTIONS_FIG5[1]
    for reading in ("Rh", "Rb"):
        for r in fgm.RATIOS:
            out.append((f"fig6 {reading} Rh={r}", dict(area=a0, second_moment=i0, rh=r, rb=fgm.RB, in_plane=reading),
                        fgm.OMEGA))
            out.append((f"fig6 {reading} Rb={r}", dict(area=a0, second_moment=i0, rh=fgm.RH, rb=r, in_plane=reading),
                        fgm.OMEGA))
    for case in (1, 2):
        for s, (a, i) in fgm.SECTIONS_FIG8.items():
            out.append((f"fig8 case{case} s{s}", dict(area=a, second_moment=i, case=case), fgm.OMEGA))
        a, i = fgm.SECTIONS_FIG8[1]
        for n in (0.5, 2.0, 5.0):
            out.append((f"fig8 sens case{case} N{n}", dict(area=a, second_moment=i, case=case, index=n), fgm.OMEGA))
        out.append((f"fig8 sens case{case} rho2700", dict(area=a, second_moment=i, case=case,
                                                         aluminium=Homogeneous(2700.0, 70e9, 0.3)), fgm.OMEGA))
    for n in fgm.INDICES:
        out.append((f"fig9 N{n}", dict(area=a0, second_moment=i0, case=1, index=n), fgm.OMEGA))
    return out


WEDGES = wedges()


@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli"])
def test_fgm_figures_modes_are_converged(theory):
    """fgm.MODES >= the automatic choice of every wedge (estimated error of the tip response <= 1e-4)."""
    worst = []
    for label, kw, omega in WEDGES:
        kw = dict(kw)
        area, inertia = kw.pop("area"), kw.pop("second_moment")
        kw.setdefault("rh", fgm.RH)
        kw.setdefault("rb", fgm.RB)
        kw.setdefault("in_plane", fgm.IN_PLANE)
        kw.setdefault("case", fgm.FIG5_CASE)
        kw.setdefault("index", fgm.FIG5_INDEX)
        beam = wedge_beam(area, inertia, **kw)
        choice = converged_modes(beam, Hub(), ModelOptions(theory=theory, modes=fgm.MODES),
                                 SpinUp(omega, fgm.RAMP_TIME), fgm.DURATION, 0.05)
        assert choice.reached, (label, choice.history)
        worst.append((choice.modes, label))
    assert max(worst)[0] <= fgm.MODES, sorted(worst)[-3:]


def test_fig3_choice_per_speed():
    """Fig. 3's SAMTB runs take the automatic choice: 4, 4, 5, 6, 10, 16 modes at 0.6 … 50 rad/s (each
    reached; history error against 24 modes measured 3.4e-6, 6.0e-6, 1.7e-6, 1.6e-5 at 0.6 … 8 rad/s, 6.3e-6 at 20 and
    8.0e-6 at 50 rad/s, docs/model.md §8.5), at most the 24 of the former convergence scan's ladder."""
    from samtb.reproduce.kane import DURATION, RAMP_TIME, SPEEDS

    got = [converged_modes(kane_beam(), Hub(), ModelOptions(theory="timoshenko", modes=5), SpinUp(w, RAMP_TIME),
                           DURATION, 0.2) for w in SPEEDS]
    assert all(c.reached and c.response_error <= 1e-4 for c in got)
    assert [c.modes for c in got] == [4, 4, 5, 6, 10, 16]
