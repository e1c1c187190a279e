"""The rest-to-rest slew (samtb.model.motion.Slew, slew_law): the profiles against their closed forms.

References: the cycloidal law theta = D(tau - sin(2 pi tau)/(2 pi)) and its derivatives written out
here independently; theta_dot must be the integral of theta_ddot and theta the integral of theta_dot
(Simpson on a fine grid, piecewise over the switching times of the discontinuous profiles), and the
finite-difference derivative of theta must be theta_dot.
"""

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from samtb.model.motion import Slew

D, TS, T0 = 1.3, 2.0, 0.4


def sample(motion, t):
    return np.array([motion(ti) for ti in t]).T


def test_cycloidal_closed_form():
    """theta, theta_dot, theta_ddot equal the closed form (to round-off, 1e-14 of the scale)."""
    m = Slew(D, TS, T0)
    t = np.linspace(T0, T0 + TS, 401)
    tau = (t - T0) / TS
    th, thd, thdd = sample(m, t)
    assert np.allclose(th, D * (tau - np.sin(2 * np.pi * tau) / (2 * np.pi)), rtol=0, atol=1e-14 * D)
    assert np.allclose(thd, D / TS * (1 - np.cos(2 * np.pi * tau)), rtol=0, atol=1e-14 * D / TS)
    assert np.allclose(thdd, 2 * np.pi * D / TS**2 * np.sin(2 * np.pi * tau), rtol=0, atol=1e-13 * D / TS**2)


def test_cycloidal_ends_and_peak_speed():
    m = Slew(D, TS, T0)
    assert m(0.0) == (0.0, 0.0, 0.0) and m(T0) == (0.0, 0.0, 0.0)
    th, thd, thdd = m(T0 + TS)
    assert th == D and thd == 0.0 and thdd == 0.0
    assert m(T0 + 5 * TS) == (D, 0.0, 0.0)                    # held at D after the slew
    # theta_dot and theta_ddot are continuous: they tend to 0 at both ends
    for edge in (T0 + 1e-9, T0 + TS - 1e-9):
        _, thd, thdd = m(edge)
        assert abs(thd) < 1e-15 and abs(thdd) < 1e-7 * D / TS**2   # (2 pi)^2 (1e-9 / Ts) D / Ts^2 = 2e-8
    th, thd, thdd = m(T0 + TS / 2)
    assert thd == pytest.approx(2 * D / TS, rel=1e-15) and th == pytest.approx(D / 2, rel=1e-15)


@pytest.mark.parametrize("profile,fraction", [("cycloidal", None), ("bang-bang", 0.5), ("trapezoidal", 1 / 3),
                                              ("trapezoidal", 0.1)])
def test_profiles_integrate_consistently(profile, fraction):
    """theta_dot = int theta_ddot and theta = int theta_dot (Simpson on 2000 points per phase: 1e-12 for
    the piecewise polynomials, ~1e-13 for the cycloid); the central difference of theta is theta_dot to
    O(h^2) = 1e-8; theta ends at D with zero speed."""
    kw = {} if fraction is None or profile == "bang-bang" else {"accel_fraction": fraction}
    m = Slew(D, TS, T0, profile, **kw)
    cuts = (T0,) + m.breakpoints[1:] if m.breakpoints else (T0, T0 + TS)
    th0 = thd0 = 0.0
    for a, b in zip(cuts[:-1], cuts[1:]):
        t = np.linspace(a, b, 2001)
        th, thd, thdd = sample(m, t[1:-1])
        th_end, thd_end, _ = m(b)
        # the phase's own end values (the jump in theta_ddot is at the cut): integrate inside the phase
        inner = np.concatenate([[a], t[1:-1], [b]])
        acc = np.concatenate([[m(a + 1e-12)[2]], thdd, [m(b - 1e-12)[2]]])
        spd = np.concatenate([[thd0], thd, [thd_end]])
        assert thd0 + cumulative_simpson(acc, x=inner)[-1] == pytest.approx(thd_end, abs=1e-12 * D / TS)
        assert th0 + cumulative_simpson(spd, x=inner)[-1] == pytest.approx(th_end, abs=1e-12 * D)
        th0, thd0 = th_end, thd_end
    assert th0 == pytest.approx(D, rel=1e-15) and thd0 == 0.0
    h = 1e-4
    t = np.linspace(T0 + 0.013, T0 + TS - 0.013, 97)
    t = t[[min(abs(ti - tb) for tb in m.breakpoints or (-1.0,)) > 2 * h for ti in t]]   # not across a kink
    fd = (sample(m, t + h)[0] - sample(m, t - h)[0]) / (2 * h)
    assert np.allclose(fd, sample(m, t)[1], rtol=0, atol=1e-7 * D / TS)


@pytest.mark.parametrize("profile,f", [("bang-bang", 0.5), ("trapezoidal", 1 / 3), ("trapezoidal", 0.2)])
def test_piecewise_profiles_closed_form(profile, f):
    """Peak speed D/((1 - f) Ts), acceleration +-D/(f (1 - f) Ts^2), zero in the coast; theta_dot is
    continuous at every switching time and theta_ddot jumps there (the breakpoints listed)."""
    m = Slew(D, TS, T0, profile, **({} if profile == "bang-bang" else {"accel_fraction": f}))
    v, a = D / ((1 - f) * TS), D / (f * (1 - f) * TS**2)
    assert m(T0 + f * TS / 2)[2] == pytest.approx(a, rel=1e-14)
    assert m(T0 + TS - f * TS / 2)[2] == pytest.approx(-a, rel=1e-14)
    assert m(T0 + TS / 2)[1] == pytest.approx(v, rel=1e-14)
    assert m.breakpoints[0] == T0 and m.breakpoints[-1] == pytest.approx(T0 + TS, rel=1e-15)
    for tb in m.breakpoints:
        before, after = m(tb - 1e-10), m(tb + 1e-10)
        assert after[1] == pytest.approx(before[1], abs=1e-8 * v)
    assert m(T0 + f * TS - 1e-9)[2] == pytest.approx(a) and m(T0 + f * TS + 1e-9)[2] == (0.0 if f < 0.5 else -a)
    assert m.max_step <= 0.25 * min(f, 1 - 2 * f if f < 0.5 else 1) * TS


def test_negative_angle_is_the_mirror_image():
    for profile in ("cycloidal", "bang-bang", "trapezoidal"):
        for t in (0.5, 1.1, 2.0):
            assert Slew(-D, TS, 0.0, profile)(t) == tuple(-x for x in Slew(D, TS, 0.0, profile)(t))


@pytest.mark.parametrize("kw", [dict(slew_time=0.0), dict(slew_time=-1.0), dict(slew_time=math.inf),
                                dict(angle=math.nan), dict(start_time=-0.1), dict(profile="s-curve"),
                                dict(accel_fraction=0.0), dict(accel_fraction=0.6)])
def test_bad_parameters(kw):
    args = dict(angle=1.0, slew_time=1.0) | kw
    with pytest.raises(ValueError, match=next(iter(kw))):
        Slew(**args)
