"""The compiled kernels (samtb.solve.kernels): the right-hand side equals the numpy model (its source) to
round-off, the derived outputs equal a numpy reference, the hub laws are the motion module's."""

import numpy as np
import pytest

from samtb import Beam, FreeHub, Homogeneous, Hub, ModelOptions, PowerLaw, SpinUp, TaperedSection, build_model
from samtb.solve.integrate import _System
from samtb.model.motion import ConstantSpeed, TabulatedMotion

kernels = pytest.importorskip("samtb.solve.kernels")
if not kernels.HAVE_NUMBA:
    pytest.skip("numba not installed", allow_module_level=True)

BEAM = Beam(4.0, TaperedSection(3.255e-3, 2.768e-5, 0.4, 0.2), PowerLaw(Homogeneous(2027.0, 70e9), Homogeneous(5700.0, 200e9), 1.0))


@pytest.mark.parametrize("theory,basis,rot", [
    ("timoshenko", "default", False), ("timoshenko", "paper", True), ("euler-bernoulli", "default", False),
    ("hybrid", "default", False), ("linear", "default", False),
])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), ConstantSpeed(3.0, 0.2), FreeHub.constant(2.0, initial_speed=1.0),
                                    FreeHub.pulse(5.0, 2.0, initial_speed=0.5)], ids=["spinup", "constant", "free", "pulse"])
def test_compiled_rhs_equals_numpy(theory, basis, rot, motion):
    """Same equations; M and h agree to 1e-13 (summation order only). The accelerations come from
    different factorizations of the same SPD system (Cholesky in the kernel, LU in numpy), so they
    agree to cond(M)·eps: cond(M) reaches 6e3 with rotary inertia here, hence 1e-10 of the largest entry."""
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(theory=theory, modes=4, basis=basis, rotary_inertia=rot))
    _assert_kernel_equals_numpy(model, motion, seed=2)


def _assert_kernel_equals_numpy(model, motion, seed):
    """rhs to 1e-10 of its largest entry at three times of a random state; M and h to 1e-13; returns the state."""
    system = _System(model, motion)
    rng = np.random.default_rng(seed)
    size = 2 * model.n + (2 if system.free else 0) + (1 if model.options.retardation_time else 0)
    y = 0.05 * rng.standard_normal(size)
    args = kernels.pack(model, motion)
    for t in (0.3, 7.0, 20.0):
        ref = system(t, y)
        got = kernels.rhs(t, y, args)
        assert np.max(np.abs(got - ref)) <= 1e-10 * np.max(np.abs(ref))
        if model.options.retardation_time:
            assert abs(got[-1] - ref[-1]) <= 1e-12 * abs(ref[-1]) and ref[-1] > 0
    q, qd = y[: model.n], y[model.n : 2 * model.n]
    mass, h = model.mass_and_bias(q, qd, 1.3)
    mk, hk = kernels.mass_and_bias(args, q.copy(), qd.copy(), 1.3)
    assert np.allclose(mk, mass, rtol=1e-13, atol=1e-13 * np.abs(mass).max())
    assert np.allclose(hk, h, rtol=1e-13, atol=1e-13 * np.abs(h).max())
    return q, qd, h


def test_check_flags_divergence_and_unsupported_motions():
    model = build_model(BEAM, Hub(), ModelOptions(modes=3))
    args = kernels.pack(model, SpinUp(1.0, 1.0), max_slope=0.5)
    y = np.zeros(2 * model.n)
    assert kernels.check(0.0, y, args) == 0
    y[1] = 2.0
    assert kernels.check(0.0, y, args) == 1
    table = TabulatedMotion((0.0, 1.0, 2.0, 3.0), (0.0, 0.1, 0.4, 0.9))
    assert not kernels.supported(table)
    with pytest.raises(ValueError):
        kernels.pack(model, table)


