"""The NREL 5-MW blade (a real, rough table): samtb's bending frequencies against pyBModes, and the
convergence in modes that sets the default basis size of tabulated cases (docs/model.md §4.1).

Reference: pyBModes 1.19 (Apache-2.0; a finite-element BModes port, 48 elements on the deck's own
stations) on the same ElastoDyn deck, ``RotatingBlade.from_elastodyn`` in its ElastoDyn-compatible
form (structural twist and offsets zeroed, axial stiffness 1e6 EI, a rotary-inertia floor of
1e-6 char^2 rhoA: negligible), with the deck's precone (-2.5 deg) set to 0 because samtb's blade
lies in the rotor plane. Hub radius 1.5 m and the blade length 61.5 m are the deck's. Its modes
are told apart by their larger displacement (flap or lag).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from samtb.analysis.bending import bending_problem
from samtb.io.elastodyn import blade_table, read_elastodyn_blade
from samtb.model.beam import Beam, Hub

pybmodes = pytest.importorskip("pybmodes")

DECK = Path(pybmodes.__file__).parent / "_examples" / "reference_decks" / "nrel5mw_oc3monopile"
RATED = 12.1 * 2.0 * np.pi / 60.0       # rad/s, the rated rotor speed (deck's RotSpeed)
PLANES = {"edge": "chordwise", "flap": "flapwise"}


@pytest.fixture(scope="module")
def beam():
    return Beam(61.5, blade_table(read_elastodyn_blade(DECK / "NRELOffshrBsline5MW_Blade.dat"), 61.5))


def samtb_hz(beam, plane, modes, speed, count=3):
    return bending_problem(beam, Hub(1.5), plane=PLANES[plane], modes=modes).frequencies([speed], count)[0] / (2 * np.pi)


@pytest.fixture(scope="module")
def pyb():
    """pyBModes' first three flap and three edge frequencies [Hz] at 0 and 12.1 rpm."""
    from pybmodes.models import RotatingBlade

    out = {}
    for rpm in (0.0, 12.1):
        blade = RotatingBlade.from_elastodyn(DECK / "NRELOffshrBsline5MW_OC3Monopile_ElastoDyn.dat")
        blade._bmi.rot_rpm = rpm
        blade._bmi.precone = 0.0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # its notes on the steps of the table near the tip
            r = blade.run(n_modes=8, check_model=False)
        kinds = ["flap" if np.abs(s.flap_disp).max() > np.abs(s.lag_disp).max() else "edge" for s in r.shapes]
        for kind in ("flap", "edge"):
            out[kind, rpm] = np.array([f for f, k in zip(r.frequencies, kinds) if k == kind][:3])
    return out


@pytest.mark.parametrize("plane", ["flap", "edge"])
def test_frequencies_against_pybmodes(beam, pyb, plane):
    """First three frequencies of each plane at rest and at 12.1 rpm, samtb at 24 modes.

    Measured: within 0.11 % of pyBModes (flap 1 +0.11 %, edge 1 +0.09 %; samtb lies above, as a
    Ritz basis that has not fully resolved the kinks of the table does). Tolerance 0.25 %: the
    residual discretisation error of both codes on a table with 49 kinks and a ten-fold stiffness
    drop over the last 0.3 m (pyBModes' own mesh refinements move it by 0.1-0.2 %). The effect of the
    rotation is tested sharply below.
    """
    for rpm, speed in ((0.0, 0.0), (12.1, RATED)):
        ours = samtb_hz(beam, plane, 24, speed)
        np.testing.assert_allclose(ours, pyb[plane, rpm], rtol=2.5e-3, err_msg=f"{plane} at {rpm} rpm")


@pytest.mark.parametrize("plane", ["flap", "edge"])
def test_centrifugal_increment_against_pybmodes(beam, pyb, plane):
    r"""The rotational part :math:`f(\Omega)^2 - f(0)^2` of the first mode of each plane (centrifugal
    stiffening with the 1.5 m hub radius, minus the in-plane softening for edge): within 0.2 % of
    pyBModes (measured 0.01 % flap, 0.02 % edge; the discretisation errors at rest and at speed
    cancel). A 0.5 % error in the centrifugal terms would fail it.
    """
    ours = samtb_hz(beam, plane, 24, RATED, 1)[0] ** 2 - samtb_hz(beam, plane, 24, 0.0, 1)[0] ** 2
    ref = pyb[plane, 12.1][0] ** 2 - pyb[plane, 0.0][0] ** 2
    assert ours == pytest.approx(ref, rel=2e-3)


def test_convergence_in_modes_on_the_real_blade(beam):
    """Relative change of the first three edge and flap frequencies at 12.1 rpm against 40 modes
    (docs/model.md §4.1, the table there). Measured worst over the six: 6 modes 3.1e-2, 8: 1.1e-2,
    12: 2.0e-3, 16: 7.3e-4, 24: 2.8e-4. The Ritz frequencies fall monotonically with the basis size
    (nested bases, exact integrals). The default of tabulated cases, 12 modes, is within 0.25 % on
    every one of them: below the scatter between independent codes on this table (above); 24 modes
    reach 0.03 %.
    """
    sizes = (6, 8, 12, 16, 24, 40)
    f = {n: np.concatenate([samtb_hz(beam, p, n, RATED) for p in ("edge", "flap")]) for n in sizes}
    err = {n: np.max(np.abs(f[n] / f[40] - 1)) for n in sizes[:-1]}
    for a, b in zip(sizes, sizes[1:]):
        assert np.all(f[b] <= f[a] * (1 + 1e-12)), (a, b)
    assert err[12] < 2.5e-3
    assert err[24] < 5e-4
    assert err[6] > err[8] > err[12] > err[16] > err[24]
