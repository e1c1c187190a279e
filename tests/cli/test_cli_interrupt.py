"""``samtb simulate`` interrupted (issue 12, goal 4) and its first run after an installation (goal 3).

A real process on a pseudo-terminal (so that it shows its progress line) running a long compiled case
(600 s of the Kane spin-up, ~2-3 s of compiled integration unloaded) is sent SIGINT or SIGTERM once its
progress line shows the integration running: it must exit with 128 + the signal (130, 143), print one
``samtb:`` line and no traceback, and leave ``OUT.partial.csv`` with the samples up to where it stopped."""

from __future__ import annotations

import os
import pty
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from samtb.solve import kernels

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def samtb_command() -> list[str]:
    """The ``samtb`` console script of this interpreter's environment (or ``python -m samtb.cli``)."""
    script = Path(sys.executable).parent / "samtb"
    return [str(script)] if script.exists() else [sys.executable, "-m", "samtb.cli"]


def _long_case(kane_data, write_case):
    kane_data["model"]["modes"] = 5
    kane_data["simulation"].update(duration=600.0, output_step=0.1, engine="compiled")
    return write_case(kane_data, "long.toml")


def _read_until(fd, proc, pattern: bytes, timeout: float) -> bytes:
    seen = b""
    end = time.monotonic() + timeout
    while pattern not in seen and time.monotonic() < end and proc.poll() is None:
        ready, _, _ = select.select([fd], [], [], 0.2)
        if ready:
            try:
                seen += os.read(fd, 4096)
            except OSError:
                break
    return seen


def _drain(fd) -> bytes:
    out = b""
    while True:
        ready, _, _ = select.select([fd], [], [], 0.5)
        if not ready:
            return out
        try:
            chunk = os.read(fd, 4096)
        except OSError:
            return out
        if not chunk:
            return out
        out += chunk


@pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba is not importable")
@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_a_compiled_run_with_its_partial_result(tmp_path, kane_data, write_case, signum, status):
    case = _long_case(kane_data, write_case)
    out = tmp_path / "long.csv"
    master, slave = pty.openpty()
    env = dict(os.environ, MPLBACKEND="Agg", SAMTB_NO_BACKGROUND_COMPILE="1")
    # SIGINT's default disposition in the child: a suite started in the background by a non-interactive shell
    # (`pytest &`) ignores SIGINT, and an ignored signal stays ignored across exec (the run then ends normally)
    proc = subprocess.Popen([*samtb_command(), "simulate", str(case), "-o", str(out), "--no-plot"], cwd=tmp_path,
                            env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    os.close(slave)
    try:
        # the progress line carries the elapsed time: the second one shows the integration is under way
        seen = _read_until(master, proc, b"%]", timeout=600.0)
        assert b"%]" in seen, seen[-500:]
        assert b"t = " in seen   # the progress line on a terminal: "t = ... / 600 s [ p%] ... s"
        proc.send_signal(signum)
        rc = proc.wait(timeout=60)
        err = (seen + _drain(master)).decode(errors="replace")
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    assert rc == status, err
    lines = [line.strip() for line in err.replace("\r", "\n").splitlines() if line.strip().startswith("samtb:")]
    assert len(lines) == 1, err
    name = signal.Signals(signum).name
    assert lines[0].startswith(f"samtb: error: interrupted ({name}) at t = "), lines[0]
    assert "written to" in lines[0] and "long.partial.csv" in lines[0]
    assert "Traceback" not in err
    assert proc.stdout.read() == b""   # no summary
    assert not out.exists()
    table = np.genfromtxt(tmp_path / "long.partial.csv", delimiter=",", names=True)
    assert 1 < table.size < 6001
    assert np.all(np.isfinite(table["v_tip"])) and np.all(np.diff(table["t"]) > 0)
    assert table["t"][0] == 0.0 and table["t"][-1] < 600.0


def test_the_first_run_after_installation_takes_the_scipy_engine_and_says_so(invoke, tmp_path, monkeypatch):
    """A cold cache (no marker): the scipy engine, one summary line naming it and the background compilation
    (started, here stubbed), the same max |v_tip| line as the compiled engine's (6 digits)."""
    from samtb.solve import warm

    started = []
    monkeypatch.delenv(warm.NO_BACKGROUND_ENV, raising=False)
    monkeypatch.setattr(warm, "cache_warm", lambda: False)
    monkeypatch.setattr(warm, "start_background_compile", lambda: started.append(1) or tmp_path / "log")
    cold = invoke("simulate", EXAMPLES / "kane.toml", "-o", tmp_path / "cold.csv", "--no-plot")
    assert cold.exit_code == 0, cold.output
    assert started == [1]
    assert "solver          Radau: " in cold.stdout
    assert "engine          scipy: the compiled engine is not compiled for this installation yet" in cold.stdout
    monkeypatch.setattr(warm, "cache_warm", lambda: True)
    hot = invoke("simulate", EXAMPLES / "kane.toml", "-o", tmp_path / "hot.csv", "--no-plot")
    assert hot.exit_code == 0, hot.output
    assert "engine " not in hot.stdout
    line = [x for x in cold.stdout.splitlines() if x.startswith("max |v_tip|")]
    assert line and line == [x for x in hot.stdout.splitlines() if x.startswith("max |v_tip|")]
    if kernels.HAVE_NUMBA:
        assert "Radau (compiled)" in hot.stdout


def test_background_compile_can_be_turned_off(invoke, tmp_path, monkeypatch):
    """SAMTB_NO_BACKGROUND_COMPILE=1: no process is started and the run takes the engine it would take warm."""
    from samtb.solve import warm

    monkeypatch.setenv(warm.NO_BACKGROUND_ENV, "1")
    monkeypatch.setattr(warm, "cache_warm", lambda: False)
    monkeypatch.setattr(warm, "start_background_compile", lambda: pytest.fail("started a background compile"))
    r = invoke("simulate", EXAMPLES / "kane.toml", "-o", tmp_path / "k.csv", "--no-plot")
    assert r.exit_code == 0, r.output
    assert "engine " not in r.stdout
