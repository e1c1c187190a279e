"""The compiled Radau IIA integrator (samtb.solve.radau) against independent references.

References: the matrix exponential (linear systems), harmonic closed forms (modal
amplitudes of an undamped oscillator), the blow-up solution 1/(1 - t), and
``scipy.integrate.Radau`` / ``solve_ivp(method="Radau")`` -- the implementation this
kernel ports, so with the same Jacobian it must take the same steps.

Error measure: the normalised error |y - ref| / (atol + rtol |ref|), i.e. in units of the
tolerance the local error test uses. Radau's error test is local; the global error over
many steps and oscillation periods may exceed one unit, and bounds of 10-20 units are
stated per test with what was seen.

Every right-hand side here takes ``args = (matrix, vector)`` so that the kernel is compiled
once for all tests (one specialisation per numba type of ``args``).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import Radau, solve_ivp
from scipy.linalg import expm

from samtb.solve import radau as R

pytestmark = pytest.mark.skipif(not R.HAVE_NUMBA, reason="numba is not importable")

if R.HAVE_NUMBA:
    from numba import njit
else:  # pragma: no cover
    def njit(*a, **k):
        return (lambda f: f) if not (a and callable(a[0])) else a[0]


@njit(cache=True)
def linear(t, y, args):
    """y' = A y with A = args[0] (an explicit loop: cheaper to compile than np.dot)."""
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


@njit(cache=True)
def square(t, y, args):
    return y * y


@njit(cache=True)
def log_rhs(t, y, args):
    out = np.empty(y.shape[0])
    for i in range(y.shape[0]):
        out[i] = math.log(y[i])
    return out


@njit(cache=True)
def magnitude_limit(t, y, args):
    """Stop with code args[1][1] once any |y_i| exceeds args[1][0] (or is nan)."""
    p = args[1]
    for i in range(y.shape[0]):
        if not abs(y[i]) <= p[0]:
            return int(p[1])
    return 0


def run(fun, args, y0, t_end, t_eval, rtol, atol, check=None, jac_scale=None, max_step=np.inf, first_step=0.0):
    y0 = np.asarray(y0, float)
    atol = np.broadcast_to(np.asarray(atol, float), y0.shape).copy()
    jac_scale = atol / rtol if jac_scale is None else jac_scale
    return R.radau_integrate(fun, check, args, 0.0, y0, t_end, np.asarray(t_eval, float), rtol, atol, jac_scale,
                             max_step, first_step)


def fd_jacobian(fun, jac_scale):
    """samtb's difference Jacobian (radau.difference_jacobian, as the scipy engine calls it) as ``jac`` for scipy."""
    return lambda t, y: R.difference_jacobian(fun, t, y, fun(t, y), jac_scale)


def scipy_steps(fun, y0, t_end, rtol, atol, **kw):
    """Step through scipy's Radau; returns (solver, accepted steps)."""
    solver = Radau(fun, 0.0, np.asarray(y0, float), t_end, rtol=rtol, atol=atol, **kw)
    steps = 0
    while solver.status == "running":
        solver.step()
        steps += 1
    return solver, steps


# --- 1. linear stiff system against the matrix exponential ---------------------------------

def stiff_linear_matrix():
    """Eigenvalues -1, -1000 and -0.05 +- 10i, rotated by a fixed orthogonal matrix."""
    b = np.zeros((4, 4))
    b[0, 0], b[1, 1] = -1.0, -1000.0
    b[2:, 2:] = [[-0.05, 10.0], [-10.0, -0.05]]
    q, _ = np.linalg.qr(np.random.default_rng(1).standard_normal((4, 4)))
    return q @ b @ q.T


