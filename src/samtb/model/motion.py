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

A rest-to-rest slew (:class:`Slew`) turns the hub by :math:`\Delta` in :math:`T_s` from
:math:`t_0`; with :math:`\tau = (t - t_0)/T_s` clipped to [0, 1], the cycloidal profile is

.. math::

    \theta = \Delta\Big(\tau - \frac{\sin 2\pi\tau}{2\pi}\Big), \quad
    \dot\theta = \frac{\Delta}{T_s}(1 - \cos 2\pi\tau), \quad
    \ddot\theta = \frac{2\pi\Delta}{T_s^2}\sin 2\pi\tau

(θ̇ and θ̈ continuous and zero at both ends, peak speed :math:`2\Delta/T_s`); the trapezoidal
profile accelerates at a constant rate over the fraction :math:`f` of :math:`T_s`, coasts, and
decelerates over the last :math:`f` (peak speed :math:`\Delta/((1 - f)T_s)`); bang-bang is
:math:`f = 1/2`. Those two have θ̈ jumps (docs/model.md §5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional, Union

import numpy as np

from samtb.model.shaping import Shaper

__all__ = ["SpinUp", "ConstantSpeed", "CallableMotion", "TabulatedMotion", "FreeHub", "Motion", "Prescribed",
           "spin_up_law", "constant_speed_law", "sine_pulse_law", "Slew", "slew_law", "shaped_slew_law", "SLEW_PROFILES",
           "PDHub", "pd_law", "pd_reference", "sample"]

#: Codes of the slew profiles (plain ints: the compiled kernel takes them as a law parameter).
CYCLOIDAL, BANG_BANG, TRAPEZOIDAL = 0, 1, 2
#: Slew profile names, as the case file spells them, and their codes.
SLEW_PROFILES = {"cycloidal": CYCLOIDAL, "bang-bang": BANG_BANG, "trapezoidal": TRAPEZOIDAL}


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


def slew_law(angle: float, slew_time: float, start_time: float, profile: int, accel_fraction: float, t: float):
    """(theta, theta_dot, theta_ddot) of a rest-to-rest slew by ``angle`` (see the module docstring).

    ``profile``: ``CYCLOIDAL``, ``BANG_BANG`` or ``TRAPEZOIDAL`` (``accel_fraction`` f of the slew
    time accelerating, as much decelerating; bang-bang is f = 1/2, whatever ``accel_fraction`` says).
    Before ``start_time`` the hub rests at 0, after the slew at ``angle``.
    """
    d, ts = angle, slew_time
    tau = (t - start_time) / ts
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return d, 0.0, 0.0
    if profile == CYCLOIDAL:
        c = 2.0 * math.pi * tau
        return (d * (tau - math.sin(c) / (2.0 * math.pi)), d / ts * (1.0 - math.cos(c)),
                2.0 * math.pi * d / (ts * ts) * math.sin(c))
    f = 0.5 if profile == BANG_BANG else accel_fraction
    speed = d / ((1.0 - f) * ts)          # coasting speed: the area under the speed trapezoid is d
    acc = speed / (f * ts)
    if tau < f:
        s = tau * ts
        return 0.5 * acc * s * s, acc * s, acc
    if tau <= 1.0 - f:
        s = f * ts
        return 0.5 * acc * s * s + speed * (tau - f) * ts, speed, 0.0
    s = (1.0 - tau) * ts
    return d - 0.5 * acc * s * s, acc * s, -acc


def shaped_slew_law(angle, slew_time, start_time, profile, accel_fraction, amplitudes, times, t):
    r"""The slew shaped by impulses: :math:`\sum_i A_i\,\theta_{slew}(t - t_i)` and its derivatives
    (samtb.model.shaping; the compiled kernel sums :func:`slew_law` in the same order)."""
    th = thd = thdd = 0.0
    for a, d in zip(amplitudes, times):
        x, xd, xdd = slew_law(angle, slew_time, start_time + d, profile, accel_fraction, t)
        th += a * x
        thd += a * xd
        thdd += a * xdd
    return th, thd, thdd


def pd_law(kp: float, kd: float, ki: float, torque_limit: float, strain_gain: float, error: float,
           error_rate: float, integral: float, root_moment: float) -> float:
    r"""Hub torque [N m] of the PD/PID law with strain feedback and saturation (:class:`PDHub`):

    .. math::

        \tau = \mathrm{sat}_{\tau_{max}}\big(k_p e + k_d\dot e + k_i z - g\,M_r\big), \qquad
        e = \theta_{ref} - \theta,\ z = \int_0^t e\,dt,\ M_r = EI(0)\psi'(0)

    (``error`` e [rad], ``error_rate`` [rad/s], ``integral`` z [rad s], ``root_moment`` M_r [N m], the
    elastic root bending moment; ``torque_limit`` [N m], ``math.inf`` for none; docs/control.md).
    """
    tau = kp * error + kd * error_rate + ki * integral - strain_gain * root_moment
    if tau > torque_limit:
        return torque_limit
    if tau < -torque_limit:
        return -torque_limit
    return tau


def pd_reference(start, change, slew_time, profile, accel_fraction, amplitudes, times, t):
    r"""(theta_ref, theta_ref_dot) of a :class:`PDHub`: ``start`` + the slew of :func:`slew_law` by ``change``
    over ``slew_time`` from t = 0 (shaped by the impulses ``amplitudes``, ``times`` if any, in the order of
    :func:`shaped_slew_law`); ``slew_time`` 0 is a step to ``start + change`` at t = 0."""
    if slew_time == 0.0:
        return start + change, 0.0
    th = thd = 0.0
    for a, d in zip(amplitudes, times):
        x, xd, _ = slew_law(change, slew_time, d, profile, accel_fraction, t)
        th += a * x
        thd += a * xd
    return start + th, thd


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

    #: the derivatives of the hub acceleration that are continuous (0, 1, ...): θ̈ and its rate are continuous,
    #: its second derivative jumps at 0 and ``ramp_time`` (docs/model.md §8.5, the weighted phase bound)
    acceleration_smoothness = 2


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

    #: θ̈ = 0: every derivative continuous (as :attr:`SpinUp.acceleration_smoothness`)
    acceleration_smoothness = 2


class _SlewProfile:
    """What a slew and a PD reference share: the ``profile``, ``accel_fraction`` and ``shaper`` fields' checks
    and the profile's code and accelerating fraction as :func:`slew_law` takes them."""

    def _check_profile(self) -> None:
        if self.profile not in SLEW_PROFILES:
            raise ValueError(f"profile must be one of {tuple(SLEW_PROFILES)}, got {self.profile!r}")
        if not 0.0 < self.accel_fraction <= 0.5:
            raise ValueError(f"accel_fraction must be in (0, 0.5], got {self.accel_fraction!r}")
        if self.shaper is not None and not isinstance(self.shaper, Shaper):
            raise ValueError(f"shaper must be a samtb.model.shaping.Shaper or None, got {self.shaper!r}")

    @property
    def code(self) -> int:
        """The profile's code for :func:`slew_law`."""
        return SLEW_PROFILES[self.profile]

    @property
    def fraction(self) -> float:
        """The accelerating fraction f of the slew time (1/2 for bang-bang; unused for cycloidal)."""
        return 0.5 if self.profile == "bang-bang" else float(self.accel_fraction)


@dataclass(frozen=True)
class Slew(_SlewProfile):
    """Rest-to-rest slew by ``angle`` [rad] in ``slew_time`` [s] from ``start_time`` [s] (module docstring).

    ``profile``: ``"cycloidal"`` (θ̈ continuous), ``"bang-bang"`` (±constant acceleration halves) or
    ``"trapezoidal"`` (accelerate over ``accel_fraction`` of the slew time, coast, decelerate).
    The last two make θ̈ jump at the switching times: :attr:`breakpoints` lists them and
    :attr:`max_step` bounds the integrator's step so that no phase of the profile is stepped over.
    ``shaper`` (a :class:`~samtb.model.shaping.Shaper`, default none): the profile convolved with its
    impulses, Σ A_i θ(t − t_i) (:func:`shaped_slew_law`): it still ends at rest at
    ``angle``, :attr:`duration` after ``start_time``.
    """

    angle: float
    slew_time: float
    start_time: float = 0.0
    profile: str = "cycloidal"
    accel_fraction: float = 1.0 / 3.0
    shaper: Optional[Shaper] = None

    def __post_init__(self):
        if not math.isfinite(self.angle):
            raise ValueError(f"angle must be finite, got {self.angle!r}")
        if not math.isfinite(self.slew_time) or self.slew_time <= 0:
            raise ValueError(f"slew_time must be a finite number > 0, got {self.slew_time!r}")
        if not math.isfinite(self.start_time) or self.start_time < 0:
            raise ValueError(f"start_time must be a finite number >= 0, got {self.start_time!r}")
        self._check_profile()

    @property
    def acceleration_smoothness(self) -> int:
        """The derivatives of θ̈ that are continuous: 1 for the cycloidal profile (θ̈ continuous, its rate jumps at
        the ends), 0 for the others (θ̈ jumps at :attr:`breakpoints`); a shaper's convolution keeps the class."""
        return 1 if self.profile == "cycloidal" else 0

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where θ̈ jumps (the start and end of each constant-acceleration phase); none for cycloidal."""
        if self.profile == "cycloidal":
            return ()
        t0, ts, f = self.start_time, self.slew_time, self.fraction
        shifts = (0.0,) if self.shaper is None else self.shaper.times
        return tuple(sorted({t0 + d + x for d in shifts for x in (0.0, f * ts, (1.0 - f) * ts, ts)}))

    @property
    def duration(self) -> float:
        """Time [s] from ``start_time`` until the hub is at rest at ``angle``: Ts, plus the shaper's last impulse."""
        return self.slew_time + (0.0 if self.shaper is None else self.shaper.duration)

    @property
    def max_step(self) -> float:
        """Largest integration step [s]: a quarter of the shortest phase of the profile, so that the
        integrator's error test sees every phase (an adaptive step grown over the rest before
        ``start_time`` could otherwise land beyond a whole phase)."""
        shortest = self.slew_time if self.profile == "cycloidal" else self.fraction * self.slew_time
        if self.profile == "trapezoidal" and self.fraction < 0.5:
            shortest = min(shortest, (1.0 - 2.0 * self.fraction) * self.slew_time)
        return 0.25 * shortest

    def __call__(self, t: float):
        if self.shaper is None:
            return slew_law(float(self.angle), float(self.slew_time), float(self.start_time), self.code,
                            self.fraction, t)
        return shaped_slew_law(float(self.angle), float(self.slew_time), float(self.start_time), self.code,
                               self.fraction, self.shaper.amplitudes, self.shaper.times, t)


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

    #: a natural C2 spline: θ̈ is continuous (zero at the ends), its rate jumps at the stations
    acceleration_smoothness = 1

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


@dataclass(frozen=True)
class PDHub(FreeHub, _SlewProfile):
    r"""A free hub driven by the PD/PID law :func:`pd_law` towards ``target`` [rad] (docs/control.md).

    Gains ``kp`` [N m/rad], ``kd`` [N m s/rad], ``ki`` [N m/(rad s)] (``ki`` > 0 appends the integral of the
    error, z [rad s], as the last state), ``torque_limit`` [N m] (saturation; ``math.inf``: none),
    ``strain_gain`` g [-] (N m of torque per N m of elastic root bending moment, :math:`\tau \mathrel{-}= g M_r`).
    The reference (:func:`pd_reference`) runs from ``initial_angle`` to ``target``: a step at t = 0 when
    ``slew_time`` is 0, else the rest-to-rest ``profile`` of :class:`Slew` over ``slew_time`` [s] (with
    ``accel_fraction``), convolved with ``shaper`` if given. ``torque`` (of :class:`FreeHub`) is unused.
    """

    target: float = 0.0
    kp: float = 0.0
    kd: float = 0.0
    ki: float = 0.0
    torque_limit: float = math.inf
    strain_gain: float = 0.0
    slew_time: float = 0.0
    profile: str = "cycloidal"
    accel_fraction: float = 1.0 / 3.0
    shaper: Optional[Shaper] = None

    def __post_init__(self):
        for name in ("target", "initial_angle", "initial_speed", "strain_gain"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
        for name in ("kp", "kd", "ki", "slew_time"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if not self.torque_limit > 0:      # inf allowed: no saturation
            raise ValueError(f"torque_limit must be > 0, got {self.torque_limit!r}")
        self._check_profile()
        if self.shaper is not None and self.slew_time == 0.0:
            raise ValueError("a shaper needs slew_time > 0 (a shaped step is not a rest-to-rest reference)")

    @property
    def impulses(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(amplitudes, times [s]) of the reference's shaper; one unit impulse at 0 unshaped."""
        if self.shaper is None:
            return (1.0,), (0.0,)
        return tuple(float(a) for a in self.shaper.amplitudes), tuple(float(d) for d in self.shaper.times)

    @property
    def reference_duration(self) -> float:
        """Time [s] when the reference comes to rest at ``target``: ``slew_time`` plus the shaper's last impulse."""
        return self.slew_time + (0.0 if self.shaper is None else self.shaper.duration)

    @property
    def integral(self) -> bool:
        """Whether the state carries the integral of the error (``ki`` > 0)."""
        return self.ki != 0.0

    def reference(self, t: float):
        """(theta_ref [rad], theta_ref_dot [rad/s]) at ``t`` (:func:`pd_reference`)."""
        a, d = self.impulses
        return pd_reference(float(self.initial_angle), float(self.target - self.initial_angle), float(self.slew_time),
                            self.code, self.fraction, a, d, t)

    def law(self, t: float, theta: float, theta_dot: float, integral: float, root_moment: float) -> float:
        """The torque [N m] at ``t`` for the hub state and the elastic root moment (:func:`pd_law`)."""
        ref, ref_dot = self.reference(t)
        return pd_law(float(self.kp), float(self.kd), float(self.ki), float(self.torque_limit),
                      float(self.strain_gain), ref - theta, ref_dot - theta_dot, integral, root_moment)


Prescribed = Union[SpinUp, ConstantSpeed, Slew, CallableMotion, TabulatedMotion]
Motion = Union[Prescribed, FreeHub]


def sample(motion, t) -> np.ndarray:
    """(S, 3) angle [rad], speed [rad/s] and acceleration [rad/s^2] of the prescribed ``motion`` at the times ``t``
    [s] (S,): ``motion(t)`` at each time.

    The closed-form motions (:class:`SpinUp`, :class:`ConstantSpeed`, :class:`Slew`, shaped or not) and
    :class:`TabulatedMotion` are evaluated on the whole array at once: the array forms below follow the scalar
    laws above term by term (those are the source; tests/model/test_motion_samples.py holds the two equal to
    round-off, across every branch), because the automatic choice of modes samples the motion thousands of
    times (docs/model.md §8.5) and one Python call per time cost it several milliseconds. A :class:`PDHub` gives
    its reference (:meth:`PDHub.reference`: angle and speed, the acceleration column zero). Any other motion is
    called one time after the other."""
    t = np.asarray(t, float)
    if isinstance(motion, SpinUp):
        return _spin_up_samples(float(motion.omega), float(motion.ramp_time), t)
    if isinstance(motion, ConstantSpeed):
        w = float(motion.omega)
        return np.stack([motion.angle + w * t, np.full(t.shape, w), np.zeros(t.shape)], axis=-1)
    if isinstance(motion, Slew):
        if motion.shaper is None:
            return _slew_samples(float(motion.angle), float(motion.slew_time), float(motion.start_time), motion.code,
                                 motion.fraction, t)
        return _shaped_slew_samples(float(motion.angle), float(motion.slew_time), float(motion.start_time),
                                    motion.code, motion.fraction, motion.shaper.amplitudes, motion.shaper.times, t)
    if isinstance(motion, TabulatedMotion):
        s = motion._spline
        t0, t1 = s.x[0], s.x[-1]
        tc = np.clip(t, t0, t1)
        out = np.stack([s(tc), s(tc, 1), s(tc, 2)], axis=-1)
        after = t > t1     # constant speed after the last sample
        w = float(s(t1, 1))
        out[after, 0] = float(s(t1)) + w * (t[after] - t1)
        out[after, 1] = w
        out[after, 2] = 0.0
        return out
    if isinstance(motion, PDHub):   # its reference (angle, speed; zero acceleration column: not sampled)
        start, change = float(motion.initial_angle), float(motion.target - motion.initial_angle)
        out = np.zeros(t.shape + (3,))
        if motion.slew_time == 0.0:
            out[..., 0] = start + change
            return out
        out[..., :2] = _shaped_slew_samples(change, float(motion.slew_time), 0.0, motion.code, motion.fraction,
                                            *motion.impulses, t)[..., :2]
        out[..., 0] += start
        return out
    return np.array([motion(x) for x in t.ravel()], dtype=float).reshape(t.shape + (3,))


def _spin_up_samples(omega: float, ramp_time: float, t: np.ndarray) -> np.ndarray:
    """:func:`spin_up_law` at the times ``t`` (array form of :func:`sample`)."""
    w, T = omega, ramp_time
    out = np.empty(t.shape + (3,))
    ramp = t <= T
    tr = t[ramp]
    c = 2.0 * math.pi / T
    out[ramp, 0] = w * tr * tr / (2.0 * T) + w * T / (4.0 * math.pi**2) * (np.cos(c * tr) - 1.0)
    out[ramp, 1] = w * tr / T - w / (2.0 * math.pi) * np.sin(c * tr)
    out[ramp, 2] = w / T * (1.0 - np.cos(c * tr))
    after = ~ramp
    out[after, 0] = w * T / 2.0 + w * (t[after] - T)
    out[after, 1] = w
    out[after, 2] = 0.0
    return out


def _shaped_slew_samples(angle, slew_time, start_time, profile, accel_fraction, amplitudes, times, t) -> np.ndarray:
    """:func:`shaped_slew_law` at the times ``t``: the impulses' slews summed in its order (array form of
    :func:`sample`)."""
    out = np.zeros(t.shape + (3,))
    for a, d in zip(amplitudes, times):
        out += a * _slew_samples(angle, slew_time, start_time + d, profile, accel_fraction, t)
    return out


def _slew_samples(angle: float, slew_time: float, start_time: float, profile: int, accel_fraction: float,
                  t: np.ndarray) -> np.ndarray:
    """:func:`slew_law` at the times ``t`` (array form of :func:`sample`)."""
    d, ts = angle, slew_time
    tau = (t - start_time) / ts
    out = np.zeros(t.shape + (3,))
    out[tau >= 1.0, 0] = d
    moving = (tau > 0.0) & (tau < 1.0)
    if profile == CYCLOIDAL:
        x = tau[moving]
        c = 2.0 * math.pi * x
        out[moving] = np.stack([d * (x - np.sin(c) / (2.0 * math.pi)), d / ts * (1.0 - np.cos(c)),
                                2.0 * math.pi * d / (ts * ts) * np.sin(c)], axis=-1)
        return out
    f = 0.5 if profile == BANG_BANG else accel_fraction
    speed = d / ((1.0 - f) * ts)
    acc = speed / (f * ts)
    rising = moving & (tau < f)
    s = tau[rising] * ts
    out[rising] = np.stack([0.5 * acc * s * s, acc * s, np.full(s.shape, acc)], axis=-1)
    coasting = moving & (tau >= f) & (tau <= 1.0 - f)
    s = f * ts
    out[coasting, 0] = 0.5 * acc * s * s + speed * (tau[coasting] - f) * ts
    out[coasting, 1] = speed
    falling = moving & (tau > 1.0 - f)
    s = (1.0 - tau[falling]) * ts
    out[falling] = np.stack([d - 0.5 * acc * s * s, acc * s, np.full(s.shape, -acc)], axis=-1)
    return out
