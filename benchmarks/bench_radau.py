"""Wall time per step: the compiled Radau kernel (samtb.solve.radau) against scipy's Radau.

Run: ``python benchmarks/bench_radau.py [--repeat N]``

Problems (both at rtol 1e-6):

* Van der Pol, mu = 1000, y0 = (2, 0), t in [0, 3000] (2 states, stiff);
* a 22-state linear stiff system: a chain of 11 unit masses on springs whose stiffness grows
  geometrically from 1 to 1e6 N/m (natural frequencies 0.27 ... 1470 rad/s), Rayleigh
  damping with the top mode critical and the lowest at 0.1 %, released from a deflected
  shape, t in [0, 10].

scipy is run the way samtb's scipy path runs it: ``solve_ivp(method="Radau")`` with the
same forward-difference Jacobian as a callable ``jac`` (one Python call of f per column),
and, for reference, with scipy's default ``num_jac`` (one vectorised call). The kernel is
warmed up (compiled or loaded from the cache) before timing; every timing is the best of
``--repeat`` runs, so the ratio is of the same run on the same machine.

A third table measures the linear-algebra choice inside the kernel: the hand-written LU
with partial pivoting (factor once, solve per Newton iteration) against ``np.linalg.inv``
once plus a matrix-vector product per solve, both compiled, on Newton matrices
``(mu/h) I - J`` of the spring chain (n = 22) and of larger chains (44, 80).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from samtb.solve import radau as R



@njit(cache=True)
def linear(t, y, args):
    a = args[0]
    n = y.shape[0]
    out = np.empty(n)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += a[i, j] * y[j]
        out[i] = s
    return out


@njit(cache=True)
def van_der_pol(t, y, args):
    mu = args[1][0]
    out = np.empty(2)
    out[0] = y[1]
    out[1] = mu * (1.0 - y[0] * y[0]) * y[1] - y[0]
    return out


def fd_jacobian(fun, jac_scale):
    """samtb's difference Jacobian (samtb.solve.radau.difference_jacobian, as the scipy engine calls it)."""
    return lambda t, y: R.difference_jacobian(fun, t, y, fun(t, y), jac_scale)


def spring_chain(masses=11, k_min=1.0, k_max=1e6):
    """y' = A y for the chain; Rayleigh damping c = a M + b K with the top mode critically
    damped (b = 2 / omega_max) and the lowest one at 0.1 %: the slow modes oscillate and set
    the step, the fast ones are stiff (the situation of samtb's axial modes)."""
    k = np.geomspace(k_min, k_max, masses)
    stiff = np.zeros((masses, masses))
    for i, ki in enumerate(k):  # spring i joins mass i-1 (or the wall) and mass i
        stiff[i, i] += ki
        if i > 0:
            stiff[i - 1, i - 1] += ki
            stiff[i - 1, i] -= ki
            stiff[i, i - 1] -= ki
    w = np.sqrt(np.linalg.eigvalsh(stiff))
    b = 2.0 / w.max()
    a_mass = max(0.0, 2e-3 * w.min() - b * w.min() ** 2)
    c = a_mass * np.eye(masses) + b * stiff
    a = np.zeros((2 * masses, 2 * masses))
    a[:masses, masses:] = np.eye(masses)
    a[masses:, :masses] = -stiff
    a[masses:, masses:] = -c
    return a, w


def best_of(repeat, fn):
    best, out = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def compare(name, fun_nb, fun_py, args, y0, t_end, t_eval, rtol, atol, repeat):
    atol = np.full(y0.size, atol)
    jac_scale = atol / rtol

    def kernel():
        return R.radau_integrate(fun_nb, None, args, 0.0, y0, t_end, t_eval, rtol, atol, jac_scale, np.inf, 0.0)

    kernel()  # warm-up: compile or load from the cache
    t_k, out = best_of(repeat, kernel)
    assert out.status == 0, out.status
    samples, steps = out.samples, out.n_steps
    jac = fd_jacobian(fun_py, jac_scale)
    t_s, sol = best_of(repeat, lambda: solve_ivp(fun_py, (0.0, t_end), y0, method="Radau", t_eval=t_eval,
                                                rtol=rtol, atol=atol, jac=jac))
    t_d, sol_d = best_of(repeat, lambda: solve_ivp(fun_py, (0.0, t_end), y0, method="Radau", t_eval=t_eval,
                                                  rtol=rtol, atol=atol))
    steps_s = _steps(fun_py, y0, t_end, rtol, atol, jac)
    steps_d = _steps(fun_py, y0, t_end, rtol, atol, None)
    diff = np.abs(samples - sol.y.T) / (atol + rtol * np.abs(sol.y.T))
    print(f"\n{name}: n = {y0.size}, rtol = {rtol:g}")
    print(f"  {'':28s}{'steps':>7s}{'wall [s]':>11s}{'us/step':>10s}{'ratio':>9s}")
    print(f"  {'kernel (samtb.solve.radau)':28s}{steps:7d}{t_k:11.4f}{1e6 * t_k / steps:10.2f}{1.0:9.1f}")
    print(f"  {'scipy, samtb FD jac':28s}{steps_s:7d}{t_s:11.4f}{1e6 * t_s / steps_s:10.2f}"
          f"{(t_s / steps_s) / (t_k / steps):9.1f}")
    print(f"  {'scipy, default num_jac':28s}{steps_d:7d}{t_d:11.4f}{1e6 * t_d / steps_d:10.2f}"
          f"{(t_d / steps_d) / (t_k / steps):9.1f}")
    print(f"  kernel n_fev {out.n_fev}, n_jev {out.n_jev}, n_lu {out.n_lu}; scipy (FD jac) nfev {sol.nfev} + jac,"
          f" njev {sol.njev}, nlu {sol.nlu}; max |kernel - scipy| = {diff.max():.2g} tolerance units")
    return (t_s / steps_s) / (t_k / steps)