def numpy_outputs(model, motion, t, states):
    """An independent reference for the derived histories: the batched numpy model
    (Model.kinematics and Model.mass_and_bias over all times at once), written from the equations
    in the docstring of samtb.solve.kernels.outputs. This was the scipy engine's own implementation
    before both engines shared the kernel's."""
    free = isinstance(motion, FreeHub)
    n = model.n
    if free:
        th, q, thd, qd = states[:, 0], states[:, 1 : n + 1], states[:, n + 1], states[:, n + 2 :]
        tau = np.array([motion.torque(ti) for ti in t])
    else:
        q, qd = states[:, :n], states[:, n:]
        hub = np.array([motion(ti) for ti in t]).reshape(t.size, 3)
        th, thd, thdd = hub[:, 0], hub[:, 1], hub[:, 2]
    kin = model.kinematics(q, qd)
    mass, h = model.mass_and_bias(q, qd, thd, kin)
    if free:
        rhs = -h
        rhs[:, 0] += tau
        acc = np.linalg.solve(mass, rhs[..., None])[..., 0]
        thdd, qdd = acc[:, 0], acc[:, 1:]
    else:
        rhs = -h[:, 1:] - mass[:, 1:, 0] * thdd[:, None]
        qdd = np.linalg.solve(mass[:, 1:, 1:], rhs[..., None])[..., 0]
        tau = mass[:, 0, 0] * thdd + np.sum(mass[:, 0, 1:] * qdd, axis=1) + h[:, 0]
    m = model.node_mass.size
    nt = model.n_translational
    r0, length = model.hub.radius, model.beam.length
    x, y = kin.x[:, :m], kin.y[:, :m]
    w, wd = thd[:, None], thdd[:, None]
    ax = (kin.jx @ qdd[:, :nt, None])[..., 0] + kin.xc - 2 * w * kin.yd - wd * y - w * w * x
    ay = (kin.jy @ qdd[:, :nt, None])[..., 0] + kin.yc + 2 * w * kin.xd + wd * x - w * w * y
    mw = model.node_mass
    moment = ((x - r0) * ay - y * ax) @ mw
    if model.rot_hub:
        wri = model.beam.properties(model.quadrature.xi).rotary_inertia * model.quadrature.weights * length
        moment += (thdd[:, None] + qdd @ model.psi_map.T) @ wri
    ei0 = model.beam.properties(np.zeros(1)).bending_stiffness[0]
    v = np.concatenate([thd[:, None], qd], axis=1)
    mv = (mass @ v[..., None])[..., 0]
    return {
        "theta": th, "theta_dot": thd, "theta_ddot": thdd,
        "u_tip": kin.x[:, -1] - r0 - length, "v_tip": kin.y[:, -1], "torque": tau,
        "root_axial_force": -(ax @ mw), "root_shear_force": -(ay @ mw), "root_bending_moment": -moment,
        "root_bending_moment_elastic": ei0 * (q @ model.psi_slope_root),
        "kinetic_energy": 0.5 * np.sum(v * mv, axis=1),
        "strain_energy": 0.5 * np.sum(q * (q @ model.stiffness), axis=1),
        "angular_momentum": mv[:, 0], "q": q.copy(), "q_dot": qd.copy(),
    }


TABLE = TabulatedMotion((0.0, 5.0, 10.0, 15.0, 20.0), (0.0, 0.5, 2.0, 4.0, 6.0))


@pytest.mark.parametrize("rot", [False, True])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), FreeHub.pulse(5.0, 2.0, initial_speed=0.5), TABLE,
                                    FreeHub.table((0.0, 10.0, 20.0), (1.0, -2.0, 0.5), initial_speed=0.5)],
                         ids=["spinup", "free", "table", "torque-table"])
def test_outputs_equal_numpy_reference(motion, rot):
    """The one implementation of the derived histories (torque, root loads, energies...), which both
    engines call (integrate._outputs over kernels.outputs), equals the batched numpy reference, for
    motions the kernel knows (hub sampled compiled) and for those only Python evaluates (the
    scipy engine's tables)."""
    from samtb.solve.integrate import _outputs

    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4, rotary_inertia=rot))
    rng = np.random.default_rng(4)
    size = 2 * model.n + (2 if isinstance(motion, FreeHub) else 0)
    t = np.linspace(0.0, 20.0, 7)
    states = 0.03 * rng.standard_normal((t.size, size))
    a, b = _outputs(model, motion, t, states), numpy_outputs(model, motion, t, states)
    assert set(a) == set(b)
    for key in a:
        scale = max(np.abs(b[key]).max(), 1e-300)
        assert np.max(np.abs(a[key] - b[key])) <= 1e-11 * scale, key


