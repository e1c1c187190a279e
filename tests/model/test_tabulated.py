"""Tabulated distributed properties (samtb.model.sections.TabulatedSection, docs/model.md §9).

References:

* a linear taper (TaperedSection, width_ratio only, so rho A, EA, EI, kappa G A and rho I are all linear
  in the span) sampled at its two end stations: the table's interpolation is the taper itself, so
  its model must equal the taper's to round-off (same quadrature, same integrands);
* a two-segment stepped cantilever at rest against an independent solution of the Euler–Bernoulli
  frequency equation (8x8 determinant of the segment solutions cosh, sinh, cos, sin with
  continuity of w, w', EI w'', (EI w'')' at the step; e.g. Jang & Bert, J. Sound Vib. 130 (1989) 342);
* a rough random table: convergence in modes against a 40-mode solution (converged refinement).
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from samtb import Beam, Homogeneous, ModelOptions, SpinUp, TabulatedSection, TaperedSection, build_model
from samtb.analysis.bending import bending_problem
from samtb.model.quadrature import gauss_elements
from samtb.model.sections import StationError
from samtb.solve.integrate import simulate_model

LENGTH = 2.0
MATERIAL = Homogeneous(2700.0, 70e9, 0.3)


def taper_and_table():
    """A width-tapered aluminium strip and its two-station table (every property linear in s)."""
    taper = Beam(LENGTH, TaperedSection(4e-4, 4e-4 * 0.02**2 / 12, 1.0, 0.5), MATERIAL)
    span = np.array([0.0, LENGTH])
    p = taper.properties(span / LENGTH)
    table = TabulatedSection(span, p.mass, p.bending_stiffness, p.axial_stiffness, p.shear_stiffness,
                             p.rotary_inertia)
    return taper, Beam(LENGTH, table)


@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
@pytest.mark.parametrize("plane", ["chordwise", "flapwise"])
def test_table_of_a_linear_taper_reproduces_its_frequencies(theory, plane):
    """Same integrands at the same nodes: frequencies equal to 1e-12 relative (round-off of the
    interpolation, ~1e-16, amplified by the eigen-solve)."""
    taper, table = taper_and_table()
    for speed in (0.0, 30.0):
        a = bending_problem(taper, theory=theory, modes=10, plane=plane).solve(speed, 5).frequencies
        b = bending_problem(table, theory=theory, modes=10, plane=plane).solve(speed, 5).frequencies
        np.testing.assert_allclose(b, a, rtol=1e-12)


@pytest.mark.parametrize("engine", ["scipy", "compiled"])
def test_table_of_a_linear_taper_reproduces_a_spin_up(engine):
    """A 0.3 s spin-up to 10 rad/s of a width-tapered strip and of its table, Timoshenko with rotary
    inertia, rtol = 1e-9, on both engines: tip histories and hub torque agree within 1e-8 of their
    peaks (measured 3.4e-10). The models differ by round-off only (~1e-16), which the adaptive step
    control turns into differences at the integrator's tolerance, hence 10 rtol."""
    from samtb import Tolerances

    taper = Beam(LENGTH, TaperedSection(1e-3, 1e-3 * 0.05**2 / 12, 1.0, 0.5), MATERIAL)
    span = np.array([0.0, LENGTH])
    p = taper.properties(span / LENGTH)
    table = Beam(LENGTH, TabulatedSection(span, p.mass, p.bending_stiffness, p.axial_stiffness,
                                          p.shear_stiffness, p.rotary_inertia))
    opts = ModelOptions(theory="timoshenko", modes=4, rotary_inertia=True)
    runs = [simulate_model(build_model(b, options=opts), SpinUp(10.0, 0.2), 0.3, 0.01, engine=engine,
                           tolerances=Tolerances(rtol=1e-9)) for b in (taper, table)]
    for field in ("v_tip", "u_tip", "torque"):
        a, b = getattr(runs[0], field), getattr(runs[1], field)
        assert np.abs(a).max() > 0
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-8 * np.abs(a).max())


def test_stations_become_element_boundaries_and_old_rules_are_unchanged():
    """The quadrature of a table has every station as a break; without stations the rule is bit-identical."""
    q0 = gauss_elements(4, 12, 1.0)
    q1 = gauss_elements(4, 12, 1.0, stations=None)
    assert np.array_equal(q0.xi, q1.xi) and np.array_equal(q0.weights, q1.weights)
    q = gauss_elements(4, 12, 1.0, stations=[0.0, 0.1, 0.5, 0.63, 1.0])
    np.testing.assert_array_equal(q.breaks, [0.0, 0.1, 0.25, 0.5, 0.63, 0.75, 1.0])
    # a piecewise-linear function with kinks at the stations times a quadratic: exact
    tab = TabulatedSection([0.0, 0.1, 0.5, 0.63, 1.0], [1.0, 3.0, 0.5, 2.0, 1.0], [1.0] * 5)
    f = lambda x: tab.interpolate("mass_per_length", x) * x**2  # noqa: E731
    exact = 0.0           # closed form: int_a^b (m_a + (m_b - m_a)(x - a)/(b - a)) x^2 dx per interval
    for a, b, ma, mb in zip(tab.span[:-1], tab.span[1:], tab.mass_per_length[:-1], tab.mass_per_length[1:]):
        slope = (mb - ma) / (b - a)
        exact += (ma - slope * a) * (b**3 - a**3) / 3 + slope * (b**4 - a**4) / 4
    assert abs(q.weights @ f(q.xi) - exact) < 1e-15
    unaligned = gauss_elements(4, 12, 1.0)
    assert abs(unaligned.weights @ f(unaligned.xi) - exact) > 1e-5   # kinks inside elements pollute (1.6e-4)


