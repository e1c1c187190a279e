"""Honesty of the after-run check (docs/model.md §8.5 "After the run"; VALIDATION.md).

For each row of the table in docs/model.md §8.5: the a-posteriori estimate of a run of N modes
(:func:`samtb.analysis.aposteriori.residual_check`, checked against N' = ``next_size(N)``) against the true
history error max_t |v_N - v_ref| / max_t |v_ref| of a refined run at the same tolerance, their ratio (honest:
within [1/3, 3]) and the check's wall time: sampling for the lowest N' frequency (``vibration=None``, as the
tests call it), and, column "auto", for the vibration frequency the ``modes = "auto"`` choice of the case
gives (``ModeChoice.vibration_frequency``, as ``api.simulate`` calls it; the same when the choice knows none). Run: ``python benchmarks/bench_aposteriori_honesty.py [ROW ...] [--cache DIR]``
(ROW: a row's name, default all; ``--cache``: keep the runs there as pickles, so a second call re-checks only).
Most of the wall time is the refined references (the Kane 50 rad/s one at 24 modes longest).
"""

from __future__ import annotations

import copy
import hashlib
import math
import pickle
import sys
import time
from pathlib import Path

import numpy as np

from samtb import api
from samtb.analysis.aposteriori import residual_check
from samtb.analysis.convergence import smooth_model
from samtb.io.case import case_from_dict, read_toml

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: name: (example, sizes checked, reference size, table overrides); rtol 1e-10 unless [simulation] sets it
ROWS = {
    "kane-4-15s": ("kane.toml", (4, 5, 6), 12, {"simulation": {"duration": 15.0}}),
    "kane-4-8s": ("kane.toml", (4,), 10, {"simulation": {"duration": 8.0, "rtol": 1e-9}}),
    "robot-arm": ("robot_arm.toml", (4,), 10, {"simulation": {"duration": 3.0}}),
    "hinged": ("articulated_blade.toml", (4,), 16, {}),
    "nrel": ("nrel5mw_blade.toml", (8, 12), 24, {"simulation": {"rtol": None}}),
    "kane-20": ("kane.toml", (6, 8), 20, {"motion": {"omega": 20.0}, "simulation": {"rtol": 1e-6}}),
    "kane-50": ("kane.toml", (10, 12), 24, {"motion": {"omega": 50.0}, "simulation": {"rtol": 1e-6}}),
    "slew": ("slew.toml", (4, 5), 16, {"simulation": {"rtol": 1e-6}}),
}


def case(example, modes, tables):
    """The example at ``modes`` with the row's tables (an rtol of None keeps the example's own)."""
    data = copy.deepcopy(read_toml(EXAMPLES / example))
    data["model"]["modes"] = modes
    if modes != "auto":
        data["model"].pop("accuracy", None)    # an example's accuracy is its automatic choice's
    data["simulation"]["rtol"] = 1e-10
    for table, values in tables.items():
        data.setdefault(table, {}).update(values)
    if data["simulation"]["rtol"] is None:
        del data["simulation"]["rtol"]
    return case_from_dict(data, name=example, base_dir=EXAMPLES)


def simulate(example, modes, tables, cache):
    """The run (from ``cache``, a directory or None, when it is there)."""
    path = None if cache is None else Path(cache) / f"{example}-{modes}-{hashlib.sha1(repr(sorted(tables.items())).encode()).hexdigest()[:10]}.pkl"
    if path is not None and path.exists():
        return pickle.loads(path.read_bytes())
    result = api.simulate(case(example, modes, tables))
    if path is not None:
        path.write_bytes(pickle.dumps(result))
    return result


def row(name, cache=None):
    """[(modes, check size, estimate, true, check's wall time, estimate "auto")] of a row of :data:`ROWS`."""
    example, sizes, ref_modes, tables = ROWS[name]
    ref = simulate(example, ref_modes, tables, cache).v_tip
    vibration = api.case_modes(case(example, "auto", tables)).choice.vibration_frequency
    out = []
    for modes in sizes:
        run = simulate(example, modes, tables, cache)
        c = case(example, modes, tables)
        true = float(np.max(np.abs(run.v_tip - ref)) / np.max(np.abs(ref)))
        checks = [residual_check(run, lambda o: api._build(c, o), c.options, smooth=smooth_model(c.beam, c.point_masses),
                                 vibration=vib) for vib in (None, vibration if math.isfinite(vibration) else None)]
        out.append((modes, checks[0].check_size, checks[0].error, true, checks[0].wall_time, checks[1].error))
    return out


def main(argv):
    cache = None
    if "--cache" in argv:
        i = argv.index("--cache")
        cache = argv[i + 1]
        Path(cache).mkdir(parents=True, exist_ok=True)
        argv = argv[:i] + argv[i + 2:]
    names = argv or list(ROWS)
    print(f"{'row':12s} {'modes':>5s} {'vs':>3s} {'estimate':>10s} {'true':>10s} {'ratio':>6s} {'check ms':>9s} "
          f"{'auto':>10s} {'ratio':>6s}")
    for name in names:
        start = time.perf_counter()
        for modes, big, est, true, wall, auto in row(name, cache):
            flag = "" if 1 / 3 <= min(est, auto) / true and max(est, auto) / true <= 3 else "  not honest"
            print(f"{name:12s} {modes:5d} {big:3d} {est:10.3g} {true:10.3g} {est / true:6.2f} {1e3 * wall:9.1f} "
                  f"{auto:10.3g} {auto / true:6.2f}{flag}", flush=True)
        print(f"# {name}: {time.perf_counter() - start:.0f} s", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
