"""Campbell diagrams (samtb.analysis.campbell): MAC tracking through crossings and veerings, critical speeds, output."""

from __future__ import annotations

import numpy as np
import pytest

from samtb.analysis.campbell import campbell, find_events, track, write_campbell_csv, write_events_csv
from samtb.io.plotting import plot_campbell
from samtb.io.case import load_case
from samtb.analysis.frequencies import ModeSet, case_frequencies


def synthetic(coupling, speeds):
    """Two modes of M = I, K = [[1 + s, c], [c, 2 - s]]: they cross at s = 0.5 when c = 0 and veer when c > 0.

    The eigen-solution is written down exactly (2x2), sorted by frequency, as a solver returns it.
    """
    sets = []
    for s in speeds:
        k = np.array([[1 + s, coupling], [coupling, 2 - s]])
        lam, vec = np.linalg.eigh(k)
        sets.append(ModeSet(float(s), np.sqrt(lam), vec, np.eye(2), np.zeros((2, 3))))
    return sets


def branches(sets, count=2):
    index, cont = track(sets, count)
    freq = np.array([s.frequencies[index[k]] for k, s in enumerate(sets)])
    vecs = [s.vectors[:, index[k]] for k, s in enumerate(sets)]
    return freq, vecs, cont


def test_tracking_follows_a_crossing():
    """Uncoupled modes cross at s = 0.5: sorting would swap them, MAC tracking keeps each identity.

    Reference: with c = 0 the modes are the unit vectors, omega_0 = sqrt(1 + s), omega_1 = sqrt(2 - s); the
    tracked branches must equal these (to round-off, 1e-14) and one crossing be reported between the two
    speeds that bracket 0.5 (linear interpolation of a smooth gap: within the 0.05 grid step).
    """
    s = np.linspace(0.0, 1.0, 21)
    sets = synthetic(0.0, s)
    freq, vecs, cont = branches(sets)
    assert np.allclose(freq[:, 0], np.sqrt(1 + s), atol=1e-14)
    assert np.allclose(freq[:, 1], np.sqrt(2 - s), atol=1e-14)
    assert cont.min() > 1 - 1e-12
    ev = find_events(s, freq, vecs, [x.weight for x in sets])
    assert [e.kind for e in ev] == ["crossing"]
    assert abs(ev[0].speed - 0.5) <= 0.05


def test_tracking_follows_a_veering():
    """Weakly coupled modes (c = 0.02) veer at s = 0.5: the branches do not cross, their shapes exchange.

    Reference: the exact 2x2 solution. Tracked branches are the sorted eigenvalues (no jump to the other
    branch: step 0.01 resolves the veering, whose width is ~2c = 0.04), continuity MAC stays > 0.9, and a
    veering (not a crossing) is reported at s = 0.5 +- 0.01 with the minimum gap 2c (to the grid: 1e-3).
    """
    s = np.linspace(0.0, 1.0, 101)
    sets = synthetic(0.02, s)
    freq, vecs, cont = branches(sets)
    exact = np.array([x.frequencies for x in sets])
    assert np.allclose(freq, exact, atol=1e-14)
    assert cont.min() > 0.9
    ev = find_events(s, freq, vecs, [x.weight for x in sets])
    assert [e.kind for e in ev] == ["veering"]
    assert abs(ev[0].speed - 0.5) <= 0.01
    gap_sq = ev[0].gap * (freq[50, 0] + freq[50, 1])      # omega_1^2 - omega_0^2 = 2c at s = 0.5
    assert abs(gap_sq - 0.04) < 1e-3


def test_coupled_veering_slenderness_70():
    """Coupled chordwise model, uniform EB beam, S = 70 (examples/campbell_veering.toml), lambda 15 -> 40:
    the third chordwise bending mode meets the first stretching mode (exact bar frequency pi/2 * 70 = 110.0
    at rest) and they veer near lambda = 26, a known feature of this model (Yoo & Shin 1998, "eigenvalue
    loci veering" of the chordwise bending and stretching modes).

    Asserted (mode identities continuous): MAC continuity >= 0.9 at every step of every branch; branches 3 and
    4 never cross (f3 < f4 throughout) and no frequency jumps (largest step change < 3 % of the frequency);
    branch 3 goes from bending (participation > 0.95 at lambda = 15) to stretching (< 0.35 at 40) and
    branch 4 the reverse; exactly one veering, between branches 3 and 4, at lambda in [24, 28].
    """
    case = load_case("examples/campbell_veering.toml")
    c = campbell(case, model="coupled", count=5, speeds=np.linspace(15.0, 40.0, 101), engine_orders=())
    assert c.continuity.min() >= 0.9
    f3, f4 = c.frequencies[:, 2], c.frequencies[:, 3]
    assert np.all(f3 < f4)
    assert np.max(np.abs(np.diff(c.frequencies, axis=0)) / c.frequencies[1:]) < 0.03
    p = c.bending_participation
    assert p[0, 2] > 0.95 and p[-1, 2] < 0.35
    assert p[0, 3] < 0.2 and p[-1, 3] > 0.95
    v = c.veerings
    assert len(v) == 1 and (v[0].i, v[0].j) == (2, 3) and 24.0 <= v[0].speed <= 28.0
    assert not c.crossings


def test_critical_speeds_are_roots():
    """Engine-order crossings: the refined critical speed s* of order k and branch b satisfies
    f_b(s*) = k s* when the case is solved again at s* (independently of the sweep) to rtol 1e-9 (brentq
    xtol 1e-12 on a smooth frequency curve). Kane beam, coupled model, 0..20 rad/s.
    """
    case = load_case("examples/kane.toml")
    c = campbell(case, model="coupled", count=3, speeds=np.linspace(0.0, 20.0, 21), engine_orders=(1, 2, 3))
    assert len(c.critical_speeds) >= 4
    for cs in c.critical_speeds:
        t = case_frequencies(case, model="coupled", count=3, speeds=[cs.speed])
        f = t.frequencies[0]
        j = int(np.argmin(np.abs(f - cs.frequency)))
        assert abs(f[j] - cs.order * cs.speed) <= 1e-9 * f[j]


def test_campbell_outputs(tmp_path):
    """CSV columns and row count, events file, PNG written (non-empty, PNG signature)."""
    case = load_case("examples/campbell_veering.toml")
    c = campbell(case, count=4, speeds=np.linspace(20.0, 32.0, 25), engine_orders=(4,))
    csv, ev, png = tmp_path / "c.csv", tmp_path / "c_events.csv", tmp_path / "c.png"
    write_campbell_csv(c, csv)
    write_events_csv(c, ev)
    plot_campbell(c, png)
    lines = csv.read_text().splitlines()
    assert lines[0] == "speed,mode,frequency,continuity_mac,bending_participation,veering"
    assert len(lines) == 1 + 25 * 4
    flagged = [ln for ln in lines[1:] if ln.endswith(",1")]
    assert flagged and all(ln.split(",")[1] in ("3", "4") for ln in flagged)
    assert "veering,,3,4," in ev.read_text()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_campbell_input_errors():
    from samtb.io.case import CaseError

    case = load_case("examples/campbell_veering.toml")
    with pytest.raises(CaseError, match=r"^speeds = "):
        campbell(case, speeds=[5.0])
    with pytest.raises(CaseError, match=r"^count = "):
        campbell(case, count=50)
    with pytest.raises(CaseError, match=r"^engine_orders = "):
        campbell(case, engine_orders=(0,))
