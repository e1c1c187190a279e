"""Gravity and external loads, the numpy source (samtb.model.loads, docs/model.md §3.9): the generalised
forces are the derivatives of the potential and of the virtual work, the tables interpolate as documented,
bad loads are refused."""

import math

import numpy as np
import pytest

from samtb import Beam, Homogeneous, Hub, Loads, ModelOptions, PowerLaw, TaperedSection, build_model
from samtb.model.loads import generalised_forces, load_stiffness, psi_tip_row, table_factor

BEAM = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2), PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))
OPTIONS = [ModelOptions(modes=4), ModelOptions(modes=4, basis="paper", rotary_inertia=True),
           ModelOptions(theory="euler-bernoulli", modes=4), ModelOptions(theory="hybrid", modes=4)]


def _state(model, seed=3):
    return 0.05 * np.random.default_rng(seed).standard_normal(model.n)


@pytest.mark.parametrize("options", OPTIONS, ids=["timoshenko", "paper-rot", "eb", "hybrid"])
def test_gravity_forces_are_minus_the_gradient_of_the_potential(options):
    """Q = -dV/d(theta, q) by central differences of V (step 1e-6: truncation ~1e-12 of Q, round-off ~1e-10);
    held to 1e-7 of max |Q|. A 0.5 % error in any term would show 5e4 times over."""
    model = build_model(BEAM, Hub(0.4, 2.0), options, loads=Loads(gravity=(4.0, -9.81)))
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
    assert not np.any(terms.explicit)


def test_potential_datum_and_rigid_value():
    """V = 0 for the undeformed beam at theta = 0 (the datum); at theta = pi/2 with gravity (0, -g) the
    undeformed beam's V is g times its first mass moment int rho A (r0 + s) ds (rigid arm, exact by the
    quadrature of a polynomial taper times a polynomial grading, to round-off)."""
    g = 9.81
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4), loads=Loads(gravity=(0.0, -g)))
    zero = np.zeros(model.n)
    assert generalised_forces(model, zero, 0.0, 0.0).potential == 0.0
    s = 4.0 * model.quadrature.xi
    moment = model.node_mass @ (0.4 + s)
    assert math.isclose(generalised_forces(model, zero, math.pi / 2, 0.0).potential, g * moment, rel_tol=1e-13)


@pytest.mark.parametrize("options", OPTIONS, ids=["timoshenko", "paper-rot", "eb", "hybrid"])
@pytest.mark.parametrize("frame", ["inertial", "floating", "follower"])
def test_tip_loads_are_their_virtual_work(options, frame):
    """Q . dq = F . d r_tip + M d(theta + psi(l)) for a variation dq (and dtheta): r_tip from Model.shape (an
    independent Gauss integration of the axis), psi(l) from the bases at xi = 1, both by central differences
    (1e-6); the distributed force against int q . dr ds with the same differences. Tolerance 1e-7 of |Q|."""
    loads = Loads(tip_force=(30.0, -50.0), tip_force_frame=frame, tip_moment=20.0, distributed_force=(3.0, 5.0))
    model = build_model(BEAM, Hub(0.4, 2.0), options, loads=loads)
    q, theta, h = _state(model), 0.4, 1e-6
    terms = generalised_forces(model, q, theta, 0.0)
    prow = psi_tip_row(model)
    c, s = math.cos(theta), math.sin(theta)
    if frame == "inertial":
        ff = np.array([c * 30.0 + s * -50.0, -s * 30.0 + c * -50.0])
    elif frame == "floating":
        ff = np.array([30.0, -50.0])
    else:
        p = prow @ q
        ff = np.array([math.cos(p) * 30.0 + math.sin(p) * 50.0, math.sin(p) * 30.0 - math.cos(p) * 50.0])
    xi = np.concatenate([model.quadrature.xi, [1.0]])
    wl = model.quadrature.weights * 4.0

    def work_position(qq, dth):
        _, x, y = model.shape(qq, xi)
        cd, sd = math.cos(dth), math.sin(dth)      # a hub rotation dth moves r by (-y, x) dth
        X, Y = cd * x - sd * y, sd * x + cd * y
        return ff @ np.array([X[-1], Y[-1]]) + wl @ (3.0 * X[:-1] + 5.0 * Y[:-1])

    rng = np.random.default_rng(5)
    for _ in range(3):
        dq = rng.standard_normal(model.n)
        dth = rng.standard_normal()
        v = np.concatenate([[dth], dq])
        fd = (work_position(q + h * dq, h * dth) - work_position(q - h * dq, -h * dth)) / (2 * h)
        fd += 20.0 * (dth + prow @ dq)
        assert abs(terms.explicit @ v - fd) <= 1e-7 * np.abs(terms.explicit).max() * np.abs(v).sum()


