"""A hinged root (docs/model.md §3.10): the bases that free psi(0), the hinge spring in K and the damper in D.

References are independent of samtb: closed forms of the pinned-free and spring-hinged Euler–Bernoulli
beam, and the exactness of the clamped bases being unchanged (bit for bit)."""

import numpy as np
import pytest
from scipy.optimize import brentq

from samtb import Beam, Homogeneous, Hub, ModelOptions, TaperedSection, build_model
from samtb.analysis.bending import bending_problem_from_model
from samtb.model.bases import IntegratedLegendre, WithConstant, field_bases
from samtb.model.root import RootCondition

BEAM = Beam(1.0, TaperedSection(1e-3, 1e-7), Homogeneous(2700.0, 70e9))
HINGE = RootCondition("hinged")


def uniform_props():
    p = BEAM.properties(np.zeros(1))
    return float(p.bending_stiffness[0]), float(p.mass[0])


def roots(f, count, top=14.0):
    """The first ``count`` roots of f on (0, top] by a sign scan and brentq."""
    xs = np.linspace(1e-3, top, 4000)
    v = f(xs)
    out = [brentq(f, xs[i], xs[i + 1], xtol=1e-14) for i in range(xs.size - 1) if v[i] * v[i + 1] < 0]
    return np.array(out[:count])


def spring_hinged(kbar):
    r"""Characteristic function of the uniform Euler–Bernoulli beam with a rotational spring at a pinned
    root and a free tip, :math:`\bar k = kl/EI`, :math:`\lambda = \beta l`:

    .. math:: \bar k\,(1 + \cos\lambda\cosh\lambda) = \lambda(\sin\lambda\cosh\lambda - \cos\lambda\sinh\lambda).

    Derivation: :math:`w = a\cos\beta x + b\sin\beta x + c\cosh\beta x + d\sinh\beta x` with
    :math:`w(0) = 0`, :math:`EIw''(0) = k\,w'(0)` (the natural condition of
    :math:`U = \tfrac12\int EIw''^2 + \tfrac12 k w'(0)^2`) and :math:`w''(l) = w'''(l) = 0`; the 4x4
    determinant is checked against this form in :func:`test_spring_hinged_closed_form_is_the_determinant`.
    Limits: :math:`\bar k = 0` gives :math:`\tan\lambda = \tanh\lambda` (pinned-free),
    :math:`\bar k\to\infty` gives :math:`1 + \cos\lambda\cosh\lambda = 0` (clamped-free); cf. Blevins,
    *Formulas for Natural Frequency and Mode Shape* (1979), Table 8-1."""
    return lambda x: kbar * (1 + np.cos(x) * np.cosh(x)) - x * (np.sin(x) * np.cosh(x) - np.cos(x) * np.sinh(x))


def test_spring_hinged_closed_form_is_the_determinant():
    """The closed form above vanishes where the boundary-condition determinant does (to 1e-9 of lambda)."""
    kbar = 3.0

    def det(lam):
        c, s, ch, sh = np.cos(lam), np.sin(lam), np.cosh(lam), np.sinh(lam)
        a = np.array([[1, 0, 1, 0],                                     # w(0) = 0
                      [-lam, -kbar, lam, -kbar],                        # l w''(0) = kbar w'(0), per beta
                      [-c, -s, ch, sh],                                 # w''(l) = 0
                      [s, -c, sh, ch]])                                 # w'''(l) = 0
        return np.linalg.det(a)

    lam_det = roots(np.vectorize(det), 3)
    lam_cf = roots(spring_hinged(kbar), 3)
    assert np.allclose(lam_det, lam_cf, rtol=1e-9)


def test_clamped_bases_are_unchanged():
    """root = "clamped" (the default) returns exactly the bases it always did, so clamped models are
    bit-identical; "hinged" adds the constant (the rigid rotation about the hinge) to psi's family."""
    for theory in ("timoshenko", "euler-bernoulli"):
        for basis in ("default", "paper"):
            assert field_bases(basis, theory, 5) == field_bases(basis, theory, 5, "clamped")
    eb = field_bases("default", "euler-bernoulli", 5, "hinged")
    assert eb.alpha == WithConstant(IntegratedLegendre(5)) and eb.condensed is None
    ti = field_bases("default", "timoshenko", 5, "hinged")
    assert ti.condensed == WithConstant(IntegratedLegendre(5)) and ti.condensed_field == "psi"
    assert ti.alpha == WithConstant(IntegratedLegendre(5))
    a = build_model(BEAM, Hub(0.2), ModelOptions(modes=4))
    b = build_model(BEAM, Hub(0.2), ModelOptions(modes=4), root=RootCondition())
    assert np.array_equal(a.stiffness, b.stiffness) and a.damping is None and a.psi_root is None


def test_paper_basis_is_refused_for_a_hinge():
    with pytest.raises(ValueError, match="root.kind = 'hinged' needs model.basis = 'default'"):
        build_model(BEAM, Hub(), ModelOptions(basis="paper", modes=4), root=HINGE)


