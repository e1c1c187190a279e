"""Material laws along the beam axis (samtb.model.materials) against their closed forms.

Each law maps xi = s/l to (rho, E, G) through ``at(xi)`` (docs/model.md §4):
homogeneous constants with G = E / (2 (1 + nu)); the two-phase power law of
paper eq. 24, P(xi) = (P_tip - P_root) xi^N + P_root; the polynomial law of
paper eq. 27; and user callables.
"""

import numpy as np
import pytest

from samtb.model.materials import FunctionMaterial, Homogeneous, PowerLaw, Polynomial

# the paper's phases (docs/model.md §4): aluminium as printed (2027 kg/m^3) and ceramic
ALUMINIUM = Homogeneous(2027.0, 70e9, 0.3)
CERAMIC = Homogeneous(5700.0, 200e9, 0.3)
XI = np.array([0.0, 0.25, 0.5, 0.75, 1.0])


# ---------------------------------------------------------------- homogeneous

def test_homogeneous_constants_and_shear_from_poisson():
    rho, e, g = ALUMINIUM.at(XI)
    assert rho.shape == e.shape == g.shape == XI.shape
    np.testing.assert_array_equal(rho, 2027.0)
    np.testing.assert_array_equal(e, 70e9)
    assert ALUMINIUM.shear == pytest.approx(70e9 / 2.6, rel=1e-15)      # G = E / (2 (1 + 0.3))
    np.testing.assert_array_equal(g, ALUMINIUM.shear)


def test_homogeneous_given_shear_modulus_overrides_poisson():
    m = Homogeneous(7800.0, 210e9, 0.3, shear_modulus_value=70e9)
    assert m.shear == 70e9
    assert m.at(0.5)[2] == 70e9


def test_homogeneous_keeps_the_shape_of_xi():
    xi = np.linspace(0.0, 1.0, 12).reshape(3, 4)
    assert all(a.shape == (3, 4) for a in ALUMINIUM.at(xi))
    assert all(np.shape(a) == () for a in ALUMINIUM.at(0.3))


@pytest.mark.parametrize("kw, match", [
    (dict(density=0.0, youngs_modulus=1.0), "density"),
    (dict(density=float("nan"), youngs_modulus=1.0), "density"),
    (dict(density=1.0, youngs_modulus=-1.0), "youngs_modulus"),
    (dict(density=1.0, youngs_modulus=1.0, poisson_ratio=0.5), "poisson_ratio"),
    (dict(density=1.0, youngs_modulus=1.0, poisson_ratio=-1.0), "poisson_ratio"),
    (dict(density=1.0, youngs_modulus=1.0, shear_modulus_value=0.0), "shear_modulus"),
])
def test_homogeneous_rejects_unphysical_values(kw, match):
    with pytest.raises(ValueError, match=match):
        Homogeneous(**kw)


# ---------------------------------------------------------------- power law (paper eq. 24)

@pytest.mark.parametrize("index", [0.5, 1.0, 2.0, 5.0])
def test_power_law_root_tip_and_mid_values(index):
    law = PowerLaw(ALUMINIUM, CERAMIC, index)      # paper case 1: aluminium root, ceramic tip
    rho, e, g = law.at(XI)
    for value, root, tip in ((rho, 2027.0, 5700.0), (e, 70e9, 200e9), (g, ALUMINIUM.shear, CERAMIC.shear)):
        assert value[0] == pytest.approx(root, rel=1e-15)            # xi = 0: the root material
        assert value[-1] == pytest.approx(tip, rel=1e-15)            # xi = 1: the tip material
        assert value[2] == pytest.approx(root + (tip - root) * 0.5**index, rel=1e-14)
        # monotone between the ends for every N > 0
        assert np.all(np.diff(value) > 0)