@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), SpinUp(-2.5, 0.7), ConstantSpeed(3.0, 0.2),
                                    FreeHub.constant(2.0), FreeHub.pulse(5.0, 2.0)],
                         ids=["spinup", "spinup-short", "constant", "torque", "pulse"])
def test_compiled_hub_laws_equal_the_motion_objects(motion):
    """The kernel's hub laws are the functions of samtb.model.motion (spin_up_law, ...), compiled:
    the source is the motion module, and the compiled values equal the motion objects' bit for bit
    (a stale numba cache after an edit of motion.py would show here)."""
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=2))
    args = kernels.pack(model, motion)
    t = np.concatenate([np.linspace(0.0, 20.0, 2001), [0.7, 2.0, 15.0]])
    got = kernels.hub_history(args, t)
    if isinstance(motion, FreeHub):
        ref = np.array([[motion.torque(ti)] for ti in t])
    else:
        ref = np.array([motion(ti) for ti in t])
    assert np.array_equal(got, ref)


def test_kernel_record_has_one_numba_type():
    """Every model and motion packs to the same numba type (scalars coerced): one compilation."""
    from numba import typeof

    a = kernels.pack(build_model(BEAM, Hub(0, 0), ModelOptions(modes=3)), SpinUp(4, 15))
    b = kernels.pack(build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=5, rotary_inertia=True)),
                     FreeHub.pulse(5.0, 2.0), max_slope=1)
    c = kernels.pack(build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=2)), TABLE, strict=False)
    assert typeof(a) == typeof(b) == typeof(c)
    assert c.law.kind == kernels.NO_LAW and b.free and not a.free


@pytest.mark.parametrize("theory,basis,rot", [
    ("timoshenko", "default", False), ("timoshenko", "paper", True), ("euler-bernoulli", "default", False),
    ("hybrid", "default", False), ("linear", "default", False),
])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), FreeHub.pulse(5.0, 2.0, initial_speed=0.5)], ids=["spinup", "pulse"])
def test_compiled_rhs_equals_numpy_with_damping(theory, basis, rot, motion):
    """A damped model (Kelvin–Voigt, eta = 2 ms: docs/model.md §3.7): the kernel's damping force equals the
    numpy source's, M and h to 1e-13 as in test_compiled_rhs_equals_numpy, and the extra state (the
    dissipated energy, rate eta qdot^T K qdot) to 1e-12 of its rate."""
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(theory=theory, modes=4, basis=basis, rotary_inertia=rot,
                                                          retardation_time=2e-3))
    q, qd, h = _assert_kernel_equals_numpy(model, motion, seed=3)
    # and the damping really acts: the bias differs from the undamped model's by eta K qdot
    _, h0 = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(theory=theory, modes=4, basis=basis,
                                                          rotary_inertia=rot)).mass_and_bias(q, qd, 1.3)
    assert np.allclose(h[1:] - h0[1:], 2e-3 * model.stiffness @ qd, rtol=1e-12, atol=1e-12 * np.abs(h).max())


def _point_mass_model(theory, basis, rot):
    from samtb import PointMass

    masses = (PointMass(1.3, 2.5, moment_of_inertia=0.2, offset=0.3), PointMass(4.0, 1.2, 0.05, 0.1))
    return build_model(BEAM, Hub(0.4, 2.0), ModelOptions(theory=theory, modes=4, basis=basis, rotary_inertia=rot),
                       point_masses=masses)


@pytest.mark.parametrize("theory,basis,rot", [
    ("timoshenko", "default", False), ("timoshenko", "paper", True), ("timoshenko", "default", True),
    ("euler-bernoulli", "default", False), ("hybrid", "default", False), ("linear", "default", False),
])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), FreeHub.pulse(5.0, 2.0, initial_speed=0.5)], ids=["spinup", "pulse"])
def test_compiled_rhs_equals_numpy_with_point_masses(theory, basis, rot, motion):
    """Point masses (docs/model.md §3.8): the kernel's _add_point_masses equals Model._add_point_masses (M and h to
    1e-13 as in test_compiled_rhs_equals_numpy), its point-mass kinematics Model.point_mass_kinematics, and
    the masses really act (M differs from the bare beam's)."""
    model = _point_mass_model(theory, basis, rot)
    q, qd, _ = _assert_kernel_equals_numpy(model, motion, seed=5)
    args = kernels.pack(model, motion)
    got = kernels._point_mass_kinematics(args, q.copy(), qd.copy())
    ref = model.point_mass_kinematics(q, qd)
    for name, value in zip(("x", "y", "jx", "jy", "xd", "yd", "xc", "yc", "psi", "psi_dot"), got):
        r = getattr(ref, name)
        assert np.allclose(value, r, rtol=1e-13, atol=1e-13 * max(np.abs(r).max(), 1e-300)), name
    bare = build_model(BEAM, Hub(0.4, 2.0), model.options)
    assert abs(model.mass_and_bias(q, qd, 1.3)[0][0, 0] - bare.mass_and_bias(q, qd, 1.3)[0][0, 0]) > 1.0


