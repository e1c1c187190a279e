"""The compiled right-hand side (samtb.solve.kernels) equals the numpy model to round-off."""

import numpy as np
import pytest

from samtb import Beam, FreeHub, Homogeneous, Hub, ModelOptions, PowerLaw, SpinUp, TaperedSection, build_model
from samtb.solve.integrate import _System
from samtb.model.motion import ConstantSpeed, TabulatedMotion

kernels = pytest.importorskip("samtb.solve.kernels")
if not kernels.HAVE_NUMBA:
    pytest.skip("numba not installed", allow_module_level=True)

BEAM = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2), PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))


@pytest.mark.parametrize("theory,basis,rot", [
    ("timoshenko", "default", False), ("timoshenko", "paper", True), ("euler-bernoulli", "default", False),
    ("hybrid", "default", False), ("linear", "default", False),
])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), ConstantSpeed(3.0, 0.2), FreeHub.constant(2.0, initial_speed=1.0),
                                    FreeHub.pulse(5.0, 2.0, initial_speed=0.5)], ids=["spinup", "constant", "free", "pulse"])
def test_compiled_rhs_equals_numpy(theory, basis, rot, motion):
    """Same equations; M and h agree to 1e-13 (summation order only). The accelerations come from
    different factorizations of the same SPD system (Cholesky in the kernel, LU in numpy), so they
    agree to cond(M)·eps: cond(M) reaches 6e3 with rotary inertia here, hence 1e-10 of the largest entry."""
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(theory=theory, modes=4, basis=basis, rotary_inertia=rot))
    system = _System(model, motion)
    rng = np.random.default_rng(2)
    size = 2 * model.n + (2 if system.free else 0)
    y = 0.05 * rng.standard_normal(size)
    args = kernels.pack(model, motion)
    for t in (0.3, 7.0, 20.0):
        ref = system(t, y)
        got = kernels.rhs(t, y, args)
        assert np.max(np.abs(got - ref)) <= 1e-10 * np.max(np.abs(ref))
    mass, h = model.mass_and_bias(y[: model.n], y[model.n : 2 * model.n], 1.3)
    mk, hk = kernels.mass_and_bias(args, y[: model.n].copy(), y[model.n : 2 * model.n].copy(), 1.3)
    assert np.allclose(mk, mass, rtol=1e-13, atol=1e-13 * np.abs(mass).max())
    assert np.allclose(hk, h, rtol=1e-13, atol=1e-13 * np.abs(h).max())


def test_check_flags_divergence_and_unsupported_motions():
    model = build_model(BEAM, Hub(), ModelOptions(modes=3))
    args = kernels.pack(model, SpinUp(1.0, 1.0), max_slope=0.5)
    y = np.zeros(2 * model.n)
    assert kernels.check(0.0, y, args) == 0
    y[1] = 2.0
    assert kernels.check(0.0, y, args) == 1
    table = TabulatedMotion((0.0, 1.0, 2.0, 3.0), (0.0, 0.1, 0.4, 0.9))
    assert not kernels.supported(table)
    with pytest.raises(ValueError):
        kernels.pack(model, table)


@pytest.mark.parametrize("rot", [False, True])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), FreeHub.pulse(5.0, 2.0, initial_speed=0.5)], ids=["spinup", "free"])
def test_compiled_outputs_equal_numpy(motion, rot):
    """The compiled derived histories (torque, root loads, energies...) equal the batched numpy ones."""
    from samtb.solve.integrate import _outputs, _outputs_compiled

    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4, rotary_inertia=rot))
    rng = np.random.default_rng(4)
    size = 2 * model.n + (2 if isinstance(motion, FreeHub) else 0)
    t = np.linspace(0.0, 20.0, 7)
    states = 0.03 * rng.standard_normal((t.size, size))
    a, b = _outputs_compiled(model, motion, t, states), _outputs(model, motion, t, states)
    assert set(a) == set(b)
    for key in a:
        scale = max(np.abs(b[key]).max(), 1e-300)
        assert np.max(np.abs(a[key] - b[key])) <= 1e-11 * scale, key