def _segment_rows(omega, seg, x):
    length, mass, ei = seg
    b = (mass * omega**2 / ei) ** 0.25
    ch, sh, c, s = np.cosh(b * x), np.sinh(b * x), np.cos(b * x), np.sin(b * x)
    return np.array([[ch, sh, c, s], [b * sh, b * ch, -b * s, b * c],
                     [ei * b**2 * ch, ei * b**2 * sh, -ei * b**2 * c, -ei * b**2 * s],
                     [ei * b**3 * sh, ei * b**3 * ch, ei * b**3 * s, -ei * b**3 * c]])


def stepped_determinant(omega, segs):
    """Frequency determinant of a clamped-free stepped Euler–Bernoulli beam (segments (l, rho A, EI))."""
    n = len(segs)
    a = np.zeros((4 * n, 4 * n))
    a[0:2, 0:4] = _segment_rows(omega, segs[0], 0.0)[:2]          # w(0) = w'(0) = 0
    r = 2
    for i in range(n - 1):                                         # w, w', M, V continuous
        a[r:r + 4, 4 * i:4 * i + 4] = _segment_rows(omega, segs[i], segs[i][0])
        a[r:r + 4, 4 * i + 4:4 * i + 8] = -_segment_rows(omega, segs[i + 1], 0.0)
        r += 4
    a[r:r + 2, 4 * n - 4:] = _segment_rows(omega, segs[-1], segs[-1][0])[2:]   # M = V = 0 at the tip
    return np.linalg.det(a / np.abs(a).max(axis=1, keepdims=True))


def stepped_frequencies(segs, count, upper):
    grid = np.linspace(1e-3, upper, 20000)
    d = [stepped_determinant(w, segs) for w in grid]
    roots = [brentq(stepped_determinant, a, b, args=(segs,), xtol=1e-14, rtol=1e-15)
             for a, b, da, db in zip(grid[:-1], grid[1:], d[:-1], d[1:]) if da * db < 0]
    return np.array(roots[:count])


def test_stepped_determinant_gives_the_uniform_cantilever():
    """The reference itself: one segment gives beta_n l = 1.87510, 4.69409, 7.85476 (Blevins, Table 8-1)."""
    f = stepped_frequencies([(1.0, 1.0, 1.0)], 3, 100.0)
    np.testing.assert_allclose(f, np.array([1.8751040687, 4.6940911330, 7.8547574382]) ** 2, rtol=1e-9)


def test_two_segment_step_against_the_frequency_equation():
    """Step at 0.4 l (rho A 3:1, EI 8:1) written as a repeated span. The polynomial basis sees a jump
    in w'' = M/EI, so the Rayleigh–Ritz error falls only as 1/N (measured: mode 1 error * N = 0.527
    at N = 20 and 0.536 at N = 30); the table is still integrated exactly. Checked: every error
    decreases with N and stays below 2 % at N = 30, and the Richardson extrapolation (N f_N - M f_M)/(N - M)
    of N = 20, 30 agrees with the frequency equation within 0.3 % for the first four modes (measured
    worst 0.1 %), tight enough to catch a 0.5 % error in the mass or the stiffness of one segment."""
    segs = [(0.4, 3.0, 8.0), (0.6, 1.0, 1.0)]
    ref = stepped_frequencies(segs, 4, 1000.0)
    beam = Beam(1.0, TabulatedSection([0.0, 0.4, 0.4, 1.0], [3.0, 3.0, 1.0, 1.0], [8.0, 8.0, 1.0, 1.0]))
    f = {n: bending_problem(beam, theory="euler-bernoulli", modes=n).solve(0.0, 4).frequencies for n in (10, 20, 30)}
    err = {n: np.abs(f[n] / ref - 1) for n in f}
    assert np.all(err[20] < err[10]) and np.all(err[30] < err[20]) and np.all(err[30] < 0.02)
    extrapolated = (30 * f[30] - 20 * f[20]) / 10
    np.testing.assert_allclose(extrapolated, ref, rtol=3e-3)


def rough_table():
    rng = np.random.default_rng(3)
    span = np.concatenate([[0.0], np.sort(rng.uniform(0, 1, 5)), [1.0]]) * 10.0
    return Beam(10.0, TabulatedSection(span, rng.uniform(50, 150, 7), rng.uniform(0.5e6, 2e6, 7)))