def test_psi_tip_row_is_the_section_rotation_at_the_tip():
    """psi(l) = psi_map extrapolated: with the nodes' psi (Model.psi_map) the row agrees with the bases'
    value at xi = 1 computed from alpha - gamma; here checked on the Euler–Bernoulli model, psi = alpha,
    against the axis slope of Model.shape (atan2 of a central difference, 1e-5 of the slope)."""
    model = build_model(BEAM, Hub(), ModelOptions(theory="euler-bernoulli", modes=4))
    q = _state(model)
    d = 1e-6
    _, x, y = model.shape(q, [1.0 - d, 1.0])
    slope = math.atan2(y[1] - y[0], x[1] - x[0])
    assert abs(psi_tip_row(model) @ q - slope) <= 1e-5 * abs(slope)


@pytest.mark.parametrize("frame", ["floating", "follower"])
def test_load_stiffness_is_minus_the_derivative_of_the_forces(frame):
    """load_stiffness = -dQ_q/dq by central differences (1e-6), to 1e-6 of its largest entry."""
    loads = Loads(gravity=(3.0, -9.81), tip_force=(300.0, -500.0), tip_force_frame=frame,
                  distributed_force=(30.0, 50.0), tip_moment=10.0)
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4), loads=loads)
    q, theta, h = _state(model), 0.3, 1e-6
    k = load_stiffness(model, q, theta, 0.0)
    fd = np.empty_like(k)
    for i in range(model.n):
        e = np.zeros(model.n)
        e[i] = h
        qp = generalised_forces(model, q + e, theta, 0.0)
        qm = generalised_forces(model, q - e, theta, 0.0)
        fd[:, i] = -((qp.gravity + qp.explicit) - (qm.gravity + qm.explicit))[1:] / (2 * h)
    assert np.max(np.abs(fd - k)) <= 1e-6 * np.abs(k).max()


def test_table_factor_interpolates_and_holds():
    tab = np.array([[1.0, 0.0], [3.0, 2.0], [4.0, -1.0]])
    assert table_factor(tab, 0.0) == (0.0, 0.0)
    assert table_factor(tab, 2.0) == (1.0, 1.0)
    assert table_factor(tab, 3.0) == (2.0, -3.0)        # a row starts the next segment
    assert table_factor(tab, 9.0) == (-1.0, 0.0)
    assert table_factor(np.zeros((0, 2)), 5.0) == (1.0, 0.0)
    loads = Loads(tip_force=(1.0, 0.0), tip_force_table=((0.0, 2.0), (0.0, 4.0)))
    fac, rate = loads.factors(1.0)
    assert fac[1] == 2.0 and rate[1] == 2.0 and fac[0] == 1.0


@pytest.mark.parametrize("kwargs", [dict(gravity=(1.0,)), dict(gravity=(math.nan, 0.0)), dict(tip_force="a"),
                                    dict(tip_force_frame="body"), dict(tip_moment=math.inf),
                                    dict(gravity_table=((0.0, 0.0), (1.0, 2.0))),
                                    dict(tip_force_table=((0.0, 1.0), (1.0,)))])
def test_bad_loads_are_refused(kwargs):
    with pytest.raises(ValueError):
        Loads(**kwargs)


def test_no_loads_is_the_default_and_inactive():
    assert not Loads().active
    model = build_model(BEAM)
    assert model.loads == Loads()
