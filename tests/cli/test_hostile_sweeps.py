"""Hostile input to ``samtb sweep`` (issue 13, items 1, 2, 3 and the sweep parts of 9).

Each test is the regression test of one finding of the hostile trial: what an adversarial user did,
and what samtb must do instead. The contract: bad input is exit status 2 and one line on stderr
naming the key (or flag) and the value, before anything is computed or written; an interrupted
sweep is exit status 130 and stores nothing of the run it interrupted; a study whose every case
failed is exit status 3, with a readable Dataset and summary CSV holding each case's status and error.
"""

from __future__ import annotations

import copy
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from samtb.sweep import CaseStore, load_study, open_study, study_from_dict

MAX_CASES = 10_000        # the limit docs/sweeps.md states (samtb.sweep.study.MAX_CASES)

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "study_small.toml"
sys.path.insert(0, str(REPO / "tests" / "sweep"))
from sweep_support import write_study  # noqa: E402


def example() -> dict:
    with EXAMPLE.open("rb") as fh:
        return tomllib.load(fh)


def errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.strip()]


def one_line(result, *needles, code: int = 2):
    """Exit status ``code`` and exactly one line on stderr, ``samtb: error: ...`` holding every needle."""
    assert result.exit_code == code, (result.exit_code, result.output, result.stderr)
    lines = errors(result.stderr)
    assert len(lines) == 1, lines
    assert lines[0].startswith("samtb: error: "), lines
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


# --------------------------------------------------------------------------- item 1: Ctrl-C
def _long_study(tmp_path: Path) -> Path:
    """One compiled simulation of ~5 s (30 s simulated at rtol 1e-9): long enough to be interrupted in it."""
    d = example()
    d["axes"] = {"motion.omega": [4.0]}
    d["base"]["simulation"].update(duration=30.0, rtol=1e-9)
    return write_study(tmp_path / "long.toml", d)


