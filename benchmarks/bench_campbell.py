"""Benchmark: a 100-speed Campbell diagram of 6 modes, coupled model, 10 modes per field.

    .venv/bin/python benchmarks/bench_campbell.py [--repeat 5]

Reports the median wall time of :func:`samtb.analysis.campbell.campbell` (steady states, linearisation, gyroscopic
eigen-solutions, MAC tracking, events; with and without the root refinement of critical speeds) for the
uniform beam of slenderness 70 (Euler–Bernoulli, 20 coordinates) and the Kane beam (Timoshenko, shear
condensed, 21 coordinates), and of the bending-only problem for comparison. Not a test: timings depend on
the machine.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from samtb.analysis.campbell import campbell
from samtb.io.case import case_from_dict, load_case


def timed(fn, repeat):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out), min(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    uniform = case_from_dict({"dimensionless": {"slenderness": 70.0, "speeds": [10.0]},
                              "model": {"theory": "euler-bernoulli", "modes": 10}}, "uniform-S70")
    kane = load_case("examples/kane.toml")
    kane = kane.__class__(**{**kane.__dict__, "options": kane.options.__class__(
        **{**kane.options.__dict__, "modes": 10})})
    cases = [
        ("uniform S=70, EB, coupled", uniform, "coupled", np.linspace(0.0, 10.0, 100)),
        ("Kane beam, Timoshenko, coupled", kane, "coupled", np.linspace(0.0, 20.0, 100)),
        ("uniform S=70, EB, bending only", uniform, "bending", np.linspace(0.0, 10.0, 100)),
    ]
    print(f"{'case':36s} {'refine':>6s} {'median [s]':>11s} {'best [s]':>9s}")
    for label, case, model, speeds in cases:
        campbell(case, model=model, count=6, speeds=speeds[:3], refine=False)       # warm-up (imports, caches)
        for refine in (False, True):
            med, best = timed(lambda: campbell(case, model=model, count=6, speeds=speeds, refine=refine),
                              args.repeat)
            print(f"{label:36s} {str(refine):>6s} {med:11.3f} {best:9.3f}")


if __name__ == "__main__":
    main()
