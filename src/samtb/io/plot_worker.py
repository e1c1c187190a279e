"""The simulate command's PNG, drawn by a second process that imports matplotlib while the first one simulates.

A warm ``samtb simulate CASE.toml`` spends about as long importing matplotlib and drawing the tip PNG
(~0.45 s of CPU) as importing numpy, scipy, numba and pydantic and simulating (docs/benchmarks.md,
"First run and start-up"). Neither import can be left out, but on a machine with two cores they need not
run one after the other: :meth:`TipPlotter.start` starts ``python -c ... samtb.io.plot_worker`` at the
command's start; that process imports matplotlib (and draws a throw-away figure with the PNG's texts, so
that the fonts and the mathtext parser are loaded) and then waits on its stdin. :meth:`TipPlotter.plot`
sends it :func:`samtb.io.plotting.tip_data` of the result and the path; it answers ``ok`` once it has
written the PNG with :func:`samtb.io.plotting.draw_tip` -- the same code and data as in one process, so
the same bytes (tests/io/test_plot_worker.py).

Whenever the worker is not there or did not answer ``ok`` (it could not be started, it died, the path
cannot be written), the PNG is drawn in this process as before, which also raises the error a user
should see. The worker is not used when this process has imported matplotlib already (a library caller,
a test: its settings may differ, and the import costs nothing more), and when no core is free (one core,
or a 1-minute load average above the cores less one half: there the second process only competes for
the same core, ~10 % more wall time measured under load). ``SAMTB_PLOT_WORKER=0`` draws here always,
``SAMTB_PLOT_WORKER=1`` uses the worker always. It never outlives the command: :meth:`TipPlotter.close`
ends it, and it exits on its own when its stdin closes without a job.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

__all__ = ["TipPlotter", "WORKER_ENV", "core_free"]

#: The environment variable that chooses: "0" draws the PNG in the command's own process, "1" by the worker.
WORKER_ENV = "SAMTB_PLOT_WORKER"
#: How long [s] to wait for the worker's answer before drawing here: a first matplotlib run builds its font cache
#: (seconds to tens of seconds); a worker that hangs must not hold the command for long
ANSWER_TIMEOUT = 120.0
_OK = b"ok"


class TipPlotter:
    """The tip PNG of ``samtb simulate``, by a worker process when one runs (:func:`start`), else here."""

    def __init__(self, process: subprocess.Popen | None = None):
        self.process = process

    @classmethod
    def start(cls, force: bool = False) -> "TipPlotter":
        """Start the worker when it can run beside this process (see the module's docstring; ``force``: start it
        anyway, for the tests). Never fails: without a worker, :meth:`plot` draws here."""
        choice = os.environ.get(WORKER_ENV, "")
        if not force and (choice == "0" or (choice != "1" and ("matplotlib" in sys.modules or not core_free()))):
            return cls(None)
        # the same sys.path as this process, so that the worker imports this samtb (a test's, an editable one)
        code = f"import sys; sys.path[:] = {sys.path!r}; from samtb.io.plot_worker import _serve; sys.exit(_serve())"
        try:
            process = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                       stderr=subprocess.DEVNULL, close_fds=True)
        except (OSError, ValueError, TypeError):   # no executable (an embedded interpreter), no process left
            return cls(None)
        return cls(process)

    def plot(self, result, path) -> Path:
        """Write the tip PNG of ``result`` to ``path`` (:func:`samtb.io.plotting.plot_tip`)."""
        from samtb.io import plotting

        job = dict(plotting.tip_data(result), path=Path(path))
        process, self.process = self.process, None
        if process is not None:
            try:
                answer, _ = process.communicate(pickle.dumps(job, protocol=pickle.HIGHEST_PROTOCOL),
                                                timeout=ANSWER_TIMEOUT)
                if process.returncode == 0 and answer == _OK:
                    return Path(path)
            except (OSError, ValueError, subprocess.TimeoutExpired):
                pass
            finally:
                _end(process)
        return plotting.draw_tip(**job)   # here: as before, and with the error a user should see

    def close(self) -> None:
        """End the worker if it is still waiting (the command failed, or wrote no PNG)."""
        process, self.process = self.process, None
        if process is not None:
            _end(process)


def core_free() -> bool:
    """Whether a core is likely idle for the worker: two cores or more, and a 1-minute load average below the
    number of cores less one half (unknown load, e.g. on Windows: yes)."""
    cores = os.cpu_count() or 1
    if cores < 2:
        return False
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):
        return True
    return load < cores - 0.5


def _end(process: subprocess.Popen) -> None:
    for stream in (process.stdin, process.stdout):
        try:
            if stream is not None:
                stream.close()
        except OSError:
            pass
    if process.poll() is None:
        process.kill()
    try:
        process.wait(timeout=10.0)
    except subprocess.TimeoutExpired:
        pass


def _warm_up(plotting) -> None:
    """Draw a small throw-away figure with the PNG's texts: loads the fonts and builds the mathtext parser
    while the command is still simulating (caches only: the PNG drawn afterwards is the same)."""
    import numpy as np

    t = np.linspace(0.0, 1.0, 3)
    fig = plotting.figure(figsize=(2.0, 2.0))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(t, t)
    ax1.set_ylabel("tip transverse $v$ [mm]")
    ax2.set_ylabel("tip axial $u$ [mm]")
    ax2.set_xlabel("time $t$ [s]")
    ax1.set_title("samtb")
    fig.canvas.draw()


def _serve() -> int:
    """The worker: import matplotlib, warm up, read one job (pickled keyword arguments of ``draw_tip``) from
    stdin, write the PNG, answer ``ok`` on stdout. No job (stdin closed): exit 0 without a word."""
    from samtb.io import plotting

    try:
        _warm_up(plotting)
    except Exception:   # the warm-up only loads caches: the job says whether drawing works
        pass
    data = sys.stdin.buffer.read()
    if not data:
        return 0
    try:
        plotting.draw_tip(**pickle.loads(data))
    except Exception:   # the command draws it again in its own process, and reports the error there
        return 1
    sys.stdout.buffer.write(_OK)
    sys.stdout.buffer.flush()
    return 0
