r"""Hub motions: prescribed angle histories and the free hub driven by a torque.

A prescribed motion is a callable ``motion(t) -> (theta, theta_dot, theta_ddot)``
(rad, rad/s, rad/s^2); the hub angle is then not a coordinate and its equation
of motion gives the driving torque. A :class:`FreeHub` makes the angle a
coordinate driven by ``torque(t)`` [N m].

The spin-up law of paper eq. 23 (Kane, Ryan & Banerjee 1987):

.. math::

    \dot\theta = \frac{\omega_0}{T}t - \frac{\omega_0}{2\pi}\sin\frac{2\pi t}{T}
    \quad (0 \le t \le T), \qquad \dot\theta = \omega_0 \quad (t > T),

so :math:`\theta = \frac{\omega_0 t^2}{2T} + \frac{\omega_0 T}{4\pi^2}(\cos\frac{2\pi t}{T} - 1)`
and :math:`\ddot\theta = \frac{\omega_0}{T}(1 - \cos\frac{2\pi t}{T})` on the ramp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Union

import numpy as np

__all__ = ["SpinUp", "ConstantSpeed", "CallableMotion", "TabulatedMotion", "FreeHub", "Motion", "Prescribed",
           "spin_up_law", "constant_speed_law", "sine_pulse_law"]


# The closed-form laws as scalar functions of plain floats and ``math`` only: the motion objects
# below call them, and samtb.solve.kernels compiles the same functions with numba, so the numpy and
# the compiled engine evaluate one source (tests/solve/test_kernels.py holds the compiled copies
# equal to these, bit for bit).
def spin_up_law(omega: float, ramp_time: float, t: float):
    """(theta, theta_dot, theta_ddot) of the spin-up of paper eq. 23 (see the module docstring)."""
    w, T = omega, ramp_time
    if t <= T:
        c = 2.0 * math.pi / T
        theta = w * t * t / (2.0 * T) + w * T / (4.0 * math.pi**2) * (math.cos(c * t) - 1.0)
        return theta, w * t / T - w / (2.0 * math.pi) * math.sin(c * t), w / T * (1.0 - math.cos(c * t))
    return w * T / 2.0 + w * (t - T), w, 0.0


def constant_speed_law(omega: float, angle: float, t: float):
    """(theta, theta_dot, theta_ddot) of a constant speed ``omega`` from ``angle`` at t = 0."""
    return angle + omega * t, omega, 0.0


def sine_pulse_law(amplitude: float, duration: float, t: float) -> float:
    r"""Torque :math:`\tau = a\sin^2(\pi t/d)` for :math:`0 \le t \le d`, else 0."""
    if 0.0 <= t <= duration:
        s = math.sin(math.pi * t / duration)
        return amplitude * s * s
    return 0.0


@dataclass(frozen=True)
class SpinUp:
    """Paper eq. 23: smooth spin-up to ``omega`` [rad/s] over ``ramp_time`` [s], constant after."""

    omega: float
    ramp_time: float

    def __post_init__(self):
        if not np.isfinite(self.omega):
            raise ValueError(f"omega must be finite, got {self.omega!r}")
        if not np.isfinite(self.ramp_time) or self.ramp_time <= 0:
            raise ValueError(f"ramp_time must be a finite number > 0, got {self.ramp_time!r}")

    def __call__(self, t: float):
        return spin_up_law(self.omega, self.ramp_time, t)


@dataclass(frozen=True)
class ConstantSpeed:
    """Constant angular speed ``omega`` [rad/s] from ``angle`` [rad] at t = 0.

    ``steady_start``: unless initial coordinates are given, start from the steady
    stretched state at ``omega`` (the beam has been turning for ever). Starting
    the undeformed beam at full speed is a velocity jump that rings the stiff
    axial modes undamped (docs/model.md §8): set ``steady_start=False`` to study that.
    """

    omega: float
    angle: float = 0.0
    steady_start: bool = True

    def __call__(self, t: float):
        return constant_speed_law(self.omega, self.angle, t)


@dataclass(frozen=True)
class CallableMotion:
    """Any prescribed angle given as three callables of t: angle, speed, acceleration."""

    theta: Callable[[float], float]
    theta_dot: Callable[[float], float]
    theta_ddot: Callable[[float], float]

    def __call__(self, t: float):
        return float(self.theta(t)), float(self.theta_dot(t)), float(self.theta_ddot(t))


@dataclass(frozen=True)
class TabulatedMotion:
    """A prescribed angle from a table (s, rad), interpolated by a C2 cubic spline.

    Speed and acceleration are the spline's derivatives; outside the table
    the end values are held: constant speed after the last sample.
    """

    time: tuple[float, ...]
    angle: tuple[float, ...]
    _spline: object = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        t = np.asarray(self.time, float)
        a = np.asarray(self.angle, float)
        if t.ndim != 1 or t.size < 4 or t.shape != a.shape:
            raise ValueError("a motion table needs >= 4 (time, angle) pairs of equal length")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
            raise ValueError("a motion table must hold finite numbers")
        if np.any(np.diff(t) <= 0):
            raise ValueError("motion table times must be strictly increasing")
        from scipy.interpolate import CubicSpline   # lazy: scipy.interpolate costs ~0.3 s of start-up

        object.__setattr__(self, "_spline", CubicSpline(t, a, bc_type="natural"))

    def __call__(self, t: float):
        s = self._spline
        t0, t1 = s.x[0], s.x[-1]
        if t > t1:
            w = float(s(t1, 1))
            return float(s(t1)) + w * (t - t1), w, 0.0
        tc = max(t, t0)
        return float(s(tc)), float(s(tc, 1)), float(s(tc, 2))


def _zero(t: float) -> float:
    return 0.0


@dataclass(frozen=True)
class FreeHub:
    """A free hub: initial angle [rad] and speed [rad/s], driven by ``torque(t)`` [N m]."""

    torque: Callable[[float], float] = _zero
    initial_speed: float = 0.0
    initial_angle: float = 0.0

    @staticmethod
    def constant(value: float, **kw) -> "FreeHub":
        return FreeHub(torque=_Constant(float(value)), **kw)

    @staticmethod
    def table(time, value, **kw) -> "FreeHub":
        return FreeHub(torque=_TorqueTable(tuple(time), tuple(value)), **kw)

    @staticmethod
    def pulse(amplitude: float, duration: float, **kw) -> "FreeHub":
        return FreeHub(torque=_SinePulse(float(amplitude), float(duration)), **kw)


@dataclass(frozen=True)
class _Constant:
    value: float

    def __call__(self, t):
        return self.value


@dataclass(frozen=True)
class _SinePulse:
    """tau(t) = amplitude * sin^2(pi t / duration) for t < duration, else 0: smooth, no ringing."""

    amplitude: float
    duration: float

    def __call__(self, t):
        return sine_pulse_law(self.amplitude, self.duration, t)


@dataclass(frozen=True)
class _TorqueTable:
    time: tuple[float, ...]
    value: tuple[float, ...]
    _f: object = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        t = np.asarray(self.time, float)
        if t.size < 2 or t.size != len(self.value) or np.any(np.diff(t) <= 0):
            raise ValueError("a torque table needs >= 2 strictly increasing times with one value each")
        from scipy.interpolate import PchipInterpolator

        object.__setattr__(self, "_f", PchipInterpolator(t, np.asarray(self.value, float), extrapolate=False))

    def __call__(self, t):
        t = min(max(t, self.time[0]), self.time[-1])
        return float(self._f(t))


Prescribed = Union[SpinUp, ConstantSpeed, CallableMotion, TabulatedMotion]
Motion = Union[Prescribed, FreeHub]
