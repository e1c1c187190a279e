"""Cost of one compiled right-hand side against a flop bound, and the derived outputs' share of a run.

Run:  python benchmarks/bench_rhs.py [--quick]

Everything is measured in this one process (Kane beam, examples/kane.toml, prescribed spin-up, Timoshenko,
no rotary inertia, default basis and quadrature):

1. Per call of ``samtb.solve.kernels.rhs`` (mass matrix from the quadrature, bias, stiffness, the SPD solve),
   called ``REPS`` times from a compiled (numba) loop, as the compiled Radau integrator calls it through its
   function pointer: no Python call or argument unboxing is included. Modes 3, 5, 8, 10 per field.
2. The flop count of one call (the formula is :func:`rhs_flops`) and two bounds: the count at the rate of
   a compiled dot-product loop on L1-resident vectors (``numba_dot_rate``, vectorised: the SIMD rate a
   compiled loop can reach), and at the DGEMM rate of numpy's BLAS (``dgemm_rate``, the machine's peak; no small kernel
   reaches it). Both rates are measured in this run.
3. The derived outputs (``kernels.outputs``: torque, root loads, energies at the 3001 output times) as a share
   of ``simulate_model`` (model built before; compilation excluded by a warm-up run), at rtol 1e-4 and 1e-6.

Every time is taken twice: wall time (``perf_counter``) and CPU time (``thread_time`` for the single-threaded
compiled loops, ``process_time`` for a run, whose integration runs in a worker thread). On a machine shared with
other jobs the wall times grow with the load (a preempted loop keeps its clock running) while the CPU times stay
near the idle wall times: the ratios to the bound use the CPU times, which measure what this script says under
load too.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from samtb import Beam, Homogeneous, Hub, ModelOptions, SpinUp, TaperedSection, build_model, simulate_model  # noqa: E402
from samtb.solve import kernels  # noqa: E402

BEAM = Beam(8.0, TaperedSection(7.297e-5, 8.219e-9), Homogeneous(2767.0, 6.895e10, 0.3), 0.8333333333)
MOTION = SpinUp(4.0, 15.0)
MODES = (3, 5, 8, 10)
TRIG = 20        # flops charged for one cos + sin pair (the libm calls cost more; generous to the bound)


def _timed(fn, *a):
    """(wall, CPU) seconds of ``fn(*a)``; CPU = this thread's (compiled loops run in it)."""
    w, c = time.perf_counter(), time.thread_time()
    fn(*a)
    return time.perf_counter() - w, time.thread_time() - c


@njit
def _rhs_loop(t, y, args, reps):
    s = 0.0
    for _ in range(reps):
        s += kernels.rhs(t, y, args)[-1]
    return s


@njit(fastmath=True)
def _dot_loop(a, b, reps):
    s = 0.0
    for _ in range(reps):
        acc = 0.0
        for i in range(a.size):
            acc += a[i] * b[i]
        s += acc
        a[0] += 1e-300 * acc      # a data dependence: the loop cannot be hoisted
    return s


def numba_dot_rate() -> float:
    """GFLOP/s of a compiled, vectorised (fastmath: reassociated) dot-product loop on two 512-element vectors
    (L1 resident): the SIMD multiply-add rate the machine gives compiled loops."""
    a, b = np.ones(512), np.ones(512)
    _dot_loop(a, b, 10)
    reps = 200_000
    best = min(_timed(_dot_loop, a, b, reps)[1] for _ in range(5))   # CPU time, as the right-hand sides
    return 2 * a.size * reps / best / 1e9


def dgemm_rate() -> float:
    a = np.random.default_rng(0).standard_normal((800, 800))
    a @ a
    best = np.inf
    for _ in range(5):
        t = time.perf_counter()
        a @ a
        best = min(best, time.perf_counter() - t)
    return 2 * 800**3 / best / 1e9


def rhs_flops(model, args) -> int:
    r"""Flops of one prescribed-motion, unloaded ``kernels.rhs`` call, counted from ``_assemble``'s loops.

    m = nodes (elements x points), p = points per element, nt = n_alpha + n_epsilon, k = 4 + 2 nt columns
    of the integrand g, n = flexible coordinates:

    * fields and their rates at the nodes: 4 nt per node; integrands: TRIG + 16 per node; g's 2 nt
      Jacobian columns: 2 nt per node                                     -> m (6 nt + TRIG + 16)
    * the cumulative quadrature (p x p block times p x k, plus the running offset) -> 2 m k (p + 1)
    * node velocities J qdot: 4 nt per node                                -> 4 m nt
    * mass matrix (upper triangle, 4 flops per pair) and bias              -> m (2 nt (nt + 1) + 11 nt + 18)
      (the upper triangle is what the equations need: the kernel sums full rows, twice that, as it is faster)
    * stiffness product K q: 2 n^2; right-hand side: 2 n; Cholesky n^3/3 + n^2/2; two triangular solves 2 n^2
    """
    m = model.node_mass.size
    p = args.weights.shape[1]
    nt = model.n_translational
    n = model.n
    k = 4 + 2 * nt
    return int(m * (6 * nt + TRIG + 16) + 2 * m * k * (p + 1) + 4 * m * nt
               + m * (2 * nt * (nt + 1) + 11 * nt + 18) + 2 * n * n + 2 * n + n**3 / 3 + n * n / 2 + 2 * n * n)