def exact_linear(a, y0, t_eval):
    """expm(A t) y0 on uniformly spaced t_eval (from 0), by powers of expm(A dt): scipy's expm
    needs ~10 ms per call for this stiff A, the powers differ from direct calls by 2e-13, i.e.
    < 1e-2 tolerance units at the tightest tolerance used here (atol 1e-10)."""
    dt = t_eval[1] - t_eval[0]
    assert np.allclose(np.diff(t_eval), dt, rtol=0.0, atol=1e-12) and t_eval[0] == 0.0
    step = expm(a * dt)
    out = np.empty((t_eval.size, y0.size))
    out[0] = y0
    for k in range(1, t_eval.size):
        out[k] = step @ out[k - 1]
    return out


def test_linear_stiff_system_against_matrix_exponential():
    """y' = A y over [0, 10] (16 periods of the 10 rad/s pair, 10^4 time constants of the stiff
    mode), against expm(A t) y0 at 201 times; atol = 1e-2 rtol. Seen: max normalised error
    1.38, 0.37, 0.26 at rtol 1e-4, 1e-6, 1e-8 (below one tolerance unit: the 5th-order
    solution is more accurate than the 3rd-order error estimate says), bound 10. Absolute error
    falls 250x and 160x per factor 100 in rtol (about rtol^(5/4), the order-5 method with an
    order-3 controller); required: at least 30x."""
    a = stiff_linear_matrix()
    y0 = np.array([1.0, 0.5, -0.3, 0.8])
    t_eval = np.linspace(0.0, 10.0, 201)
    ref = exact_linear(a, y0, t_eval)
    assert np.allclose(ref[-1], expm(10.0 * a) @ y0, rtol=1e-12, atol=1e-14)
    args = (a, np.zeros(1))
    abs_err = []
    for rtol in (1e-4, 1e-6, 1e-8):
        atol = 1e-2 * rtol
        out = run(linear, args, y0, 10.0, t_eval, rtol, atol)
        assert out.status == 0 and out.t_reached == 10.0 and out.n_filled == t_eval.size
        y = out.samples
        assert np.array_equal(y[0], y0)  # t_eval[0] = t0 gets y0 exactly
        normalised = np.abs(y - ref) / (atol + rtol * np.abs(ref))
        assert normalised.max() < 10.0, (rtol, normalised.max())
        abs_err.append(np.abs(y - ref).max())
    assert abs_err[1] < abs_err[0] / 30 and abs_err[2] < abs_err[1] / 30, abs_err


# --- 2 and 5. Van der Pol, mu = 1000 ---------------------------------------------------------

MU = 1000.0
VDP_Y0 = np.array([2.0, 0.0])
VDP_T = 2000.0  # 1.2 relaxation periods ((3 - 2 ln 2) mu = 1614): two sharp transitions (t ~ 807, 1614)
VDP_T_EVAL = np.linspace(0.0, VDP_T, 201)


def vdp_py(t, y):
    return np.array([y[1], MU * (1.0 - y[0] ** 2) * y[1] - y[0]])


def vdp_jac(t, y):
    return np.array([[0.0, 1.0], [-2.0 * MU * y[0] * y[1] - 1.0, MU * (1.0 - y[0] ** 2)]])


@pytest.fixture(scope="module")
def vdp_reference():
    """scipy Radau at rtol = atol = 1e-10 with the analytic Jacobian (596 Jacobians, 1480 LUs)."""
    sol = solve_ivp(vdp_py, (0.0, VDP_T), VDP_Y0, method="Radau", rtol=1e-10, atol=1e-10, jac=vdp_jac,
                    t_eval=VDP_T_EVAL)
    assert sol.status == 0
    return sol.y.T


