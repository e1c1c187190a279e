"""Reproduction of the paper's Tables 1–3 (samtb.reproduce.tables) and the vibration command line.

The references are the printed cells of the paper's Tables 1–3 (transcribed in src/samtb/reproduce/tables.py)
and the closed forms of docs/model.md §6.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from samtb.cli import main
from samtb.reproduce.tables import TABLE2_REF20, table1, table2, table3

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"


@pytest.fixture(scope="module")
def t3():
    return table3()


def test_table1_exact_and_misprints():
    """Table 1: samtb = sqrt(360), sqrt(504), sqrt(672) to rtol 1e-9 (converged basis); the printed SAMTB cell
    of beam 1 equals the exact value to its 5 printed decimals (atol 5e-6); beams 2 and 3 are printed *below*
    the exact values by more than 4 units of the last digit, which no Rayleigh–Ritz truncation can give
    (the 10-sine values are above the exact ones): the note must say so.
    """
    t = table1()
    samtb, exact, paper = t.column("samtb"), t.column("exact"), t.column("paper")
    assert np.allclose(samtb, exact, rtol=1e-9, atol=0)
    assert abs(paper[0] - exact[0]) <= 5e-6
    assert np.all(exact[1:] - paper[1:] > 4e-5)
    assert np.all(t.column("samtb_paper_basis") > exact)
    assert np.allclose(t.column("ref19")[1:], exact[1:], atol=5e-6)        # Ref.[19] is exact to its digits
    assert "below" in t.note and "upper bound" in t.note


def test_table2_reference_column_is_a_uniform_flapwise_beam():
    """Table 2: Ref.[20]'s column is matched by a uniform flapwise Timoshenko beam, S = 30, E/(kappa G) = 3.059,
    with rotary inertia and its centrifugal term, to rtol 6e-4. Justification: Ref.[20]'s lambda = 0 cell
    (3.4804) is itself 1.6e-4 above the exact transfer-matrix value 3.479841 (test_vibration), and its
    differences from this model scatter in sign and size (max 5.2e-4 at lambda = 1), the signature of its
    method (DTM/DQEL) error, not of a different model. The stated 0.8 wedge misses by > 9 % at lambda = 0,
    and nothing tried gets the paper's own SAMTB lambda = 0 cell (3.3566) within 3 %.
    """
    t = table2()
    rows = t.rows
    uni = [r for r in rows if r["source"] == "Ref.[20]" and r["interpretation"].startswith("uniform, flapwise")
           and r["rotary_inertia"]]
    assert [r["lam"] for r in uni] == [0, 1, 2, 4, 8]
    assert max(abs(r["rel_diff"]) for r in uni) < 6e-4
    wedge = [r for r in rows if r["source"] == "Ref.[20]" and r["depth_ratio"] == 0.8 and r["lam"] == 0]
    assert all(abs(r["rel_diff"]) > 0.09 for r in wedge)
    samtb0 = [r for r in rows if r["source"] == "SAMTB" and r["lam"] == 0]
    assert all(abs(r["rel_diff"]) > 0.03 for r in samtb0)


# Cells (sigma, lambda, Rh, Rb) that no consistent interpretation reproduces; every other one is reproduced.
TABLE3_WRONG = {
    (0.0, 5, 0.8, 0.6), (0.0, 5, 0.5, 0.5), (0.0, 5, 0.4, 0.2),
    *((0.5, 2, rh, rb) for rh, rb in ((1, 1), (0.8, 0.6), (0.5, 0.5), (0.4, 0.2))),
    *((s, 5, rh, rb) for s in (0.5, 1.0, 2.0) for rh, rb in ((1, 1), (0.8, 0.6), (0.5, 0.5), (0.4, 0.2))),
    (2.0, 2, 1.0, 1.0),
}


def test_table3_reproduction(t3):
    """Table 3 by the bending-only chordwise EB problem, cube on Rb (depth_ratio = Rb), printed "sigma = 0"
    read as sigma = 0.05. A cell is reproduced when the converged or the 10-sine value is within 1.5e-4 of the
    printed one (4 decimals: 5e-5 rounding, plus up to 1e-4 of the paper's own sine truncation in the uniform
    column); one cell (sigma = 0, lambda = 10, Rh = Rb = 0.5) is off by 5.4e-4 ("last digit"); the 20 cells of
    TABLE3_WRONG are off by 2.8e-3 to 2.4 (no sigma or lambda fits them consistently) and the rest, 27, are
    reproduced. The alternative reading (cube on Rh) misses every good cell of the (0.8, 0.6) and (0.4, 0.2)
    columns by > 2 % (observed 2.5–7.4 %).
    """
    verdict = {(r["sigma"], r["lam"], r["Rh"], r["Rb"]): r["verdict"] for r in t3.rows}
    wrong = {k for k, v in verdict.items() if v == "wrong"}
    assert wrong == TABLE3_WRONG
    assert [k for k, v in verdict.items() if v == "last digit"] == [(0.0, 10, 0.5, 0.5)]
    assert sum(v == "reproduced" for v in verdict.values()) == 27
    for r in t3.rows:
        best = min(abs(r["samtb"] - r["paper"]), abs(r["samtb_paper_basis"] - r["paper"]))
        if (r["sigma"], r["lam"], r["Rh"], r["Rb"]) in TABLE3_WRONG:
            assert best > 2.5e-3
        elif (r["Rh"], r["Rb"]) in ((0.8, 0.6), (0.4, 0.2)):
            assert abs(r["rel_diff_cube_on_Rh"]) > 0.02
    # sigma = 0 as printed misses the lambda = 2 and 10 cells of the tapered columns by > 2e-4 relative
    printed0 = [r for r in t3.rows if r["sigma"] == 0 and r["lam"] in (2, 10) and r["Rh"] != 1.0]
    assert all(abs(r["rel_diff_sigma_as_printed"]) > 2e-4 for r in printed0)
    assert "sigma = 0.05" in t3.note and "copy error" in t3.note


# ----------------------------------------------------------------------------------------------- CLI
def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def read_csv(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def test_cli_reproduce(tmp_path):
    out = tmp_path / "tables"
    r = invoke("reproduce", "tables", "-o", out)
    assert r.exit_code == 0, r.output
    for n in (1, 2, 3):
        rows = read_csv(out / f"table{n}.csv")
        assert {"paper", "samtb", "rel_diff"} <= set(rows[0])
        assert (out / f"table{n}.md").read_text().startswith(f"# Table {n}")
    assert len(read_csv(out / "table3.csv")) == 48
    r = invoke("reproduce", "table9", "-o", out)
    assert r.exit_code == 2
    r = invoke("reproduce", "table1", "-o", tmp_path / "no" / "such")
    assert r.exit_code == 2 and "-o/--output" in r.output


def test_cli_frequencies_dimensionless_example(tmp_path):
    """examples/table3_dimensionless.toml (Table 3, sigma = 0.5, Rh = Rb = 1) through the CLI: its first
    frequencies equal table3()'s converged values (14 modes; the example's 10 are converged to < 1e-9 on this
    uniform beam: rtol 1e-8)."""
    out = tmp_path / "f.csv"
    r = invoke("frequencies", EXAMPLES / "table3_dimensionless.toml", "--count", "2", "-o", out)
    assert r.exit_code == 0, r.output
    rows = read_csv(out)
    assert list(rows[0]) == ["speed", "mode", "frequency"]
    assert [(float(x["speed"]), int(x["mode"])) for x in rows] == [(s, m) for s in (2, 5, 10) for m in (1, 2)]
    ref = {r["lam"]: r["samtb"] for r in table3().rows if r["sigma"] == 0.5 and r["Rh"] == 1.0}
    for x in rows[::2]:
        assert abs(float(x["frequency"]) / ref[float(x["speed"])] - 1) < 1e-8


def test_cli_frequencies_table2_example(tmp_path):
    """examples/table2_timoshenko.toml (flapwise) reproduces Ref.[20] of Table 2 to rtol 6e-4 (see above)."""
    out = tmp_path / "f.csv"
    r = invoke("frequencies", EXAMPLES / "table2_timoshenko.toml", "--model", "flapwise", "--count", "1", "-o", out)
    assert r.exit_code == 0, r.output
    f = np.array([float(x["frequency"]) for x in read_csv(out)])
    assert np.allclose(f, TABLE2_REF20, rtol=6e-4, atol=0)


def test_cli_frequencies_dimensional_and_coupled(tmp_path):
    out = tmp_path / "k.csv"
    r = invoke("frequencies", EXAMPLES / "kane.toml", "--model", "coupled", "--count", "3", "--speeds", "0:10:3",
               "-o", out)
    assert r.exit_code == 0, r.output
    rows = read_csv(out)
    assert list(rows[0]) == ["speed", "mode", "frequency", "frequency_hz", "bending_participation"]
    assert [float(x["speed"]) for x in rows[::3]] == [0.0, 5.0, 10.0]
    for x in rows:
        assert abs(float(x["frequency_hz"]) * 2 * np.pi / float(x["frequency"]) - 1) < 1e-9


@pytest.mark.parametrize("args, key", [
    (["--speeds", "1,x"], "--speeds"),
    (["--speeds", "-1"], "--speeds"),
    (["--count", "40"], "--count"),
    (["--model", "coupled"], "dimensionless.slenderness"),
    (["-o", "/no/such/dir/f.csv"], "-o/--output"),
])
def test_cli_frequencies_bad_input(tmp_path, args, key):
    """Bad input: exit status 2 and one line on stderr naming the key and the value."""
    runner = CliRunner()
    r = runner.invoke(main, ["frequencies", str(EXAMPLES / "table3_dimensionless.toml"), "-o",
                             str(tmp_path / "f.csv"), *args])
    assert r.exit_code == 2
    err = r.stderr if hasattr(r, "stderr") else r.output
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and key in lines[0] and lines[0].startswith("samtb: error:")


def test_cli_campbell_example(tmp_path):
    """examples/campbell_veering.toml: PNG, branch CSV and events CSV written; the veering is reported."""
    png = tmp_path / "c.png"
    r = invoke("campbell", EXAMPLES / "campbell_veering.toml", "--count", "4", "--speeds", "20:32:49",
               "--engine-orders", "4", "-o", png)
    assert r.exit_code == 0, r.output
    assert png.read_bytes()[:4] == b"\x89PNG"
    rows = read_csv(tmp_path / "c.csv")
    assert len(rows) == 49 * 4
    ev = read_csv(tmp_path / "c_events.csv")
    assert any(e["kind"] == "veering" and (e["mode"], e["other_mode"]) == ("3", "4") for e in ev)
    assert "veering         modes 3 and 4" in r.output
    r = CliRunner().invoke(main, ["campbell", str(EXAMPLES / "campbell_veering.toml"), "--engine-orders", "0",
                                  "-o", str(png)])
    assert r.exit_code == 2
