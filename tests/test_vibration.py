"""Free vibration (samtb.analysis.vibration): bending-only, flapwise and coupled problems against independent references.

Every check is normalised as |x - ref| / (atol + rtol |ref|) <= 1 with the tolerance
justified where it is set. References: closed forms, exact transfer-matrix and
shooting solutions of the governing ODEs (written here, independent of the
Rayleigh–Ritz code), and published tables with the numbers transcribed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize

from samtb.model.beam import Beam, Hub
from samtb.io.case import case_from_dict, load_case
from samtb.solve.integrate import steady_state
from samtb.model.materials import Polynomial
from samtb.model.equations import ModelOptions, build_model
from samtb.model.sections import TaperedSection
from samtb.analysis.vibration import (
    CoupledProblem, bending_problem, case_frequencies, coupled_modes, linearise, steady_state_newton,
)


def check(value, ref, rtol=0.0, atol=0.0):
    """Assert max |value - ref| / (atol + rtol |ref|) <= 1 and return that normalised error."""
    value, ref = np.asarray(value, float), np.asarray(ref, float)
    err = np.max(np.abs(value - ref) / (atol + rtol * np.abs(ref)))
    assert err <= 1.0, f"normalised error {err:.3g}: {value} vs {ref}"
    return err


def dl_beam(mass=(1.0,), stiffness=(1.0,), depth_ratio=1.0, width_ratio=1.0, slenderness=None, modulus_ratio=2.6):
    """A dimensionless beam: rho0 = E0 = l = A0 = 1, I0 = 1/S^2 (or 1), kappa G A = E A / modulus_ratio."""
    i0 = 1.0 / slenderness**2 if slenderness else 1.0
    beam = Beam(1.0, TaperedSection(1.0, i0, depth_ratio, width_ratio),
                Polynomial(tuple(mass), tuple(stiffness), 1.0, 1.0, modulus_ratio), 1.0)
    return beam, i0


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
    (listed in docs/model.md §7): lambda = 1, 2, 4, 6, 8, 10, 12 -> 3.6816 ... 13.1702.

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


# ----------------------------------------------------------------------------------------- coupled
HAMZA_CHERIF_HOUMAT = {2: 3.6195, 4: 3.8880, 6: 4.2393, 8: 4.6105, 10: 4.9700}


def uniform_model(slenderness=70.0, modes=10, theory="euler-bernoulli", **kw):
    beam, i0 = dl_beam(slenderness=slenderness, modulus_ratio=3.059)
    return build_model(beam, Hub(0.0), ModelOptions(theory=theory, modes=modes, **kw)), i0


def coupled_first(model, i0, lam, reference):
    return CoupledProblem(model, reference).solve(lam * np.sqrt(i0), 3).frequencies[0] / np.sqrt(i0)


def test_coupled_hamza_cherif_houmat_undeformed():
    """Coupled chordwise (bending + stretch + Coriolis), uniform EB beam of slenderness 70, sigma = 0:
    Hamza-Cherif & Houmat (2004; docs/model.md §6), lambda = 2..10 -> 3.6195, 3.8880, 4.2393, 4.6105, 4.9700.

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


def test_dimensional_and_dimensionless_agree():
    """The Kane beam (examples/kane.toml) in rad/s and as a [dimensionless] case with S = l/sqrt(I/A) and
    E/(kappa G) = 2(1 + nu)/kappa must give the same dimensionless frequencies for all three models:
    omega sqrt(rho A l^4/(E I)) at lambda = Omega sqrt(rho A l^4/(E I)). Both go through the same code with
    different scalings, so rtol = 1e-8 (Newton and eigen round-off at slenderness 754).
    """
    case = load_case("examples/kane.toml")
    b = case.beam
    p = b.properties(np.zeros(1))
    scale = np.sqrt(p.mass[0] * b.length**4 / p.bending_stiffness[0])
    s = b.length / np.sqrt(b.section.second_moment / b.section.area)
    ratio = (p.axial_stiffness[0] / p.shear_stiffness[0])
    dcase = case_from_dict({"dimensionless": {"slenderness": float(s), "modulus_ratio": float(ratio),
                                              "speeds": [0.0, 20.0]},
                            "model": {"theory": "timoshenko", "modes": case.options.modes}}, "kane_dl")
    for model in ("bending", "flapwise", "coupled"):
        dim = case_frequencies(case, model=model, count=3, speeds=[0.0, 20.0 / scale])
        dls = case_frequencies(dcase, model=model, count=3)
        assert not dim.dimensionless and dls.dimensionless
        check(dim.frequencies * scale, dls.frequencies, rtol=1e-8)
        check(dim.frequencies_hz, dim.frequencies / (2 * np.pi), rtol=1e-15)


def test_case_frequencies_table_and_errors():
    """FrequencyTable contract: shapes (n_speeds, K), ascending frequencies, mode shapes with unit maximum and a
    non-negative tip; bad input raises CaseError naming the key."""
    from samtb.io.case import CaseError

    case = load_case("examples/table3_dimensionless.toml")
    t = case_frequencies(case, count=4)
    assert t.frequencies.shape == (3, 4) and t.dimensionless and t.columns == ["speed", "mode", "frequency"]
    assert np.all(np.diff(t.frequencies, axis=1) > 0)
    assert t.shapes.shape == (3, 4, t.xi.size)
    check(np.abs(t.shapes).max(axis=2), 1.0, atol=1e-12)
    assert np.all(t.shapes[:, :, -1] >= 0) and np.all(t.shapes[:, :, 0] == 0)
    with pytest.raises(CaseError, match="--modes"):
        case_frequencies(case, count=11)
    with pytest.raises(CaseError, match="dimensionless.slenderness"):
        case_frequencies(case, model="coupled")
    bad = case_from_dict({"dimensionless": {"mass": [1.0, -2.0]}, "model": {"theory": "euler-bernoulli"}})
    with pytest.raises(CaseError, match="dimensionless.mass"):
        case_frequencies(bad)
    ts = case_from_dict({"dimensionless": {"slenderness": 30.0}, "model": {"theory": "timoshenko"}})
    with pytest.raises(CaseError, match="dimensionless.modulus_ratio"):
        case_frequencies(ts)
    hy = dataclasses.replace(case, options=dataclasses.replace(case.options, theory="hybrid"))
    with pytest.raises(CaseError, match="model.theory"):
        case_frequencies(hy)
