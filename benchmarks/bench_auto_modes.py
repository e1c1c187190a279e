"""Cost and honesty of ``[model] modes = "auto"`` (issue 14; docs/model.md §8.5).

For each case: the wall time of the choice (the eigen-analyses and quasi-static solves, uncached), of the
run at the chosen size and of the run at the case's integer modes, their ratios, and the estimated errors
of the choice against the true history error max |v - v_ref| / max |v_ref| of a refined run (24 modes
for the Kane beam, 20 otherwise). Run: ``python benchmarks/bench_auto_modes.py [--quick | --examples]``
(``--quick``: only the Kane spin-up at 4 rad/s; ``--examples``: every simulation example, see
:func:`examples`). Timings on a shared machine are noisy: compare ratios from one run.
"""

from __future__ import annotations

import copy
import sys
import time
from pathlib import Path

import numpy as np

from samtb import api
from samtb.io.case import case_from_dict, read_toml

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(example: str, modes, omega=None, **model):
    data = copy.deepcopy(read_toml(EXAMPLES / example))
    data["model"]["modes"] = modes
    data["model"].update(model)
    if omega is not None:
        data["motion"]["omega"] = omega
    case = case_from_dict(data, name=example, base_dir=EXAMPLES)
    api._CHOICES.clear()                        # the cost of a fresh choice, not of the cache
    start = time.perf_counter()
    chosen = api.case_modes(case)
    choice_time = time.perf_counter() - start
    start = time.perf_counter()
    result = api.simulate(case)                 # the choice is cached now: this is the run alone
    return result, choice_time, time.perf_counter() - start


def main(quick: bool) -> None:
    cases = [("kane.toml", 4.0, 24, {})]
    if not quick:
        cases += [("kane.toml", 50.0, 24, {}), ("kane.toml", 50.0, 24, {"accuracy": 1e-3}),
                  ("fgm_wedge.toml", None, 20, {}), ("robot_arm.toml", None, 20, {}), ("slew.toml", None, 20, {})]
    run("kane.toml", 5)                          # load the compiled integrator once, outside the timings
    refs = {}
    for example, omega, ref_modes, extra in cases:
        given = {e: g for e, g, _ in EXAMPLE_CASES}[example]      # slew.toml is "auto" now
        auto, choice_time, auto_time = run(example, "auto", omega, **extra)
        fixed, _, fixed_time = run(example, given, omega)
        if (example, omega) not in refs:
            refs[example, omega] = run(example, ref_modes, omega)[0].v_tip
        ref = refs[example, omega]
        m = auto.metadata

        def err(r):
            return float(np.max(np.abs(r.v_tip - ref)) / np.max(np.abs(ref)))

        print(f"{example} omega={omega} {extra}: auto {m['modes']} modes (frequencies {m['modes_estimated_error']:.2g}, "
              f"tip response {m.get('modes_response_error', float('nan')):.2g} [static {m.get('modes_static_error', float('nan')):.2g}, phase {m.get('modes_phase_error', float('nan')):.2g}], true {err(auto):.2g}); "
              f"{given} modes true {err(fixed):.2g}; choice {choice_time:.3f} s = {choice_time / auto_time:.1%} of "
              f"its run ({auto_time:.2f} s); auto run / {given}-mode run {auto_time / fixed_time:.2f}; "
              f"(choice + auto run) / {given}-mode run {(choice_time + auto_time) / fixed_time:.2f}", flush=True)


#: the simulation examples: (file, the integer modes it had before issue 14's review of the examples, the
#: reference size of the refined run)
EXAMPLE_CASES = (("kane.toml", 5, 24), ("fgm_wedge.toml", 5, 20), ("robot_arm.toml", 3, 20), ("slew.toml", 3, 20),
                 ("slew_pd.toml", 3, 20), ("articulated_blade.toml", 6, 20), ("nrel5mw_blade.toml", 12, 24))
#: repetitions of each timed run (the fastest is kept: the others are disturbed by the machine's load)
REPEAT = 3


def examples() -> None:
    """Per simulation example: the history error of its integer modes and of auto against the refined run, what
    auto chooses, and the cost (fresh choice + run at the chosen size) / (run at the integer), fastest of
    REPEAT each, taken back to back in this process."""
    run("kane.toml", 5)                          # load the compiled integrator once, outside the timings
    print("| example | integer modes: history error | auto: modes, estimate, history error | choice [s] | "
          "run at auto [s] | run at the integer [s] | (choice + auto run) / integer run |")
    print("|---|---|---|---|---|---|---|")
    for example, given, ref_modes in EXAMPLE_CASES:
        ref = run(example, ref_modes)[0].v_tip
        fixed = [run(example, given) for _ in range(REPEAT)]
        auto = [run(example, "auto") for _ in range(REPEAT)]
        m = auto[0][0].metadata

        def err(r):
            return float(np.max(np.abs(r.v_tip - ref)) / np.max(np.abs(ref)))

        choice, auto_run = min(a[1] for a in auto), min(a[2] for a in auto)
        fixed_run = min(f[2] for f in fixed)
        print(f"| {example} | {given}: {err(fixed[0][0]):.2g} | {m['modes']}: {m['modes_response_error']:.2g}, "
              f"{err(auto[0][0]):.2g} | {choice:.3f} | {auto_run:.3f} | {fixed_run:.3f} | "
              f"{(choice + auto_run) / fixed_run:.2f} |", flush=True)


if __name__ == "__main__":
    if "--examples" in sys.argv[1:]:
        examples()
    else:
        main("--quick" in sys.argv[1:])