def rhs_table(reps: int):
    rows = []
    for modes in MODES:
        model = build_model(BEAM, Hub(), ModelOptions(modes=modes))
        args = kernels.pack(model, MOTION)
        y = 1e-3 * np.ones(2 * model.n)
        _rhs_loop(1.0, y, args, 10)           # compile (first size only) and warm up
        walls, cpus = [], []
        for _ in range(5):
            wall, cpu = _timed(_rhs_loop, 1.0, y, args, reps)
            walls.append(wall / reps)
            cpus.append(cpu / reps)
        rows.append((modes, model.n, model.node_mass.size, min(cpus), statistics.median(cpus), min(walls),
                     rhs_flops(model, args)))
    return rows


def outputs_share(repeats: int, rtol: float = 1e-6):
    """(solve wall, outputs, total, outputs CPU, total CPU) times [s] of examples/kane.toml's run (5 modes,
    30 s, 0.01 s output step) at ``rtol``, medians, and the sample count; CPU = the process's."""
    from samtb.solve.integrate import Tolerances, _outputs

    model = build_model(BEAM, Hub(), ModelOptions(modes=5))
    tol = Tolerances(rtol=rtol)
    simulate_model(model, MOTION, 30.0, 0.01, tolerances=tol)             # warm-up
    solve, outs, total, outs_cpu, total_cpu = [], [], [], [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        r = simulate_model(model, MOTION, 30.0, 0.01, tolerances=tol)
        total.append(time.perf_counter() - t)
        total_cpu.append(time.process_time() - c)
        solve.append(r.stats.wall_time)
        states = np.hstack([r.q, r.q_dot])
        t, c = time.perf_counter(), time.process_time()
        _outputs(model, MOTION, r.t, states)
        outs.append(time.perf_counter() - t)
        outs_cpu.append(time.process_time() - c)
    med = statistics.median
    return med(solve), med(outs), med(total), med(outs_cpu), med(total_cpu), r.t.size


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer calls and repeats")
    args = parser.parse_args()
    reps = 20_000 if args.quick else 200_000
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; numpy {np.__version__}")
    dot, gemm = numba_dot_rate(), dgemm_rate()
    print(f"measured rates: compiled dot loop {dot:.2f} GFLOP/s, numpy DGEMM {gemm:.1f} GFLOP/s")
    rows = rhs_table(reps)
    print(f"\n1. One kernels.rhs call from a compiled loop ({reps} calls, CPU time best / median of 5; wall best)")
    print(f"{'modes':>5s} {'coords':>6s} {'nodes':>5s} {'best [us]':>9s} {'median':>7s} {'wall':>7s} {'flops':>7s} "
          f"{'dot bound':>9s} {'ratio':>5s} {'DGEMM bound':>11s} {'ratio':>5s}")
    for modes, n, m, best, med, wall, fl in rows:
        b1, b2 = fl / dot / 1e3, fl / gemm / 1e3
        print(f"{modes:5d} {n:6d} {m:5d} {best * 1e6:9.2f} {med * 1e6:7.2f} {wall * 1e6:7.2f} {fl:7d} {b1:7.2f}us "
              f"{best * 1e6 / b1:5.1f} {b2:9.2f}us {best * 1e6 / b2:5.1f}")
    print("\n2. Kane 5 modes, 30 s, derived outputs' share of simulate_model (medians; wall, and CPU of the process)")
    for k, rtol in enumerate((1e-4, 1e-6)):
        solve, outs, total, outs_cpu, total_cpu, samples = outputs_share(3 if args.quick else 7, rtol)
        print(f"   rtol {rtol:.0e}: simulate_model {total:.4f} s (CPU {total_cpu:.4f} s), "
              f"the integration {solve:.4f} s, the outputs at {samples} samples {outs:.4f} s (CPU {outs_cpu:.4f} s, "
              f"{1e6 * outs_cpu / samples:.1f} us/sample) = {100 * outs / total:.1f} % of the run "
              f"(CPU {100 * outs_cpu / total_cpu:.1f} %)")


if __name__ == "__main__":
    main()
