"""Cost and honesty of ``[model] modes = "auto"`` (issue 14; docs/model.md §8.5).

For each case: the wall time of the choice (the eigen-analyses and quasi-static solves, uncached), of the
run at the chosen size and of the run at the case's integer modes, their ratios, and the estimated errors
of the choice against the true history error max |v - v_ref| / max |v_ref| of a refined run (24 modes
for the Kane beam, 20 otherwise). Run: ``python benchmarks/bench_auto_modes.py [--quick | --examples]``
(``--quick``: only the Kane spin-up at 4 rad/s; ``--examples``: every simulation example, see
:func:`examples`; ``--cli``: the command a user runs, ``samtb simulate``, end to end, see :func:`cli`). Timings on
a shared machine are noisy: compare ratios from one run. ``--sweep``: one case of a sweep whose cases each need their
own choice (:func:`sweep`).
"""

from __future__ import annotations

import copy
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from samtb import api
from samtb.analysis import aposteriori, convergence
from samtb.model import bases, quadrature
from samtb.io.case import case_from_dict, read_toml

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(example: str, modes, omega=None, check=True, **model):
    case_ = case(example, modes, omega, check, **model)
    _clear()                                    # the cost of a fresh choice and fresh models, as in a new process
    start = time.perf_counter()
    api.case_modes(case_)
    choice_time = time.perf_counter() - start
    start = time.perf_counter()
    result = api.simulate(case_)                # the choice is cached now: this is the run alone
    run_time = time.perf_counter() - start
    _clear()                                    # and the whole call, as `samtb simulate` makes it
    start = time.perf_counter()
    api.simulate(case_)
    return result, choice_time, run_time, time.perf_counter() - start


def _clear() -> None:
    """Forget the choices, models and rules made so far: the state of a new process."""
    api._CHOICES.clear()
    api._MODELS.clear()
    api._SAMPLES.clear()
    convergence._ANALYSES.clear()
    bases._AT.clear()
    quadrature._gauss_elements.cache_clear()
    aposteriori._NUMPY_SECONDS[0] = 0.0        # a new process has spent nothing on numpy checks


def main(quick: bool) -> None:
    cases = [("kane.toml", 4.0, 24, {})]
    if not quick:
        cases += [("kane.toml", 50.0, 24, {}), ("kane.toml", 50.0, 24, {"accuracy": 1e-3}),
                  ("fgm_wedge.toml", None, 20, {}), ("robot_arm.toml", None, 20, {}), ("slew.toml", None, 20, {})]
    run("kane.toml", 5)                          # load the compiled integrator once, outside the timings
    refs = {}
    for example, omega, ref_modes, extra in cases:
        given = {e: g for e, g, _ in EXAMPLE_CASES}[example]      # slew.toml is "auto" now
        auto, choice_time, auto_time, _ = run(example, "auto", omega, **extra)
        fixed, _, fixed_time, _ = run(example, given, omega)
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
                 ("slew_pd.toml", 3, 20), ("articulated_blade.toml", 6, 20), ("nrel5mw_blade.toml", 12, 40))
#: repetitions of each timed run (the fastest is kept: the others are disturbed by the machine's load)
REPEAT = 5


def _bytecode() -> None:
    """Compile samtb's sources to bytecode, as ``pip install`` leaves them: a machine that sets
    PYTHONDONTWRITEBYTECODE would otherwise compile every module a call imports (the automatic choice's
    analysis modules: ~9 ms) in every new process, which no installed copy does."""
    import compileall

    import samtb

    compileall.compile_dir(str(Path(samtb.__file__).parent), quiet=1)


