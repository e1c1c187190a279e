"""Throughput of ``samtb sweep``: cases per second with 1 and 2 workers, and the parallel efficiency.

Usage::

    python benchmarks/bench_sweep.py [--study examples/study_small.toml] [--repeat 3] [--workers 1,2]

For every worker count it starts a Dask ``LocalCluster`` of single-threaded
processes (what ``samtb sweep --workers N`` does), warms each worker up with one
throw-away case (imports, numba's cached kernels), then runs the whole study into
a fresh, empty store and times it from the first submission to the last stored
result. It also times the in-process serial executor (``--workers 1`` of the
CLI) and the cluster start-up. Parallel efficiency is

    E(N) = rate(N) / (N * rate(1))       (rates of warm LocalClusters)

With only 9 cases, 2 workers are also limited by the tail (the last case runs
alone): the ideal is 9 / (2 * 5) = 0.9 when every case costs the same. The
machine's load average is printed before and after: other processes on the
cores make the numbers smaller and noisier. *Utilisation* is the CPU time of the
runs divided by (workers x wall time): well below 1, the workers did not get
their cores (or waited on the driver).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _run(plan, executor, workers=1, **kw):
    """(cases/s, utilisation): utilisation = CPU seconds of the runs / (workers x wall seconds)."""
    from samtb.sweep import CaseStore, execute

    cpu = []
    directory = tempfile.mkdtemp(prefix="bench-sweep-")
    try:
        outcome = execute(plan, CaseStore(directory), workers=workers,
                          on_record=lambda rec, _: cpu.append(rec.info.get("cpu_time", 0.0)), **kw)
    finally:
        shutil.rmtree(directory, ignore_errors=True)
    assert outcome.computed == len(plan.runs) and not outcome.lost, outcome
    return outcome.computed / outcome.wall_time, sum(cpu) / (workers * outcome.wall_time)


def _warm_up(client, plan, n_workers):
    from samtb.sweep import run_task

    payload = plan.runs[0].payload()
    workers = list(client.scheduler_info()["workers"])
    futures = [client.submit(run_task, payload, key=f"warm-{i}", workers=[w], pure=False)
               for i, w in enumerate(workers[:n_workers])]
    client.gather(futures)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--study", default=str(REPO / "examples" / "study_small.toml"))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--workers", default="1,2")
    args = parser.parse_args(argv)

    from dask.distributed import Client
    from threadpoolctl import threadpool_limits

    from samtb import __version__
    from samtb.sweep import load_study, local_cluster, run_task

    counts = [int(n) for n in args.workers.split(",")]
    plan = load_study(args.study).plan()
    n_cases = len(plan.runs)
    print(f"samtb {__version__}, study {args.study}: {n_cases} runs, {os.cpu_count()} cores, "
          f"load average before {os.getloadavg()[0]:.2f}")

    with threadpool_limits(1):                                 # as run_task itself does
        run_task(plan.runs[0].payload())                       # warm this process up too
    runs = [_run(plan, "serial", workers=1) for _ in range(args.repeat)]
    serial = [r for r, _ in runs]
    print(f"{'in-process serial':<28}{statistics.median(serial):8.3f} cases/s   (runs: "
          + ", ".join(f"{r:.3f}" for r in serial) + f"; utilisation {statistics.median(u for _, u in runs):.2f})")

    rates = {}
    for n in counts:
        t0 = time.perf_counter()
        with local_cluster(n) as cluster, Client(cluster) as client:
            client.wait_for_workers(n)
            startup = time.perf_counter() - t0
            _warm_up(client, plan, n)
            runs = [_run(plan, "dask", workers=n, client=client) for _ in range(args.repeat)]
        rates[n] = statistics.median(r for r, _ in runs)
        print(f"{f'LocalCluster, {n} worker(s)':<28}{rates[n]:8.3f} cases/s   (runs: "
              + ", ".join(f"{r:.3f}" for r, _ in runs) + f"; utilisation {statistics.median(u for _, u in runs):.2f}; "
              f"cluster start-up {startup:.2f} s)")

    if 1 in rates:
        for n in counts:
            if n > 1:
                eff = rates[n] / (n * rates[1])
                ideal = n_cases / (n * -(-n_cases // n))
                print(f"parallel efficiency E({n}) = {eff:.2f}  (vs 1-worker cluster; ideal for {n_cases} equal "
                      f"cases {ideal:.2f}); speed-up over in-process serial {rates[n] / statistics.median(serial):.2f}x")
    print(f"load average after {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