def test_condensed_shear_cannot_carry_a_damper():
    """The condensed psi with a damper would obey a first-order law, not C = R A: refused, naming the keys."""
    with pytest.raises(ValueError, match="root.damping"):
        build_model(BEAM, Hub(), ModelOptions(modes=4), root=RootCondition("hinged", 10.0, 1.0))
    with pytest.raises(ValueError, match="root.damping"):
        build_model(BEAM, Hub(), ModelOptions(modes=4, retardation_time=1e-3), root=RootCondition("hinged", 10.0))
    # rotary inertia makes psi dynamic; Euler–Bernoulli has no condensed field: both accepted
    m = build_model(BEAM, Hub(), ModelOptions(modes=4, rotary_inertia=True), root=RootCondition("hinged", 10.0, 1.0))
    assert m.damped and np.allclose(m.damping, 1.0 * np.outer(m.psi_root, m.psi_root))
    m = build_model(BEAM, Hub(), ModelOptions(theory="euler-bernoulli", modes=4, retardation_time=1e-3),
                    root=RootCondition("hinged", 10.0, 2.0))
    k_material = build_model(BEAM, Hub(), ModelOptions(theory="euler-bernoulli", modes=4), root=HINGE).stiffness
    assert np.allclose(m.damping, 1e-3 * k_material + 2.0 * np.outer(m.psi_root, m.psi_root), rtol=1e-14, atol=0)
    assert np.allclose(m.stiffness, k_material + 10.0 * np.outer(m.psi_root, m.psi_root), rtol=1e-14, atol=0)


@pytest.mark.parametrize("bad", [dict(kind="pinned"), dict(kind="hinged", stiffness=-1.0),
                                 dict(kind="hinged", damping=float("nan")), dict(kind="clamped", stiffness=5.0)])
def test_root_condition_checks_its_values(bad):
    with pytest.raises(ValueError, match="root"):
        RootCondition(**bad)


def test_pinned_free_frequencies_converge_spectrally():
    """Non-rotating hinged, spring-free uniform EB beam: tan(b) = tanh(b), b = 3.9266, 7.0686, 10.2102
    (Blevins 1979, Table 8-1), omega = b^2 sqrt(EI/(rho A l^4)), plus the rigid mode omega = 0.
    Convergence in modes per field (errors of modes 2-4, seen): 6: 1e-6 / 2e-4 / 3e-2, 8: 6e-10 / 9e-7 /
    6e-4, 10: 3e-11 / 1e-9 / 4e-6, 12: 3e-11 / 2e-10 / 1.3e-8: spectral, as for the clamped basis.
    Tolerance at 12 modes: 1e-8 on the first three elastic modes (the b values are exact to ~1e-12)."""
    ei, m = uniform_props()
    b = roots(spring_hinged(0.0), 3)
    assert np.allclose(b, [3.926602312, 7.068582745, 10.21017612], rtol=1e-9)
    ref = b**2 * np.sqrt(ei / m)
    errors = []
    for modes in (6, 8, 10, 12):
        model = build_model(BEAM, Hub(), ModelOptions(theory="euler-bernoulli", modes=modes), root=HINGE)
        modes_ = bending_problem_from_model(model).solve(0.0, 4)
        assert abs(modes_.eigenvalues[0]) <= 1e-12 * modes_.eigenvalues[1]       # the rigid rotation
        errors.append(np.abs(modes_.frequencies[1:4] / ref - 1))
    errors = np.array(errors)
    assert np.all(np.diff(errors[:, 2]) < 0)                                     # converges
    assert errors[-1].max() < 2e-8


@pytest.mark.parametrize("kbar", [0.5, 2.0, 10.0])
def test_spring_hinged_frequencies_match_the_closed_form(kbar):
    """Spring-hinged cantilever at rest, k = kbar EI/l (closed form of :func:`spring_hinged`, brentq).
    Seen at 14 modes: <= 4e-14 for the first three; at 10 modes 8e-10. Tolerance 1e-11 at 14 modes."""
    ei, m = uniform_props()
    ref = roots(spring_hinged(kbar), 3) ** 2 * np.sqrt(ei / m)
    model = build_model(BEAM, Hub(), ModelOptions(theory="euler-bernoulli", modes=14),
                        root=RootCondition("hinged", kbar * ei / BEAM.length))
    got = bending_problem_from_model(model).solve(0.0, 3).frequencies
    assert np.max(np.abs(got / ref - 1)) < 1e-11


@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
def test_stiff_spring_recovers_the_clamp(theory):
    """k -> infinity: the hinged model's frequencies (at rest and rotating, both planes) tend to the
    clamped model's as EI/(k l) (the root rotation psi(0) ~ M/k). k = 1e6 EI/l: 1e-5 relative, seen ~2e-6."""
    ei, _ = uniform_props()
    opts = ModelOptions(theory=theory, modes=8)
    clamped = build_model(BEAM, Hub(0.1), opts)
    hinged = build_model(BEAM, Hub(0.1), opts, root=RootCondition("hinged", 1e6 * ei / BEAM.length))
    for plane in ("chordwise", "flapwise"):
        for speed in (0.0, 50.0):
            a = bending_problem_from_model(clamped, plane).solve(speed, 3).frequencies
            b = bending_problem_from_model(hinged, plane).solve(speed, 3).frequencies
            assert np.max(np.abs(b / a - 1)) < 1e-5
            assert np.max(np.abs(b / a - 1)) > 1e-9        # a finite spring is softer: the check has teeth
