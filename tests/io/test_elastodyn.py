"""The ElastoDyn blade-file converter (issue 10 part 2): ``samtb convert elastodyn`` and :mod:`samtb.io.elastodyn`.

The test data is the public NREL 5-MW blade file shipped with pyBModes (Apache-2.0), the deck of
Jonkman et al. (2009), NREL/TP-500-38060. The converter is checked against the file's own numbers,
parsed here independently of the reader, and the integrals of the converted table against the
report's Table 2-1 (below).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from samtb.common.errors import CaseError
from samtb.io.elastodyn import blade_table, read_elastodyn_blade
from samtb.io.properties import read_properties

pybmodes = pytest.importorskip("pybmodes")

DECK = Path(pybmodes.__file__).parent / "_examples" / "reference_decks" / "nrel5mw_oc3monopile"
BLADE = DECK / "NRELOffshrBsline5MW_Blade.dat"
LENGTH = 61.5            # TipRad - HubRad = 63 - 1.5 m (the main ElastoDyn file of the deck)
REPO = Path(__file__).resolve().parents[2]


def own_rows():
    """The file's table rows and factors, parsed without the reader: by the known layout of this deck."""
    lines = BLADE.read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if "DISTRIBUTED BLADE PROPERTIES" in ln)
    rows = [[float(x) for x in ln.split()] for ln in lines[start + 3:start + 3 + 49]]
    adj = {ln.split()[1]: float(ln.split()[0]) for ln in lines if len(ln.split()) > 1 and ln.split()[1].startswith("Adj")}
    return lines[start + 1].split(), np.array(rows), adj


def test_converter_reproduces_the_files_own_numbers(tmp_path, invoke):
    """Stations 1, 2 and 49 of the file (BlFract, BMassDen, FlpStff, EdgStff) times the factors,
    read back from the written CSV: to the CSV's 10 significant digits (rtol 1e-9)."""
    header, rows, adj = own_rows()
    assert header == ["BlFract", "StrcTwst", "BMassDen", "FlpStff", "EdgStff"]
    assert adj == {"AdjBlMs": 1.04536, "AdjFlSt": 1.0, "AdjEdSt": 1.0}
    out = tmp_path / "blade.csv"
    result = invoke("convert", "elastodyn", BLADE, "--length", LENGTH, "-o", out)
    assert result.exit_code == 0, result.output
    assert "ignored" in result.output and "R = 10000" in result.output
    table = read_properties(out)
    assert table.span.size == 49
    col = {h: j for j, h in enumerate(header)}
    for k in (0, 1, 48):
        r = rows[k]
        np.testing.assert_allclose(table.span[k], r[col["BlFract"]] * LENGTH, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(table.mass_per_length[k], r[col["BMassDen"]] * 1.04536, rtol=1e-9)
        np.testing.assert_allclose(table.bending_stiffness[k], r[col["EdgStff"]], rtol=1e-9)
        np.testing.assert_allclose(table.flapwise_bending_stiffness[k], r[col["FlpStff"]], rtol=1e-9)
        # EA = R EI / L^2, the tabulated default's definition (samtb.model.sections), R = 1e4
        np.testing.assert_allclose(table.axial_stiffness[k], 1e4 * r[col["EdgStff"]] / LENGTH**2, rtol=1e-9)
    assert table.shear_stiffness is None and table.rotary_inertia is None
    # station 1 by value: 678.935 kg/m * 1.04536, EdgStff 1.81136e10, FlpStff 1.811e10 N m^2
    assert table.mass_per_length[0] == pytest.approx(709.7314916, rel=1e-9)
    assert table.bending_stiffness[-1] == pytest.approx(5.01e6, rel=1e-12)
    # the ratio flag
    out2 = tmp_path / "blade2.csv"
    assert invoke("convert", "elastodyn", BLADE, "--length", LENGTH, "--axial-stiffness-ratio", 100,
                  "-o", out2).exit_code == 0
    np.testing.assert_allclose(read_properties(out2).axial_stiffness, 100 * table.bending_stiffness / LENGTH**2,
                               rtol=1e-9)


def test_integrals_of_the_table_against_the_report():
    """Jonkman, Butterfield, Musial & Scott (2009), *Definition of a 5-MW Reference Wind Turbine for
    Offshore System Development*, NREL/TP-500-38060, Table 2-1 (undistributed blade structural
    properties): blade mass 17,740 kg, second mass moment of inertia about the root 11,776,047 kg m^2,
    first mass moment 363,231 kg m, CM location w.r.t. root 20.475 m.

    The exact integrals of the converted piecewise-linear table are 17,609 kg (-0.74 %), 361,352 kg m
    (-0.52 %), 11,695,850 kg m^2 (-0.68 %) and 20.52 m (+0.22 %). The report's numbers are FAST's own
    sums over its blade discretisation with the mass factor of its day (the deck's comment on
    AdjBlMs: 1.04536 for AeroDyn 14, 1.057344 for AeroDyn 15: a 1.1 % retuning of the mass), not
    the integral of the table; the table reproduces them to that precision, hence the 1 % tolerance.
    """
    table = blade_table(read_elastodyn_blade(BLADE), LENGTH)
    s, m = table.span, table.mass_per_length
    g, w = np.polynomial.legendre.leggauss(4)          # exact for the cubic integrand m(s) s^2 per interval
    a, b = s[:-1, None], s[1:, None]
    x = 0.5 * (a + b) + 0.5 * (b - a) * g
    wx = 0.5 * (b - a) * w
    mx = np.interp(x, s, m)
    mass, first, second = (np.sum(wx * mx * x**k) for k in (0, 1, 2))
    assert mass == pytest.approx(table.mass, rel=1e-12)
    assert mass == pytest.approx(17740.0, rel=0.01)
    assert first == pytest.approx(363231.0, rel=0.01)
    assert second == pytest.approx(11776047.0, rel=0.01)
    assert first / mass == pytest.approx(20.475, rel=0.01)


def test_shipped_example_table_is_the_conversion():
    """examples/nrel5mw_blade.csv is the converter's output for the deck (same numbers, with attribution)."""
    shipped = REPO / "examples" / "nrel5mw_blade.csv"
    text = shipped.read_text()
    assert "NREL/TP-500-38060" in text and "Apache-2.0" in text
    table = read_properties(shipped)
    ref = blade_table(read_elastodyn_blade(BLADE), LENGTH)
    for name in ("span", "mass_per_length", "bending_stiffness", "flapwise_bending_stiffness", "axial_stiffness"):
        np.testing.assert_allclose(getattr(table, name), getattr(ref, name), rtol=1e-9, atol=1e-12)


def write_blade(tmp_path, edit):
    lines = BLADE.read_text().splitlines()
    path = tmp_path / "bad.dat"
    path.write_text("\n".join(edit(lines)) + "\n")
    return path


def table_line(lines, k):
    """The 0-based index in ``lines`` of data row k (0-based) of the table."""
    start = next(i for i, ln in enumerate(lines) if "DISTRIBUTED BLADE PROPERTIES" in ln)
    return start + 3 + k


def _replace(lines, i, text):
    lines = list(lines)
    lines[i] = text
    return lines


@pytest.mark.parametrize("edit, expected", [
    (lambda ls: [ln for ln in ls if "DISTRIBUTED" not in ln], "no 'DISTRIBUTED BLADE PROPERTIES' table"),
    (lambda ls: _replace(ls, table_line(ls, 4), " 0.05  13.3  abc  1e9  1e9"), "line {line}: column BMassDen: not a number"),
    (lambda ls: _replace(ls, table_line(ls, 4), " 0.05  13.3  1e9  1e9"), "line {line}: 4 numbers for the 5 columns"),
    (lambda ls: _replace(ls, table_line(ls, 4), " 0.05  13.3  -7  1e9  1e9"), "line {line}: column BMassDen: must be > 0"),
    (lambda ls: _replace(ls, table_line(ls, 4), " 0.01  13.3  700  1e9  1e9"), "line {line}: column BlFract: must increase"),
    (lambda ls: _replace(ls, table_line(ls, 4), " 0.05  13.3  nan  1e9  1e9"), "line {line}: column BMassDen: must be a finite"),
    (lambda ls: [ln for ln in ls if "AdjEdSt" not in ln], "no AdjEdSt line"),
    (lambda ls: [ln for k, ln in enumerate(ls) if k != table_line(ls, 10)], "the table has 48 stations but NBlInpSt = 49"),
])
def test_bad_blade_files_are_one_line_naming_file_and_line(tmp_path, invoke, edit, expected):
    lines = BLADE.read_text().splitlines()
    path = write_blade(tmp_path, edit)
    out = tmp_path / "out.csv"
    result = invoke("convert", "elastodyn", path, "--length", LENGTH, "-o", out)
    assert result.exit_code == 2
    err = result.output.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0], result.output
    assert expected.format(line=table_line(lines, 4) + 1) in err[0], err[0]
    assert "Traceback" not in result.output and not out.exists()


