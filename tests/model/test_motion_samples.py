"""The array form of the motion laws (:func:`samtb.model.motion.sample`) against the scalar laws, their source.

The automatic choice of modes samples a prescribed motion on thousands of times (docs/model.md §8.5); the array
forms must give what ``motion(t)`` gives at each time, on every branch of each law: before, during and after a
spin-up's ramp and a slew, each phase of the trapezoidal and bang-bang profiles (and exactly at their switching
times, where the scalar law's ``<`` and ``<=`` decide the branch), a shaped slew's overlapping impulses, a
table's spline inside and beyond its ends. Tolerance: 4 units in the last place of the history's largest value
(numpy's vectorised sine and cosine may round differently from ``math``'s; every other operation is the same
in the same order).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from samtb.model.motion import CallableMotion, ConstantSpeed, Slew, SpinUp, TabulatedMotion, sample
from samtb.model.shaping import Shaper

ULPS = 4


def _times(*breaks, end):
    """Dense times over [0, end] with every break point itself and its floating-point neighbours."""
    grid = np.linspace(0.0, end, 1201)
    exact = [b for b in breaks]
    near = [np.nextafter(b, -math.inf) for b in breaks] + [np.nextafter(b, math.inf) for b in breaks]
    return np.unique(np.concatenate([grid, exact, near]))


def _assert_equal_to_scalar(motion, t):
    ref = np.array([motion(x) for x in t], dtype=float)
    got = sample(motion, t)
    assert got.shape == (t.size, 3)
    scale = np.max(np.abs(ref), axis=0)
    tol = ULPS * np.spacing(np.maximum(scale, np.finfo(float).tiny))
    assert np.all(np.abs(got - ref) <= tol), np.max(np.abs(got - ref) / np.maximum(scale, 1e-300), axis=0)


def test_spin_up():
    motion = SpinUp(omega=4.0, ramp_time=15.0)
    _assert_equal_to_scalar(motion, _times(15.0, end=20.0))


def test_constant_speed():
    _assert_equal_to_scalar(ConstantSpeed(omega=2.5, angle=0.3), _times(end=4.0))


@pytest.mark.parametrize("profile,fraction", [("cycloidal", 1 / 3), ("bang-bang", 1 / 3), ("trapezoidal", 0.2),
                                              ("trapezoidal", 0.5)])
def test_slew_every_phase(profile, fraction):
    motion = Slew(angle=1.2, slew_time=2.0, start_time=0.5, profile=profile, accel_fraction=fraction)
    f = motion.fraction
    _assert_equal_to_scalar(motion, _times(0.5, 0.5 + 2.0 * f, 0.5 + 2.0 * (1 - f), 2.5, end=3.0))


@pytest.mark.parametrize("profile", ["cycloidal", "trapezoidal"])
def test_shaped_slew(profile):
    shaper = Shaper(amplitudes=(0.25, 0.5, 0.25), times=(0.0, 0.4, 0.8), name="zvd", frequency=7.85, damping=0.0)
    motion = Slew(angle=-0.7, slew_time=1.5, start_time=0.2, profile=profile, shaper=shaper)
    _assert_equal_to_scalar(motion, _times(*motion.breakpoints, 0.2, 2.5, end=3.0))


def test_table_inside_and_beyond():
    t = np.linspace(0.0, 2.0, 9)
    motion = TabulatedMotion(time=tuple(t), angle=tuple(np.sin(t) + 0.1 * t * t))
    _assert_equal_to_scalar(motion, _times(0.0, 2.0, end=3.0))


def test_any_other_motion_is_called():
    motion = CallableMotion(lambda x: x * x, lambda x: 2.0 * x, lambda x: 2.0)
    t = np.linspace(0.0, 1.0, 7)
    np.testing.assert_array_equal(sample(motion, t), np.array([motion(x) for x in t]))


@pytest.mark.parametrize("slew_time,shaped", [(0.0, False), (1.5, False), (1.5, True)])
def test_pd_reference(slew_time, shaped):
    """A PD hub samples its reference (angle, speed); the acceleration column is zero."""
    from samtb.model.motion import PDHub

    shaper = Shaper(amplitudes=(0.5, 0.5), times=(0.0, 0.4), name="zv", frequency=7.85, damping=0.0) if shaped else None
    motion = PDHub(initial_angle=0.2, target=1.1, kp=10.0, kd=1.0, slew_time=slew_time, profile="trapezoidal",
                   accel_fraction=0.25, shaper=shaper)
    t = _times(1.5, 1.9, end=3.0)
    ref = np.array([motion.reference(x) for x in t], dtype=float)
    got = sample(motion, t)
    scale = np.max(np.abs(ref), axis=0)
    assert np.all(np.abs(got[:, :2] - ref) <= ULPS * np.spacing(np.maximum(scale, np.finfo(float).tiny)))
    assert not np.any(got[:, 2])
