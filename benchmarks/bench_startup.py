"""First run after a fresh installation, and warm start-up (issue 12 goals 3 and 6).

Run:  python benchmarks/bench_startup.py [--keep DIR] [--repeats 3]

In one command, on this checkout: a fresh virtual environment in a temporary directory, ``pip install .``
of the checkout (timed), then in a scratch directory

1. the first ``samtb simulate examples/kane.toml`` (wall time; goal 3: within 5 s — the compiled engine is not
   compiled yet, so the run takes the scipy engine and starts the background compile, which the summary says);
2. the wait for the background compile (``python -m samtb.solve.warm``'s marker file, its log's time);
3. ``--repeats`` warm runs each of ``samtb simulate examples/kane.toml`` with the PNG (the default) and with
   ``--no-plot``, interleaved, and ``samtb --help`` (goal 6: within 1 s of wall time beyond the simulation);
   each warm run's solver time is read from its summary line.

Wall times are those of the whole command as a user sees it (``subprocess`` from here). Run it on an idle
machine: under load the times, and whether the PNG worker is used (``samtb.io.plot_worker``), change.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOLVER = re.compile(r"^solver .*?, ([0-9.]+) s$", re.M)


def timed(cmd, cwd, env) -> tuple[float, str]:
    start = time.perf_counter()
    run = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if run.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed ({run.returncode}):\n{run.stderr}")
    return wall, run.stdout + run.stderr


def solver_time(text: str) -> float:
    match = SOLVER.search(text)
    return float(match.group(1)) if match else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keep", type=Path, default=None, help="build the venv here and keep it (default: a temp dir)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--compile-timeout", type=float, default=600.0, help="[s] to wait for the background compile")
    args = parser.parse_args()
    base = args.keep or Path(tempfile.mkdtemp(prefix="samtb-startup-"))
    base.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "SAMTB_NO_BACKGROUND_COMPILE")}
    try:
        venv = base / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        python, samtb = venv / "bin" / "python", venv / "bin" / "samtb"
        install, _ = timed([python, "-m", "pip", "install", "-q", str(ROOT)], base, env)
        work = base / "work"
        work.mkdir(exist_ok=True)
        case = str(ROOT / "examples" / "kane.toml")
        first, text = timed([samtb, "simulate", case, "-o", "first.csv"], work, env)
        engine = next((line for line in text.splitlines() if line.startswith("engine")), "engine  (compiled)")
        print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; python {sys.version.split()[0]}")
        print(f"pip install .                      {install:6.2f} s")
        print(f"first samtb simulate kane.toml     {first:6.2f} s   (goal 3: <= 5 s)  solver {solver_time(text):.2f} s")
        print(f"  {engine.strip()[:110]}")
        # the background compile's log ends with "done in ... s" after it wrote its marker (samtb.solve.warm);
        # wait for that line, then for its process to exit, so that no warm run shares a core with it
        cache = next((venv / "lib").glob("python*/site-packages/samtb/solve/__pycache__"), None)
        log = cache / "samtb-background-compile.log" if cache is not None else None
        start, done = time.perf_counter(), None
        while log is not None and done is None:
            if time.perf_counter() - start > args.compile_timeout:
                raise SystemExit("the background compile did not finish")
            time.sleep(1.0)
            done = re.search(r"done in ([0-9.]+) s", log.read_text()) if log.exists() else None
        while subprocess.run(["pgrep", "-f", f"{venv}/bin/python.*samtb.solve.warm"], capture_output=True).returncode == 0:
            time.sleep(0.5)
        print(f"background compile                 {float(done.group(1)) if done else float('nan'):6.2f} s")
        rows = {"png": [], "no-plot": []}
        solver = []
        for _ in range(args.repeats):
            wall, text = timed([samtb, "simulate", case, "-o", "warm.csv"], work, env)
            rows["png"].append(wall)
            solver.append(solver_time(text))
            wall, text = timed([samtb, "simulate", case, "-o", "warm.csv", "--no-plot"], work, env)
            rows["no-plot"].append(wall)
            solver.append(solver_time(text))
        helps = [timed([samtb, "--help"], work, env)[0] for _ in range(args.repeats)]
        s = statistics.median(solver)
        for name, walls in rows.items():
            m = statistics.median(walls)
            print(f"warm simulate ({name:7s})          {m:6.2f} s median of {' / '.join(f'{w:.2f}' for w in walls)}"
                  f"   beyond the solver {m - s:.2f} s (goal 6: <= 1 s)")
        print(f"solver line (median)               {s:6.2f} s")
        print(f"samtb --help                       {statistics.median(helps):6.2f} s")
    finally:
        if args.keep is None:
            shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
