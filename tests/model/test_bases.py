"""Shape families (samtb.model.bases): the properties the model relies on."""

import numpy as np
import pytest

from samtb.model.bases import IntegratedLegendre, Legendre, Sine, WithConstant, field_bases
from samtb.model.quadrature import gauss_elements


def _gram(values, quad):
    """Gram matrix int_0^1 v_i v_j dxi of sampled shapes by the quadrature they were sampled on."""
    return values.T @ (quad.weights[:, None] * values)


def test_integrated_legendre_derivatives_orthonormal_and_zero_at_root():
    quad = gauss_elements(2, 20)
    fam = IntegratedLegendre(8)
    v, d = fam.evaluate(quad.xi)
    assert np.allclose(_gram(d, quad), np.eye(8), atol=1e-13)
    assert np.allclose(fam.root(), 0.0, atol=1e-15)
    # derivative consistent with values: the cumulative integral of d reproduces v
    assert np.allclose(quad.cumulative[:-1] @ d, v, atol=1e-13)


def test_legendre_orthogonal():
    quad = gauss_elements(2, 20)
    v, d = Legendre(6).evaluate(quad.xi)
    assert np.allclose(_gram(v, quad), np.diag(1.0 / (2 * np.arange(6) + 1)), atol=1e-14)
    # derivative by differences
    h = 1e-6
    vp, _ = Legendre(6).evaluate(quad.xi + h)
    vm, _ = Legendre(6).evaluate(quad.xi - h)
    assert np.allclose((vp - vm) / (2 * h), d, atol=1e-6)


def test_sine_is_paper_eq8():
    xi = np.linspace(0, 1, 7)
    v, d = Sine(3).evaluate(xi)
    for i in range(1, 4):
        assert np.allclose(v[:, i - 1], np.sin((i - 0.5) * np.pi * xi) / np.sqrt(2))
        assert np.allclose(d[:, i - 1], (i - 0.5) * np.pi * np.cos((i - 0.5) * np.pi * xi) / np.sqrt(2))


def test_default_timoshenko_bases_allow_root_shear_and_clamp_psi():
    b = field_bases("default", "timoshenko", 5)
    assert b.condensed_field == "psi"
    assert np.allclose(b.condensed.root(), 0.0)            # psi(0) = 0: the clamp
    assert b.alpha.size == 6 and b.alpha.root()[0] == 1.0  # alpha(0) = gamma(0) free
    # the Euler-Bernoulli limit psi = alpha is representable: the psi space lies in the alpha space
    xi = np.linspace(0, 1, 40)
    pa, _ = WithConstant(IntegratedLegendre(5)).evaluate(xi)
    pc, _ = b.condensed.evaluate(xi)
    coef, *_ = np.linalg.lstsq(pa, pc, rcond=None)
    assert np.allclose(pa @ coef, pc, atol=1e-12)


def test_paper_bases_and_errors():
    b = field_bases("paper", "timoshenko", 3)
    assert b.condensed_field == "gamma" and isinstance(b.alpha, Sine)
    assert field_bases("default", "euler-bernoulli", 3).condensed is None
    with pytest.raises(ValueError):
        field_bases("fourier", "timoshenko", 3)
    with pytest.raises(ValueError):
        field_bases("default", "timoshenko", 0)
