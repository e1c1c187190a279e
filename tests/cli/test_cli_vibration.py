"""``samtb frequencies`` and ``samtb campbell`` (samtb.cli.vibration): --count, the deprecated --modes,
errors translated from the library's argument names into flags, CSV through the one writer."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from click.testing import CliRunner

from samtb.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run(*args):
    r = CliRunner().invoke(main, [str(a) for a in args])
    err = r.stderr if hasattr(r, "stderr") else r.output
    return r, [ln for ln in err.splitlines() if ln.strip()]


def test_frequencies_count_and_deprecated_modes(tmp_path):
    """--modes K still works, warns once on stderr, and writes the same file as --count K."""
    case = EXAMPLES / "table3_dimensionless.toml"
    new, old = tmp_path / "new.csv", tmp_path / "old.csv"
    r, err = run("frequencies", case, "--count", "2", "-o", new, "-q")
    assert r.exit_code == 0 and err == []
    r, err = run("frequencies", case, "--modes", "2", "-o", old, "-q")
    assert r.exit_code == 0
    assert len(err) == 1 and err[0].startswith("samtb: warning: --modes is deprecated: use --count")
    assert new.read_text() == old.read_text()
    rows = list(csv.DictReader(new.open()))
    assert len(rows) == 3 * 2 and [int(x["mode"]) for x in rows[:2]] == [1, 2]


def test_frequencies_modes_and_count_together(tmp_path):
    r, err = run("frequencies", EXAMPLES / "table3_dimensionless.toml", "--count", "2", "--modes", "3",
                 "-o", tmp_path / "f.csv")
    assert r.exit_code == 2 and err[-1].startswith("samtb: error: --modes = 3:") and "--count" in err[-1]


@pytest.mark.parametrize("args, flag", [
    (["--count", "40"], "--count = 40"),
    (["--modes", "40"], "--modes = 40"),
])
def test_frequencies_count_error_names_the_flag_given(tmp_path, args, flag):
    """The library raises CaseError('count', ...); the command names the flag the user typed."""
    r, err = run("frequencies", EXAMPLES / "table3_dimensionless.toml", *args, "-o", tmp_path / "f.csv")
    assert r.exit_code == 2 and err[-1].startswith(f"samtb: error: {flag}:")


def test_campbell_count_and_deprecated_modes(tmp_path):
    """campbell --count K tracks K branches; --modes K is its deprecated alias (same CSV, a warning)."""
    case = EXAMPLES / "campbell_veering.toml"
    args = ("--speeds", "20:26:7", "--engine-orders", "4", "-q")
    r, err = run("campbell", case, "--count", "3", *args, "-o", tmp_path / "a.png")
    assert r.exit_code == 0 and err == []
    r, err = run("campbell", case, "--modes", "3", *args, "-o", tmp_path / "b.png")
    assert r.exit_code == 0 and len(err) == 1 and "--modes is deprecated" in err[0]
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
    assert len((tmp_path / "a.csv").read_text().splitlines()) == 1 + 7 * 3


@pytest.mark.parametrize("args, flag", [
    (["--count", "50"], "--count = 50"),
    (["--modes", "50"], "--modes = 50"),
    (["--speeds", "5"], "--speeds = [5.0]"),
])
def test_campbell_errors_name_flags(tmp_path, args, flag):
    r, err = run("campbell", EXAMPLES / "campbell_veering.toml", *args, "-o", tmp_path / "c.png")
    assert r.exit_code == 2 and err[-1].startswith(f"samtb: error: {flag}:")