@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), FreeHub.pulse(5.0, 2.0, initial_speed=0.5)], ids=["spinup", "free"])
def test_outputs_with_point_masses_equal_numpy_reference(motion):
    """The root loads include the point masses' inertial forces m a_c (and J (theta_ddot + psi_ddot) in the moment):
    kernels.outputs against the batched numpy reference plus those terms from Model.point_mass_kinematics."""
    from samtb.solve.integrate import _outputs

    model = _point_mass_model("timoshenko", "default", True)
    rng = np.random.default_rng(6)
    size = 2 * model.n + (2 if isinstance(motion, FreeHub) else 0)
    t = np.linspace(0.0, 20.0, 5)
    states = 0.03 * rng.standard_normal((t.size, size))
    a, b = _outputs(model, motion, t, states), numpy_outputs(model, motion, t, states)
    n = model.n
    if isinstance(motion, FreeHub):
        q, qd, thd = states[:, 1 : n + 1], states[:, n + 2 :], states[:, n + 1]
    else:
        q, qd = states[:, :n], states[:, n:]
        thd = np.array([motion(ti)[1] for ti in t])
    thdd = b["theta_ddot"]
    mass, h = model.mass_and_bias(q, qd, thd)
    if isinstance(motion, FreeHub):
        rhs = -h
        rhs[:, 0] += np.array([motion.torque(ti) for ti in t])
        qdd = np.linalg.solve(mass, rhs[..., None])[..., 0][:, 1:]
    else:
        qdd = np.linalg.solve(mass[:, 1:, 1:], (-h[:, 1:] - mass[:, 1:, 0] * thdd[:, None])[..., None])[..., 0]
    pk = model.point_mass_kinematics(q, qd)
    w, wd = thd[:, None], thdd[:, None]
    ax = np.einsum("tpj,tj->tp", pk.jx, qdd) + pk.xc - 2 * w * pk.yd - wd * pk.y - w * w * pk.x
    ay = np.einsum("tpj,tj->tp", pk.jy, qdd) + pk.yc + 2 * w * pk.xd + wd * pk.x - w * w * pk.y
    mp = np.array([p.mass for p in model.point_masses])
    jp = np.array([p.moment_of_inertia for p in model.point_masses])
    b["root_axial_force"] = b["root_axial_force"] - ax @ mp
    b["root_shear_force"] = b["root_shear_force"] - ay @ mp
    b["root_bending_moment"] = b["root_bending_moment"] - (((pk.x - model.hub.radius) * ay - pk.y * ax) @ mp
                                                           + (thdd[:, None] + qdd @ model.point_mass_psi.T) @ jp)
    for key in a:
        scale = max(np.abs(b[key]).max(), 1e-300)
        assert np.max(np.abs(a[key] - b[key])) <= 1e-11 * scale, key