def test_power_law_index_one_is_linear_and_index_zero_is_the_tip_material():
    rho, e, _ = PowerLaw(ALUMINIUM, CERAMIC, 1.0).at(XI)
    np.testing.assert_allclose(rho, 2027.0 + (5700.0 - 2027.0) * XI, rtol=1e-15)
    np.testing.assert_allclose(e, 70e9 + 130e9 * XI, rtol=1e-15)
    # N = 0: xi^0 = 1 everywhere, including 0^0 at the root
    rho0, e0, g0 = PowerLaw(ALUMINIUM, CERAMIC, 0.0).at(XI)
    np.testing.assert_array_equal(rho0, 5700.0)
    np.testing.assert_array_equal(e0, 200e9)
    np.testing.assert_allclose(g0, CERAMIC.shear, rtol=1e-15)


def test_power_law_swapping_the_ends_is_the_complementary_grading():
    # case 2 (ceramic root) at xi equals root + tip minus case 1 at xi: P1 + P2 = P_a + P_z pointwise
    xi = np.linspace(0.0, 1.0, 9)
    case1 = PowerLaw(ALUMINIUM, CERAMIC, 2.0).at(xi)
    case2 = PowerLaw(CERAMIC, ALUMINIUM, 2.0).at(xi)
    np.testing.assert_allclose(case1[0] + case2[0], 2027.0 + 5700.0, rtol=1e-15)
    np.testing.assert_allclose(case1[1] + case2[1], 270e9, rtol=1e-15)
    # at xi = 2^(-1/2) with N = 2 the two cases cross at the mean
    mid = 2.0**-0.5
    assert PowerLaw(ALUMINIUM, CERAMIC, 2.0).at(mid)[0] == pytest.approx(0.5 * (2027.0 + 5700.0), rel=1e-14)


@pytest.mark.parametrize("index", [-0.5, float("nan"), float("inf")])
def test_power_law_rejects_bad_index(index):
    with pytest.raises(ValueError, match="index"):
        PowerLaw(ALUMINIUM, CERAMIC, index)


# ---------------------------------------------------------------- polynomial (paper eq. 27)

def test_polynomial_law_of_table1_beam_b():
    # paper Table 1 (b): rho/rho0 = 1 + xi, E/E0 = 324/5 + 214/5 xi + 104/5 xi^2 - 6/5 xi^3 - 11/5 xi^4 + xi^5
    b = (324 / 5, 214 / 5, 104 / 5, -6 / 5, -11 / 5, 1.0)
    law = Polynomial((1.0, 1.0), b, density_scale=2.0, modulus_scale=3.0, modulus_ratio=2.5)
    rho, e, g = law.at(XI)
    np.testing.assert_allclose(rho, 2.0 * (1.0 + XI), rtol=1e-15)
    expected = 3.0 * sum(c * XI**i for i, c in enumerate(b))
    np.testing.assert_allclose(e, expected, rtol=1e-14)
    assert e[0] == pytest.approx(3.0 * 324 / 5) and e[-1] == pytest.approx(3.0 * sum(b))
    np.testing.assert_allclose(g, e / 2.5, rtol=1e-15)              # modulus_ratio is E/G


def test_polynomial_constant_is_homogeneous():
    rho, e, g = Polynomial((1.0,), (1.0,)).at(XI)
    np.testing.assert_array_equal(rho, 1.0)
    np.testing.assert_array_equal(e, 1.0)
    np.testing.assert_allclose(g, 1.0 / 2.6, rtol=1e-15)           # default modulus_ratio 2.6 = 2 (1 + 0.3)


# ---------------------------------------------------------------- user callables

def test_function_material_evaluates_and_broadcasts():
    law = FunctionMaterial(lambda x: 1000.0 + 500.0 * x, lambda x: 1e9, lambda x: 4e8 * np.ones_like(x))
    rho, e, g = law.at(XI)
    np.testing.assert_allclose(rho, 1000.0 + 500.0 * XI)
    assert e.shape == XI.shape and np.all(e == 1e9)                  # a scalar result is broadcast
    assert g.shape == XI.shape and np.all(g == 4e8)
