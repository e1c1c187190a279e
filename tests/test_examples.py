"""Every shipped example loads and runs, and the README's quick start works as written."""

from __future__ import annotations

import csv
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import samtb
from samtb.io.case import read_toml
from samtb.solve.results import CSV_COLUMNS

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((REPO / "examples").glob("*.toml"))
SHORT = 3.0          # seconds of simulated time per example: enough to check the run, cheap


def is_study(path) -> bool:
    """A parameter-study file for ``samtb sweep`` (a ``[sweep]`` table over a ``[base]`` case), not a case."""
    data = read_toml(path)
    return "sweep" in data or "base" in data


def test_there_are_examples():
    names = {p.name for p in EXAMPLES}
    assert {"kane.toml", "fgm_wedge.toml"} <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_loads(path):
    if is_study(path):
        pytest.skip(f"{path.name} is a study file for samtb sweep (tested with the sweep)")
    case = samtb.load_case(path)
    assert case.name == path.stem
    assert case.beam is not None or case.dimensionless is not None


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_simulates(path):
    data = read_toml(path)
    if is_study(path) or "beam" not in data or "motion" not in data or "simulation" not in data:
        pytest.skip(f"{path.name} is not a time-simulation case (a [dimensionless], vibration or study file)")
    sim = data["simulation"]
    sim["duration"] = min(sim["duration"], SHORT)
    sim["output_step"] = min(sim["output_step"], sim["duration"])
    case = samtb.case_from_dict(data, name=path.stem, base_dir=path.parent)   # a property table is beside it
    result = samtb.simulate(case)
    assert result.t[0] == 0.0 and result.t[-1] == pytest.approx(sim["duration"])
    assert result.finite_length() == result.t.size
    for name in CSV_COLUMNS:
        assert np.all(np.isfinite(getattr(result, name))), name
    assert np.all(result.kinetic_energy >= 0) and np.all(result.strain_energy >= 0)
    _, x, y = result.shape(result.t.size - 1)
    length, r0 = case.beam.length, case.hub.radius
    assert x[-1] == pytest.approx(r0 + length + result.u_tip[-1], abs=1e-12 * length)
    assert y[-1] == pytest.approx(result.v_tip[-1], abs=1e-12 * length)
    assert result.stats.status == "success"


# ---------------------------------------------------------------- README


def readme_quick_start() -> list[str]:
    text = (REPO / "README.md").read_text()
    section = re.search(r"^## Quick start\n(.*?)(?=^## )", text, flags=re.M | re.S)
    assert section, "README.md has no '## Quick start' section"
    blocks = re.findall(r"```(?:sh|bash|console)?\n(.*?)```", section.group(1), flags=re.S)
    assert blocks, "the quick start has no code block"
    return [line for block in blocks for line in block.strip().splitlines() if line.strip()]


def test_readme_quick_start_is_two_commands():
    commands = readme_quick_start()
    assert len(commands) == 2, commands
    run, test = commands
    assert "pip install ." in run and run.rstrip().endswith("samtb simulate examples/kane.toml")
    assert 'pip install -e ".[test]"' in test and test.rstrip().endswith("python -m pytest")
    # the CI runs the README's test command (with -q)
    ci = (REPO / ".ci" / "run").read_text()
    assert re.search(r"^python -m pytest( -q)?$", ci, flags=re.M)
    assert 'pip install --quiet -e ".[test]"' in ci


def test_readme_lists_only_existing_commands():
    """Every ``samtb COMMAND`` the README names is registered (by the module its table says provides it)."""
    import importlib.util

    from samtb.cli import main

    text = (REPO / "README.md").read_text()
    named = set(re.findall(r"`samtb ([a-z]+)\b", text))
    assert "simulate" in named and "simulate" in main.commands
    provider = dict(re.findall(r"^\| `samtb ([a-z]+)` \|.*\| `(samtb\.[a-z_.]+)` \|$", text, flags=re.M))
    for command in sorted(named - {"simulate"}):
        assert command in provider, f"README names `samtb {command}` without saying which module provides it"
        assert importlib.util.find_spec(provider[command]) is not None, f"README's module {provider[command]} does not exist"
        assert command in main.commands, f"README names `samtb {command}`, which {provider[command]} does not register"


def test_readme_quick_start_runs(tmp_path, run_samtb):
    """``samtb simulate examples/kane.toml`` as a new user runs it: summary, CSV and PNG in the working directory."""
    (tmp_path / "examples").mkdir()
    shutil.copy(REPO / "examples" / "kane.toml", tmp_path / "examples" / "kane.toml")
    proc = run_samtb("simulate", "examples/kane.toml", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    summary = proc.stdout.strip().splitlines()
    assert 4 <= len(summary) <= 10
    assert summary[0].startswith("case            kane")
    assert any(line.startswith("max |v_tip|") for line in summary)
    assert summary[-1] == "wrote           kane.csv, kane.png"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["examples", "kane.csv", "kane.png"]
    with open(tmp_path / "kane.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == list(CSV_COLUMNS) and len(rows) == 3002
    assert (tmp_path / "kane.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_readme_python_examples_run(tmp_path, monkeypatch):
    """The README's Python blocks run as printed (in a directory with the examples beside them)."""
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 2
    shutil.copytree(REPO / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)
    assert (tmp_path / "kane.csv").exists() and (tmp_path / "kane.nc").exists()
    assert namespace["result"].v_tip.min() < 0


PY_EXAMPLES = sorted((REPO / "examples").glob("*.py"))


@pytest.mark.parametrize("path", PY_EXAMPLES, ids=[p.stem for p in PY_EXAMPLES])
def test_python_example_runs(path, tmp_path, monkeypatch):
    """Every examples/*.py runs to the end as a script (its own checks are assertions), in a scratch directory."""
    import runpy

    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(path), run_name="__main__")
