"""Kelvin–Voigt structural damping in the model (docs/model.md §3.7): the damping force of
Model.mass_and_bias is dR/dqdot of the dissipation function R = 1/2 int eta (EA eps_dot^2 + EI psi_dot'^2
+ kGA gamma_dot^2) ds evaluated independently (fine grid, the bases evaluated afresh, finite differences),
the exact condensation of the shear field, and the complex eigenvalues of the damped linearisation."""

import dataclasses

import numpy as np
import pytest

from samtb import Beam, Homogeneous, Hub, ModelOptions, PowerLaw, TaperedSection, build_model
from samtb.analysis.coupled import coupled_modes, linearise

#: the deep graded wedge of Fig. 5 section (2): shear matters, and the properties vary along the span
BEAM = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2), PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))
ETA = 3e-3


def dissipation(model, q_dot, points=200):
    """R = 1/2 eta int (EA eps_dot^2 + EI psi_dot'^2 + kGA gamma_dot^2) ds by Gauss–Legendre on ``points``
    nodes, from the fields as docs/model.md §3.1 defines them (not from the model's matrices).

    Uncondensed coordinates only (every coordinate dynamic): ``q_dot = [A, B(, C)]`` rates."""
    xi, w = np.polynomial.legendre.leggauss(points)
    xi, w = 0.5 * (xi + 1.0), 0.5 * w
    length = model.beam.length
    props = model.beam.properties(xi)
    na, ne = model.n_alpha, model.n_epsilon
    b = model.bases
    fa, dfa = b.alpha.evaluate(xi)
    fe, _ = b.epsilon.evaluate(xi)
    a_dot, e_dot = fa @ q_dot[:na], fe @ q_dot[na : na + ne]
    if b.condensed is None:                    # Euler–Bernoulli: psi = alpha, gamma = 0
        psi_slope, gamma = (dfa @ q_dot[:na]) / length, 0.0 * xi
    else:
        fc, dfc = b.condensed.evaluate(xi)
        c_dot = q_dot[na + ne :]
        if b.condensed_field == "psi":         # default basis: psi = Phi_c C, gamma = alpha - psi
            psi_slope, gamma = (dfc @ c_dot) / length, a_dot - fc @ c_dot
        else:                                  # paper basis: gamma = Phi_c C, psi = alpha - gamma
            psi_slope, gamma = (dfa @ q_dot[:na] - dfc @ c_dot) / length, fc @ c_dot
    density = props.axial_stiffness * e_dot**2 + props.bending_stiffness * psi_slope**2 + props.shear_stiffness * gamma**2
    return 0.5 * model.options.retardation_time * length * float(w @ density)


def damping_force(model, q, q_dot, theta_dot=1.7):
    """The velocity-proportional part of the bias that the damping adds: h(eta) - h(0) at the same state."""
    undamped = build_model(model.beam, model.hub, dataclasses.replace(model.options, retardation_time=0.0))
    return model.mass_and_bias(q, q_dot, theta_dot)[1][1:] - undamped.mass_and_bias(q, q_dot, theta_dot)[1][1:]


@pytest.mark.parametrize("theory,basis", [("timoshenko", "default"), ("timoshenko", "paper"), ("euler-bernoulli", "default"),
                                          ("hybrid", "default"), ("linear", "default")])
def test_damping_force_is_the_gradient_of_the_dissipation_function(theory, basis):
    """dR/dqdot by central differences of the independent R (exact for a quadratic R up to round-off): the
    damping force of every theory, uncondensed (the shear field dynamic, rotary_inertia = true, when there
    is one). Tolerance 1e-7 of the largest entry: differences of R on a 200-point rule; seen 4e-12."""
    rot = theory == "timoshenko"
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(theory=theory, basis=basis, modes=4, rotary_inertia=rot,
                                                          retardation_time=ETA))
    rng = np.random.default_rng(4)
    q, q_dot = 0.02 * rng.standard_normal(model.n), rng.standard_normal(model.n)
    q_dot[model.slices["epsilon"]] *= 1e-3
    got = damping_force(model, q, q_dot)
    ref = np.empty(model.n)
    for k in range(model.n):
        step = 1e-4 * max(1.0, abs(q_dot[k]))
        up, dn = q_dot.copy(), q_dot.copy()
        up[k] += step
        dn[k] -= step
        ref[k] = (dissipation(model, up) - dissipation(model, dn)) / (2 * step)
    assert np.max(np.abs(got - ref)) <= 1e-7 * np.max(np.abs(ref))