def test_ctrl_c_in_a_serial_sweep_exits_130_and_stores_nothing(tmp_path, samtb_cmd, invoke):
    """SIGINT while the compiled integrator runs used to become a SystemError stored as the case's failure
    (exit 0, and the re-run reused the fake failure). Now: exit 130, no entry, the re-run computes it."""
    study = _long_study(tmp_path)
    out = tmp_path / "long.nc"
    proc = subprocess.Popen([*samtb_cmd, "sweep", str(study), "-o", str(out), "--workers", "1", "--progress"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                            # a background process may inherit an ignored SIGINT: Python then never raises
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        # the progress line "0/1 cases done" is printed when the runs start: then we are in the run
        line = proc.stderr.readline()
        assert "0/1 cases done" in line, line
        time.sleep(2.0)   # past the set-up, inside the compiled integrator
        assert proc.poll() is None, "the case finished before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, (proc.returncode, stdout, stderr)
    assert "interrupted" in stderr and "Traceback" not in stderr, stderr
    store = Path(f"{out}.store")
    assert not store.exists() or not CaseStore(store, create=False).keys(), "the interrupted run was stored"
    assert not out.exists()
    # the re-run computes it (dry run: it counts it as to run, not as stored)
    dry = invoke("sweep", study, "-o", out, "--dry-run")
    assert dry.exit_code == 0, dry.stderr
    assert "0 stored" in dry.output and "1 to run" in dry.output, dry.output


def test_an_interrupt_turned_into_another_exception_is_not_a_failure(monkeypatch):
    """Compiled code reports a pending KeyboardInterrupt as a SystemError: run_task must re-raise the interrupt."""
    from samtb.sweep import executor

    def interrupted(payload):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise SystemError("<built-in method _radau_core> returned a result with an exception set")

    monkeypatch.setattr(executor, "_analyse", interrupted)
    with pytest.raises(KeyboardInterrupt):
        executor.run_task({"hash": "0" * 64, "analysis": "simulate", "case": {}, "options": {}})


# --------------------------------------------------------------------------- item 2: every case fails
def _all_failing_simulations(tmp_path: Path) -> Path:
    """The linear (no stiffening) model spun to 50 and 80 rad/s: both diverge within a second."""
    d = example()
    d["base"]["model"]["theory"] = "linear"
    d["base"]["simulation"]["duration"] = 2.0
    d["axes"] = {"motion.omega": [50.0, 80.0]}
    return write_study(tmp_path / "allfail.toml", d)


def _all_failing_frequencies(tmp_path: Path) -> Path:
    """10 frequencies asked of a basis of 4: every frequency analysis fails (valid study, failing runs)."""
    d = example()
    d["sweep"]["analysis"] = "frequencies"
    d["sweep"]["frequencies"] = {"count": 10}
    d["axes"] = {"motion.omega": [4.0, 6.0]}
    return write_study(tmp_path / "allfailf.toml", d)


@pytest.mark.parametrize("make", [_all_failing_simulations, _all_failing_frequencies], ids=["simulate", "frequencies"])
def test_a_study_whose_every_case_fails(make, tmp_path, invoke):
    """Used to write a .nc that xarray cannot open (and exit 2 "zero-size array to reduction", or exit 0 for
    frequencies). Now: a readable Dataset and CSV with every case's status and error, exit 3 saying how many."""
    study = make(tmp_path)
    out = tmp_path / "s.nc"
    result = invoke("sweep", study, "-o", out, "--workers", "1")
    one_line(result, "all 2 cases", "failed", str(out), code=3)
    ds = open_study(out)
    assert ds["status"].values.tolist() == ["failed", "failed"]
    assert all(str(e) for e in ds["error"].values)
    assert int(ds.attrs["cases_failed"]) == 2 and int(ds.attrs["cases_ok"]) == 0
    rows = (tmp_path / "s.csv").read_text().splitlines()
    assert rows[0].startswith("case,omega,status") and rows[0].endswith(",error")
    assert len(rows) == 3 and all(",failed," in r for r in rows[1:])


# --------------------------------------------------------------------------- item 3: unbounded studies
def _huge(tmp_path: Path, axes: int = 12, values: int = 10) -> Path:
    d = example()
    keys = ["motion.omega", "material.index", "motion.ramp_time", "beam.depth_ratio", "beam.width_ratio",
            "simulation.rtol", "model.modes", "beam.length", "beam.area", "beam.second_moment",
            "simulation.duration", "hub.radius"][:axes]
    d["axes"] = {k: [round(0.01 * (i + 1), 4) if k != "model.modes" else i + 1 for i in range(values)]
                 for k in keys}
    return write_study(tmp_path / "huge.toml", d)


@pytest.mark.parametrize("dry", [False, True], ids=["run", "dry-run"])
def test_an_unbounded_study_is_counted_and_refused_before_expanding(dry, tmp_path, invoke):
    """12 axes x 10 values (1e12 cases) grew to 3.5 GB and crashed, --dry-run included."""
    study = _huge(tmp_path)
    start = time.perf_counter()
    result = invoke("sweep", study, "-o", tmp_path / "h.nc", *(["--dry-run"] if dry else []))
    assert time.perf_counter() - start < 5.0
    one_line(result, "--max-cases", str(MAX_CASES), "1000000000000 cases")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["huge.toml"]


def test_max_cases_is_the_limit_and_overridable(tmp_path, invoke):
    """The example study has 9 cases: --max-cases 8 refuses it, --max-cases 9 lets the dry run expand it."""
    from samtb.sweep import study

    assert study.MAX_CASES == MAX_CASES
    result = invoke("sweep", EXAMPLE, "-o", tmp_path / "s.nc", "--dry-run", "--max-cases", "8")
    one_line(result, "--max-cases = 8", "9 cases")
    result = invoke("sweep", EXAMPLE, "-o", tmp_path / "s.nc", "--dry-run", "--max-cases", "9")
    assert result.exit_code == 0, result.stderr
    assert "9 distinct" in result.output


def test_the_count_is_exact_without_expanding():
    """40 axes of 10 values: 1e40 cases, counted exactly (no int64 overflow), refused by plan()."""
    from samtb.common.errors import CaseError

    d = example()
    study = study_from_dict(d)
    big = type(study)(study.name, study.base, tuple(study.axes) * 20, "product", study.analyses, study.frequencies)
    assert big.size == 3 ** 40
    with pytest.raises(CaseError, match=f"{3 ** 40} cases"):
        big.plan()


# --------------------------------------------------------------------------- item 9: the study's contradictions
def test_a_bogus_frequency_model_names_the_key(tmp_path, invoke):
    """[sweep.frequencies] model = "bogus" used to run (every case failed, exit 0, messages naming --model)."""
    d = example()
    d["sweep"]["analysis"] = "frequencies"
    d["sweep"]["frequencies"] = {"model": "bogus"}
    result = invoke("sweep", write_study(tmp_path / "s.toml", d), "-o", tmp_path / "s.nc")
    one_line(result, "sweep.frequencies.model = 'bogus'", "bending")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


@pytest.mark.parametrize("value", ["bogus", ["simulate", "bogus"], 3])
def test_a_bad_analysis_names_sweep_analysis(value, tmp_path, invoke):
    """The key was reported as sweep.analysis.literal['simulate','frequencies']."""
    d = example()
    d["sweep"]["analysis"] = value
    line = one_line(invoke("sweep", write_study(tmp_path / "s.toml", d), "-o", tmp_path / "s.nc"),
                    f"sweep.analysis = {value!r}:", "simulate")
    assert "literal" not in line


def test_a_bad_scheduler_leaves_no_store_directory(tmp_path, invoke):
    result = invoke("sweep", EXAMPLE, "-o", tmp_path / "s.nc", "--scheduler", "bogus://nowhere:1")
    one_line(result, "--scheduler", "bogus://nowhere:1")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("values", [[4, 4.0], [4.0, 6.0, 4]])
def test_equal_axis_values_are_refused(values, tmp_path, invoke):
    """[4, 4.0] gave two equal coordinates."""
    d = example()
    d["axes"] = {"motion.omega": values, "material.index": [1.0]}
    one_line(invoke("sweep", write_study(tmp_path / "s.toml", d), "-o", tmp_path / "s.nc"),
             'axes."motion.omega"', "appears twice", "same value")


def test_equal_tables_on_an_axis_are_refused():
    from samtb.common.errors import CaseError

    d = example()
    tip = d["base"]["material"]["tip"]
    d["axes"] = {"material.tip": [copy.deepcopy(tip), {**tip, "density": int(tip["density"])}]}
    with pytest.raises(CaseError, match="appears twice"):
        study_from_dict(d)


def test_workers_are_bounded(tmp_path, invoke):
    """No bound on --workers (~230 MB each): now at most 4 per core."""
    cores = len(os.sched_getaffinity(0))
    result = invoke("sweep", EXAMPLE, "-o", tmp_path / "s.nc", "--workers", 4 * cores + 1)
    one_line(result, f"--workers = {4 * cores + 1}", f"<= {4 * cores}")
    assert list(tmp_path.iterdir()) == []


def test_example_still_loads():
    assert load_study(EXAMPLE).size == 9


@pytest.fixture
def samtb_cmd():
    """The installed ``samtb`` console script of this interpreter's environment (or ``python -m``)."""
    script = Path(sys.executable).parent / "samtb"
    return [str(script)] if script.exists() else [sys.executable, "-m", "samtb.cli"]
