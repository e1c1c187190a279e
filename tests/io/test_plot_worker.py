"""The simulate PNG drawn by the plot worker (samtb.io.plot_worker) is the PNG drawn in one process, the worker
falls back and never outlives the command, and the imports a command does not need stay out of it
(issue 12 goal 6; docs/benchmarks.md, "First run and start-up"). No timing is asserted: these are the
guards of the mechanism, the times are measured by hand (docs/benchmarks.md)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import samtb.io.plotting as plotting
from samtb.io.plot_worker import TipPlotter

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def result():
    """What plot_tip reads of a SimulationResult: histories like a spin-up's, 3001 samples, and the model's options."""
    t = np.linspace(0.0, 15.0, 3001)
    return SimpleNamespace(t=t, v_tip=-0.5 * np.sin(0.7 * t) * np.exp(-0.1 * t), u_tip=1e-4 * (1.0 - np.cos(t)),
                           metadata={"case": "worker"},
                           model=SimpleNamespace(options=SimpleNamespace(theory="timoshenko", modes=5, basis="default")))


def test_worker_png_is_the_in_process_png(result, tmp_path, monkeypatch):
    """Byte for byte: the same drawing code on the same data; the parent does not draw (draw_tip here would fail)."""
    plotter = TipPlotter.start(force=True)
    assert plotter.process is not None
    with monkeypatch.context() as m:
        m.setattr(plotting, "draw_tip", lambda **job: pytest.fail("drawn in the command's process, not the worker"))
        plotter.plot(result, tmp_path / "worker.png")
    assert plotter.process is None
    plotting.plot_tip(result, tmp_path / "here.png")
    assert (tmp_path / "worker.png").read_bytes() == (tmp_path / "here.png").read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["here.png", "worker.png"]   # no temporary file left


def test_worker_failure_is_reported_as_before(result, tmp_path):
    """A path the worker cannot write: drawn again here, which raises the OSError the command reports in one line."""
    plotter = TipPlotter.start(force=True)
    with pytest.raises(OSError):
        plotter.plot(result, tmp_path / "missing" / "tip.png")
    assert list(tmp_path.iterdir()) == []


def test_close_ends_a_waiting_worker():
    plotter = TipPlotter.start(force=True)
    process = plotter.process
    plotter.close()
    assert process.poll() is not None and plotter.process is None


def test_no_worker_where_matplotlib_is_imported(monkeypatch):
    """In this process matplotlib is imported (its settings may differ): drawn here, no second process."""
    import matplotlib  # noqa: F401

    monkeypatch.delenv("SAMTB_PLOT_WORKER", raising=False)
    assert TipPlotter.start().process is None
    monkeypatch.setenv("SAMTB_PLOT_WORKER", "1")
    plotter = TipPlotter.start()
    assert plotter.process is not None
    plotter.close()


def _python(code: str, **env) -> subprocess.CompletedProcess:
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO / "src"), os.environ.get("PYTHONPATH", "")]),
                       **env)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=environment)


def test_cli_imports_no_heavy_package():
    """``samtb --help`` stays fast: importing the command group imports none of the numerical packages."""
    run = _python("import sys, samtb.cli; heavy = {'numpy', 'scipy', 'numba', 'pydantic', 'matplotlib', 'pandas', "
                  "'xarray'} & {m.split('.')[0] for m in sys.modules}; assert not heavy, heavy")
    assert run.returncode == 0, run.stderr


def test_simulate_with_the_worker_never_imports_matplotlib(tmp_path):
    """The command's process simulates and writes the CSV; only the worker imports matplotlib, and the PNG is there."""
    case = tmp_path / "spin.toml"
    case.write_text('[beam]\nlength = 1.0\narea = 1e-4\nsecond_moment = 1e-9\n'
                    '[material]\ndensity = 2700.0\nyoungs_modulus = 7e10\npoisson_ratio = 0.3\n'
                    '[model]\nmodes = 2\n[motion]\nkind = "spin-up"\nomega = 1.0\nramp_time = 0.5\n'
                    '[simulation]\nduration = 0.5\noutput_step = 0.01\nengine = "scipy"\n')
    code = ("import atexit, sys\n"
            "atexit.register(lambda: print('MATPLOTLIB', 'matplotlib' in sys.modules))\n"
            f"sys.argv = ['samtb', 'simulate', {str(case)!r}, '-o', {str(tmp_path / 'spin.csv')!r}, '-q']\n"
            "from samtb.cli import main\nmain()\n")
    run = _python(code, SAMTB_PLOT_WORKER="1")
    assert run.returncode == 0, run.stderr
    assert "MATPLOTLIB False" in run.stdout
    assert (tmp_path / "spin.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spin.csv", "spin.png", "spin.toml"]
