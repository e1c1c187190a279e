"""The free-vibration share of a hub acceleration (:func:`samtb.analysis.convergence.vibration_share`), which
weights the a-priori phase bound of ``[model] modes = "auto"`` (docs/model.md §8.5), against closed forms.

Reference: the undamped single-mode response to -bF(t) from rest. For the spin-up acceleration
F = A (1 - cos(Omega t)) on [0, tau], Omega = 2 pi / tau, zero after (paper eq. 23 differentiated twice), the
free vibration after the ramp has the exact amplitude (b / omega^2) |omega int_0^tau F e^{-i omega s} ds| =
(b / omega^2) 2A |sin(omega tau / 2)| Omega^2 / |omega^2 - Omega^2|; over the quasi-static peak 2A b / omega^2
that is w = |sin(omega tau / 2)| Omega^2 / |omega^2 - Omega^2|, the largest free vibration of the run at the
frequencies where the sine is 1 (during the ramp it is Omega^2 / (2 omega^2), from the jump of F'' at t = 0).
A step of F rings at its quasi-static size: w = 1.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from samtb import api
from samtb.analysis.convergence import Excitation, vibration_share
from samtb.io.case import case_from_dict
from samtb.model.motion import Slew, SpinUp

from tests.conftest import EXAMPLES, load_example

TAU, OMEGA0, DURATION = 15.0, 4.0, 30.0


def spin_up(samples: int) -> Excitation:
    t = np.linspace(0.0, DURATION, samples)
    motion = SpinUp(OMEGA0, TAU)
    return Excitation(t, np.array([motion(x)[2] for x in t]), motion, motion.acceleration_smoothness)


def closed_form(omega: float) -> float:
    big = 2.0 * math.pi / TAU
    return abs(math.sin(omega * TAU / 2.0)) * big**2 / abs(omega**2 - big**2)


@pytest.mark.parametrize("k, samples", [(3, 4001), (7, 4001), (25, 4001), (101, 4001), (101, 401)])
def test_spin_up_share_is_the_closed_form(k, samples):
    """At omega = (2k + 1) pi / tau (sin = 1) the share is the closed form to 1 % (Filon's integral: the cubic
    Hermite interpolant of F integrated exactly; 0.2 % measured up to omega h = 0.5, where a plain
    trapezoidal rule would be off by (omega h)^2 / 12 of the peak, 200 times the value at k = 101). With 401
    samples (omega h = 1.6 at k = 101) the motion is resampled over its ramp to omega h <= 0.5."""
    omega = (2 * k + 1) * math.pi / TAU
    got = spin_up(samples).shares(np.array([omega]))[0]
    assert got == pytest.approx(closed_form(omega), rel=1e-2)


@pytest.mark.parametrize("motion", [SpinUp(OMEGA0, TAU), Slew(1.5, 2.0, 0.5, "cycloidal"),
                                    Slew(1.5, 2.0, 0.5, "bang-bang"), Slew(1.5, 2.0, 0.5, "trapezoidal")],
                         ids=["spin-up", "cycloidal", "bang-bang", "trapezoidal"])
def test_bound_holds(motion):
    """The bound of the motion's smoothness class (s = 2 spin-up, 1 cycloidal slew, 0 bang-bang and trapezoidal:
    sum_{j<s} |F^(j)(0)| / omega^j + (|F^(s)(0)| + TV(F^(s))) / omega^s) is never below the integrated share,
    at frequencies the 40001 samples resolve (omega h <= 0.5) and on the coarse 401 samples' bound; 1 % allowed
    for the fine samples' own integration error (measured <= 0.2 %)."""
    t = np.linspace(0.0, 6.0, 40001)
    fine = Excitation(t, np.array([motion(x)[2] for x in t]), None, motion.acceleration_smoothness)
    coarse_t = np.linspace(0.0, 6.0, 401)
    coarse = Excitation(coarse_t, np.array([motion(x)[2] for x in coarse_t]), None, motion.acceleration_smoothness)
    omegas = np.geomspace(0.5, 3000.0, 30)
    exact = fine.shares(omegas)
    assert np.all(coarse.bound(omegas) >= exact * (1 - 1e-2)), (coarse.bound(omegas) / exact).min()


