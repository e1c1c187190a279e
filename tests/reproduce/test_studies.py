"""The figure studies (samtb.reproduce), the report (samtb.reproduce.report) and `samtb reproduce` for figures.

What is checked: the studies' independent helpers against closed forms; that every verdict follows from the
numbers the study reports (recomputed here from the written CSV); that `samtb reproduce FIG --quick` writes a
valid PNG, the CSV of every curve and a report whose closing note lists every claim; that reports accumulate.
The physics of the comparison models is tested in test_comparison.py.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from samtb.cli import main
from samtb.reproduce import FIGURES, StudyOptions, fig3
from samtb.reproduce.common import AGREE, Curve, Claim, Panel, Study, Table, kane_beam, max_rel_diff, wedge_beam
from samtb.reproduce.fgm import _monotone, _unimodal, static_lag

VERDICTS = {"holds", "partly holds", "does not hold", "not checked"}
QUICK = StudyOptions(quick=True, crosscheck=False)


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def read_curves(path):
    out = {}
    with open(path) as fh:
        for row in csv.DictReader(fh):
            out.setdefault(row["curve"], []).append((float(row["t"]), float(row["v_tip"]), float(row["u_tip"])))
    return {k: np.array(v) for k, v in out.items()}


def assert_png(path):
    from PIL import Image

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(path) as im:
        im.verify()
    with Image.open(path) as im:
        assert im.size[0] > 500 and im.size[1] > 300
        assert np.unique(np.asarray(im.convert("L"))).size > 20


# ------------------------------------------------------------------------------------ helpers
def test_static_lag_uniform_closed_form():
    """static_lag of a uniform beam = rho A a 11 l^5 / (120 EI) (cantilever under a triangular load);
    trapezoidal rule on 4001 nodes: rtol 1e-6."""
    beam = kane_beam()
    p = beam.properties(np.zeros(1))
    exact = p.mass[0] * 0.8 * 11 * beam.length**5 / (120 * p.bending_stiffness[0])
    assert static_lag(beam, 0.8) == pytest.approx(exact, rel=1e-6)


def test_wedge_reading_swaps_depth_and_width():
    """'Rh in plane' cubes Rh in I; 'Rb in plane' cubes Rb; the area is the same either way (Fig. 4)."""
    a = wedge_beam(1e-3, 1e-6, rh=0.4, rb=0.2, in_plane="Rh").section.at(np.array([1.0]))
    b = wedge_beam(1e-3, 1e-6, rh=0.4, rb=0.2, in_plane="Rb").section.at(np.array([1.0]))
    assert a[0][0] == pytest.approx(b[0][0]) == pytest.approx(1e-3 * 0.08)
    assert a[1][0] == pytest.approx(1e-6 * 0.4**3 * 0.2) and b[1][0] == pytest.approx(1e-6 * 0.2**3 * 0.4)


def test_trend_predicates():
    assert _monotone([3, 2, 1]) and not _monotone([3, 3, 1]) and _monotone([3, 3, 1], strict=False)
    assert _unimodal([1, 3, 2, 1])[:2] == (True, True)
    assert _unimodal([1, 3, 2, 2.5])[:2] == (True, False)
    assert _unimodal([3, 2, 1])[:2] == (False, False)


# ------------------------------------------------------------------------------------ fig. 3
@pytest.fixture(scope="module")
def fig3_two_speeds():
    return fig3(QUICK, speeds=(0.6, 8.0))


def test_fig3_verdicts_follow_from_curves(fig3_two_speeds):
    """Two speeds (0.6 and 8 rad/s). Every number of the claims is recomputed from the curves and every verdict
    from those numbers and the stated thresholds: ref. [9]'s first-order model agrees with SAMTB within AGREE at
    both; samtb's nonlinear hybrid differs by more at 8 rad/s (its truncation, ~1.8 %); the linear model is
    bounded at 0.6 and diverges at 8 (> omega_1 = 2.91 rad/s); shear is negligible."""
    s = fig3_two_speeds
    c = s.curves
    for w in ("0.6", "8"):
        assert {f"{p}_{w}" for p in ("samtb", "paper3", "eb", "firstorder", "hybrid", "linear")} <= set(c)
    assert c["linear_0.6"].ok and not c["linear_8"].ok and c["hybrid_8"].ok
    ref9 = next(cl for cl in s.claims if "ref. [9]" in cl.statement)
    for w in ("0.6", "8"):
        for key, curve in (("rel_peak_diff", "firstorder"), ("hybrid_rel_peak_diff", "hybrid")):
            expected = (c[f"{curve}_{w}"].peak_v - c[f"samtb_{w}"].peak_v) / c[f"samtb_{w}"].peak_v
            assert ref9.numbers[f"{key}_{w}"] == pytest.approx(expected, rel=1e-12)
    ok = [abs(ref9.numbers[f"rel_peak_diff_{w}"]) <= AGREE for w in ("0.6", "8")]
    assert ref9.verdict == ("holds" if all(ok) else "partly holds" if any(ok) else "does not hold")
    assert abs(ref9.numbers["hybrid_rel_peak_diff_8"]) > AGREE
    shear = next(cl for cl in s.claims if "Shear" in cl.statement)
    assert shear.verdict == ("holds" if max(shear.numbers.values()) <= AGREE else "does not hold")
    assert shear.numbers["shear_effect_8"] == pytest.approx(max_rel_diff(c["eb_8"], c["samtb_8"]))
    kane = next(cl for cl in s.claims if "Kane" in cl.statement)
    assert kane.verdict == "holds" and kane.numbers["omega1"] == pytest.approx(2.9105, abs=1e-3)
    assert kane.numbers["linear_end_8"] < 30.0 == kane.numbers["linear_end_0.6"]
    assert all(cl.verdict in VERDICTS for cl in s.claims)


# ------------------------------------------------------------------------------------ report
def test_write_study_has_no_nan_and_marks_divergence(tmp_path):
    """A synthetic study with a diverged curve and a NaN table cell: the files hold no 'nan', the diverged
    curve has fewer rows, the section lists the claim and its verdict."""
    from samtb.reproduce.report import assemble_report, write_study

    t = np.linspace(0, 2, 21)
    s = Study("fig7", "Fig. 7 — synthetic", "claim text", ["p = 1"], ["c = 2"], layout=(1, 1))
    s.add(Curve("a", "a", t, np.sin(t) * 1e-3, 1e-6 * t, {"x": 1.0}))
    s.add(Curve("b", "b", t[:5], np.sin(t[:5]) * 2e-3, 0 * t[:5], {"x": math.nan}, status="diverged", message="m"))
    s.panels.append(Panel("panel", ("a", "b"), ylim_from=("a",)))
    s.tables.append(Table("T", ("x", "y"), ({"x": 1.0, "y": math.nan},)))
    s.claims.append(Claim("fig7", "Statement S.", "holds", "because 1 < 2", {"v": math.nan}))
    paths = write_study(s, tmp_path)
    assert_png(paths["png"])
    curves = read_curves(paths["csv"])
    assert len(curves["a"]) == 21 and len(curves["b"]) == 5
    report = assemble_report(tmp_path)
    for key in ("csv", "summary", "md", "claims"):
        assert "nan" not in paths[key].read_text().lower()
    assert "nan" not in report.read_text().lower()
    text = report.read_text()
    assert "*Statement S.* — **holds**" in text and "Closing note" in text
    assert json.loads(paths["claims"].read_text())["claims"][0]["numbers"]["v"] is None


# ------------------------------------------------------------------------------------ CLI
def test_reproduce_fig7_quick_cli(tmp_path):
    """`samtb reproduce fig7 --quick` writes PNG, CSV (every curve), summary, section and report; the claim's
    numbers are recomputed from the CSV (3 vs 10 sine modes) to the CSV's 10 digits; then fig8 and table1 into
    the same directory accumulate into one report with every claim in the closing note."""
    out = tmp_path / "repro"
    r = invoke("reproduce", "fig7", "-o", out, "--quick", "-q")
    assert r.exit_code == 0, r.output
    for name in ("fig7.png", "fig7.csv", "fig7_summary.csv", "fig7.md", "fig7_claims.json", "report.md"):
        assert (out / name).is_file(), name
    assert_png(out / "fig7.png")
    curves = read_curves(out / "fig7.csv")
    assert set(curves) == {f"{b}_{m}" for b in ("paper", "default") for m in (3, 5, 10)}
    for arr in curves.values():
        assert np.all(np.isfinite(arr)) and arr[-1, 0] == pytest.approx(30.0) and len(arr) == 151
    claims = json.loads((out / "fig7_claims.json").read_text())["claims"]
    v3, v10 = curves["paper_3"][:, 1], curves["paper_10"][:, 1]
    assert claims[0]["numbers"]["d3"] == pytest.approx(np.max(np.abs(v3 - v10)) / np.max(np.abs(v10)), rel=1e-6)
    n_ok = sum(claims[0]["numbers"][k] <= AGREE for k in ("d3", "d5"))
    assert claims[0]["verdict"] == {2: "holds", 1: "partly holds", 0: "does not hold"}[n_ok]
    r = invoke("reproduce", "fig8", "-o", out, "--quick", "-q")
    assert r.exit_code == 0, r.output
    r = invoke("reproduce", "table1", "-o", out, "-q")
    assert r.exit_code == 0, r.output
    report = (out / "report.md").read_text()
    closing = report.split("Closing note")[1]
    for name in ("fig7", "fig8"):
        for c in json.loads((out / f"{name}_claims.json").read_text())["claims"]:
            assert c["verdict"] in VERDICTS
            assert c["statement"] in closing
    assert "Table 1" in closing and "## Fig. 7" in report and "## Fig. 8" in report
    assert report.index("## Fig. 7") < report.index("## Fig. 8") < report.index("Table 1 —")


def test_reproduce_bad_target_and_output(tmp_path):
    assert invoke("reproduce", "fig4", "-o", tmp_path).exit_code == 2
    r = invoke("reproduce", "fig7", "--quick", "-o", tmp_path / "no" / "such")
    assert r.exit_code == 2 and "-o/--output" in r.output


def test_every_figure_target_is_registered():
    assert set(FIGURES) == {"fig3", "fig5", "fig6", "fig7", "fig8", "fig9"}


def test_registry_builds_the_choices_and_groups():
    """One registry (samtb.reproduce.TARGETS): the figure and table maps, the report order, the command's
    choices and the group expansions all come from it; an unknown target is a CaseError naming the argument."""
    from samtb.cli.reproduce import TARGETS as CLI_CHOICES
    from samtb.common.errors import CaseError
    from samtb.reproduce import CHOICES, TABLES, TARGETS, expand
    from samtb.reproduce.report import FIGURE_ORDER, TABLE_ORDER

    assert tuple(FIGURES) == FIGURE_ORDER and tuple(TABLES) == TABLE_ORDER
    assert set(FIGURES) | set(TABLES) == set(TARGETS)
    assert CLI_CHOICES == CHOICES and set(CHOICES) == set(TARGETS) | {"tables", "figures", "all"}
    assert expand("all") == (list(TABLE_ORDER), list(FIGURE_ORDER))
    assert expand("figures") == ([], list(FIGURE_ORDER)) and expand("fig6") == ([], ["fig6"])
    assert expand("tables") == (list(TABLE_ORDER), []) and expand("table2") == (["table2"], [])
    with pytest.raises(CaseError) as err:
        expand("fig4")
    assert err.value.key == "target"
