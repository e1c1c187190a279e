"""Gravity on point masses, the numpy source (samtb.model.loads.generalised_forces and load_stiffness,
docs/model.md §3.8, §3.9): the forces are minus the gradient of the potential, the load stiffness minus
the derivative of the forces, the datum and the resultant are the rigid body's."""

import math

import numpy as np
import pytest

from samtb import Beam, Homogeneous, Hub, Loads, ModelOptions, PointMass, PowerLaw, TaperedSection, build_model
from samtb.model.loads import generalised_forces, load_stiffness

BEAM = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2), PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))
OPTIONS = [ModelOptions(modes=4), ModelOptions(modes=4, basis="paper", rotary_inertia=True),
           ModelOptions(modes=4, rotary_inertia=True), ModelOptions(theory="euler-bernoulli", modes=4),
           ModelOptions(theory="hybrid", modes=4)]
IDS = ["timoshenko", "paper-rot", "timoshenko-rot", "eb", "hybrid"]
# an offset mass inside the span and a tip mass with an offset: both terms of the centre c = r(s_p) + d e(psi_p)
MASSES = (PointMass(1.3, 2.5, moment_of_inertia=0.2, offset=0.3), PointMass(4.0, 1.2, 0.05, 0.1))
GRAVITY = Loads(gravity=(4.0, -9.81))


def _model(options, masses=MASSES, loads=GRAVITY):
    return build_model(BEAM, Hub(0.4, 2.0), options, point_masses=masses, loads=loads)


def _state(model, seed=3):
    return 0.05 * np.random.default_rng(seed).standard_normal(model.n)


@pytest.mark.parametrize("options", OPTIONS, ids=IDS)
def test_point_mass_gravity_is_minus_the_gradient_of_the_potential(options):
    """Q = -dV/d(theta, q) by central differences of V (step 1e-6: truncation ~1e-12 of Q, round-off ~1e-10),
    held to 1e-7 of max |Q|; and the point masses' share is the difference from the bare beam's (it is not
    zero: a 0.5 % error in the point masses' terms, ~1e-3 of max |Q| here, would show 1e4 times over)."""
    model = _model(options)
    q, theta, h = _state(model), 0.7, 1e-6
    terms = generalised_forces(model, q, theta, 0.0)
    pot = lambda qq, th: generalised_forces(model, qq, th, 0.0).potential  # noqa: E731
    fd = np.empty(model.n + 1)
    fd[0] = -(pot(q, theta + h) - pot(q, theta - h)) / (2 * h)
    for i in range(model.n):
        e = np.zeros(model.n)
        e[i] = h
        fd[1 + i] = -(pot(q + e, theta) - pot(q - e, theta)) / (2 * h)
    assert np.max(np.abs(fd - terms.gravity)) <= 1e-7 * np.abs(terms.gravity).max()
    bare = build_model(BEAM, Hub(0.4, 2.0), options, loads=GRAVITY)
    share = terms.gravity - generalised_forces(bare, q, theta, 0.0).gravity
    assert np.abs(share).max() > 0.05 * np.abs(terms.gravity).max()


def test_point_mass_potential_datum_and_rigid_value():
    """V = 0 at the datum (undeformed, theta = 0; round-off of the summed rows: 1e-12 of m g l); at theta = pi/2
    with gravity (0, -g) an undeformed point mass adds m g (r0 + s_p + d) to the beam's V (rigid lever arm, exact);
    the resultant of gravity on the beam is the total weight m_total g (floating components) and its moment
    about the root point the weight's, sum m g_f,y (x - r0) (x along the undeformed beam)."""
    g = 9.81
    loads = Loads(gravity=(0.0, -g))
    model = _model(ModelOptions(modes=4), loads=loads)
    bare = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4), loads=loads)
    zero = np.zeros(model.n)
    assert abs(generalised_forces(model, zero, 0.0, 0.0).potential) <= 1e-12 * 10.0 * g * 4.0
    rigid = sum(p.mass * g * (0.4 + p.position + p.offset) for p in MASSES)
    v = generalised_forces(model, zero, math.pi / 2, 0.0).potential - generalised_forces(bare, zero, math.pi / 2, 0.0).potential
    assert math.isclose(v, rigid, rel_tol=1e-13)
    res = generalised_forces(model, zero, 0.0, 0.0).resultant - generalised_forces(bare, zero, 0.0, 0.0).resultant
    weight = sum(p.mass for p in MASSES) * g
    assert math.isclose(res[1], -weight, rel_tol=1e-14) and res[0] == 0.0
    assert math.isclose(res[2], -g * sum(p.mass * (p.position + p.offset) for p in MASSES), rel_tol=1e-13)


@pytest.mark.parametrize("options", OPTIONS, ids=IDS)
def test_point_mass_load_stiffness_is_minus_the_derivative_of_the_forces(options):
    """load_stiffness = -dQ_q/dq by central differences (1e-6) with the point masses (offset term included),
    to 1e-6 of its largest entry; the point masses' share of it is checked by itself the same way (the
    bare beam's subtracted on both sides), so an error in the offset term cannot hide behind the beam's."""
    model = _model(options)
    bare = build_model(BEAM, Hub(0.4, 2.0), options, loads=GRAVITY)
    q, theta, h = _state(model), 0.3, 1e-6

    def forces(mod, qq):
        terms = generalised_forces(mod, qq, theta, 0.0)
        return (terms.gravity + terms.explicit)[1:]

    fd = np.empty((model.n, model.n))
    fd_bare = np.empty_like(fd)
    for i in range(model.n):
        e = np.zeros(model.n)
        e[i] = h
        fd[:, i] = -(forces(model, q + e) - forces(model, q - e)) / (2 * h)
        fd_bare[:, i] = -(forces(bare, q + e) - forces(bare, q - e)) / (2 * h)
    k = load_stiffness(model, q, theta, 0.0)
    assert np.max(np.abs(fd - k)) <= 1e-6 * np.abs(k).max()
    share = k - load_stiffness(bare, q, theta, 0.0)
    assert np.abs(share).max() > 1e-3 * np.abs(k).max()
    assert np.max(np.abs((fd - fd_bare) - share)) <= 1e-6 * np.abs(share).max()
    assert np.allclose(k, k.T, rtol=0, atol=1e-12 * np.abs(k).max())   # gravity is conservative