def test_convergence_in_modes_on_a_rough_table():
    """Seven random stations (kinks in rho A and EI) spinning at 5 rad/s: the error of the first four
    frequencies against 40 modes falls with N (measured, worst of the four: 6 modes 6.6e-2, 8: 7.9e-3,
    12: 3.1e-4, 20: 7.2e-5). The default of tabulated cases, 12 modes (io.case.TABULATED_DEFAULT_MODES),
    is where all four are within 5e-4."""
    from samtb.io.case import TABULATED_DEFAULT_MODES

    beam = rough_table()
    solve = lambda n: bending_problem(beam, theory="euler-bernoulli", modes=n).solve(5.0, 4).frequencies  # noqa: E731
    ref = solve(40)
    worst = {n: np.abs(solve(n) / ref - 1).max() for n in (6, 8, 12, 20)}
    assert worst[6] > worst[8] > worst[12] > worst[20]
    assert worst[TABULATED_DEFAULT_MODES] < 5e-4
    assert worst[8] > 5e-4            # fewer modes would not do


def test_flapwise_uses_the_flapwise_stiffness_and_mass_is_exact():
    """flapwise_bending_stiffness = 4 EI: flapwise frequencies at rest are twice the in-plane ones
    (omega ~ sqrt(EI)); the mass is the exact trapezoid integral."""
    span, m, ei = [0.0, 0.3, 1.0], [2.0, 1.5, 1.0], [3.0, 2.0, 1.0]
    beam = Beam(1.0, TabulatedSection(span, m, ei, flapwise_bending_stiffness=[4 * e for e in ei]))
    a = bending_problem(beam, modes=12).solve(0.0, 3).frequencies
    b = bending_problem(beam, modes=12, plane="flapwise").solve(0.0, 3).frequencies
    np.testing.assert_allclose(b, 2 * a, rtol=1e-10)
    assert beam.mass == pytest.approx(0.3 * 1.75 + 0.7 * 1.25, rel=1e-15)


def test_defaults_and_refusals():
    """No EA: EA = 1e4 EI / l^2; no kappa G A: Timoshenko refused; no rho I: rotary inertia refused."""
    beam = Beam(2.0, TabulatedSection([0.0, 2.0], [1.0, 1.0], [8.0, 4.0]))
    np.testing.assert_allclose(beam.properties(np.array([0.0, 1.0])).axial_stiffness, [2e4, 1e4])
    with pytest.raises(ValueError, match="shear_stiffness"):
        build_model(beam, options=ModelOptions(theory="timoshenko"))
    with pytest.raises(ValueError, match="rotary_inertia"):
        build_model(beam, options=ModelOptions(theory="euler-bernoulli", rotary_inertia=True))
    with pytest.raises(ValueError, match="last span"):
        Beam(2.5, beam.section)
    with pytest.raises(ValueError, match="no material"):
        Beam(2.0, beam.section, MATERIAL)


@pytest.mark.parametrize("kw, station, column", [
    (dict(span=[0.0], mass_per_length=[1.0], bending_stiffness=[1.0]), 0, "span"),
    (dict(span=[0.1, 1.0], mass_per_length=[1.0, 1.0], bending_stiffness=[1.0, 1.0]), 0, "span"),
    (dict(span=[0.0, 0.5, 0.4, 1.0], mass_per_length=[1.0] * 4, bending_stiffness=[1.0] * 4), 2, "span"),
    (dict(span=[0.0, 0.5, 0.5, 0.5, 1.0], mass_per_length=[1.0] * 5, bending_stiffness=[1.0] * 5), 3, "span"),
    (dict(span=[0.0, 1.0, 1.0], mass_per_length=[1.0] * 3, bending_stiffness=[1.0] * 3), 2, "span"),
    (dict(span=[0.0, 1.0], mass_per_length=[1.0, -1.0], bending_stiffness=[1.0, 1.0]), 1, "mass_per_length"),
    (dict(span=[0.0, 1.0], mass_per_length=[1.0, 1.0], bending_stiffness=[0.0, 1.0]), 0, "bending_stiffness"),
    (dict(span=[0.0, 1.0], mass_per_length=[1.0, 1.0], bending_stiffness=[1.0, np.nan]), 1, "bending_stiffness"),
    (dict(span=[0.0, 1.0], mass_per_length=[1.0, 1.0], bending_stiffness=[1.0, 1.0], shear_stiffness=[1.0, -2.0]),
     1, "shear_stiffness"),
])
def test_bad_tables_name_station_and_column(kw, station, column):
    with pytest.raises(StationError) as info:
        TabulatedSection(**kw)
    assert (info.value.station, info.value.column) == (station, column)


def test_exudyn_crosscheck_refuses_a_table_without_shear():
    """Exudyn's beam is shear-deformable: an Euler–Bernoulli table has no counterpart there (a CaseError, not 0 GA)."""
    from samtb import CaseError, Hub
    from samtb.analysis.crosscheck import exudyn_history

    beam = Beam(1.0, TabulatedSection([0.0, 1.0], [1.0, 1.0], [1.0, 1.0]))
    with pytest.raises(CaseError, match="shear_stiffness"):
        exudyn_history(beam, Hub(), SpinUp(1.0, 1.0), 0.1, 0.01)