def test_step_rings_fully():
    """A step of F (constant hub acceleration from t = 0) leaves a free vibration as large as its quasi-static
    response; no hub acceleration, no weighting."""
    t = np.linspace(0.0, 10.0, 2001)
    assert vibration_share(t, np.ones_like(t), 7.0) == pytest.approx(1.0, rel=1e-9)
    assert vibration_share(t, np.zeros_like(t), 7.0) == 1.0      # no hub acceleration: no weighting


def test_weighting_only_where_the_run_starts_in_equilibrium():
    """The phase bound is weighted where the hub's motion and constant loads are the only excitations of a run
    that starts in equilibrium (docs/model.md §8.5): the Kane spin-up and the robot arm (gravity, its default
    start in the static droop); not under gravity from the undeformed state (``start = "rest"``) or with a
    load whose time table changes it."""
    def case(name, **motion):
        data = load_example(name)
        data["model"]["modes"] = "auto"
        data["motion"].update(motion)
        return data

    from dataclasses import replace

    kane, arm, rest = (case_from_dict(d, base_dir=EXAMPLES) for d in
                       (case("kane.toml"), case("robot_arm.toml"), case("robot_arm.toml", start="rest")))
    table = replace(arm, loads=replace(arm.loads, gravity_table=((0.0, 1.0), (1.0, 0.5))))
    for c, weighted in ((kane, True), (arm, True), (rest, False), (table, False)):
        assert api._starts_in_equilibrium(c, c.motion) is weighted, c.name


#: the hub speed [rad/s] of the turning-load closed forms
SPEED = 1.27


@pytest.mark.parametrize("ratio", [2.0, 3.0, 5.43, 10.0, 30.0])
@pytest.mark.parametrize("duration", [10.0, 60.0])
def test_turning_load_share_is_the_closed_form(ratio, duration):
    """A load that turns with the hub (gravity in the floating frame): the mode's force c cos(Omega t) or
    s sin(Omega t) at constant speed Omega from the equilibrium at t = 0. Closed forms of
    eta'' + omega^2 eta = -b F from eta(0) = -b F(0)/omega^2, eta'(0) = 0: for cos the free vibration
    (b/omega^2) Omega^2/|omega^2 - Omega^2| over the quasi-static peak of F - F(0), 2 b/omega^2; for sin (the
    start's velocity misses the forced one) (b/omega^2) Omega omega/|omega^2 - Omega^2| over b/omega^2.
    :meth:`Excitation.mode_shares` never below them and within 1.5 (the split's slow part is taken to second
    order, L - L''/omega^2; what remains of the forced response, O(Omega^4/omega^4), comes on top of the free
    vibration: measured 1.00-1.43, 2001 samples; 1.37 at omega = 2 Omega); the first-order split alone would
    be 2 times the closed form for cos."""
    from samtb.model.motion import ConstantSpeed

    t = np.linspace(0.0, duration, 2001)
    motion = ConstantSpeed(SPEED, 0.0)
    hist = np.array([motion(x) for x in t])
    ex = Excitation(t, hist[:, 2].copy(), motion, motion.acceleration_smoothness, hist[:, 0].copy())
    omega = np.array([ratio * SPEED])
    zero, one = np.zeros(1), np.ones(1)
    w2 = omega[0] ** 2 - SPEED**2
    cos_share = ex.mode_shares(omega, zero, one, zero)[0] / (SPEED**2 / abs(w2) / 2.0)
    sin_share = ex.mode_shares(omega, zero, zero, one)[0] / (SPEED * omega[0] / abs(w2))
    assert 1.0 - 1e-3 <= cos_share <= 1.5 and 1.0 - 1e-3 <= sin_share <= 1.5, (cos_share, sin_share)
    # the bound of the turning load is never below the integrated share
    assert ex.mode_shares(omega, zero, one, zero, exact=False)[0] >= ex.mode_shares(omega, zero, one, zero)[0]


def test_turning_load_without_load_is_the_hub_share():
    """Without load coefficients :meth:`Excitation.mode_shares` is the hub acceleration's :meth:`shares`."""
    ex = spin_up(4001)
    omegas = np.array([1.0, 3.3, 20.0])
    assert np.array_equal(ex.mode_shares(omegas, np.ones(3), np.zeros(3), np.zeros(3)), ex.shares(omegas))
