"""Composite Gauss rule and the spectral cumulative-integration operator (samtb.model.quadrature)."""

import numpy as np
import pytest

from samtb.model.quadrature import gauss_elements, gauss_on_prefix, quadrature_rule


@pytest.mark.parametrize("elements,points,grading", [(1, 8, 1.0), (4, 6, 1.0), (5, 7, 4.0)])
def test_polynomials_integrated_exactly(elements, points, grading):
    """Integration exact to degree 2p-1 per element; cumulative exact to degree p-1 (closed forms x^k/(k+1))."""
    quad = gauss_elements(elements, points, grading)
    for k in range(2 * points):
        assert abs(quad.weights @ quad.xi**k - 1.0 / (k + 1)) <= 1e-14
    nodes = np.append(quad.xi, 1.0)
    for k in range(points):
        exact = nodes ** (k + 1) / (k + 1)
        assert np.max(np.abs(quad.cumulative @ quad.xi**k - exact)) <= 1e-14


def test_cumulative_converges_spectrally():
    """int_0^x cos(6 x) = sin(6x)/6: the error falls by orders of magnitude per added point (spectral)."""
    errs = []
    for p in (4, 6, 8, 10, 12):
        quad = gauss_elements(2, p)
        nodes = np.append(quad.xi, 1.0)
        errs.append(np.max(np.abs(quad.cumulative @ np.cos(6 * quad.xi) - np.sin(6 * nodes) / 6)))
    assert errs[-1] < 1e-12
    assert all(b < 0.05 * a for a, b in zip(errs, errs[1:]))


def test_grading_refines_root():
    quad = gauss_elements(4, 5, root_grading=8.0)
    lengths = np.diff(quad.breaks)
    assert lengths[-1] / lengths[0] == pytest.approx(8.0)
    assert quad.breaks[0] == 0.0 and quad.breaks[-1] == 1.0


def test_bad_arguments():
    with pytest.raises(ValueError):
        gauss_elements(0, 5)
    with pytest.raises(ValueError):
        gauss_elements(2, 5, root_grading=0.0)


@pytest.mark.parametrize("modes", [1, 3, 4, 5, 10, 20])
def test_quadrature_rule_from_modes(modes):
    """The rule written once: max(12, modes + 8) points per element (or the given ``points``), and
    max(24, 2 modes + 8) on each [0, xi]; the time model's options and model take it from there."""
    from samtb.model.beam import Beam, Hub
    from samtb.model.equations import ModelOptions, build_model
    from samtb.model.materials import Polynomial
    from samtb.model.sections import TaperedSection

    rule = quadrature_rule(modes)
    assert (rule.points, rule.prefix_points) == (max(12, modes + 8), max(24, 2 * modes + 8))
    assert quadrature_rule(modes, points=7).points == 7
    assert quadrature_rule(modes, points=7).prefix_points == rule.prefix_points
    opts = ModelOptions(theory="euler-bernoulli", modes=modes, elements=3)
    assert opts.quadrature_points == rule.points
    model = build_model(Beam(1.0, TaperedSection(1.0, 1.0), Polynomial((1.0,), (1.0,), 1.0, 1.0, 2.6), 1.0),
                        Hub(), opts)
    assert model.quadrature.size == 3 * rule.points
    assert model.quadrature_points_for_shape == rule.prefix_points


def test_gauss_on_prefix_exact_for_polynomials():
    """An n-point rule on [0, x_j] integrates t^k, k <= 2n - 1, exactly: x_j^(k+1)/(k+1); x = 0 gives 0."""
    xi = np.array([0.0, 0.25, 0.5, 1.0])
    n = 6
    pts, wts = gauss_on_prefix(xi, n)
    assert pts.shape == wts.shape == (xi.size, n)
    for k in range(2 * n):
        got = np.sum(wts * pts**k, axis=1)
        assert np.max(np.abs(got - xi ** (k + 1) / (k + 1))) <= 1e-15
