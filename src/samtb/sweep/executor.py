"""Execution of a plan: each run in this process, on a Dask ``LocalCluster`` or on a running cluster.

Role in the sweep: :func:`execute` computes the runs of a :class:`~samtb.sweep.plan.Plan` that the
:class:`~samtb.sweep.store.CaseStore` lacks and stores each one as it arrives (``as_completed``), so a
killed driver loses only the runs in flight. :func:`run_task` is the unit of work shipped to the
workers: plain data in, plain data out, so it runs unchanged in-process or on any machine that has
the same samtb installed.

Every run computes with one BLAS/OpenMP thread (:func:`threadpoolctl.threadpool_limits`): a
multithreaded BLAS sums in another order, which the adaptive integrator turns into differences of
~1e-10 relative; with one thread a case gives the same bits in-process, on a local worker and on a
remote one. The workers are the parallelism.

Imports :mod:`samtb.api` and :mod:`samtb.analysis.vibration` (inside the run), :mod:`samtb.io.case`,
:mod:`samtb.sweep.plan` and :mod:`samtb.sweep.store`; :mod:`dask.distributed` only when a cluster is used.
"""

from __future__ import annotations

import logging
import os
import signal
import socket
import threading
import time
import traceback as _traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from samtb import __version__
from samtb.common.errors import CaseError, SimulationError
from samtb.io.case import case_from_dict
from samtb.sweep.plan import Plan, Run, one_line
from samtb.sweep.store import STATUS_FAILED, STATUS_OK, CaseStore, Record

__all__ = ["THREAD_ENV", "Outcome", "run_task", "execute", "local_cluster", "connect", "default_store",
           "worker_version"]

#: One BLAS/OpenMP thread per worker process: the workers are the parallelism.
THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "VECLIB_MAXIMUM_THREADS": "1", "NUMEXPR_NUM_THREADS": "1"}


# --------------------------------------------------------------------------- the unit of work
def run_task(payload: dict) -> dict:
    """Run one analysis of one case (plain data in, plain data out); never raises for a failing case.

    Returns a dict with ``hash``, ``analysis``, ``status`` (``"ok"``/``"failed"``),
    ``arrays``, ``info``, ``error`` (one line) and ``traceback``.
    """
    start, cpu_start = time.perf_counter(), time.process_time()
    analysis = payload["analysis"]
    info = {"host": socket.gethostname(), "pid": os.getpid(), "samtb_version": __version__, "name": payload.get("name", "")}
    out = {"hash": payload["hash"], "analysis": analysis, "status": STATUS_OK, "arrays": {}, "info": info,
           "error": "", "traceback": ""}
    try:
        with threadpool_limits(1):    # the same bits on every executor (see the module's docstring)
            out["arrays"], extra = _analyse(payload)
        info.update(extra)
    except Exception as exc:  # noqa: BLE001 - a failing case is a result, recorded with its message
        if _caused_by_interrupt(exc):
            # Ctrl-C inside compiled code surfaces as a SystemError whose context is the KeyboardInterrupt:
            # an interrupt, not a property of the case -- never a stored failure
            raise KeyboardInterrupt from None
        out.update(status=STATUS_FAILED, arrays={}, error=one_line(exc), traceback=_traceback.format_exc())
        if isinstance(exc, SimulationError):
            info["failed_at"] = float(exc.time)
    info["wall_time"] = time.perf_counter() - start
    info["cpu_time"] = time.process_time() - cpu_start
    return out