def test_van_der_pol_against_reference_and_scipy(vdp_reference):
    """Stiff Van der Pol (mu = 1000) at rtol = atol = 1e-6.

    (a) Against the rtol-1e-10 reference: seen max normalised error 1.4 (at samples on the fast
        transitions, where a small time shift of the jump counts fully), bound 20.
    (b) Against solve_ivp(method="Radau") with its default (adaptive num_jac) Jacobian: the same
        steps, Jacobians and LUs were seen (616, 122, 430) -- required within 2 %; the samples
        agree to 7e-5 tolerance units (last-bit differences of the difference Jacobian), bound 1.
    (c) Against scipy's Radau given samtb's forward-difference Jacobian (the same one the
        kernel computes): identical counts, and scipy's nfev + 2 per Jacobian = the kernel's
        n_fev (the kernel counts the Jacobian's evaluations, scipy does not).
    """
    rtol = 1e-6
    atol = np.full(2, 1e-6)
    args = (np.zeros((1, 1)), np.array([MU]))
    out = run(van_der_pol, args, VDP_Y0, VDP_T, VDP_T_EVAL, rtol, atol)
    assert out.status == 0 and out.t_reached == VDP_T and out.n_filled == VDP_T_EVAL.size
    y, steps, nfev, njev, nlu = out.samples, out.n_steps, out.n_fev, out.n_jev, out.n_lu
    ref = vdp_reference
    assert (np.abs(y - ref) / (atol + rtol * np.abs(ref))).max() < 20.0

    sol = solve_ivp(vdp_py, (0.0, VDP_T), VDP_Y0, method="Radau", rtol=rtol, atol=atol, t_eval=VDP_T_EVAL)
    _, sp_steps = scipy_steps(vdp_py, VDP_Y0, VDP_T, rtol, atol)
    assert abs(steps - sp_steps) <= 0.02 * sp_steps
    assert abs(njev - sol.njev) <= 0.02 * sol.njev and abs(nlu - sol.nlu) <= 0.02 * sol.nlu
    assert (np.abs(y - sol.y.T) / (atol + rtol * np.abs(sol.y.T))).max() < 1.0

    solver, same_steps = scipy_steps(vdp_py, VDP_Y0, VDP_T, rtol, atol, jac=fd_jacobian(vdp_py, atol / rtol))
    assert (same_steps, solver.njev, solver.nlu) == (steps, njev, nlu)
    assert solver.nfev + 2 * solver.njev == nfev


@pytest.mark.parametrize("rtol", [1e-4, 1e-8])
def test_cost_budget_van_der_pol(rtol):
    """Steps and f-evaluations within 10 % of scipy's solve_ivp(method="Radau") (default Jacobian).

    scipy's nfev leaves out the Jacobian's evaluations (num_jac calls the unwrapped function),
    the kernel's n_fev includes n = 2 per Jacobian: compared are the non-Jacobian evaluations
    with scipy's nfev, and the totals with nfev + 2 njev (num_jac needs at least n per
    Jacobian). Seen: identical counts (steps / nfev / njev 218 / 2084 / 63 at rtol 1e-4,
    1853 / 14443 / 280 at 1e-8).
    """
    atol = np.full(2, rtol)
    args = (np.zeros((1, 1)), np.array([MU]))
    out = run(van_der_pol, args, VDP_Y0, VDP_T, VDP_T_EVAL[:2], rtol, atol)
    assert out.status == 0
    steps, nfev, njev = out.n_steps, out.n_fev, out.n_jev
    solver, sp_steps = scipy_steps(vdp_py, VDP_Y0, VDP_T, rtol, atol)
    assert abs(steps - sp_steps) <= 0.1 * sp_steps
    assert abs((nfev - 2 * njev) - solver.nfev) <= 0.1 * solver.nfev
    assert abs(nfev - (solver.nfev + 2 * solver.njev)) <= 0.1 * (solver.nfev + 2 * solver.njev)


# --- 3. undamped oscillator with a stiff spring -----------------------------------------------

def two_mode_oscillator(w_low=1.0, w_high=1000.0, angle=0.5):
    """x'' + K x = 0, K = V diag(w_low^2, w_high^2) V^T, as y' = A y; returns (A, V)."""
    v = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    k = v @ np.diag([w_low ** 2, w_high ** 2]) @ v.T
    a = np.zeros((4, 4))
    a[:2, 2:] = np.eye(2)
    a[2:, :2] = -k
    return a, v


def modal_amplitudes(y, v, w_low=1.0, w_high=1000.0):
    q, qd = y[:, :2] @ v, y[:, 2:] @ v
    return q, np.hypot(q[:, 0], qd[:, 0] / w_low), np.hypot(q[:, 1], qd[:, 1] / w_high)


