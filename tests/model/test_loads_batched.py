"""The batched numpy source of the loads (samtb.model.loads.generalised_forces with leading batch axes,
docs/model.md §3.9; issue 14, the cost of ``modes = "auto"``): a batch of states gives each state's one-state
numbers, and the after-run check's residual (samtb.analysis.aposteriori._residuals_numpy), which takes the load
forces of all its samples in one call a model, equals the former state-by-state evaluation.

Reference: the one-state call, itself held by tests/model/test_loads.py (derivatives of the potential and the
virtual work), tests/model/test_point_mass_gravity.py and tests/solve/test_kernels.py (the compiled twin). The
batch reorders only the sums of the products (stacked matrix products instead of one-state ones): round-off,
1e-16 relative seen; held to 1e-13 of each field's largest entry. A 0.5 % error in any term, or one state's load
evaluated at another state's angle, time or coordinates, would show at 1e-3 or more.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from samtb import Beam, Homogeneous, Hub, Loads, ModelOptions, PointMass, PowerLaw, TaperedSection, build_model
from samtb.model.loads import FRAMES, generalised_forces

BEAM = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2), PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))
OPTIONS = [ModelOptions(modes=4), ModelOptions(modes=4, basis="paper", rotary_inertia=True),
           ModelOptions(theory="euler-bernoulli", modes=4), ModelOptions(theory="hybrid", modes=4)]
IDS = ["timoshenko", "paper-rot", "eb", "hybrid"]
# an offset mass inside the span and a tip mass with an offset (as tests/model/test_point_mass_gravity.py)
MASSES = (PointMass(1.3, 2.5, moment_of_inertia=0.2, offset=0.3), PointMass(4.0, 1.2, 0.05, 0.1))
GRAVITY = (4.0, -9.81)
#: a time table (t [s], factor [-]) shared by every load; the batch times span before, inside and after it
TABLE = ((0.5, 1.0, 2.0), (0.0, 1.0, 0.3))
TIMES = (0.0, 0.5, 0.7, 1.0, 1.6, 2.0, 3.5)
#: relative tolerance of a batched field against the one-state loop, of the field's largest entry (docstring)
RTOL = 1e-13

LOADS = {
    "gravity": (Loads(gravity=GRAVITY), ()),
    "gravity+masses": (Loads(gravity=GRAVITY), MASSES),
    **{f"tip-{frame}": (Loads(tip_force=(30.0, -50.0), tip_force_frame=frame, tip_moment=20.0), ())
       for frame in FRAMES},
    "distributed": (Loads(distributed_force=(3.0, 5.0)), ()),
    "all-tables": (Loads(gravity=GRAVITY, tip_force=(30.0, -50.0), tip_force_frame="follower", tip_moment=20.0,
                         distributed_force=(3.0, 5.0), gravity_table=TABLE, tip_force_table=TABLE,
                         tip_moment_table=TABLE, distributed_force_table=TABLE), MASSES),
}


def _states(model, shape, seed=5):
    """Seeded small states: q ~ 1e-2 (..., n), hub angles over a full turn, times of :data:`TIMES`."""
    rng = np.random.default_rng(seed)
    q = 1e-2 * rng.standard_normal(shape + (model.n,))
    theta = rng.uniform(-math.pi, math.pi, shape)
    t = rng.choice(np.array(TIMES), shape)
    return q, theta, t


def _assert_matches_loop(model, q, theta, t):
    batch = generalised_forces(model, q, theta, t)
    shape = q.shape[:-1]
    loop = [generalised_forces(model, q[i], float(theta[i]), float(t[i])) for i in np.ndindex(shape)]
    for field in batch._fields:
        got = np.asarray(getattr(batch, field))
        ref = np.array([getattr(one, field) for one in loop]).reshape(got.shape)
        assert got.shape[: len(shape)] == shape, field
        assert np.max(np.abs(got - ref)) <= RTOL * np.max(np.abs(ref)), field
    return batch


@pytest.mark.parametrize("options", OPTIONS, ids=IDS)
@pytest.mark.parametrize("name", sorted(LOADS))
def test_batch_equals_the_one_state_loop(name, options):
    loads, masses = LOADS[name]
    model = build_model(BEAM, Hub(0.4, 2.0), options, point_masses=masses, loads=loads)
    q, theta, t = _states(model, (13,))
    batch = _assert_matches_loop(model, q, theta, t)
    # the batch's loads are not trivially zero: what each case loads shows
    if loads.has_gravity:
        assert np.max(np.abs(batch.gravity)) > 0.0
    if name != "gravity" and name != "gravity+masses":
        assert np.max(np.abs(batch.explicit)) > 0.0
    # load_forces, batched as generalised_forces
    forces = model.load_forces(q, theta, t)
    np.testing.assert_array_equal(forces, batch.gravity + batch.explicit)


@pytest.mark.parametrize("name", ["all-tables", "tip-follower", "gravity+masses"])
def test_two_batch_axes_and_broadcast_angle_and_time(name):
    """A (3, 4) batch of states; a scalar angle and time broadcast over it."""
    loads, masses = LOADS[name]
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4), point_masses=masses, loads=loads)
    q, theta, t = _states(model, (3, 4), seed=11)
    batch = _assert_matches_loop(model, q, theta, t)
    assert batch.gravity.shape == (3, 4, model.n + 1) and batch.resultant.shape == (3, 4, 3)
    assert batch.potential.shape == (3, 4)
    _assert_matches_loop(model, q, np.full((3, 4), 0.3), np.full((3, 4), 0.8))
    scalar = generalised_forces(model, q, 0.3, 0.8)
    np.testing.assert_array_equal(scalar.explicit, generalised_forces(model, q, np.full((3, 4), 0.3), 0.8).explicit)


def test_one_state_keeps_its_types():
    """Unbatched, the potential and its rate stay floats and the forces (n+1,) (the engine's one-state calls)."""
    loads, masses = LOADS["all-tables"]
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4), point_masses=masses, loads=loads)
    q, theta, t = _states(model, ())
    terms = generalised_forces(model, q, float(theta), float(t))
    assert type(terms.potential) is float and type(terms.potential_rate) is float
    assert terms.gravity.shape == (model.n + 1,) and terms.resultant.shape == (3,)
    assert model.tip_jacobian(q).shape == (2, model.n)
    np.testing.assert_array_equal(model.tip_jacobian(q[None])[0], model.tip_jacobian(q))


