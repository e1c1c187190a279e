"""The coupled frequency analysis linearised about the static equilibrium under gravity (issue 10 part 8,
docs/model.md §3.9): a cantilever hanging from (gravity along +X, tension) or standing on (along -X,
compression) its root, against the first-order perturbation of the clamped-free Euler–Bernoulli mode."""

import math

import numpy as np
from scipy.integrate import quad

from samtb import Beam, Homogeneous, Hub, Loads, ModelOptions, TaperedSection, build_model
from samtb.analysis.coupled import coupled_modes, linearise

LENGTH = 1.0
BEAM = Beam(LENGTH, TaperedSection(2e-3, 6.667e-8, 1.0, 1.0), Homogeneous(2700.0, 70e9))
BETA1 = 1.8751040687119611      # first root of 1 + cos b cosh b = 0


def _mode(s):
    b = BETA1 * s / LENGTH
    k = (math.cos(BETA1) + math.cosh(BETA1)) / (math.sin(BETA1) + math.sinh(BETA1))
    return math.cosh(b) - math.cos(b) - k * (math.sinh(b) - math.sin(b))


def _mode_slope(s, h=1e-5):
    return (_mode(s + h) - _mode(s - h)) / (2 * h)


def _first_bending(model):
    modes = coupled_modes(linearise(model, 0.0))
    return modes.frequencies[np.argmax(modes.bending_participation > 0.5)]


def test_gravity_along_the_beam_shifts_the_first_frequency_by_the_string_stiffness():
    """Hanging under gravity g along the beam, the axial force N(s) = rho A g (l - s) adds the string
    stiffness int N phi'^2 ds to the Rayleigh quotient: d(omega^2)/dg = int rho A (l - s) phi'^2 ds /
    int rho A phi^2 ds (first order, exact), phi the clamped-free mode (closed form). The model's shift by
    a central difference over g = +-9.81 m/s^2 (cancels O(g^2); the shift is 0.14 % of omega^2) with 8 modes.
    The reference leaves out the pre-stretch eps = N/EA ~ 4e-7, which changes the geometry by O(eps), 2.7e-4
    of the shift: measured 2.6e-4. Tolerance 1e-3 of the shift, enough to catch a 0.5 % error of the
    geometric stiffness. Hanging raises the frequency, standing lowers it; gravity across the beam (no axial
    force to first order) leaves it to O(g^2) (measured 1.7e-3 of the shift)."""
    g = 9.81
    opts = ModelOptions(theory="euler-bernoulli", modes=8)
    w0 = _first_bending(build_model(BEAM, Hub(), opts))
    up = _first_bending(build_model(BEAM, Hub(), opts, loads=Loads(gravity=(g, 0.0))))
    down = _first_bending(build_model(BEAM, Hub(), opts, loads=Loads(gravity=(-g, 0.0))))
    assert up > w0 > down
    num = quad(lambda s: (LENGTH - s) * _mode_slope(s) ** 2, 0.0, LENGTH, epsabs=0, epsrel=1e-12)[0]
    den = quad(lambda s: _mode(s) ** 2, 0.0, LENGTH, epsabs=0, epsrel=1e-12)[0]
    expected = g * num / den                         # d(omega^2) for +g, first order
    measured = (up**2 - down**2) / 2
    assert abs(measured / expected - 1) < 1e-3
    across = _first_bending(build_model(BEAM, Hub(), opts, loads=Loads(gravity=(0.0, -g))))
    assert abs(across**2 - w0**2) < 0.02 * expected
