"""Input shaping of the rest-to-rest slew (samtb.model.shaping, Slew(shaper=...)).

References, independent of the integrated equations:

* the impulse sequences' closed forms (Singer & Seering 1990 for ZV and ZVD; Singhose, Seering & Singer 1994
  for EI with V_tol = 5 %): sum A_i = 1, and a single-mode oscillator x'' + 2 zeta w x' + w^2 x = sum A_i
  delta(t - t_i), whose response after the last impulse is the superposition of the impulse responses
  e^{-zeta w (t - t_i)} sin(w_d (t - t_i)) / w_d, is left at rest (ZV, ZVD) or at V_tol (EI) of one impulse's;
* the sensitivity curves of the undamped shapers at the frequency ratio r = w / w_s: ZV V = |cos(pi r / 2)|,
  ZVD V = cos^2(pi r / 2) (the two- and three-impulse sums in closed form);
* the residual vibration of a linear time-invariant mode driven by sum A_i theta(t - t_i) is V times that of
  theta (superposition of shifted responses): the ratio shaped / unshaped of the first mode's residual
  amplitude after a small-angle slew is V at the modelled frequency (0) and at a mistuned one.
"""

import math

import numpy as np
import pytest
import scipy.linalg

from samtb import Beam, Homogeneous, Hub, ModelOptions, TaperedSection, Tolerances, build_model, simulate_model
from samtb.common.errors import CaseError
from samtb.io.case import case_from_dict
from samtb.model.motion import Slew
from samtb.model.shaping import EI_VTOL, Shaper, ei, percentage_vibration, shaper, zv, zvd

kernels = pytest.importorskip("samtb.solve.kernels")

# the arm of tests/solve/test_slew_runs.py (examples/slew.toml): first clamped frequency 15.5 rad/s
A, I, RHO, E, L, R0, JH = 6e-5, 4.5e-11, 2700.0, 70e9, 1.0, 0.05, 0.01
TOL = Tolerances(rtol=1e-7, atol_strain=1e-14)


def arm():
    return build_model(Beam(L, TaperedSection(A, I), Homogeneous(RHO, E)), Hub(R0, JH), ModelOptions(modes=3))


def oscillator_residual(s: Shaper, w, zeta):
    """Residual amplitude of x'' + 2 zeta w x' + w^2 x = sum A_i delta(t - t_i) just after the last impulse,
    from the impulse responses summed on a grid over one damped period (independent of percentage_vibration),
    relative to one unit impulse's at the same time."""
    wd = w * math.sqrt(1 - zeta**2)
    t = s.times[-1] + np.linspace(0.0, 2 * np.pi / wd, 2001)
    x = sum(a * np.exp(-zeta * w * (t - ti)) * np.sin(wd * (t - ti)) / wd for a, ti in zip(s.amplitudes, s.times))
    one = np.exp(-zeta * w * (t - t[0])) / wd      # envelope of one unit impulse given at t_N
    return np.max(np.abs(x) / one)


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.2])
@pytest.mark.parametrize("name", ["zv", "zvd", "ei"])
def test_shaper_closed_forms(name, zeta):
    """sum A = 1 (to 1e-15); the oscillator at the design frequency is left with V = 0 (ZV, ZVD: < 1e-12 of one
    impulse, seen ~1e-16) or V_tol (EI: to 1e-3, the grid's resolution of the peak); percentage_vibration agrees
    with the direct sum to 1e-3; the times are 0, T_d/2 (, T_d)."""
    if name == "ei" and zeta:
        with pytest.raises(ValueError, match="undamped"):
            ei(10.0, zeta)
        return
    w = 10.0
    s = shaper(name, w, zeta)
    assert sum(s.amplitudes) == pytest.approx(1.0, abs=1e-15)
    td = 2 * np.pi / (w * math.sqrt(1 - zeta**2))
    assert np.allclose(s.times, [0.0, td / 2, td][: len(s.times)], rtol=1e-15)
    direct = oscillator_residual(s, w, zeta)
    target = EI_VTOL if name == "ei" else 0.0
    assert direct == pytest.approx(target, abs=1e-3 if name == "ei" else 1e-12)
    assert float(percentage_vibration(s, w, zeta)) == pytest.approx(target, abs=1e-13)
    for r in (0.8, 0.9, 1.1, 1.3):
        assert float(percentage_vibration(s, r * w, zeta)) == pytest.approx(oscillator_residual(s, r * w, zeta),
                                                                              rel=1e-3)