@pytest.mark.parametrize("frame", ["inertial", "floating", "follower"])
@pytest.mark.parametrize("rot", [False, True])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), FreeHub.constant(2.0, initial_speed=1.0)], ids=["spinup", "free"])
def test_compiled_loads_equal_numpy(frame, rot, motion):
    """Gravity and external loads (docs/model.md §3.9): kernels._external is the compiled twin of
    samtb.model.loads.generalised_forces. With every load on, scaled by tables, the rhs (the external work
    rate is its last entry) equals the numpy system to 1e-10 of its largest entry (the accelerations'
    cond(M)·eps, as in test_compiled_rhs_equals_numpy) and the work rate to 1e-12 of itself; the potential
    history (kernels.load_histories) to 1e-12."""
    from samtb import Loads
    from samtb.model.loads import generalised_forces

    loads = Loads(gravity=(3.0, -9.81), tip_force=(50.0, -80.0), tip_force_frame=frame, tip_moment=30.0,
                  distributed_force=(5.0, -7.0), gravity_table=((0.0, 5.0, 10.0), (1.0, 0.5, 2.0)),
                  tip_force_table=((1.0, 20.0), (0.0, 1.0)))
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(modes=4, rotary_inertia=rot), loads=loads)
    system = _System(model, motion)
    rng = np.random.default_rng(2)
    y = 0.05 * rng.standard_normal(2 * model.n + (2 if system.free else 0) + 1)
    args = kernels.pack(model, motion)
    for t in (0.3, 7.0, 20.0):
        ref = system(t, y)
        got = kernels.rhs(t, y, args)
        assert np.max(np.abs(got - ref)) <= 1e-10 * np.max(np.abs(ref))
        assert abs(got[-1] - ref[-1]) <= 1e-12 * abs(ref[-1]) and ref[-1] != 0
    t = np.array([0.3, 7.0, 20.0])
    states = np.ascontiguousarray(np.tile(y, (3, 1)))
    drive = kernels.hub_history(args, t)
    pot = kernels.load_histories(args, t, states, drive)
    n = model.n
    for i, ti in enumerate(t):
        theta, q = (y[0], y[1 : n + 1]) if system.free else (drive[i, 0], y[:n])
        ref = generalised_forces(model, q, theta, ti).potential
        assert abs(pot[i] - ref) <= 1e-12 * abs(ref)
@pytest.mark.parametrize("theory,rot,root", [
    ("euler-bernoulli", False, (250.0, 3.0)), ("timoshenko", True, (250.0, 3.0)), ("timoshenko", False, (250.0, 0.0)),
])
@pytest.mark.parametrize("eta", [0.0, 2e-3])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), FreeHub.constant(2.0, initial_speed=1.0)], ids=["spinup", "free"])
def test_compiled_rhs_equals_numpy_with_a_hinge(theory, rot, root, eta, motion):
    """A hinged root (docs/model.md §3.10): spring in K, damper and Kelvin–Voigt in the damping matrix D. The
    kernel's rhs equals the numpy source's to 1e-10 of its largest entry, M and h to 1e-13, the dissipated-energy
    rate qdot^T D qdot to 1e-12; the hinge moment output is k psi(0)."""
    from samtb.model.root import RootCondition

    if theory == "timoshenko" and not rot and eta:
        pytest.skip("refused: Kelvin–Voigt with a hinge spring on a condensed shear field (test_hinge.py)")
    model = build_model(BEAM, Hub(0.4, 2.0), ModelOptions(theory=theory, modes=4, rotary_inertia=rot,
                                                          retardation_time=eta), root=RootCondition("hinged", *root))
    system = _System(model, motion)
    rng = np.random.default_rng(7)
    size = 2 * model.n + (2 if system.free else 0) + (1 if model.damped else 0)
    y = 0.05 * rng.standard_normal(size)
    args = kernels.pack(model, motion)
    for t in (0.3, 7.0):
        ref = system(t, y)
        got = kernels.rhs(t, y, args)
        assert np.max(np.abs(got - ref)) <= 1e-10 * np.max(np.abs(ref))
        if model.damped:
            assert abs(got[-1] - ref[-1]) <= 1e-12 * abs(ref[-1]) and ref[-1] > 0
    start = 1 if system.free else 0
    q, qd = y[start : start + model.n], y[start + model.n + start : start + 2 * model.n + start]
    mass, h = model.mass_and_bias(q, qd, 1.3)
    mk, hk = kernels.mass_and_bias(args, q.copy(), qd.copy(), 1.3)
    assert np.allclose(mk, mass, rtol=1e-13, atol=1e-13 * np.abs(mass).max())
    assert np.allclose(hk, h, rtol=1e-13, atol=1e-13 * np.abs(h).max())
    out = kernels.outputs(args, kernels.pack_outputs(model), np.array([0.3]), y[None, : size - model.damped],
                          kernels.hub_history(args, np.array([0.3])))
    col = kernels.OUTPUT_COLUMNS.index("root_bending_moment_elastic")
    assert out[0, col] == pytest.approx(root[0] * (model.psi_root @ q), rel=1e-13)
    assert typeof_equal(args, kernels.pack(build_model(BEAM, Hub(0, 0), ModelOptions(modes=3)), motion))