def test_oscillator_unresolved_high_mode_is_damped_low_mode_kept():
    """Undamped 2-DOF oscillator, omega = 1 and 1000 rad/s (a soft and a stiff spring), over
    20 s (3 low periods), rtol 1e-6, atol 1e-9. The stiff mode starts at 1e-10 (below atol):
    the controller does not resolve it (seen: 200 steps, h omega_high ~ 100; resolving it takes
    > 4e4 steps) and the L-stable method damps it (|R(z)| -> 0): seen 1e-10 -> 2e-17, required
    a factor 1e3. The resolved low mode must keep its amplitude (exactly 1) and phase (cos t)
    to 10 rtol (seen 1.7e-7 and 1.6e-7)."""
    a, v = two_mode_oscillator()
    x0 = v[:, 0] + 1e-10 * v[:, 1]
    y0 = np.concatenate([x0, np.zeros(2)])
    t_eval = np.linspace(0.0, 20.0, 401)
    rtol = 1e-6
    out = run(linear, (a, np.zeros(1)), y0, 20.0, t_eval, rtol, 1e-9)
    assert out.status == 0 and out.n_filled == t_eval.size
    assert out.n_steps < 2000
    q, amp_low, amp_high = modal_amplitudes(out.samples, v)
    assert np.abs(amp_low - 1.0).max() < 10 * rtol
    assert np.abs(q[:, 0] - np.cos(t_eval)).max() < 10 * rtol
    assert amp_high[-1] < 1e-3 * amp_high[0]


def test_oscillator_resolved_high_mode_is_kept():
    """The same oscillator with the stiff mode at 1e-3 (far above atol) over 2 s: now the error
    control resolves it (h omega_high ~ 0.1, 2.0e4 steps) and both amplitudes are kept: seen
    relative drifts 1e-11 (low) and 7e-6 (high), required 10 rtol and 100 rtol (the high mode
    has ~300 periods here, each step loses a little amplitude)."""
    a, v = two_mode_oscillator()
    y0 = np.concatenate([v[:, 0] + 1e-3 * v[:, 1], np.zeros(2)])
    t_eval = np.linspace(0.0, 2.0, 101)
    rtol = 1e-6
    out = run(linear, (a, np.zeros(1)), y0, 2.0, t_eval, rtol, 1e-9)
    assert out.status == 0 and out.n_steps > 1e4
    _, amp_low, amp_high = modal_amplitudes(out.samples, v)
    assert np.abs(amp_low - 1.0).max() < 10 * rtol
    assert np.abs(amp_high / 1e-3 - 1.0).max() < 100 * rtol


# --- 4. stopping: check(), step-size underflow, non-finite Jacobian --------------------------

def test_check_stops_a_blow_up():
    """y' = y^2, y(0) = 1 blows up at t = 1 (y = 1/(1 - t)); check returns 1 once |y| > 1e6,
    so the run ends with status 11 within 1e-6 of t = 1, the samples up to there finite and on
    the closed form: seen relative error 1e-6 (rtol 1e-6) up to t = 0.999, bound 1e-4 (the
    error grows like the solution near the pole; at t <= 0.99 it is 1e-6, bound 1e-5)."""
    args = (np.zeros((1, 1)), np.array([1e6, 1.0]))
    t_eval = np.linspace(0.0, 2.0, 2001)
    out = run(square, args, [1.0], 2.0, t_eval, 1e-6, 1e-6, check=magnitude_limit)
    assert out.status == 11
    t_reached, filled, y = out.t_reached, out.n_filled, out.samples
    assert 1.0 - 1e-6 <= t_reached < 1.0
    assert 900 < filled <= 1000 and t_eval[filled - 1] <= t_reached
    assert np.all(np.isfinite(y[:filled])) and np.all(np.isnan(y[filled:]))
    t = t_eval[:filled]
    rel = np.abs(y[:filled, 0] * (1.0 - t) - 1.0)
    assert rel.max() < 1e-4 and rel[t <= 0.99].max() < 1e-5
    # without check(): the step size underflows just past the pole, where scipy's Radau fails too
    out = run(square, args, [1.0], 2.0, t_eval, 1e-6, 1e-6)
    solver, sp_steps = scipy_steps(lambda t, y: y * y, [1.0], 2.0, 1e-6, 1e-6)
    assert out.status == 1 and solver.status == "failed"
    assert abs(out.t_reached - solver.t) < 1e-12 and abs(out.n_steps - sp_steps) <= 2