def test_undamped_sensitivity_curves():
    """ZV: V(r) = |cos(pi r / 2)|, ZVD: cos^2(pi r / 2), EI: V_tol at r = 1 and below it near r = 1 +- 0.1
    (its two zeros), over r in [0.5, 1.5], to 1e-14."""
    r = np.linspace(0.5, 1.5, 101)
    assert np.allclose(percentage_vibration(zv(7.0), 7.0 * r), np.abs(np.cos(np.pi * r / 2)), atol=1e-14)
    assert np.allclose(percentage_vibration(zvd(7.0), 7.0 * r), np.cos(np.pi * r / 2) ** 2, atol=1e-14)
    v_ei = percentage_vibration(ei(7.0), 7.0 * r)
    assert v_ei[50] == pytest.approx(EI_VTOL, abs=1e-14) and v_ei[40] < EI_VTOL and v_ei[60] < EI_VTOL


@pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("motion", [Slew(0.2, 0.6, 0.1, shaper=zv(15.5)), Slew(0.2, 0.6, shaper=zvd(15.5, 0.1)),
                                    Slew(1.0, 1.0, 0.1, "trapezoidal", 0.1, shaper=ei(12.0)),
                                    Slew(0.5, 1.0, 0.0, "bang-bang", shaper=zv(30.0))],
                         ids=["zv", "zvd-damped", "ei-trapezoidal", "zv-bang-bang"])
def test_compiled_shaped_slew_equals_the_motion_object(motion):
    """The kernel's shaped SLEW is samtb.model.motion.shaped_slew_law compiled: bit for bit; it ends at rest at
    the angle after Ts + t_last, and the discontinuous profiles list the shifted switching times."""
    args = kernels.pack(arm(), motion)
    assert args.law.kind == kernels.SLEW and args.law.impulses == len(motion.shaper.times)
    t = np.concatenate([np.linspace(0.0, 3.0, 3001), motion.breakpoints])
    assert np.array_equal(kernels.hub_history(args, t), np.array([motion(ti) for ti in t]))
    end = motion.start_time + motion.duration
    assert motion(end + 1e-12) == (pytest.approx(motion.angle, rel=1e-15), 0.0, 0.0)
    assert motion(end - 1e-3)[1] != 0.0
    if motion.profile != "cycloidal":
        assert len(motion.breakpoints) == 4 * len(motion.shaper.times) - (motion.profile == "bang-bang") * len(
            motion.shaper.times)


def first_mode(model):
    zero = np.zeros(model.n)
    mass, _ = model.mass_and_bias(zero, zero, 0.0)
    w2, phi = scipy.linalg.eigh(model.stiffness, mass[1:, 1:])
    return np.sqrt(w2[0]), phi[:, 0], mass[1:, 1:]


def residuals(model, motion, w1, phi, mqq):
    """(first-mode residual amplitude sqrt(eta^2 + (eta'/w1)^2), peak |v_tip|) over two periods after the
    manoeuvre; the modal amplitude's spread over the window is checked < 2 % (a free oscillation)."""
    period = 2 * np.pi / w1
    end = motion.start_time + motion.duration
    r = simulate_model(model, motion, end + 2 * period, 0.002, tolerances=TOL)
    after = r.t > end
    eta, eta_dot = r.q[after] @ mqq @ phi, r.q_dot[after] @ mqq @ phi
    a = np.sqrt(eta**2 + (eta_dot / w1) ** 2)
    assert np.ptp(a) <= 0.02 * a.mean() + 1e-12
    return a.mean(), np.abs(r.v_tip[after]).max()


@pytest.fixture(scope="module")
def slews():
    """0.2 rad cycloidal slews of 1.5 first periods (a large unshaped residual): unshaped, ZV, ZVD, EI at w1 and
    at 1.1 w1 (10 % frequency error)."""
    model = arm()
    w1, phi, mqq = first_mode(model)
    ts = 1.5 * 2 * np.pi / w1
    out = {"w1": w1}
    for key, s in [("none", None), ("zv", zv(w1)), ("zvd", zvd(w1)), ("ei", ei(w1)), ("zv+10%", zv(1.1 * w1)),
                   ("zvd+10%", zvd(1.1 * w1)), ("ei+10%", ei(1.1 * w1))]:
        out[key] = residuals(model, Slew(0.2, ts, 0.0, shaper=s), w1, phi, mqq)
    return out


def test_shaping_cancels_the_residual_vibration(slews):
    """At the modelled frequency the first mode's residual falls by > 1000x with ZV and ZVD (linear theory: to 0;
    seen 2.1e-4 and 6.9e-5 of the unshaped, i.e. 4700x and 14000x: the O((theta_dot/w1)^2) centrifugal stiffening
    during the slew is what the linear theory leaves out), the peak residual tip deflection by > 20x (seen 1700x
    and 2500x: 41 mm -> 24 um and 16 um). EI leaves V_tol = 5 % of it (to 1 %: seen 5.009 %)."""
    mode0, tip0 = slews["none"]
    for key in ("zv", "zvd"):
        mode, tip = slews[key]
        assert mode < 1e-3 * mode0
        assert tip < tip0 / 20
    assert slews["ei"][0] / mode0 == pytest.approx(EI_VTOL, rel=1e-2)


