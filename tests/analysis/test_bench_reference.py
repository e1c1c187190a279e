"""The cached reference histories of benchmarks/bench_exudyn_curve.py are converged and agree.

The benchmark's errors are measured against benchmarks/exudyn_curve_reference.csv (computed once by
``python benchmarks/bench_exudyn_curve.py --make-reference``); this test re-checks that cache without running
either code (it reads the CSV: well under a second):

* Kane spin-up at omega0 = 4 and 10 rad/s: samtb at 24 modes, rtol 1e-9 against Exudyn's quadratic element at
  32 elements / 0.25 ms, an independent geometrically exact beam (refinement changes 1.2e-6 and 8.3e-6).
  Tolerance 1e-5 of the peak: 3x the worst measured (3.1e-6); a 0.5 % centrifugal-stiffening error moves
  v_tip by ~6.5e-4 at omega0 = 4 (VALIDATION.md, the crosscheck rows), far above it.
* graded wedge (Fig. 5 section (2), rotary inertia): Exudyn's 8/16/32-element sequence at 1 ms converges at
  second order in the element size (constant element-averaged properties: a midpoint rule of the graded
  stiffness and mass), observed 2.02; its Richardson extrapolation lies 5.4e-5 of the peak from samtb at 12
  modes, rtol 1e-9, against 2.8e-3 for the finest level. Tolerances: order 2 +- 0.15, extrapolation 1.5e-4
  (3x measured), which still needs the extrapolation to close 95 % of the finest level's gap.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import bench_exudyn_curve as bench  # noqa: E402  (benchmarks/ is not a package)


@pytest.fixture(scope="module")
def ref():
    return bench.load_reference(bench.REFERENCE_FILE)


@pytest.mark.parametrize("key", ["kane4", "kane10"])
def test_kane_reference_samtb_matches_exudyn(ref, key):
    finest = bench.exudyn_column(key, *bench.ref_levels(key)[-1])
    assert bench.error(ref[bench.column(key, "samtb")], ref[finest]) < 1e-5


def test_wedge_exudyn_sequence_extrapolates_to_samtb(ref):
    seq = [ref[bench.exudyn_column("wedge", ne, dt)] for ne, dt in bench.ref_levels("wedge")]
    order, extrapolated = bench.richardson(seq, bench.DURATION)
    samtb = ref[bench.column("wedge", "samtb")]
    assert abs(order - 2.0) < 0.15
    assert bench.error(extrapolated, samtb) < 1.5e-4
    assert bench.error(seq[-1], samtb) > 1e-3        # the finest level alone is not converged


def test_richardson_recovers_a_synthetic_order():
    """v_h = v* + C h^p with p = 1.5: the observed order and v* are recovered to rounding."""
    t = bench.output_times(bench.DURATION, bench.OUTPUT_STEP)
    exact, shape = np.sin(t), np.cos(3 * t)
    seq = [exact + 0.1 * h ** 1.5 * shape for h in (1.0, 0.5, 0.25)]
    order, extrapolated = bench.richardson(seq, bench.DURATION)
    assert order == pytest.approx(1.5, abs=1e-12)
    assert np.max(np.abs(extrapolated - exact)) < 1e-12