@pytest.mark.parametrize("basis", ["default", "paper"])
def test_condensed_damping_is_exact(basis):
    """docs/model.md §3.7: with one eta on every strain the inertia-free row reads
    K_CA(a + eta a_dot) + K_CC(c + eta c_dot) = 0, so c = R a holds for all time from a consistent start and
    the damping force on the retained coordinates is eta K_cond q_dot. Check it against the uncondensed
    stiffness (the model with the shear field dynamic): with c_dot = R a_dot its C rows vanish and its (A, B)
    rows equal the condensed force, to round-off (1e-10 of the largest entry)."""
    cond = build_model(BEAM, Hub(), ModelOptions(basis=basis, modes=4, retardation_time=ETA))
    full = build_model(BEAM, Hub(), ModelOptions(basis=basis, modes=4, rotary_inertia=True, retardation_time=ETA))
    na, ne = cond.n_alpha, cond.n_epsilon
    rng = np.random.default_rng(5)
    rates = rng.standard_normal(cond.n)
    q_full_dot = np.concatenate([rates, cond.recovery @ rates[:na]])
    force_full = ETA * full.stiffness @ q_full_dot
    force_cond = damping_force(cond, np.zeros(cond.n), rates)
    scale = np.abs(force_full).max()
    assert np.max(np.abs(force_full[na + ne :])) <= 1e-10 * scale
    assert np.max(np.abs(force_full[: na + ne] - force_cond)) <= 1e-10 * scale


def test_zero_retardation_time_leaves_the_equations_unchanged():
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4))
    same = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4, retardation_time=0.0))
    rng = np.random.default_rng(6)
    q, q_dot = 0.02 * rng.standard_normal(model.n), rng.standard_normal(model.n)
    for a, b in zip(model.mass_and_bias(q, q_dot, 2.0), same.mass_and_bias(q, q_dot, 2.0)):
        assert np.array_equal(a, b)
    assert same.dissipation_rate(q_dot) == 0.0


@pytest.mark.parametrize("value", [-1e-3, float("nan"), float("inf")])
def test_bad_retardation_time_is_refused(value):
    with pytest.raises(ValueError, match="retardation_time"):
        ModelOptions(retardation_time=value)


def test_complex_eigenvalues_give_zeta_of_stiffness_proportional_damping():
    """The non-rotating linearisation is M x'' + eta K x' + K x = 0 with C = eta K: every mode has
    zeta_k = eta omega_k / 2 and damped frequency omega_k sqrt(1 - zeta_k^2), omega_k the undamped ones
    (classical modal damping; Clough & Penzien, Dynamics of Structures, §12). Checked for the 4 lowest
    modes (zeta 0.015 to 0.3) to 1e-9; seen 9e-13."""
    eta = 2e-4
    undamped = coupled_modes(linearise(build_model(BEAM, Hub(), ModelOptions(modes=4)), 0.0, reference="undeformed"))
    damped = coupled_modes(linearise(build_model(BEAM, Hub(), ModelOptions(modes=4, retardation_time=eta)), 0.0,
                                     reference="undeformed"))
    omega = undamped.frequencies[:4]
    zeta = eta * omega / 2
    assert np.all(undamped.damping_ratios == 0.0)
    np.testing.assert_allclose(damped.damping_ratios[:4], zeta, rtol=1e-9)
    np.testing.assert_allclose(damped.frequencies[:4], omega * np.sqrt(1 - zeta**2), rtol=1e-9)
    np.testing.assert_allclose(damped.natural_frequencies[:4], omega, rtol=1e-9)
