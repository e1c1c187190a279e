"""Bending-only problems (samtb.analysis.bending): chordwise and flapwise against independent references.

Every check is normalised as |x - ref| / (atol + rtol |ref|) <= 1 with the tolerance
justified where it is set. References: closed forms, exact transfer-matrix and
shooting solutions of the governing ODEs (written here, independent of the
Rayleigh–Ritz code), and published tables with the numbers transcribed.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize

from analysis_helpers import check, dl_beam
from samtb.analysis.bending import bending_problem
from samtb.model.beam import Hub


def first_freqs(beam, i0, lam, count=1, sigma=0.0, **kw):
    p = bending_problem(beam, Hub(sigma), **kw)
    return p.solve(lam * np.sqrt(i0), count).frequencies / np.sqrt(i0)


# ----------------------------------------------------------------------- independent ODE solutions
def cantilever_roots(count=3):
    """Roots beta_k of 1 + cos(beta) cosh(beta) = 0: omega_k = beta_k^2 (uniform EB cantilever, exact)."""
    f = lambda b: 1.0 + np.cos(b) * np.cosh(b)  # noqa: E731
    return np.array([scipy.optimize.brentq(f, (k - 0.5) * np.pi - 0.6, (k - 0.5) * np.pi + 0.6, xtol=1e-15)
                     for k in range(1, count + 1)]) ** 2


def timoshenko_exact(slenderness, modulus_ratio, rotary=True, count=3, top=60.0):
    """Uniform clamped-free Timoshenko beam, exact: transfer matrix expm(A l) of the constant-coefficient ODE.

    kappa G A (w'' - psi') + rho A omega^2 w = 0,  EI psi'' + kappa G A (w' - psi) + rho I omega^2 psi = 0;
    w(0) = psi(0) = 0, EI psi'(l) = 0, w'(l) - psi(l) = 0. Dimensionless: rho A = 1, EI = 1/S^2,
    kappa G A = 1/modulus_ratio, rho I = 1/S^2 (if rotary), l = 1; returns omega sqrt(rho A l^4/EI).
    """
    ei, kga, ri = 1.0 / slenderness**2, 1.0 / modulus_ratio, (1.0 / slenderness**2 if rotary else 0.0)

    def det(om):
        w2 = om * om * ei
        a = np.array([[0, 1, 0, 0], [-w2 / kga, 0, 0, 1], [0, 0, 0, 1], [0, -kga / ei, (kga - ri * w2) / ei, 0]])
        y = scipy.linalg.expm(a)[:, [1, 3]]                  # columns: w'(0) = 1, psi'(0) = 1
        return np.linalg.det(np.array([y[3], y[1] - y[2]]))

    grid = np.linspace(0.5, top, 300)          # roots are > 10 apart: a 0.2 step brackets each once
    d = np.array([det(g) for g in grid])
    roots = [scipy.optimize.brentq(det, grid[i], grid[i + 1], xtol=1e-13)
             for i in range(grid.size - 1) if np.sign(d[i]) != np.sign(d[i + 1])]
    return np.array(roots[:count])


def shooting_first(beam, hub_speed, sigma=0.0, *, plane="flapwise", shear=False, rotary=False, bracket):
    """A natural frequency [rad/s] of a rotating cantilever by shooting on its ODE (solve_ivp DOP853, rtol 1e-12).

    Euler–Bernoulli, state (w, w', M = EI w'', S = M' - T w'):
        w' = theta, theta' = M/EI, M' = S + T theta, S' = (omega^2 + c Omega^2) rho A w  (c = 1 chordwise, 0 flapwise)
    Timoshenko (flapwise, Banerjee 2001 with the rotary-inertia centrifugal term), state (w, psi, M, V):
        w' = (V + kGA psi)/(kGA + T), psi' = M/EI, M' = -kGA (w' - psi) - rho I (omega^2 + Omega^2) psi,
        V' = -rho A omega^2 w.
    T(s) = Omega^2 int_s^l rho A (R + tau) dtau. Clamp at 0; M = 0 and S (or V) = 0 at l: the root of the
    2x2 boundary determinant in ``bracket`` (brentq). The section laws here are polynomials in s: they are
    interpolated exactly (degree 20 at 41 Chebyshev points) and T is their exact integral.
    """
    length = beam.length
    nodes = 0.5 * length * (1 - np.cos(np.pi * np.arange(41) / 40))
    p = beam.properties(nodes / length)
    fit = lambda v: np.polynomial.Polynomial.fit(nodes, v, 20).convert()  # noqa: E731
    ei, ra, kga, ri = (fit(p.bending_stiffness), fit(p.mass), fit(p.shear_stiffness),
                       fit(p.rotary_inertia if rotary else 0 * p.mass))
    f = (ra * np.polynomial.Polynomial([sigma * length, 1.0])).integ()
    tension = hub_speed**2 * (f(length) - f)
    c = 1.0 if plane == "chordwise" else 0.0

    def rhs(s, y, om):
        e, m_, t = ei(s), ra(s), tension(s)
        out = np.empty_like(y)
        if not shear:
            w, th, m, sh = y[0::4], y[1::4], y[2::4], y[3::4]
            out[0::4], out[1::4], out[2::4] = th, m / e, sh + t * th
            out[3::4] = (om * om + c * hub_speed**2) * m_ * w
            return out
        k, r = kga(s), ri(s)
        w, psi, m, v = y[0::4], y[1::4], y[2::4], y[3::4]
        wp = (v + k * psi) / (k + t)
        out[0::4], out[1::4] = wp, m / e
        out[2::4] = -k * (wp - psi) - r * (om * om + hub_speed**2) * psi
        out[3::4] = -m_ * om * om * w
        return out

    def det(om):
        y0 = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0])     # both unit root loads in one solve
        sol = scipy.integrate.solve_ivp(rhs, (0.0, length), y0, args=(om,), method="DOP853", rtol=1e-12,
                                        atol=1e-14)
        y = sol.y[:, -1]
        return y[2] * y[7] - y[3] * y[6]

    return scipy.optimize.brentq(det, *bracket, xtol=1e-13, rtol=1e-13)


# ------------------------------------------------------------------------------------- bending only
def test_uniform_nonrotating_euler_bernoulli():
    """Uniform EB cantilever at rest: 3.516015, 22.034492, 61.697214 (Blevins, *Formulas for Natural Frequency
    and Mode Shape*, Table 8-1; = beta_k^2 with 1 + cos beta cosh beta = 0).

    Tolerance: the printed values are rounded to 6 decimals (error <= 5e-7), the 12-mode polynomial basis is
    converged to ~1e-12 (test_convergence_with_modes), so atol = 1e-6. Against the roots computed here
    (brentq, xtol 1e-15): rtol = 1e-10.
    """
    beam, i0 = dl_beam()
    for plane in ("chordwise", "flapwise"):
        f = first_freqs(beam, i0, 0.0, 3, plane=plane, modes=12)
        check(f, [3.516015, 22.034492, 61.697214], atol=1e-6)
        check(f, cantilever_roots(3), rtol=1e-10)


WRIGHT_1982 = {1: 3.6816, 2: 4.1373, 4: 5.5850, 6: 7.3604, 8: 9.2568, 10: 11.2023, 12: 13.1702}


def test_rotating_flapwise_uniform_wright_1982():
    """Uniform rotating EB cantilever, sigma = 0, flapwise first frequency: Wright, Smith, Thresher & Wang (1982),
    *J. Appl. Mech.* 49, 197–202 (Frobenius series), also Banerjee (2000), *J. Sound Vib.* 233, 857–875
    (transcribed in docs/model.md §7): lambda = 1, 2, 4, 6, 8, 10, 12 -> 3.6816 ... 13.1702.

    Tolerance: printed to 4 decimals, so |exact - printed| <= 5e-5; samtb (14 modes) is converged to < 1e-8
    here, so atol = 5e-5 + 1e-8. (lambda = 12 sits at 4.95e-5: 13.17015 rounds up.)
    """
    beam, i0 = dl_beam()
    got = np.array([first_freqs(beam, i0, lam, plane="flapwise", modes=14)[0] for lam in WRIGHT_1982])
    check(got, list(WRIGHT_1982.values()), atol=5e-5 + 1e-8)


def test_chordwise_identity():
    """Bending-only chordwise vs flapwise, EB: omega_c^2 = omega_f^2 - lambda^2 for every mode (docs/model.md §7).

    Exact for the discrete problems too (K_c = K_f - lambda^2 M), so the tolerance is round-off: with the
    reciprocal eigen-solution (eigh(M, K)) the error is ~1e-15 relative; rtol = 1e-11 on omega^2.
    Done on a tapered FGM beam with a hub, where nothing else is simple.
    """
    beam, i0 = dl_beam((1.0, 0.5), (26, 16, 6, -4, 1), 0.4, 0.2)
    for lam in (0.0, 2.0, 5.0, 20.0):
        fc = first_freqs(beam, i0, lam, 4, sigma=0.7, plane="chordwise", modes=14)
        ff = first_freqs(beam, i0, lam, 4, sigma=0.7, plane="flapwise", modes=14)
        check(fc**2, ff**2 - lam**2, rtol=1e-11)


@pytest.mark.parametrize("k, mass, stiffness, omega2", [
    (1, (1.0,), (26, 16, 6, -4, 1), 360.0),
    (2, (1.0, 1.0), (324 / 5, 214 / 5, 104 / 5, -6 / 5, -11 / 5, 1.0), 504.0),
    (3, (1.0, 1.0, 1.0), (587 / 5, 406 / 5, 45.0, 44 / 5, 3 / 5, -2.0, 1.0), 672.0),
])
def test_table1_closed_forms(k, mass, stiffness, omega2):
    """Paper Table 1 beams: exact mode w = 6xi^2 - 4xi^3 + xi^4, omega^2 = 360, 504, 672 (docs/model.md §6).

    Check of the reference itself: (E I w'')'' = omega^2 rho A w holds identically (polynomial algebra).
    samtb: tolerance rtol = 1e-6 on omega (the brief); observed ~1e-10 (the exact mode is a degree-3 slope,
    inside the polynomial basis, so only round-off remains).
    """
    P = np.polynomial.Polynomial
    w = P([0, 0, 6, -4, 1])
    lhs = (P(stiffness) * w.deriv(2)).deriv(2)
    rhs = omega2 * P(mass) * w
    assert np.allclose((lhs - rhs).coef, 0.0, atol=1e-9)
    beam, i0 = dl_beam(mass, stiffness)
    check(first_freqs(beam, i0, 0.0, modes=10)[0], np.sqrt(omega2), rtol=1e-6)


# Int. J. Mech. Mater. Eng. 10:19 (2015), doi:10.1186/s40712-015-0040-0, Table 1, entries marked (a):
# results of Ozgumus & Kaya (2006), Meccanica 41, 661–670 (differential transform method), for the
# non-rotating double-tapered cantilever, h = h0 (1 - tau_h xi) (in-plane, cubed), b = b0 (1 - tau_b xi).
OZGUMUS_KAYA = {  # tau_h -> first frequency for tau_b = 0, 0.2, 0.4, 0.6, 0.8
    0.0: (3.51602, 3.76286, 4.09698, 4.58531, 5.39759),
    0.2: (3.60828, 3.85512, 4.18932, 4.67816, 5.49266),
    0.4: (3.73708, 3.98419, 4.31878, 4.80842, 5.62552),
    0.6: (3.93428, 4.18235, 4.51799, 5.00903, 5.82882),
    0.8: (4.29249, 4.54368, 4.88244, 5.37614, 6.19639),
}
OZGUMUS_KAYA_2_3 = {  # (tau_h, tau_b) -> (second, third) frequency, same table
    (0.0, 0.4): (23.1186, 62.7763), (0.4, 0.0): (19.1138, 50.3537), (0.6, 0.6): (19.0649, 45.7384),
    (0.8, 0.8): (18.3855, 39.8336), (0.2, 0.8): (24.0153, 60.0094),
}


def test_tapered_nonrotating_ozgumus_kaya():
    """Double-tapered non-rotating cantilever vs the published table (transcribed above).

    Tolerance: the fundamental is printed to 5 decimals and the 2nd/3rd to 4; a DTM series value is
    itself rounded, so allow one unit of the last printed digit: atol = 1e-5 and 1e-4. Observed worst
    5.1e-6 (fundamental). This checks the taper law: depth cubed, width linear.
    """
    taus = (0.0, 0.2, 0.4, 0.6, 0.8)
    got, ref = [], []
    for th, row in OZGUMUS_KAYA.items():
        for tb, r in zip(taus, row):
            beam, i0 = dl_beam(depth_ratio=1 - th, width_ratio=1 - tb)
            got.append(first_freqs(beam, i0, 0.0, plane="flapwise", modes=14)[0])
            ref.append(r)
    check(got, ref, atol=1e-5)
    for (th, tb), r in OZGUMUS_KAYA_2_3.items():
        beam, i0 = dl_beam(depth_ratio=1 - th, width_ratio=1 - tb)
        check(first_freqs(beam, i0, 0.0, 3, plane="flapwise", modes=14)[1:], r, atol=1e-4)


def test_tapered_nonrotating_mabie_rogers():
    """Mabie & Rogers (1972), *J. Acoust. Soc. Am.* 51, 1771–1774, double-tapered cantilever, as used by the
    code_aster validation test SDLL09 (V2.02.009): root 0.04 x 0.04 m (case 1) or 0.04 x 0.05 m (case 2,
    the 0.05 dimension out of plane) to a 0.01 x 0.01 m tip; f_i = lambda_i h1/L^2 sqrt(E/12 rho)/(2 pi)
    with h1 the tip depth: case 1 lambda = 23.289, 73.9, 165.23; case 2 24.308, 75.56, 167.21. In samtb's
    scaling (root section) omega = lambda_i h1/h0 = lambda_i/4.

    Tolerance rtol = 1e-3: the table gives 3–5 significant digits (73.9: +-7e-4) and code_aster's own test
    accepts 2e-3. Observed 1.5e-4 to 3.4e-4 (the Ozgumus–Kaya test above is the tight one).
    """
    for wr, ref in ((0.25, (23.289, 73.9, 165.23)), (0.2, (24.308, 75.56, 167.21))):
        beam, i0 = dl_beam(depth_ratio=0.25, width_ratio=wr)
        check(first_freqs(beam, i0, 0.0, 3, plane="flapwise", modes=16), np.array(ref) / 4.0, rtol=1e-3)


@pytest.mark.parametrize("slenderness", [30.0, 10.0])
@pytest.mark.parametrize("rotary", [True, False])
def test_uniform_timoshenko_exact(slenderness, rotary):
    """Uniform non-rotating Timoshenko cantilever vs the exact transfer-matrix solution (timoshenko_exact).

    E/(kappa G) = 3.059 (Banerjee 2001). With the default basis (psi_r and alpha in polynomial spaces, exact
    clamp) 12 modes converge to ~1e-12; rtol = 1e-9 covers the expm/brentq reference (xtol 1e-13).
    Both planes: at rest they coincide.
    """
    ex = timoshenko_exact(slenderness, 3.059, rotary)
    beam, i0 = dl_beam(slenderness=slenderness, modulus_ratio=3.059)
    for plane in ("chordwise", "flapwise"):
        got = first_freqs(beam, i0, 0.0, 3, plane=plane, theory="timoshenko", modes=12, rotary_inertia=rotary)
        check(got, ex, rtol=1e-9)


def test_rotating_timoshenko_shooting():
    """Rotating flapwise Timoshenko beam (shear, rotary inertia and its centrifugal term rho I Omega^2 psi)
    vs shooting on its ODE (shooting_first, Banerjee 2001 formulation): uniform S = 30 at lambda = 4 and a
    tapered FGM beam (depth 0.5, width 0.7, rho = 1 + xi, E = 1 + xi + xi^2, S = 12) on a hub sigma = 0.5 at
    lambda = 6. The shooting root is bracketed within +-1 % of samtb's value (so a wrong samtb value fails:
    brentq finds no sign change) and converged to ~1e-11 (DOP853 rtol 1e-12, exact polynomial coefficients);
    rtol = 1e-7 is the integrator's accumulated error with margin.
    """
    beam, i0 = dl_beam(slenderness=30.0, modulus_ratio=3.059)
    w = 4.0 * np.sqrt(i0)
    got = bending_problem(beam, plane="flapwise", theory="timoshenko", modes=12, rotary_inertia=True).solve(w, 1)
    f = got.frequencies[0]
    check(f, shooting_first(beam, w, shear=True, rotary=True, bracket=(0.99 * f, 1.01 * f)), rtol=1e-7)
    beam, i0 = dl_beam((1.0, 1.0), (1.0, 1.0, 1.0), 0.5, 0.7, slenderness=12.0, modulus_ratio=3.0)
    w = 6.0 * np.sqrt(i0)
    got = bending_problem(beam, Hub(0.5), plane="flapwise", theory="timoshenko", modes=14,
                          rotary_inertia=True).solve(w, 1)
    f = got.frequencies[0]
    check(f, shooting_first(beam, w, 0.5, shear=True, rotary=True, bracket=(0.99 * f, 1.01 * f)), rtol=1e-7)


def test_rotating_tapered_chordwise_shooting():
    """Bending-only chordwise EB of a paper Table 3 beam (E = 26 + 16xi + 6xi^2 - 4xi^3 + xi^4, depth 0.2 (Rb),
    width 0.4 (Rh), sigma = 1, lambda = 10) vs shooting on (EI w'')'' - (T w')' - Omega^2 rho A w = omega^2 rho A w.
    rtol = 1e-8 (both converged to ~1e-10). Also the printed Table 3 cell 33.4241 (4 decimals: atol 1.5e-4).
    """
    beam, i0 = dl_beam((1.0,), (26, 16, 6, -4, 1), 0.2, 0.4)
    got = bending_problem(beam, Hub(1.0), plane="chordwise", modes=16).solve(10.0, 1).frequencies[0]
    check(got, shooting_first(beam, 10.0, 1.0, plane="chordwise", bracket=(0.99 * got, 1.01 * got)), rtol=1e-8)
    check(got, 33.4241, atol=1.5e-4)


def test_convergence_with_modes():
    """Convergence with the basis size, shown and asserted (docs/model.md §8).

    Default basis (integrated Legendre slopes): spectral. On the Table 3 beam (depth 0.2, width 0.4,
    sigma = 1, lambda = 10), first three chordwise frequencies against a 20-mode solution: the error falls by
    > 1e4 from 8 to 16 modes (observed 8.5e4) and is < 1e-8 at 16 (observed 3.3e-9, third mode). Paper basis (eq. 8 sines, every phi'' = 0 at the root):
    algebraic, the same step gains < 20x, and at 16 modes it is > 1e3 times worse. Timoshenko (S = 10,
    rotary inertia): the default basis reaches 1e-10 at 12 modes; the paper basis, forcing gamma(0) = 0,
    is still ~1e-2 off at 16.
    """
    beam, _ = dl_beam((1.0,), (26, 16, 6, -4, 1), 0.2, 0.4)
    ref = bending_problem(beam, Hub(1.0), modes=20).solve(10.0, 3).frequencies

    def err(n, basis):
        f = bending_problem(beam, Hub(1.0), modes=n, basis=basis).solve(10.0, 3).frequencies
        return np.max(np.abs(f / ref - 1))

    d = {n: err(n, "default") for n in (4, 8, 12, 16)}
    p = {n: err(n, "paper") for n in (4, 8, 12, 16)}
    assert d[4] > d[8] > d[12] > d[16]
    assert p[4] > p[8] > p[12] > p[16]
    assert d[8] / d[16] > 1e4 and d[16] < 1e-8
    assert p[8] / p[16] < 20 and p[16] > 1e3 * d[16]

    tb, i0 = dl_beam(depth_ratio=0.5, width_ratio=0.5, slenderness=10, modulus_ratio=3.059)
    kw = dict(plane="flapwise", theory="timoshenko", rotary_inertia=True)
    tref = bending_problem(tb, modes=24, **kw).solve(5 * np.sqrt(i0), 3).frequencies

    def terr(n, basis):
        f = bending_problem(tb, modes=n, basis=basis, **kw).solve(5 * np.sqrt(i0), 3).frequencies
        return np.max(np.abs(f / tref - 1))

    assert terr(4, "default") > terr(8, "default") > terr(12, "default")
    assert terr(12, "default") < 1e-10
    assert terr(16, "paper") > 5e-3


# ------------------------------------------------------------------------ one model builder
def test_built_from_the_time_model():
    """The bending problem is the time model's (build_model): its quadrature, its bending strain energy
    (shear condensed by the model) and its section-rotation map; options and the keywords build the same
    problem, bit for bit."""
    from samtb.analysis.bending import bending_problem_from_model
    from samtb.model.equations import ModelOptions, build_model

    beam, i0 = dl_beam(depth_ratio=0.6, width_ratio=0.8, slenderness=20.0, modulus_ratio=3.059)
    for theory, rotary in (("euler-bernoulli", False), ("timoshenko", False), ("timoshenko", True)):
        opts = ModelOptions(theory=theory, modes=8, rotary_inertia=rotary)
        model = build_model(beam, Hub(0.5), opts)
        p = bending_problem_from_model(model, "flapwise")
        q = bending_problem(beam, Hub(0.5), plane="flapwise", theory=theory, modes=8, rotary_inertia=rotary)
        r = bending_problem(beam, Hub(0.5), plane="flapwise", options=opts)
        for other in (q, r):
            for name in ("mass", "stiffness", "centrifugal", "shape_map"):
                assert np.array_equal(getattr(p, name), getattr(other, name)), (theory, rotary, name)
        assert p.size == model.n_alpha + (model.n_condensed if rotary else 0)   # C dynamic only with rotary inertia
        idx = np.r_[0:model.n_alpha, model.n_translational:model.n]
        check(p.stiffness, model.stiffness[np.ix_(idx, idx)], atol=1e-15 * np.abs(model.stiffness).max())
        assert p.model is model and p.theory == theory and p.rotary_inertia == rotary


def test_options_follow_the_model():
    """root_grading and the quadrature points of ModelOptions reach the bending problem (the bending builder
    used to make its own rule and ignored root_grading); a graded, converged problem agrees with the uniform
    one (rtol 1e-10: 16 modes and 30 points converge the first frequency far below that on this beam)."""
    from samtb.model.equations import ModelOptions

    beam, i0 = dl_beam((1.0,), (26, 16, 6, -4, 1), 0.2, 0.4)
    base = dict(theory="euler-bernoulli", modes=16)
    flat = bending_problem(beam, Hub(1.0), options=ModelOptions(**base))
    graded = bending_problem(beam, Hub(1.0), options=ModelOptions(**base, root_grading=4.0, points=30))
    assert graded.model.quadrature.size == 4 * 30
    assert np.diff(graded.model.quadrature.breaks)[0] < np.diff(flat.model.quadrature.breaks)[0]
    check(graded.solve(10.0, 1).frequencies, flat.solve(10.0, 1).frequencies, rtol=1e-10)


def test_bending_arguments():
    """Options or keywords, not both; the bending theories and planes only; count within the basis."""
    from samtb.common.errors import CaseError
    from samtb.model.equations import ModelOptions

    beam, _ = dl_beam()
    with pytest.raises(TypeError, match="modes"):
        bending_problem(beam, options=ModelOptions(theory="euler-bernoulli"), modes=4)
    with pytest.raises(CaseError, match=r"^theory = 'hybrid'"):
        bending_problem(beam, theory="hybrid")
    with pytest.raises(CaseError, match=r"^plane = 'edgewise'"):
        bending_problem(beam, plane="edgewise")
    p = bending_problem(beam, modes=4)
    with pytest.raises(CaseError, match=r"^count = 5"):
        p.solve(0.0, 5)
