"""The fast paths of the a-posteriori check (issue 14 cost item; docs/model.md §8.5 "After the run").

* :func:`samtb.solve.kernels.embedded_residuals`, the compiled residual, equals the numpy source
  :func:`samtb.analysis.aposteriori._residuals_numpy` to round-off: on examples/kane.toml (5 modes),
  examples/robot_arm.toml (3 modes: tip mass, gravity, damping) and examples/articulated_blade.toml (4 modes,
  the lag hinge). The residual is the small unbalanced part of terms that nearly cancel (max |r| is 5e-5 to
  5e-4 of the terms here), so its round-off is measured against the terms' scale, max |h'_q| + max
  |M'_q theta theta''|: relative 1e-10 (seen 2e-16 to 2e-14); the mass blocks are compared entry by entry.
* the compiled Newmark recurrence (:func:`samtb.solve.kernels.newmark`) equals the step-by-step source
  :func:`~samtb.analysis.aposteriori._perturbation_loop` to round-off (relative 1e-10);
* :func:`~samtb.analysis.aposteriori.residual_check` gives the same ``error`` with the compiled kernels and
  with the numpy path: rtol 1e-9 (seen 7e-10 on kane, 0 on the tip mass), except on the hinged blade, whose
  estimate (5e-10) lies at the round-off floor of its residual: the tip sees a part of r about 1e-3 of its
  largest entries, and noise of 1e-14 of the terms' scale added to r (the size of the two paths' difference)
  moves the estimate by 1e-5 (measured), the two paths' estimates differ by 1.8e-7: rtol 1e-6 there.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from samtb import api
from samtb.analysis import aposteriori as ap
from samtb.analysis.convergence import next_size, smooth_model
from samtb.io.case import case_from_dict
from samtb.solve import kernels
from samtb.solve.statics import relative_rest_tangent

from tests.conftest import EXAMPLES, load_example

pytestmark = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="the compiled kernels need numba")

#: (example, modes, rtol of the check's error between the two paths; module docstring): plain spin-up; tip mass,
#: gravity and damping; the lag hinge
CASES = {"kane": ("kane.toml", 5, 1e-9), "tip-mass": ("robot_arm.toml", 3, 1e-9),
         "hinged": ("articulated_blade.toml", 4, 1e-6)}
#: the output times the residuals are compared at (evenly spaced plus the peak, as the check samples)
SAMPLES = 80


def _case(example, modes):
    data = copy.deepcopy(load_example(example))
    data["model"]["modes"] = modes
    data["model"].pop("accuracy", None)      # an example's accuracy is its automatic choice's
    return case_from_dict(data, base_dir=EXAMPLES)


@pytest.fixture(scope="module", params=sorted(CASES))
def run(request):
    """(case, result of the compiled engine, N'-model, rtol of the error) of one of :data:`CASES`."""
    example, modes, rtol = CASES[request.param]
    case = _case(example, modes)
    result = api.simulate(case)
    assert result.stats.method.endswith("(compiled)")
    return case, result, api._build(case, replace(case.options, modes=next_size(modes))), rtol


def _samples(result):
    k = ap.sample_indices(result.v_tip, SAMPLES)
    return [np.asarray(getattr(result, name), float)[k]
            for name in ("t", "theta", "q", "q_dot", "theta_dot", "theta_ddot")]


def test_compiled_residual_equals_numpy(run):
    case, result, big, _ = run
    small = result.model
    idx = ap.embed(small, big)
    samples = _samples(result)
    r_np, m_np = ap._residuals_numpy(small, big, idx, *samples)
    r_c, m_c = ap._residuals_compiled(small, big, idx, *samples)
    # the scale of the terms whose sum r is: the N'-bias and the hub-acceleration coupling at the embedded states
    t, theta, q, qd, w, wd = samples
    Q, Qd = np.zeros((t.size, big.n)), np.zeros((t.size, big.n))
    Q[:, idx], Qd[:, idx] = q, qd
    mass, h = big.mass_and_bias(Q, Qd, w, big.kinematics(Q, Qd))
    scale = np.max(np.abs(h[:, 1:])) + np.max(np.abs(mass[:, 1:, 0] * wd[:, None]))
    err = np.max(np.abs(r_c - r_np)) / scale
    rel = np.max(np.abs(r_c - r_np)) / np.max(np.abs(r_np))
    print(f"{result.model.options.modes} modes: |r_c - r_np| / terms {err:.2e}, / max|r| {rel:.2e}")
    assert err < 1e-10
    np.testing.assert_allclose(m_c, m_np, rtol=1e-12, atol=1e-12 * np.max(np.abs(m_np)))


def _check_matrices(run):
    """What the check integrates for the run's case: the N'-model, the samples' times and hub speeds, the
    residual and N'-mass at them (the numpy path), and the state of the peak embedded in the N'-model."""
    _, result, big, _ = run
    idx = ap.embed(result.model, big)
    samples = _samples(result)
    r, mass = ap._residuals_numpy(result.model, big, idx, *samples)
    ref = np.zeros(big.n)
    ref[idx] = result.q[int(np.argmax(np.abs(result.v_tip)))]
    return big, samples[0], samples[4], r, mass, ref


def test_fast_newmark_equals_the_loop(run):
    """On the check's own matrices (the N'-mass at the samples, its damping, the tangent of the peak), driven by
    the residual; and with a doubled damping, a 1-sample and a 2-sample history."""
    big, t, w, r, mass, ref = _check_matrices(run)
    elastic = relative_rest_tangent(big, ref, 0.0)[1]
    kt = elastic[None] + (w * w)[:, None, None] * (relative_rest_tangent(big, ref, 1.0)[1] - elastic)[None]
    damping = big.damping
    for d in (damping, None if damping is None else 2.0 * np.asarray(damping)):
        for count in (t.size, 2, 1):
            args = (mass[:count], d, kt[:count], -r[:count], t[:count])
            loop = ap._perturbation_loop(*args)
            scale = np.max(np.abs(loop))
            fast = ap._perturbation(*args, compiled=True)
            assert np.max(np.abs(fast - loop)) <= 1e-10 * scale, count


def test_check_error_equal_both_ways(run, monkeypatch):
    case, result, _, rtol = run
    smooth = smooth_model(case.beam, case.point_masses)

    def check():
        return ap.residual_check(result, lambda o: api._build(case, o), case.options, smooth=smooth)

    monkeypatch.setattr(ap, "_compiled_ready", lambda res, samples: True)
    compiled = check()
    monkeypatch.setattr(ap, "_compiled_ready", lambda res, samples: False)
    numpy_path = check()
    print(f"{result.model.options.modes} modes: error {compiled.error:.9e} compiled, {numpy_path.error:.9e} numpy")
    assert compiled.samples == numpy_path.samples
    assert compiled.error == pytest.approx(numpy_path.error, rel=rtol, abs=0.0)
    assert compiled.tip_correction == pytest.approx(numpy_path.tip_correction, rel=rtol, abs=0.0)


def test_which_path(run, monkeypatch):
    """The scipy engine's run (numba code maybe never loaded) never runs the check compiled; a compiled run does
    once the kernels are loaded in the process, else only when the check pays their load from the cache."""
    _, result, _, _ = run
    stats = SimpleNamespace(method="Radau", compile_time=0.0)
    assert not ap._compiled_ready(SimpleNamespace(stats=stats, model=result.model), 10 ** 6)
    assert not ap._compiled_ready(SimpleNamespace(), 10 ** 6)
    ap._residuals_compiled(result.model, result.model, np.arange(result.model.n), *_samples(result))
    ap._perturbation(np.eye(2)[None].repeat(2, 0), None, np.eye(2)[None].repeat(2, 0), np.ones((2, 2)),
                     np.arange(2.0), compiled=True)
    assert ap._compiled_ready(result, 1)   # loaded in this process
    monkeypatch.setattr(ap, "_kernels_loaded", lambda: False)   # as in a new process
    monkeypatch.setattr(ap, "_NUMPY_SECONDS", [0.0])
    weight = ap.sample_weight(result.model)
    assert not ap._compiled_ready(result, int(ap.BREAK_EVEN_SAMPLES // weight) - 1)
    assert ap._compiled_ready(result, ap.BREAK_EVEN_SAMPLES)   # the kernels are in the cache (loaded above)
    # rent or buy: once the process's numpy checks have taken the kernels' load time, a small check loads them
    monkeypatch.setattr(ap, "_NUMPY_SECONDS", [ap.KERNEL_LOAD_SECONDS])
    assert ap._compiled_ready(result, 1)


def test_fast_newmark_equals_the_loop_with_substeps(run):
    """The substeps (mass and tangent linear, the force's cubic spline between the samples): the compiled twin
    equals the loop on the check's matrices, the tangent varying in time; one substep is the plain rule."""
    big, t, w, r, mass, ref = _check_matrices(run)
    ends = tuple((s * s, relative_rest_tangent(big, ref, s)[1]) for s in (0.0, float(np.max(np.abs(w))) or 1.0))
    kt = ap._tangent_history(ends, w)
    plain = ap._perturbation(mass, big.damping, kt, -r, t)
    np.testing.assert_array_equal(ap._perturbation(mass, big.damping, kt, -r, t, substeps=1), plain)
    for count in (t.size, 3, 2):
        args = (mass[:count], big.damping, kt[:count], -r[:count], t[:count])
        loop = ap._perturbation(*args, substeps=3)
        fast = ap._perturbation(*args, compiled=True, substeps=3)
        assert np.max(np.abs(fast - loop)) <= 1e-10 * np.max(np.abs(loop)), count


@pytest.mark.parametrize("knots", [2, 3, 4, 5, 50, 301])
def test_spline_slopes_are_scipys(knots):
    """The check's spline slopes (written out to spare a ``samtb simulate`` the import of scipy.interpolate) are
    scipy's not-a-knot CubicSpline's, at uneven knots and on several columns, to 1e-13 of their size (measured
    2e-16)."""
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(knots)
    x = np.sort(rng.uniform(0.0, 10.0, knots))
    y = rng.normal(size=(knots, 7))
    ref = CubicSpline(x, y, axis=0)(x, 1)
    assert np.max(np.abs(ap.spline_slopes(x, y) - ref)) <= 1e-13 * np.max(np.abs(ref))


def test_the_check_does_not_import_scipy_interpolate():
    """Importing scipy.interpolate costs a ``samtb simulate`` 0.1-0.4 s (docs/benchmarks.md): the after-run check
    must not need it."""
    import subprocess
    import sys

    code = ("import sys, samtb.api, samtb.analysis.aposteriori; "
            "print('scipy.interpolate' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.strip()
    assert out == "False"


def test_a_large_model_counts_its_size(monkeypatch):
    """A sample of the NREL 5-MW blade's check (20 modes: 1428 nodes x 40 coordinates) counts its size over the
    measured model's (fgm_wedge at 5 modes: weight 1), so its 72-sample check takes the compiled path when the
    kernels are in the cache (measured: 1.5 s numpy, 0.17 s compiled), where the samples alone kept it on numpy;
    the examples' small models still count 1 a sample."""
    blade = api.model_of(_case("nrel5mw_blade.toml", 20))
    assert ap.sample_weight(blade) == pytest.approx(1428 * 40 / (52 * 11))
    assert ap.sample_weight(api.model_of(_case("fgm_wedge.toml", 5))) == 1.0
    assert ap.sample_weight(api.model_of(_case("kane.toml", 5))) == 1.0
    monkeypatch.setattr(ap, "_kernels_loaded", lambda: False)
    monkeypatch.setattr(ap, "_NUMPY_SECONDS", [0.0])
    result = SimpleNamespace(model=blade, stats=SimpleNamespace(method="Radau (compiled)", compile_time=1.0))
    assert ap._compiled_ready(result, 72)
    small = SimpleNamespace(model=api.model_of(_case("kane.toml", 5)), stats=result.stats)
    assert not ap._compiled_ready(small, 72)