def sweep(count: int = 12) -> None:
    """Per simulation example: the mean wall time of one case in a sweep of ``count`` cases run one after the other
    in one process whose compiled engine is loaded, each case with its own choice (the cases differ in their
    simulated duration, by 1 % each: a setting the choice reads), ``"auto"`` over the example's integer; fastest
    of REPEAT sweeps each, interleaved, each in a new process. The after-run check's kernels load when the
    process's numpy checks have paid for them (:data:`samtb.analysis.aposteriori.KERNEL_LOAD_SECONDS`), as in
    a sweep's worker."""
    import subprocess

    _bytecode()
    code = ("import sys, time, copy; sys.path.insert(0, %r); import bench_auto_modes as b; from samtb import api; "
            "from samtb.io.case import case_from_dict, read_toml; b.run('kane.toml', 5); b._clear(); "
            "base = read_toml(b.EXAMPLES / %r); cases = []\n"
            "for k in range(%d):\n"
            "    d = copy.deepcopy(base); d['model']['modes'] = %r\n"
            "    if d['model']['modes'] != 'auto': d['model'].pop('accuracy', None)\n"
            "    d['simulation']['duration'] = float(d['simulation']['duration']) * (1 + 0.01 * k)\n"
            "    cases.append(case_from_dict(d, name=%r, base_dir=b.EXAMPLES))\n"
            "t = time.perf_counter()\n"
            "for c in cases: api.simulate(c)\n"
            "print((time.perf_counter() - t) / len(cases))")
    print(f"| example | auto: one case of a sweep [s] | integer [s] | auto / integer |")
    print("|---|---|---|---|")
    for example, given, _ in EXAMPLE_CASES:
        times = {"auto": [], given: []}
        for _ in range(REPEAT):
            for modes in times:
                out = subprocess.run([sys.executable, "-c", code % (str(Path(__file__).parent), example, count, modes,
                                                                     example)],
                                     capture_output=True, text=True)
                if out.returncode:
                    raise SystemExit(f"{example} at {modes} modes failed:\n{out.stderr}")
                times[modes].append(float(out.stdout.split()[-1]))
        auto, fixed = min(times["auto"]), min(times[given])
        print(f"| {example} | {auto:.3f} | {fixed:.3f} | {auto / fixed:.2f} |", flush=True)


def _fresh_call(example: str, modes) -> float:
    """The wall time [s] of one ``api.simulate`` call of ``example`` at ``modes`` in a new Python process whose
    compiled engine is loaded (by a 5-mode Kane run first, as in :func:`examples`) and nothing else: the choice,
    the models, the rules and the after-run check's kernels as a first call of a session finds them."""
    import subprocess

    code = ("import sys, time; sys.path.insert(0, %r); import bench_auto_modes as b; from samtb import api; "
            "b.run('kane.toml', 5); case = b.case(%r, %r); b._clear(); t = time.perf_counter(); api.simulate(case); "
            "print(time.perf_counter() - t)") % (str(Path(__file__).parent), example, modes)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return float(out.stdout.split()[-1])


def case(example: str, modes, omega=None, check=True, **model):
    """The example case at ``modes`` (``omega``: the motion's; ``model``: more [model] keys)."""
    data = copy.deepcopy(read_toml(EXAMPLES / example))
    data["model"]["modes"] = modes
    if modes != "auto":
        data["model"].pop("accuracy", None)    # an example's accuracy is its automatic choice's
    data["model"].update(model)
    if modes == "auto":
        data["model"]["check"] = check
    if omega is not None:
        data["motion"]["omega"] = omega
    return case_from_dict(data, name=example, base_dir=EXAMPLES)


