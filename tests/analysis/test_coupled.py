"""The coupled chordwise model (samtb.analysis.coupled): the planar model linearised about its steady state.

Against Hamza-Cherif & Houmat (2004), finite differences of the model's own bias, and the bending-only
problem and the exact bar at rest. Checks normalised as in tests/analysis/test_bending.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis_helpers import check, dl_beam
from samtb.analysis.bending import bending_problem
from samtb.analysis.coupled import CoupledProblem, linearise, steady_state_newton
from samtb.io.case import load_case
from samtb.model.beam import Hub
from samtb.model.equations import ModelOptions, build_model
from samtb.solve.integrate import steady_state


HAMZA_CHERIF_HOUMAT = {2: 3.6195, 4: 3.8880, 6: 4.2393, 8: 4.6105, 10: 4.9700}


def uniform_model(slenderness=70.0, modes=10, theory="euler-bernoulli", **kw):
    beam, i0 = dl_beam(slenderness=slenderness, modulus_ratio=3.059)
    return build_model(beam, Hub(0.0), ModelOptions(theory=theory, modes=modes, **kw)), i0


def coupled_first(model, i0, lam, reference):
    return CoupledProblem(model, reference).solve(lam * np.sqrt(i0), 3).frequencies[0] / np.sqrt(i0)


def test_coupled_hamza_cherif_houmat_undeformed():
    """Coupled chordwise (bending + stretch + Coriolis), uniform EB beam of slenderness 70, sigma = 0:
    Hamza-Cherif & Houmat (2004) via docs/model.md §6, lambda = 2..10 -> 3.6195, 3.8880, 4.2393, 4.6105, 4.9700.

    Their model (that of Yoo & Shin 1998) is linearised about the undeformed beam: samtb's
    reference="undeformed". The printed values are samtb's truncated to 4 decimals (all five differences lie
    in [0, 1e-4)); tolerance atol = 1e-4, one unit of the last digit. Observed worst 7e-5.
    """
    model, i0 = uniform_model()
    got = [coupled_first(model, i0, lam, "undeformed") for lam in HAMZA_CHERIF_HOUMAT]
    ref = np.array(list(HAMZA_CHERIF_HOUMAT.values()))
    check(got, ref, atol=1e-4)
    assert np.all(np.array(got) >= ref)          # truncation, not rounding


def test_coupled_steady_state_linearisation():
    """Linearised about the steady *stretched* state (the default), the same frequencies differ from the
    undeformed-state ones by O(eps_s), the steady root strain eps_s ~ Omega^2 l^2 rho/(2E) = lambda^2/(2 S^2).

    Asserted: (1) lambda = 2, 4 agree with Hamza-Cherif & Houmat to rtol 1e-3 (the brief's tolerance;
    eps_s <= 1.6e-3 there); (2) for every lambda the relative difference to the undeformed linearisation
    lies between 0.2 eps_s and 0.8 eps_s (observed 0.42–0.66 eps_s); (3) at S = 700 the difference at lambda = 10
    is 100x smaller (ratio 100 +- 10 %): it is the geometric effect of the stretch, not a numerical error.
    The brief's rtol = 1e-3 against the printed values does NOT hold for lambda >= 6 (differences
    1.8e-3, 2.9e-3, 4.3e-3): see docs/vibration.md.
    """
    model, i0 = uniform_model()
    for lam, ref in HAMZA_CHERIF_HOUMAT.items():
        st = coupled_first(model, i0, lam, "steady")
        un = coupled_first(model, i0, lam, "undeformed")
        eps = lam**2 / (2 * 70.0**2)
        if lam <= 4:
            check(st, ref, rtol=1e-3)
        assert 0.2 * eps < 1 - st / un < 0.8 * eps
    diffs = []
    for s in (70.0, 700.0):
        m, i = uniform_model(s)
        diffs.append(1 - coupled_first(m, i, 10.0, "steady") / coupled_first(m, i, 10.0, "undeformed"))
    check(diffs[0] / diffs[1], 100.0, rtol=0.1)


@pytest.mark.parametrize("theory, rotary", [("euler-bernoulli", False), ("timoshenko", False),
                                            ("timoshenko", True), ("hybrid", False)])
def test_linearisation_against_finite_differences(theory, rotary):
    """K = dh_q/dq and G = dh_q/dqdot of the model's own bias (Model.mass_and_bias) by central differences.

    At a perturbed (non-equilibrium) state of the FGM wedge example, at 30 rad/s on a 0.3 m hub. G by central
    differences is exact up to round-off (h_q is quadratic in qdot), rtol 1e-10; K has an O(h^2) truncation
    with h = 1e-6 rad / 1e-9 strain, rtol 1e-8 of max|K|. G must be skew-symmetric and K symmetric (the
    system is conservative at constant hub speed) to round-off (1e-12 relative); the steady state equals
    samtb.solve.integrate.steady_state (rtol 1e-10); the kinetic-energy split sums to M.
    """
    case = load_case("examples/fgm_wedge.toml")
    model = build_model(case.beam, Hub(0.3), ModelOptions(theory=theory, modes=5, rotary_inertia=rotary))
    w = 30.0
    qs = steady_state_newton(model, w)
    check(qs, steady_state(model, w), atol=1e-10 * np.abs(qs).max())
    rng = np.random.default_rng(1)
    q = qs.copy()
    q[: model.n_alpha] += 1e-2 * rng.standard_normal(model.n_alpha)
    lin = linearise(model, w, q)
    n = model.n
    hq = lambda qq, qd: model.mass_and_bias(qq, qd, w)[1][1:]  # noqa: E731
    k_fd, g_fd = np.zeros((n, n)), np.zeros((n, n))
    for j in range(n):
        h = 1e-9 if model.n_alpha <= j < model.n_translational else 1e-6
        e = np.zeros(n)
        e[j] = h
        k_fd[:, j] = (hq(q + e, 0 * e) - hq(q - e, 0 * e)) / (2 * h)
        e[j] = 0.1
        g_fd[:, j] = (hq(q, e) - hq(q, -e)) / 0.2
    ks, gs = np.abs(lin.stiffness).max(), np.abs(lin.gyroscopic).max()
    check(lin.stiffness, k_fd, atol=1e-8 * ks)
    check(lin.gyroscopic, g_fd, atol=1e-10 * gs)
    check(lin.gyroscopic, -lin.gyroscopic.T, atol=1e-12 * gs)
    check(k_fd, k_fd.T, atol=1e-8 * ks)
    check(lin.axial_mass + lin.transverse_mass + lin.rotary_mass, lin.mass, atol=1e-14 * np.abs(lin.mass).max())


def test_coupled_at_rest_and_participation():
    """At Omega = 0 the coupled problem splits: its bending frequencies equal the bending-only problem on the
    same basis (rtol 1e-10, round-off), and its axial ones the exact bar frequencies (2k - 1) pi/2 sqrt(EA/rho A)/l
    (uniform, S = 70: dimensionless (2k - 1) pi/2 * 70; the Legendre stretch basis with 10 modes converges to
    < 1e-9, rtol 1e-8). Participation: bending-dominated modes ~1, axial ~0, and the two shares sum to 1.
    """
    model, i0 = uniform_model(modes=10)
    s = CoupledProblem(model).solve(0.0, 8)
    f = s.frequencies / np.sqrt(i0)
    bend = f[s.bending_participation > 0.5]
    ax = f[s.bending_participation < 0.5]
    beam, _ = dl_beam(slenderness=70.0)
    check(bend, bending_problem(beam, modes=10).solve(0.0, bend.size).frequencies / np.sqrt(i0), rtol=1e-10)
    check(ax[:2], np.array([1, 3]) * np.pi / 2 * 70.0, rtol=1e-8)
    check(s.bending_participation + s.axial_participation, 1.0, atol=1e-12)
    s = CoupledProblem(model).solve(5.0 * np.sqrt(i0), 8)
    assert np.all(np.abs(s.real_parts) < 1e-8 * s.frequencies.max())       # undamped and stable here