def test_nonfinite_jacobian_is_status_3():
    """y' = log y from y = 0: f and the difference Jacobian are -inf/inf; scipy's lu_factor raises
    ValueError there, the kernel stops with status 3 at t0 (only the t0 sample filled)."""
    args = (np.zeros((1, 1)), np.zeros(1))
    out = run(log_rhs, args, [0.0], 1.0, [0.0, 0.5], 1e-6, 1e-6, jac_scale=np.ones(1))
    assert (out.status, out.t_reached, out.n_filled) == (3, 0.0, 1)
    with np.errstate(all="ignore"), pytest.raises(ValueError):
        solve_ivp(lambda t, y: np.log(y), (0.0, 1.0), [0.0], method="Radau")


# --- the difference Jacobian: one source, compiled and as Python ---------------------------

@njit(cache=True)
def mixed(t, y, args):
    """A nonlinear f(t, y) of three states with a parameter in args[1][0]."""
    out = np.empty(3)
    out[0] = math.sin(y[0]) * y[1] + t
    out[1] = y[0] * y[0] * y[2] - math.exp(0.1 * y[1])
    out[2] = y[2] ** 3 + args[1][0] * y[0]
    return out


def test_difference_jacobian_compiled_equals_python():
    """radau._fd_jacobian is samtb's one difference Jacobian: compiled inside the kernel and run as
    Python by radau.difference_jacobian (the scipy engine's ``jac`` and statics' Newton). Both give
    the same columns (to 1e-14; seen: identical), with the step sqrt(eps) max(|y_k|, s_k) and
    sqrt(eps) where both are 0 (third column), and match the analytic Jacobian to the
    difference's truncation (seen 2e-8, bound 1e-6)."""
    args = (np.zeros((1, 1)), np.array([2.0]))
    y = np.array([0.3, -1.2, 0.0])
    scale = np.array([1e-6, 1.0, 0.0])
    f = mixed(0.5, y, args)
    compiled = np.empty((3, 3))
    work = np.empty(3)
    y_before = y.copy()
    R._fd_jacobian(mixed, 0.5, y, f, args, scale, compiled, work)
    python = R.difference_jacobian(lambda t, x: mixed(t, x, args), 0.5, y, f, scale)
    assert np.array_equal(y, y_before)
    assert np.max(np.abs(compiled - python)) <= 1e-14 * np.max(np.abs(python))
    exact = np.array([[math.cos(y[0]) * y[1], math.sin(y[0]), 0.0],
                      [2.0 * y[0] * y[2], -0.1 * math.exp(0.1 * y[1]), y[0] ** 2],
                      [2.0, 0.0, 3.0 * y[2] ** 2]])
    assert np.max(np.abs(python - exact)) < 1e-6
    h = math.sqrt(R.EPS) * max(abs(y[1]), scale[1])
    yk = y.copy()
    yk[1] += h
    assert np.array_equal(python[:, 1], (mixed(0.5, yk, args) - f) / (yk[1] - y[1]))


# --- options and edges: max_step, first_step, repeated output times -------------------------