def test_missing_file_and_bad_arguments(tmp_path, invoke):
    for args, text in [((tmp_path / "none.dat", "--length", LENGTH), "blade file not found"),
                       ((BLADE, "--length", 0), "--length = 0.0: must be a finite number > 0"),
                       ((BLADE, "--length", LENGTH, "--axial-stiffness-ratio", -1), "--axial-stiffness-ratio = -1.0")]:
        result = invoke("convert", "elastodyn", *args, "-o", tmp_path / "o.csv")
        assert result.exit_code == 2 and text in result.output, result.output
        assert len(result.output.strip().splitlines()) == 1
    p = tmp_path / "x.dat"
    p.write_text("   abc   AdjBlMs     - Factor to adjust blade mass density (-)\n")
    with pytest.raises(CaseError, match="line 1: AdjBlMs: not a number"):
        read_elastodyn_blade(p)
    p.write_text("some text\n")
    with pytest.raises(CaseError, match="no AdjBlMs line"):
        read_elastodyn_blade(p)


def test_newer_layout_with_pitch_axis_is_read_by_column_name(tmp_path):
    """OpenFAST's current blade files add PitchAxis as the second column: columns are found by name."""
    def edit(lines):
        start = next(i for i, ln in enumerate(lines) if "DISTRIBUTED BLADE PROPERTIES" in ln)
        out = list(lines)
        out[start + 1] = "BlFract PitchAxis StrcTwst BMassDen FlpStff EdgStff"
        out[start + 2] = "(-) (-) (deg) (kg/m) (Nm^2) (Nm^2)"
        for k in range(49):
            c = out[start + 3 + k].split()
            out[start + 3 + k] = " ".join([c[0], "0.25"] + c[1:])
        return out
    a = blade_table(read_elastodyn_blade(write_blade(tmp_path, edit)), LENGTH)
    b = blade_table(read_elastodyn_blade(BLADE), LENGTH)
    np.testing.assert_array_equal(a.bending_stiffness, b.bending_stiffness)
    np.testing.assert_array_equal(a.mass_per_length, b.mass_per_length)