def typeof_equal(a, b):
    """A hinged or damped model packs to the numba type of a clamped undamped one: no recompilation."""
    from numba import typeof

    return typeof(a) == typeof(b)


@pytest.mark.parametrize("theory,basis,rot", [
    ("timoshenko", "default", False), ("timoshenko", "paper", True), ("timoshenko", "default", True),
    ("euler-bernoulli", "default", False), ("hybrid", "default", False),
])
@pytest.mark.parametrize("motion", [SpinUp(6.0, 15.0), FreeHub.constant(2.0, initial_speed=1.0)], ids=["spinup", "free"])
def test_compiled_point_mass_gravity_equals_numpy(theory, basis, rot, motion):
    """Gravity on point masses (docs/model.md §3.8, §3.9): kernels._external adds the point masses' weight as
    samtb.model.loads.generalised_forces does. Gravity scaled by a table and a tip force on: the rhs equals the
    numpy system to 1e-10 of its largest entry (cond(M)·eps, as in test_compiled_loads_equal_numpy), the work rate
    to 1e-12; _external's forces, resultant and potential to 1e-12; kernels.load_histories' V to 1e-12; and the
    point masses really act (the forces differ from the bare beam's)."""
    from samtb import Loads, PointMass
    from samtb.model.loads import generalised_forces

    loads = Loads(gravity=(3.0, -9.81), tip_force=(50.0, -80.0), gravity_table=((0.0, 5.0, 10.0), (1.0, 0.5, 2.0)))
    masses = (PointMass(1.3, 2.5, moment_of_inertia=0.2, offset=0.3), PointMass(4.0, 1.2, 0.05, 0.1))
    options = ModelOptions(theory=theory, modes=4, basis=basis, rotary_inertia=rot)
    model = build_model(BEAM, Hub(0.4, 2.0), options, point_masses=masses, loads=loads)
    system = _System(model, motion)
    rng = np.random.default_rng(4)
    y = 0.05 * rng.standard_normal(2 * model.n + (2 if system.free else 0) + 1)
    args = kernels.pack(model, motion)
    n = model.n
    for t in (0.3, 7.0, 20.0):
        ref = system(t, y)
        got = kernels.rhs(t, y, args)
        assert np.max(np.abs(got - ref)) <= 1e-10 * np.max(np.abs(ref))
        assert abs(got[-1] - ref[-1]) <= 1e-12 * abs(ref[-1]) and ref[-1] != 0
    q = (y[1 : n + 1] if system.free else y[:n]).copy()
    qd = (y[n + 2 : 2 * n + 2] if system.free else y[n : 2 * n]).copy()
    theta, t = 0.8, 7.0
    asm = kernels._assemble(args, q, qd, 1.1)
    grav, expl, res, pot, rate = kernels._external(args, t, theta, q, asm[2], asm[3], asm[4], asm[5], asm[10])
    terms = generalised_forces(model, q, theta, t)
    for a, b in ((grav, terms.gravity), (expl, terms.explicit), (res, terms.resultant)):
        assert np.max(np.abs(a - b)) <= 1e-12 * np.abs(b).max()
    assert abs(pot - terms.potential) <= 1e-12 * abs(terms.potential)
    assert abs(rate - terms.potential_rate) <= 1e-12 * abs(terms.potential_rate)
    bare = generalised_forces(build_model(BEAM, Hub(0.4, 2.0), options, loads=loads), q, theta, t)
    assert np.abs(terms.gravity - bare.gravity).max() > 0.05 * np.abs(terms.gravity).max()
    times = np.array([0.3, 7.0, 20.0])
    states = np.ascontiguousarray(np.tile(y, (3, 1)))
    drive = kernels.hub_history(args, times)
    hist = kernels.load_histories(args, times, states, drive)
    for i, ti in enumerate(times):
        th = y[0] if system.free else drive[i, 0]
        ref = generalised_forces(model, q, th, ti).potential
        assert abs(hist[i] - ref) <= 1e-12 * abs(ref)