def test_max_step_first_step_and_output_times_like_scipy():
    """max_step and first_step follow scipy's code paths (clipping resets the controller's
    memory): with them set, the kernel again takes exactly scipy's steps on the linear system
    (same Jacobian for a linear f up to rounding). Output times equal to t0 get y0, one equal
    to t_end the end state; samples are continuous across step ends (dense output)."""
    a = stiff_linear_matrix()
    y0 = np.array([1.0, 0.5, -0.3, 0.8])
    rtol, atol = 1e-6, 1e-8
    grid = np.linspace(0.0, 5.0, 51)
    t_eval = np.concatenate([[0.0], grid, [5.0]])
    out = run(linear, (a, np.zeros(1)), y0, 5.0, t_eval, rtol, atol, max_step=0.05, first_step=1e-4)
    assert out.status == 0 and out.n_filled == t_eval.size
    y, steps = out.samples, out.n_steps
    assert np.array_equal(y[0], y0) and np.array_equal(y[1], y0)
    assert steps >= 100  # 5 s at <= 0.05
    jac = fd_jacobian(lambda t, x: a @ x, np.full(4, atol / rtol))
    _, sp_steps = scipy_steps(lambda t, x: a @ x, y0, 5.0, rtol, atol, jac=jac, max_step=0.05, first_step=1e-4)
    assert steps == sp_steps
    ref = exact_linear(a, y0, grid)
    ref = np.concatenate([ref[:1], ref, ref[-1:]])
    assert np.array_equal(y[-1], y[-2])
    assert (np.abs(y - ref) / (atol + rtol * np.abs(ref))).max() < 10.0


def test_argument_validation():
    args = (np.zeros((1, 1)), np.zeros(1))
    with pytest.raises(ValueError, match="t_eval"):
        run(square, args, [1.0], 1.0, [0.5, 0.2], 1e-6, 1e-6)
    with pytest.raises(ValueError, match="t_eval"):
        run(square, args, [1.0], 1.0, [0.5, 2.0], 1e-6, 1e-6)
    with pytest.raises(ValueError, match="atol"):
        R.radau_integrate(square, None, args, 0.0, np.ones(2), 1.0, np.zeros(1), 1e-6, np.ones(3), np.ones(2),
                          np.inf, 0.0)
    assert R.status_message(11) == "stopped by check() with code 1"


# --- packaging: works without numba, and a new process loads the cache -----------------------

def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env=dict(os.environ))


def test_module_imports_without_numba():
    code = (
        "import sys; sys.modules['numba'] = None\n"
        "import numpy as np\n"
        "import samtb.solve.radau as R\n"
        "assert not R.HAVE_NUMBA\n"
        "try:\n"
        "    R.radau_integrate(None, None, (), 0.0, np.ones(1), 1.0, np.zeros(1), 1e-6, np.ones(1), np.ones(1),"
        " np.inf, 0.0)\n"
        "except ImportError as exc:\n"
        "    print('ImportError:', exc)\n"
    )
    out = _python(code)
    assert out.returncode == 0, out.stderr
    assert "ImportError:" in out.stdout and "numba" in out.stdout


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="JIT disabled")
def test_new_process_loads_the_cached_kernel():
    """The kernel compiled by the tests above is on disk: a new process with a different
    right-hand side of the same ``args`` type loads it (no cache miss) instead of compiling."""
    R._entry_point((np.zeros((1, 1)), np.zeros(1)))  # compiled (or loaded) in this process
    code = (
        "import numpy as np\n"
        "from numba import njit\n"
        "import samtb.solve.radau as R\n"
        "@njit\n"
        "def decay(t, y, args):\n"
        "    return -args[1][0] * y\n"
        "args = (np.zeros((1, 1)), np.array([2.0]))\n"
        "out = R.radau_integrate(decay, None, args, 0.0, np.ones(1), 1.0, np.array([1.0]), 1e-8,"
        " np.full(1, 1e-10), np.full(1, 1e-2), np.inf, 0.0)\n"
        "assert out.status == 0 and abs(out.samples[0, 0] - np.exp(-2.0)) < 1e-7, out\n"
        "print('misses', sum(R._radau_core.stats.cache_misses.values()),"
        " 'hits', sum(R._radau_core.stats.cache_hits.values()))\n"
    )
    out = _python(code)
    assert out.returncode == 0, out.stderr
    assert "misses 0 hits 1" in out.stdout, out.stdout
