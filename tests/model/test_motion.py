"""Hub motions (samtb.model.motion) against their closed forms.

A prescribed motion returns (theta, theta_dot, theta_ddot) at t; the spin-up of
paper eq. 23 is stated in docs/model.md §5, the free-hub torque pulse in §8.4.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from samtb.model.motion import CallableMotion, ConstantSpeed, FreeHub, SpinUp, TabulatedMotion


# ---------------------------------------------------------------- SpinUp (paper eq. 23)

def test_spinup_closed_form_on_the_ramp():
    w, T = 4.0, 15.0
    m = SpinUp(w, T)
    assert m(0.0) == (0.0, 0.0, 0.0)                                # from rest, with zero acceleration
    th, thd, thdd = m(T / 2)
    assert thd == pytest.approx(w / 2, rel=1e-14)                   # sin(pi) = 0
    assert thdd == pytest.approx(2 * w / T, rel=1e-14)              # the peak acceleration, 1 - cos(pi) = 2
    assert th == pytest.approx(w * T / 8 - w * T / (2 * math.pi**2), rel=1e-14)
    for t in np.linspace(0.0, T, 7):
        th, thd, thdd = m(t)
        assert thd == pytest.approx(w * t / T - w / (2 * math.pi) * math.sin(2 * math.pi * t / T), abs=1e-14)
        assert thdd == pytest.approx(w / T * (1 - math.cos(2 * math.pi * t / T)), abs=1e-14)


def test_spinup_is_continuous_at_the_ramp_end_and_constant_after():
    w, T = 6.0, 15.0
    m = SpinUp(w, T)
    at_end = m(T)
    assert at_end[0] == pytest.approx(w * T / 2, rel=1e-14)
    assert at_end[1] == pytest.approx(w, rel=1e-14)
    assert at_end[2] == pytest.approx(0.0, abs=1e-15)
    eps = 1e-7
    before, after = m(T - eps), m(T + eps)
    assert after[0] - before[0] == pytest.approx(2 * eps * w, rel=1e-6)   # angle continuous (slope w)
    assert after[1] == w and before[1] == pytest.approx(w, abs=1e-12)      # speed continuous
    assert after[2] == 0.0 and abs(before[2]) < 1e-12                      # acceleration continuous
    for t in (T + 1.0, 30.0):
        assert m(t) == (pytest.approx(w * T / 2 + w * (t - T), rel=1e-15), w, 0.0)


def test_spinup_angle_speed_and_acceleration_are_consistent():
    """theta is the integral of theta_dot, theta_dot of theta_ddot, across the ramp end."""
    m = SpinUp(10.0, 15.0)
    for t in (3.0, 7.5, 15.0, 20.0):
        angle, _ = quad(lambda s: m(s)[1], 0.0, t, points=[15.0] if t > 15.0 else None, epsabs=1e-12)
        assert m(t)[0] == pytest.approx(angle, rel=1e-11)
        if t < 15.0:
            speed, _ = quad(lambda s: m(s)[2], 0.0, t, epsabs=1e-12)
            assert m(t)[1] == pytest.approx(speed, rel=1e-11)
    h = 1e-5
    for t in (1.0, 7.5, 14.0):
        assert (m(t + h)[0] - m(t - h)[0]) / (2 * h) == pytest.approx(m(t)[1], rel=1e-8)
        assert (m(t + h)[1] - m(t - h)[1]) / (2 * h) == pytest.approx(m(t)[2], rel=1e-7)


@pytest.mark.parametrize("omega, ramp", [(float("nan"), 1.0), (1.0, 0.0), (1.0, -2.0), (1.0, float("inf"))])
def test_spinup_rejects_bad_parameters(omega, ramp):
    with pytest.raises(ValueError):
        SpinUp(omega, ramp)


# ---------------------------------------------------------------- other prescribed motions

def test_constant_speed_and_callable_motion():
    assert ConstantSpeed(3.0, angle=0.5)(2.0) == (6.5, 3.0, 0.0)
    assert ConstantSpeed(3.0).steady_start is True
    m = CallableMotion(np.sin, np.cos, lambda t: -np.sin(t))
    out = m(0.3)
    assert all(type(v) is float for v in out)
    assert out == pytest.approx((math.sin(0.3), math.cos(0.3), -math.sin(0.3)))


def test_tabulated_motion_reproduces_a_linear_table_exactly():
    t = np.linspace(0.0, 2.0, 6)
    m = TabulatedMotion(tuple(t), tuple(1.0 + 3.0 * t))
    for s in (0.0, 0.3, 1.1, 2.0):
        th, thd, thdd = m(s)
        assert th == pytest.approx(1.0 + 3.0 * s, rel=1e-14)
        assert thd == pytest.approx(3.0, rel=1e-13)
        assert thdd == pytest.approx(0.0, abs=1e-12)


def test_tabulated_motion_interpolates_and_differentiates_a_smooth_table():
    # sin on [0, pi]: its second derivative vanishes at both ends, so the natural spline's end
    # conditions are exact and the spline errors are the interior O(h^4), O(h^3), O(h^2)
    t = np.linspace(0.0, math.pi, 101)
    m = TabulatedMotion(tuple(t), tuple(np.sin(t)))
    for ti, ai in zip(t, np.sin(t)):
        assert m(ti)[0] == pytest.approx(ai, abs=1e-15)              # the samples themselves
    s = np.linspace(0.01, math.pi - 0.01, 37)
    got = np.array([m(x) for x in s])
    np.testing.assert_allclose(got[:, 0], np.sin(s), atol=1e-7)
    np.testing.assert_allclose(got[:, 1], np.cos(s), atol=1e-5)
    np.testing.assert_allclose(got[:, 2], -np.sin(s), atol=2e-3)


def test_tabulated_motion_outside_the_table():
    t = np.linspace(0.0, 1.0, 5)
    m = TabulatedMotion(tuple(t), tuple(t**2))
    end = m(1.0)
    later = m(3.0)
    assert later == (pytest.approx(end[0] + end[1] * 2.0, rel=1e-14), pytest.approx(end[1], rel=1e-14), 0.0)
    assert m(-1.0) == m(0.0)                                         # held at the first sample before it


@pytest.mark.parametrize("time, angle", [
    ((0.0, 1.0, 2.0), (0.0, 1.0, 2.0)),                 # fewer than 4 samples
    ((0.0, 1.0, 1.0, 2.0), (0.0, 1.0, 2.0, 3.0)),       # not strictly increasing
    ((0.0, 1.0, 2.0, 3.0), (0.0, 1.0, float("nan"), 3.0)),
    ((0.0, 1.0, 2.0, 3.0), (0.0, 1.0, 2.0)),            # lengths differ
])
def test_tabulated_motion_rejects_bad_tables(time, angle):
    with pytest.raises(ValueError):
        TabulatedMotion(time, angle)


# ---------------------------------------------------------------- free hub

def test_free_hub_defaults_to_no_torque():
    hub = FreeHub()
    assert hub.torque(0.0) == 0.0 and hub.torque(5.0) == 0.0
    assert hub.initial_speed == 0.0 and hub.initial_angle == 0.0


def test_free_hub_sine_squared_pulse():
    amp, dur = 40.0, 5.0
    hub = FreeHub.pulse(amp, dur, initial_speed=1.0)
    tau = hub.torque
    assert hub.initial_speed == 1.0
    assert tau(0.0) == 0.0 and tau(dur / 2) == pytest.approx(amp, rel=1e-15)
    assert tau(dur) == pytest.approx(0.0, abs=1e-12) and tau(dur + 1e-9) == 0.0 and tau(-1.0) == 0.0
    assert tau(dur / 4) == pytest.approx(amp / 2, rel=1e-14)        # sin^2(pi/4) = 1/2
    # smooth start: tau ~ amp (pi t / dur)^2 near t = 0, so no step in torque or its rate
    assert tau(1e-4) == pytest.approx(amp * (math.pi * 1e-4 / dur) ** 2, rel=1e-6)
    # angular impulse amp * dur / 2: the speed a rigid hub of inertia J gains is amp dur / (2 J)
    impulse, _ = quad(tau, 0.0, dur, epsabs=1e-12)
    assert impulse == pytest.approx(amp * dur / 2, rel=1e-12)


def test_free_hub_constant_and_table_torques():
    assert FreeHub.constant(2.5).torque(123.0) == 2.5
    hub = FreeHub.table((0.0, 1.0, 2.0), (0.0, 10.0, 10.0))
    assert hub.torque(1.0) == pytest.approx(10.0) and hub.torque(0.0) == pytest.approx(0.0)
    assert 0.0 < hub.torque(0.5) < 10.0                               # monotone (PCHIP) between samples
    assert hub.torque(1.5) == pytest.approx(10.0)                     # no overshoot on the flat part
    assert hub.torque(-1.0) == hub.torque(0.0) and hub.torque(5.0) == hub.torque(2.0)   # held outside
    with pytest.raises(ValueError):
        FreeHub.table((0.0, 0.0), (1.0, 2.0))
