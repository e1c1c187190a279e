"""Hostile output paths of ``samtb simulate`` and the CSV format (issue 13, items 7 and 16).

Found by the hostile trial: a 300-character output name gave an ``OSError`` traceback while a legal
250-character one was refused as "directory not writable"; an existing ``OUT.partial.csv`` that is a
directory gave a traceback instead of exit 3; a failing re-run left the older complete ``OUT.csv``
beside its new ``OUT.partial.csv`` looking current; the CSV wrote ``-0``. Now: one line naming the
path (exit 2 before the run, exit 3 for a failed run), legal names accepted, the older result removed
(and said so), negative zero written ``0``.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import pytest

from samtb.common.files import csv_cell, write_csv

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "sweep"))
from sweep_support import dump_study  # noqa: E402


def quick_case() -> dict:
    """The base of examples/study_small.toml: 1 s simulated at rtol 1e-4 (a fraction of a second)."""
    with (REPO / "examples" / "study_small.toml").open("rb") as fh:
        return tomllib.load(fh)["base"]


def diverging_case() -> dict:
    """The linear (no stiffening) model spun up to 50 rad/s: diverges at t = 0.70 s, results up to 0.65 s."""
    d = quick_case()
    d["model"]["theory"] = "linear"
    d["motion"]["omega"] = 50.0
    d["simulation"]["duration"] = 2.0
    return d


def write(tmp_path: Path, data: dict, name: str = "case.toml") -> Path:
    path = tmp_path / name
    path.write_text(dump_study(data))
    return path


def lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.strip()]


def test_a_name_too_long_is_one_line(tmp_path, invoke):
    out = tmp_path / ("b" * 300 + ".csv")
    result = invoke("simulate", write(tmp_path, quick_case()), "-o", out, "--no-plot")
    assert result.exit_code == 2, result.output
    (line,) = lines(result.stderr)
    assert line.startswith("samtb: error: -o/--output = ") and "304 bytes" in line and "255" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def test_a_legal_250_character_name_is_accepted(tmp_path, invoke):
    out = tmp_path / ("a" * 246 + ".csv")
    plot = tmp_path / ("p" * 246 + ".png")
    result = invoke("simulate", write(tmp_path, quick_case()), "-o", out, "--plot", plot)
    assert result.exit_code == 0, result.stderr
    assert out.is_file() and plot.is_file()
    assert lines(result.stderr) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["case.toml", out.name, plot.name])


def test_a_partial_output_that_is_a_directory(tmp_path, invoke):
    """The run diverges and OUT.partial.csv is a directory: exit 3, one line naming it and why."""
    (tmp_path / "out.partial.csv").mkdir()
    result = invoke("simulate", write(tmp_path, diverging_case()), "-o", tmp_path / "out.csv", "--no-plot")
    assert result.exit_code == 3, result.output
    (line,) = lines(result.stderr)
    assert line.startswith("samtb: error: ") and "diverged" in line
    assert f"{tmp_path / 'out.partial.csv'}: Is a directory" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml", "out.partial.csv"]
    assert list((tmp_path / "out.partial.csv").iterdir()) == []


def test_a_partial_output_name_too_long(tmp_path, invoke):
    """A legal 250-byte OUT.csv whose OUT.partial.csv would be 258 bytes: exit 3, one line."""
    out = tmp_path / ("a" * 246 + ".csv")
    result = invoke("simulate", write(tmp_path, diverging_case()), "-o", out, "--no-plot")
    assert result.exit_code == 3, result.output
    (line,) = lines(result.stderr)
    assert "could not be written" in line and "File name too long" in line, line


def test_a_failing_rerun_removes_the_older_result(tmp_path, invoke):
    """OUT.csv and OUT.png of an earlier successful run must not stay beside the failed run's OUT.partial.csv."""
    case = write(tmp_path, quick_case())
    assert invoke("simulate", case, "-o", tmp_path / "out.csv").exit_code == 0
    assert (tmp_path / "out.csv").is_file() and (tmp_path / "out.png").is_file()
    write(tmp_path, diverging_case())
    result = invoke("simulate", case, "-o", tmp_path / "out.csv")
    assert result.exit_code == 3
    assert "removed" in result.stderr and str(tmp_path / "out.csv") in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml", "out.partial.csv"]
    # and a successful run afterwards removes the stale partial result
    write(tmp_path, quick_case())
    result = invoke("simulate", case, "-o", tmp_path / "out.csv", "--no-plot")
    assert result.exit_code == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml", "out.csv"]


@pytest.mark.parametrize("zero", [-0.0, __import__("numpy").float64(-0.0)])
def test_csv_writes_no_negative_zero(zero, tmp_path):
    assert csv_cell(zero) == "0"
    assert csv_cell(-1e-300) == "-1e-300"     # a small negative number keeps its sign
    path = write_csv(tmp_path / "z.csv", ["a", "b"], [[zero, 1.5]])
    assert path.read_text() == "a,b\n0,1.5\n"