def _steps(fun, y0, t_end, rtol, atol, jac):
    from scipy.integrate import Radau
    solver = Radau(fun, 0.0, y0, t_end, rtol=rtol, atol=atol, jac=jac)
    steps = 0
    while solver.status == "running":
        solver.step()
        steps += 1
    return steps


# --- LU versus inverse ---------------------------------------------------------------------
@njit(cache=True)
def _lu_path(a, b, solves):
    lu = a.copy()
    piv = np.empty(a.shape[0], dtype=np.int64)
    R._lu_factor(lu, piv)
    x = np.empty_like(b)
    for _ in range(solves):
        x[:] = b
        R._lu_solve(lu, piv, x)
    return x


@njit(cache=True)
def _inv_path(a, b, solves):
    """Invert once, multiply per solve (real or complex ``a``: numba specialises per dtype)."""
    inv = np.linalg.inv(a)
    x = np.empty_like(b)
    for _ in range(solves):
        x[:] = inv @ b
    return x


@njit(cache=True)
def _lu_c_path(ar, ai, br, bi, solves):
    lr = ar.copy()
    li = ai.copy()
    piv = np.empty(ar.shape[0], dtype=np.int64)
    R._lu_factor_c(lr, li, piv)
    xr = np.empty_like(br)
    xi = np.empty_like(bi)
    for _ in range(solves):
        xr[:] = br
        xi[:] = bi
        R._lu_solve_c(lr, li, piv, xr, xi)
    return xr + 1j * xi


def linear_algebra(repeat, solves=4):
    print(f"\nLinear algebra per factorisation ({solves} solves, as in a typical Newton solve + error estimate):")
    print(f"  {'n':>4s} {'h':>8s} {'cond':>9s} | {'LU us':>8s} {'inv us':>8s} | {'LU resid':>9s} {'inv resid':>9s}"
          f" | {'cLU us':>8s} {'cinv us':>8s} | {'cLU resid':>9s} {'cinv resid':>10s}")
    rng = np.random.default_rng(0)
    mu_r, mu_c = float(R.MU_REAL), complex(R.MU_COMPLEX)
    for masses in (11, 22, 40):
        a, w = spring_chain(masses)
        n = a.shape[0]
        for h in (1e-3, 1e-1):
            m = mu_r / h * np.eye(n) - a
            mc = mu_c / h * np.eye(n) - a
            b = rng.standard_normal(n)
            bc = b + 1j * rng.standard_normal(n)
            times = []
            for fn, fargs in ((_lu_path, (m, b, solves)), (_inv_path, (m, b, solves)),
                              (_lu_c_path, (mc.real.copy(), mc.imag.copy(), bc.real.copy(), bc.imag.copy(), solves)),
                              (_inv_path, (mc, bc, solves))):
                fn(*fargs)
                reps = max(1, 2000 // n)
                t, x = best_of(repeat, lambda: [fn(*fargs) for _ in range(reps)][-1])
                times.append((1e6 * t / reps, x))
            res = []
            for (_, x), (mat, rhs) in zip(times, ((m, b), (m, b), (mc, bc), (mc, bc))):
                res.append(np.linalg.norm(mat @ x - rhs) / (np.linalg.norm(mat, 2) * np.linalg.norm(x)))
            print(f"  {n:4d} {h:8.0e} {np.linalg.cond(m):9.2e} | {times[0][0]:8.1f} {times[1][0]:8.1f} |"
                  f" {res[0]:9.1e} {res[1]:9.1e} | {times[2][0]:8.1f} {times[3][0]:8.1f} | {res[2]:9.1e} {res[3]:10.1e}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--skip-linalg", action="store_true")
    opts = parser.parse_args()

    start = time.perf_counter()
    R._entry_point((np.zeros((1, 1)), np.zeros(1)))
    print(f"kernel ready (compiled or loaded from the cache) in {time.perf_counter() - start:.2f} s")

    mu = 1000.0

    def vdp_py(t, y):
        return np.array([y[1], mu * (1.0 - y[0] ** 2) * y[1] - y[0]])

    ratios = {}
    ratios["vdp"] = compare("Van der Pol, mu = 1000, t in [0, 3000]", van_der_pol, vdp_py,
                            (np.zeros((1, 1)), np.array([mu])), np.array([2.0, 0.0]), 3000.0,
                            np.linspace(0.0, 3000.0, 301), 1e-6, 1e-6, opts.repeat)
    a, w = spring_chain()
    y0 = np.concatenate([np.linspace(0.1, 1.0, 11) * 1e-2, np.zeros(11)])
    ratios["chain"] = compare(f"22-state spring chain (omega {w.min():.2g} ... {w.max():.3g} rad/s), t in [0, 10]",
                              linear, lambda t, y: a @ y, (a, np.zeros(1)), y0, 10.0, np.linspace(0.0, 10.0, 501),
                              1e-6, 1e-9, opts.repeat)
    print("\nspeed-up per step (scipy with samtb's FD Jacobian / kernel): "
          + ", ".join(f"{k} {v:.0f}x" for k, v in ratios.items()))
    if not opts.skip_linalg:
        linear_algebra(opts.repeat)


if __name__ == "__main__":
    main()