def test_check_residual_with_loads_equals_the_state_by_state_form():
    """The check's numpy residual on the robot arm's run (examples/robot_arm.toml, 3 modes: gravity and a tip
    mass) equals the former one-state-a-call evaluation of the load forces (written out here) to 1e-12 of
    max |r| (the two differ by the round-off of the loads' sums; the residual, a small unbalanced part of
    nearly cancelling terms, is ~1e-4 of them)."""
    from dataclasses import replace

    from samtb import api
    from samtb.analysis import aposteriori as ap
    from samtb.analysis.convergence import next_size
    from samtb.io.case import case_from_dict

    from tests.conftest import EXAMPLES, load_example

    data = copy.deepcopy(load_example("robot_arm.toml"))
    data["model"]["modes"] = 3
    case = case_from_dict(data, base_dir=EXAMPLES)
    result = api.simulate(case)
    small = result.model
    big = api._build(case, replace(case.options, modes=next_size(3)))
    idx = ap.embed(small, big)
    k = ap.sample_indices(result.v_tip, ap.SAMPLES)
    t, theta, q, qd, w, wd = (np.asarray(getattr(result, name), float)[k]
                              for name in ("t", "theta", "q", "q_dot", "theta_dot", "theta_ddot"))
    r, mass_qq = ap._residuals_numpy(small, big, idx, t, theta, q, qd, w, wd)

    # the former form: the load forces one state a call
    count = t.size
    mass, h = small.mass_and_bias(q, qd, w, small.kinematics(q, qd))
    rhs = -h[:, 1:] - mass[:, 1:, 0] * wd[:, None]
    rhs += np.array([small.load_forces(q[i], theta[i], t[i])[1:] for i in range(count)])
    qdd = np.linalg.solve(mass[:, 1:, 1:], rhs[..., None])[..., 0]
    Q, Qd, Qdd = (np.zeros((count, big.n)) for _ in range(3))
    Q[:, idx], Qd[:, idx], Qdd[:, idx] = q, qd, qdd
    mass, h = big.mass_and_bias(Q, Qd, w, big.kinematics(Q, Qd))
    ref = mass[:, 1:, 0] * wd[:, None] + (mass[:, 1:, 1:] @ Qdd[..., None])[..., 0] + h[:, 1:]
    ref -= np.array([big.load_forces(Q[i], theta[i], t[i])[1:] for i in range(count)])

    assert small.loads.active and small.point_masses
    assert np.max(np.abs(r - ref)) <= 1e-12 * np.max(np.abs(ref))
    np.testing.assert_array_equal(mass_qq, mass[:, 1:, 1:])


def test_auto_checked_error_same_on_both_paths(monkeypatch):
    """``modes = "auto"`` on examples/robot_arm.toml: the check's ``modes_checked_error`` by the numpy path (the
    batched load forces) equals the compiled path's (:func:`samtb.solve.kernels.embedded_residuals`, which
    evaluates the loads by the compiled twin, one state at a time) to 1e-9 relative (the tolerance of
    tests/analysis/test_aposteriori_fast.py). Measured: numpy 1.3763056445794e-06, compiled 1.3763056443770e-06
    (1.5e-10 apart); before the loads batched, main's numpy path gave 1.3763056445756e-06 and its compiled one
    the same 1.3763056443770e-06."""
    from samtb import api
    from samtb.analysis import aposteriori as ap
    from samtb.io.case import case_from_dict
    from samtb.solve import kernels

    from tests.conftest import EXAMPLES, load_example

    if not kernels.HAVE_NUMBA:
        pytest.skip("the compiled path needs numba")
    data = copy.deepcopy(load_example("robot_arm.toml"))
    data["model"]["modes"] = "auto"
    case = case_from_dict(data, base_dir=EXAMPLES)
    errors = {}
    for name, compiled in (("numpy", False), ("compiled", True)):
        monkeypatch.setattr(ap, "_compiled_ready", lambda result, samples, flag=compiled: flag)
        result = api.simulate(case)
        errors[name] = result.metadata["modes_checked_error"]
    assert result.model.options.modes == 3
    assert 0.0 < errors["numpy"] < 1e-4
    assert errors["numpy"] == pytest.approx(errors["compiled"], rel=1e-9, abs=0.0)