def examples() -> None:
    """Per simulation example: the history error of its integer modes and of auto against the refined run, what
    auto chooses, and the cost: one ``api.simulate`` call of the case with ``"auto"`` (choice, run, after-run
    check) over one call with the example's integer, each the first call of a new process with the compiled
    engine loaded (:func:`_fresh_call`), fastest of REPEAT each, interleaved; beside it, in this process from a
    fresh state (no cached choice, model or rule: :func:`_clear`), the choice alone and the check alone (the
    auto run with ``check = true`` minus the run with ``check = false``, over the latter)."""
    _bytecode()
    run("kane.toml", 5)                          # load the compiled integrator once, outside the timings
    print("| example | integer modes: history error | auto: modes, estimate, history error | choice [s] | "
          "auto: simulate [s] | integer: simulate [s] | auto / integer | check / run |")
    print("|---|---|---|---|---|---|---|---|")
    for example, given, ref_modes in EXAMPLE_CASES:
        ref = run(example, ref_modes)[0].v_tip
        fixed, auto, unchecked, calls = [], [], [], {"auto": [], given: []}
        for _ in range(REPEAT):      # interleaved, so that a drift of the machine's speed hits all alike
            fixed.append(run(example, given))
            auto.append(run(example, "auto"))
            unchecked.append(run(example, "auto", check=False)[2])
            for modes in calls:
                calls[modes].append(_fresh_call(example, modes))
        unchecked = min(unchecked)
        m = auto[0][0].metadata

        def err(r):
            return float(np.max(np.abs(r.v_tip - ref)) / np.max(np.abs(ref)))

        choice, auto_run = min(a[1] for a in auto), min(a[2] for a in auto)
        auto_call, fixed_call = min(calls["auto"]), min(calls[given])
        print(f"| {example} | {given}: {err(fixed[0][0]):.2g} | {m['modes']}: {m['modes_response_error']:.2g}, "
              f"{err(auto[0][0]):.2g} | {choice:.3f} | {auto_call:.3f} | {fixed_call:.3f} | "
              f"{auto_call / fixed_call:.2f} | {max(auto_run - unchecked, 0.0) / unchecked:.0%} |", flush=True)


def _with_modes(text: str, modes) -> str:
    """The case file ``text`` with its ``[model] modes`` line set to ``modes`` (added when it has none)."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "[model]")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")), len(lines))
    value = f'modes = "{modes}"' if modes == "auto" else f"modes = {modes}"
    keys = [lines[i].split("=")[0].strip() for i in range(start + 1, end)]
    if modes != "auto" and "accuracy" in keys:      # an example's accuracy is its automatic choice's
        lines[start + 1 + keys.index("accuracy")] = ""
    if "modes" in keys:
        lines[start + 1 + keys.index("modes")] = value
    else:
        lines.insert(start + 1, value)
    out = "\n".join(lines) + "\n"
    assert tomllib.loads(out)["model"]["modes"] == modes, modes
    return out


def cli() -> None:
    """Per simulation example: the wall time of ``samtb simulate CASE -o CASE.csv --no-plot`` in a new process
    (start-up, reading the case, the choice, the run, the after-run check, writing the CSV) with ``"auto"`` over
    the same with the example's integer modes, fastest of REPEAT each, interleaved. The case files are the
    examples with only ``[model] modes`` set, in a temporary directory beside their property tables."""
    import shutil
    import subprocess
    import tempfile

    _bytecode()
    print("| example | auto: samtb simulate [s] | integer: samtb simulate [s] | auto / integer |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for csv in EXAMPLES.glob("*.csv"):
            shutil.copy(csv, tmp)
        for example, given, _ in EXAMPLE_CASES:
            paths = {}
            for modes in ("auto", given):
                paths[modes] = Path(tmp) / f"{Path(example).stem}_{modes}.toml"
                paths[modes].write_text(_with_modes((EXAMPLES / example).read_text(), modes))
            times = {m: [] for m in paths}
            for _ in range(REPEAT):
                for modes, path in paths.items():
                    start = time.perf_counter()
                    subprocess.run(["samtb", "simulate", str(path), "-o", str(path.with_suffix(".csv")), "--no-plot",
                                    "-q"], check=True, capture_output=True)
                    times[modes].append(time.perf_counter() - start)
            auto, fixed = min(times["auto"]), min(times[given])
            print(f"| {example} | {auto:.2f} | {fixed:.2f} | {auto / fixed:.2f} |", flush=True)


if __name__ == "__main__":
    if "--cli" in sys.argv[1:]:
        cli()
    elif "--sweep" in sys.argv[1:]:
        sweep()
    elif "--examples" in sys.argv[1:]:
        examples()
    else:
        main("--quick" in sys.argv[1:])