def test_mistuned_shapers_follow_the_sensitivity_curve(slews):
    """Designed at 1.1 w1 (10 % frequency error, r = 1/1.1): shaped / unshaped first-mode residual = V(r) of the
    linear theory, ZV |cos(pi r / 2)| = 0.1423, ZVD cos^2(pi r / 2) = 0.02025 and EI (percentage_vibration)
    0.02873, to 1 % (seen -0.11 %, -0.48 % and +0.41 %: the nonlinearity at 0.2 rad; a 0.5 % error in the
    shaper's times would change the ZV ratio by 5 %)."""
    r = 1 / 1.1
    mode0, w1 = slews["none"][0], slews["w1"]
    v_zv, v_zvd, v_ei = (slews[k][0] / mode0 for k in ("zv+10%", "zvd+10%", "ei+10%"))
    assert v_zv == pytest.approx(abs(math.cos(math.pi * r / 2)), rel=1e-2)
    assert v_zvd == pytest.approx(math.cos(math.pi * r / 2) ** 2, rel=1e-2)
    assert v_ei == pytest.approx(float(percentage_vibration(ei(1.1 * w1), w1)), rel=1e-2)
    assert v_zvd < v_zv


def test_ninety_degree_slew():
    """The 90 deg cycloidal slew of 1.5 first periods (the issue's classic result): the first mode's residual
    falls by > 50x with ZV and > 150x with ZVD at the modelled frequency (seen 75x and 228x; the linear theory's
    infinite factor is limited at this amplitude by the O((theta_dot/w1)^2) stiffening, peak theta_dot/w1 = 0.13,
    which the small-angle test above removes)."""
    model = arm()
    w1, phi, mqq = first_mode(model)
    ts = 1.5 * 2 * np.pi / w1
    amp = {key: residuals(model, Slew(np.pi / 2, ts, 0.0, shaper=s), w1, phi, mqq)[0]
           for key, s in [("none", None), ("zv", zv(w1)), ("zvd", zvd(w1))]}
    assert amp["none"] / amp["zv"] > 50 and amp["none"] / amp["zvd"] > 150


CASE = {"hub": {"radius": R0, "moment_of_inertia": JH}, "beam": {"length": L, "area": A, "second_moment": I},
        "material": {"density": RHO, "youngs_modulus": E, "poisson_ratio": 0.3}, "model": {"modes": 3}}


def test_case_file_shaper_takes_the_first_flexible_frequency():
    """Without shaper_frequency the case's first mode at rest is used: the clamped arm's eigenvalue to 1e-10."""
    case = case_from_dict({**CASE, "motion": {"kind": "slew", "angle": 0.2, "slew_time": 0.6, "shaper": "zvd"}})
    w1 = first_mode(arm())[0]
    assert case.motion.shaper.name == "zvd" and case.motion.shaper.frequency == pytest.approx(w1, rel=1e-10)
    given = case_from_dict({**CASE, "motion": {"kind": "slew", "angle": 0.2, "slew_time": 0.6, "shaper": "zv",
                                               "shaper_frequency": 20.0, "shaper_damping": 0.1}})
    assert given.motion.shaper == zv(20.0, 0.1)
    plain = case_from_dict({**CASE, "motion": {"kind": "slew", "angle": 0.2, "slew_time": 0.6}})
    assert plain.motion.shaper is None


def test_shaped_slew_from_a_case_file_runs_and_records_the_shaper():
    """samtb.simulate on a shaped slew: compiled engine, the hub at rest at the angle after Ts + t_last, and the
    result's metadata names the shaper and its frequency."""
    import samtb

    case = case_from_dict({**CASE, "motion": {"kind": "slew", "angle": 0.2, "slew_time": 0.6, "shaper": "zv"},
                           "simulation": {"duration": 1.0, "output_step": 0.01, "atol_strain": 1e-12}})
    r = samtb.simulate(case)
    assert r.metadata["shaper"] == "zv" and r.metadata["shaper_frequency"] == case.motion.shaper.frequency
    assert r.theta[-1] == pytest.approx(0.2, rel=1e-15) and r.theta_dot[-1] == 0.0
    assert r.stats.method == "Radau (compiled)" or not kernels.HAVE_NUMBA


@pytest.mark.parametrize("extra, key", [({"shaper": "zvv"}, "motion.shaper"),
                                        ({"shaper": "zv", "shaper_frequency": 0.0}, "motion.shaper_frequency"),
                                        ({"shaper": "zv", "shaper_damping": 1.0}, "motion.shaper_damping"),
                                        ({"shaper": "ei", "shaper_damping": 0.1}, "motion.shaper_damping"),
                                        ({"shaper_frequency": 10.0}, "motion.shaper_frequency")])
def test_bad_shaper_keys_name_the_key(extra, key):
    with pytest.raises(CaseError) as info:
        case_from_dict({**CASE, "motion": {"kind": "slew", "angle": 0.2, "slew_time": 0.6, **extra}})
    assert info.value.key == key