def _caused_by_interrupt(exc: BaseException) -> bool:
    """Whether a KeyboardInterrupt is in the cause/context chain of ``exc``."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


class _InterruptWatch:
    """Records a SIGINT that arrives while a run computes in this process (and still raises KeyboardInterrupt).

    Whatever the run then returns -- a result, or a failure made of the interrupt by code that
    swallowed it -- is not the case's own: the serial executor discards it (:func:`execute`).
    Installed only in the main thread and only over Python's default handler (an ignored SIGINT
    stays ignored).
    """

    def __init__(self):
        self.hit = False
        self._previous = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self._previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        self.hit = True
        raise KeyboardInterrupt

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
        return False


def _analyse(payload: dict) -> tuple[dict, dict]:
    """The arrays and the info of one run; raises what the analysis raises."""
    analysis = payload["analysis"]
    case = case_from_dict(payload["case"], name=payload.get("name", "case"))
    if analysis == "simulate":
        from samtb.api import simulate

        result = simulate(case)
        s = result.stats
        arrays = {name: np.asarray(values, dtype=float) for name, values in result.columns().items()}
        return arrays, dict(solver_method=s.method, solver_steps=int(s.steps), rhs_evaluations=int(s.rhs_evaluations),
                            jacobian_evaluations=int(s.jacobian_evaluations), solver_wall_time=float(s.wall_time))
    if analysis == "frequencies":
        from samtb.analysis.vibration import case_frequencies   # imported by the runs that need it

        opts = payload.get("options", {})
        table = case_frequencies(case, model=opts.get("model", "bending"), count=int(opts.get("count", 3)),
                                 speeds=opts.get("speeds"))
        speeds = np.atleast_1d(np.asarray(table.speeds, dtype=float))
        freqs = np.asarray(table.frequencies, dtype=float).reshape(speeds.size, -1)
        units = getattr(table, "units", None)
        return {"speed": speeds, "frequency": freqs}, ({"frequency_units": units} if isinstance(units, str) else {})
    raise ValueError(f"unknown analysis {analysis!r}")


def worker_version() -> str:
    """The samtb version of the process that runs this (used to check the workers of a cluster)."""
    return __version__


def _record(out: dict, run: Run) -> Record:
    info = dict(out.get("info", {}))
    info["config"] = run.case
    info["options"] = run.options
    return Record(hash=out["hash"], analysis=out["analysis"], status=out["status"], arrays=out.get("arrays", {}),
                  info=info, error=out.get("error", ""), traceback=out.get("traceback", ""))


# --------------------------------------------------------------------------- execution
@dataclass
class Outcome:
    """What :func:`execute` did: run counts, the lost runs (with the reason) and the wall time."""

    total: int = 0           # distinct runs of the study
    reused: int = 0          # found in the store
    pending: int = 0         # to compute in this session
    computed: int = 0        # computed now (ok or failed)
    failed: int = 0          # failures among computed and invalid ones recorded now
    invalid: int = 0         # invalid cases recorded now (no computation)
    lost: list = field(default_factory=list)   # (run, message): not stored, re-run to compute
    wall_time: float = 0.0
    executor: str = ""
    started: float = field(default_factory=time.perf_counter)

    @property
    def done(self) -> int:
        return self.computed + len(self.lost)

    @property
    def complete(self) -> bool:
        return not self.lost and self.computed >= self.pending

    def eta(self) -> float | None:
        elapsed = time.perf_counter() - self.started
        if self.done == 0:
            return None
        return elapsed / self.done * max(self.pending - self.done, 0)


def default_store(output) -> Path:
    """The store directory of a study result file: ``<output>.store`` beside it."""
    output = Path(output)
    return output.with_name(output.name + ".store")


def _pending_runs(plan: Plan, store: CaseStore, retry_failed: bool, outcome: Outcome) -> list[Run]:
    """The runs to do now: those not in the store (or unreadable there), and failed ones if ``retry_failed``.

    An invalid case stays recorded: its validation error does not change on a re-run.
    """
    present = store.keys()
    pending = []
    for run in plan.runs:
        rec = store.get(run.hash) if run.hash in present else None
        if rec is None or (retry_failed and not rec.ok and run.invalid is None):
            pending.append(run)
        else:
            outcome.reused += 1
    return pending


def execute(plan: Plan, store: CaseStore, *, workers: int = 1, scheduler: str | None = None,
            client=None, retry_failed: bool = False,
            on_record: Callable[[Record, Outcome], None] | None = None,
            progress: Callable[[Outcome], None] | None = None) -> Outcome:
    """Compute the runs of ``plan`` missing from ``store``, storing each one as it completes.

    ``workers = 1`` without ``scheduler``/``client`` runs in this process; ``workers > 1``
    starts a Dask ``LocalCluster`` of that many single-threaded worker processes;
    ``scheduler`` (an address such as ``tcp://host:8786``) connects to a running
    cluster; ``client`` uses an existing :class:`distributed.Client`. Invalid cases are
    recorded as failures without being run. A run whose worker dies too often (Dask's
    ``KilledWorker``) or whose connection is lost is *not* stored: it is reported in
    :attr:`Outcome.lost` and computed by the next call. A store that cannot be written (read-only,
    deleted during the run, a directory where an entry goes) raises :class:`CaseError` with the key
    ``store`` naming the path; the entries written until then stay, complete.
    """
    outcome = Outcome(total=len(plan.runs))
    pending = _pending_runs(plan, store, retry_failed, outcome)
    if pending:   # before computing anything: a store that cannot take the results is bad input (key "store")
        store.check_writable()
        for run in pending:
            store.check_entry(run.hash)
    to_compute = []
    for run in pending:
        if run.invalid is not None:
            rec = Record(run.hash, run.analysis, STATUS_FAILED, {}, {"stage": "validation", "name": run.name,
                                                                    "config": run.case, "options": run.options,
                                                                    "samtb_version": __version__},
                         error=run.invalid)
            store.put(rec, overwrite=True)
            outcome.invalid += 1
            outcome.failed += 1
            if on_record:
                on_record(rec, outcome)
        else:
            to_compute.append(run)
    outcome.pending = len(to_compute)
    outcome.started = time.perf_counter()
    if progress:
        progress(outcome)

    def finish(run: Run, out: dict):
        rec = _record(out, run)
        store.put(rec, overwrite=True)
        outcome.computed += 1
        if not rec.ok:
            outcome.failed += 1
        if on_record:
            on_record(rec, outcome)
        if progress:
            progress(outcome)

    if not to_compute:
        outcome.executor = "none (all runs stored)"
    elif client is not None:
        outcome.executor = f"Dask cluster at {client.scheduler.address}"
        _run_dask(client, to_compute, finish, outcome, progress)
    elif scheduler is not None:
        if not dask_available():
            raise CaseError("scheduler", scheduler, DASK_MISSING)
        with connect(scheduler) as cl:
            _check_workers(cl)
            outcome.executor = f"Dask cluster at {scheduler}"
            _run_dask(cl, to_compute, finish, outcome, progress)
    elif min(workers, len(to_compute)) <= 1 or not dask_available():
        # without Dask (a plain install) the study still runs, serially, and says how to run it in parallel
        outcome.executor = "in-process (serial)" if min(workers, len(to_compute)) <= 1 else \
            f"in-process (serial: {DASK_MISSING})"
        for run in to_compute:
            with _InterruptWatch() as watch:
                out = run_task(run.payload())
            if watch.hit:   # interrupted during this run: nothing of it is stored, a re-run computes it
                raise KeyboardInterrupt
            finish(run, out)
    else:
        from dask.distributed import Client

        n = min(workers, len(to_compute))
        outcome.executor = f"Dask LocalCluster, {n} worker processes"
        with local_cluster(n) as cluster, Client(cluster) as cl:
            _run_dask(cl, to_compute, finish, outcome, progress)
    outcome.wall_time = time.perf_counter() - outcome.started
    return outcome


DASK_MISSING = "parallel runs need Dask: pip install 'samtb[sweep]'"


def dask_available() -> bool:
    """Whether :mod:`dask.distributed` can be imported (it is the optional ``sweep`` extra)."""
    import importlib.util

    return importlib.util.find_spec("distributed") is not None and importlib.util.find_spec("dask") is not None


def local_cluster(n_workers: int, **kwargs):
    """A Dask ``LocalCluster`` of ``n_workers`` single-threaded processes with one BLAS thread each."""
    from dask.distributed import LocalCluster

    opts = dict(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None,
                silence_logs=logging.CRITICAL, env=dict(THREAD_ENV))
    opts.update(kwargs)
    return LocalCluster(**opts)


def connect(address: str, timeout: str = "20s"):
    """A :class:`distributed.Client` of the running cluster at ``address``; a failure names ``scheduler``."""
    import copy

    import dask
    from dask.distributed import Client
    from distributed import client as _client_module

    saved = copy.deepcopy(dask.config.config)
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        # a Client that failed to start has already made itself the process's default client and dask's
        # scheduler: undone, or every later dask computation of the process (xarray's to_netcdf too) tries it
        dask.config.config.clear()
        dask.config.config.update(saved)
        for key, cl in list(_client_module._global_clients.items()):
            if cl.status != "running":
                _client_module._global_clients.pop(key, None)
        raise CaseError("scheduler", address, f"cannot connect to a Dask scheduler there ({one_line(exc)})") from None


def _check_workers(client):
    try:
        versions = client.run(worker_version)
    except Exception as exc:  # noqa: BLE001
        raise CaseError("scheduler", client.scheduler.address,
                        f"the workers cannot run samtb ({one_line(exc)}); install samtb {__version__} on every worker") from None
    wrong = {w: v for w, v in versions.items() if v != __version__}
    if wrong:
        w, v = next(iter(wrong.items()))
        raise CaseError("scheduler", client.scheduler.address,
                        f"worker {w} runs samtb {v}, this driver {__version__}: results would not match their keys")


def _run_dask(client, runs: list[Run], finish, outcome: Outcome, progress):
    from dask.distributed import as_completed

    futures = {}
    for run in runs:
        fut = client.submit(run_task, run.payload(), key=f"samtb-{run.analysis}-{run.hash}", pure=False)
        futures[fut.key] = (fut, run)
    try:
        for fut in as_completed([f for f, _ in futures.values()]):
            _, run = futures[fut.key]
            try:
                out = fut.result()
            except Exception as exc:  # noqa: BLE001 - lost to the infrastructure (KilledWorker, comm...)
                outcome.lost.append((run, one_line(exc)))
                if progress:
                    progress(outcome)
                continue
            finally:
                fut.release()
            if out.get("info", {}).get("samtb_version") != __version__:
                outcome.lost.append((run, f"worker runs samtb {out.get('info', {}).get('samtb_version')}"))
                continue
            finish(run, out)
    finally:
        for fut, _ in futures.values():
            if not fut.done():
                fut.cancel()


