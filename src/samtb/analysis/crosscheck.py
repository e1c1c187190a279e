r"""Independent truth model: a geometrically exact finite-element beam in Exudyn.

The SAMTB equations (:mod:`samtb.model.equations`) are an assumed-modes discretisation
in a floating frame. To check their time histories this module solves the
same physical problem with a different method, no modal truncation and a
different code base: the planar Simo–Reissner beam (Simo & Vu-Quoc 1986,
*On the dynamics of flexible beams under large overall motions — the plane
case*, J. Appl. Mech. 53) as implemented by ``ObjectBeamGeometricallyExact2D``
in Exudyn (Gerstmayr, *Exudyn — a C++-based Python package for flexible
multibody systems*, Multibody Syst. Dyn. 2023; https://github.com/jgerstmayr/EXUDYN).

Finite-element model
--------------------
* ``elements`` two-node elements of equal length ``l / elements`` on the
  beam axis, from the hub radius ``r0`` to ``r0 + l``, in the *inertial*
  frame (no floating frame: the overall rotation is carried by the nodal
  coordinates themselves, so the mass matrix is constant and every inertial
  coupling — centrifugal stiffening, Coriolis, Euler — is exact).
* Nodes are ``NodeRigidBody2D``: three coordinates each, the displacement
  :math:`(u_X, u_Y)` of the axis point and the cross-section rotation
  :math:`\psi_\mathrm{abs}` (absolute, i.e. hub angle + section rotation).
* Per element (Exudyn source ``CObjectBeamGeometricallyExact2D.cpp``):
  linear interpolation of position and rotation; the strains of the
  Simo–Reissner beam, :math:`\Gamma_1 = \mathbf r'\cdot\mathbf e_1(\psi) - 1`
  (stretch along the section normal), :math:`\Gamma_2 = \mathbf r'\cdot\mathbf e_2(\psi)`
  (shear), :math:`K = \psi'` (curvature), evaluated at the element midpoint
  (one-point reduced integration, which avoids shear locking; convergence
  of tip quantities is :math:`O(h^2)`); strain energy
  :math:`\tfrac12\int (EA\,\Gamma_1^2 + \kappa GA\,\Gamma_2^2 + EI\,K^2)\,ds`;
  consistent mass matrix (3-point Gauss) with translational inertia
  :math:`\rho A` and, optionally, the section's rotary inertia :math:`\rho I`.
  These strains differ from SAMTB's (:math:`\varepsilon = |\mathbf r'| - 1`,
  :math:`\gamma` the angle between tangent and section normal, docs/model.md §1)
  only at second order in :math:`\gamma`: the two theories agree for small
  shear angles, which is every case here.
* Graded and tapered beams: each element gets the *average* over the element
  of :math:`\rho A`, :math:`EA`, :math:`EI`, :math:`\kappa GA`, :math:`\rho I`
  from :meth:`samtb.Beam.properties` (4-point Gauss–Legendre); the
  piecewise-constant approximation is another :math:`O(h^2)` error that
  refinement removes.

Hub and clamp
-------------
* Prescribed motion: the three coordinates of the root node are driven by
  ``CoordinateConstraint`` objects (``ObjectConnectorCoordinate``, equation
  :math:`q_\mathrm{node} = \mathrm{offset}(t)`) whose ``offsetUserFunction``
  returns the clamp kinematics :math:`u_X = r_0(\cos\theta - 1)`,
  :math:`u_Y = r_0\sin\theta`, :math:`\psi_\mathrm{abs} = \theta` (index-3,
  position-level constraints). The beam is thus clamped at radius ``r0``
  along the hub's rotating x axis.
* :class:`samtb.model.motion.FreeHub`: the root node carries an
  ``ObjectRigidBody2D`` of zero mass and moment of inertia
  ``hub.moment_of_inertia`` (a massless body's inertia is the same about
  every point), the point of that body at the hub axis is pinned to the
  ground by ``ObjectJointRevolute2D``, and the torque acts on the root node
  through ``LoadTorqueVector`` with a ``loadVectorUserFunction``.
* :class:`samtb.model.motion.PDHub`: the same free hub, the torque
  :math:`\tau = k_p(\theta_\mathrm{ref}-\theta) + k_d(\dot\theta_\mathrm{ref}-\dot\theta)` (saturated at
  ``torque_limit``, :meth:`PDHub.law`) from the ``springForceUserFunction`` of an
  ``ObjectConnectorCoordinateSpringDamper`` between the ground and the root node's rotation, which
  hands it the hub angle and rate of the current Newton iterate. The integral term (``ki``) is one ODE1
  coordinate, the strain feedback (``strain_gain``) reads the root moment from the first two elements
  (:func:`_add_pd`).
* Hinged root (:class:`samtb.model.root.RootCondition`, prescribed motions only): the root node's two
  position coordinates follow the hub, its rotation is free, and an ``ObjectConnectorCoordinateSpringDamper``
  between the ground and that rotation has the force :math:`k(\psi_\mathrm{abs}-\theta(t)) +
  c(\dot\psi_\mathrm{abs}-\dot\theta(t))`, i.e. the spring-damper on :math:`\psi(0)` of docs/model.md §3.10.

Loads and the loaded start
--------------------------
Gravity (:class:`samtb.model.loads.Loads`) is the consistent load of the elements' uniform weight,
:math:`\rho A h g/2` on the position of each end node (exact for the linear interpolation), plus each point
mass's weight on its node; an inertial tip force and a tip moment are ``LoadForceVector`` /
``LoadTorqueVector`` on the tip node (a floating tip force under a prescribed motion turns with
:math:`\theta(t)`). Distributed forces, follower forces and load tables are refused (:func:`_check_loads`).
``start = "steady"`` (from rest) starts from the static equilibrium under these loads with the hub held at
:math:`\theta(0)`, solved by Exudyn (:func:`_static_state`), as samtb's loaded steady start.
* Prescribed motions include :class:`samtb.model.motion.Slew` (any callable angle): the same
  constraint user functions.
* Initial state: the straight, undeformed beam at rest relative to the hub
  (nodal positions and velocities of a rigid rotation by the initial angle
  and speed), as in :func:`samtb.simulate_model`.

Point masses
------------
A :class:`samtb.PointMass` on the axis (``offset`` 0) is an ``ObjectRigidBody2D`` with its mass and
moment of inertia on the node at its position (a node is inserted into the mesh there if none sits
on it): the node's position is the axis point and its rotation the section's absolute rotation, so
the kinetic energy is that of docs/model.md §3.8. An offset centre of mass is refused.

Time integration
----------------
Exudyn's implicit generalised-α method (Chung & Hulbert 1993, *J. Appl. Mech.*
60; Arnold & Brüls 2007, *Multibody Syst. Dyn.* 18, for the index-3
constrained form), fixed step ``step`` (Exudyn halves it only if Newton
fails), spectral radius at infinity :math:`\rho_\infty = 0.9` (a little
numerical dissipation of the 10⁵ rad/s axial and shear element modes,
negligible at the bending frequencies, :math:`\omega h \lesssim 0.1`),
sparse LU (``EigenSparse``), modified Newton with one Jacobian per step
(the overall rotation turns the tangent stiffness; this halves the
iterations). Newton's test uses the *increment* (``residualMode = 1``,
relative and absolute tolerance ``1e-10``): the default residual test cannot
reach its relative tolerance of 1e-8 when the axial stiffness makes the
round-off of the elastic forces larger than that, and Exudyn then keeps
halving the step (measured: 14x the steps and 30x the time, same answer).
Initial accelerations are solved for from the equations of motion; without
rotary inertia the rotation coordinates carry no mass, Exudyn cannot, and
zero initial accelerations are used: exact for a start from rest with zero
hub acceleration (:class:`~samtb.model.motion.SpinUp`), a small start-up transient
otherwise. Measured on the Kane beam: space and time errors are both
:math:`O(h^2)`; 64 elements / 2 ms give v_tip to ~1e-4 of its peak.

Output
------
The root node's rotation gives :math:`\theta(t)` (equal to the prescribed
angle, or the free hub's angle); the tip node's inertial position
:math:`(X, Y)` is turned back into the floating frame,
:math:`x = X\cos\theta + Y\sin\theta`, :math:`y = -X\sin\theta + Y\cos\theta`,
and :math:`u_\mathrm{tip} = x - r_0 - l`, :math:`v_\mathrm{tip} = y`
(docs/model.md §1; v > 0 in the direction of rotation). Histories are recorded at
every step and interpolated onto the output times by a cubic spline.

Exudyn is an optional dependency (``pip install ".[crosscheck]"``); it is
imported only when a history is computed.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from samtb.common.errors import CaseError
from samtb.model.beam import Beam, Hub
from samtb.solve.integrate import SimulationError, output_times
from samtb.model.loads import Loads
from samtb.model.motion import FreeHub, PDHub
from samtb.model.root import CLAMPED, RootCondition

__all__ = [
    "CrosscheckHistory", "RefinementLevel", "RefinementRecord", "exudyn_history", "converged_history",
    "compare", "output_times", "exudyn_available", "EXUDYN_MISSING",
]

#: Spectral radius at infinity of the generalised-alpha integrator.
SPECTRAL_RADIUS = 0.9
#: Newton increment tolerance (residualMode = 1): metres / radians.
NEWTON_TOLERANCE = 1e-10
#: Message used when Exudyn is not installed.
EXUDYN_MISSING = ('the Exudyn cross-check needs the exudyn package: pip install ".[crosscheck]" in a clone of samtb '
                  "(as README spells it), or pip install samtb[crosscheck] from a package index")


def exudyn_available() -> bool:
    """True when the optional ``exudyn`` package can be imported."""
    try:
        import exudyn  # noqa: F401
    except ImportError:
        return False
    return True


def _import_exudyn():
    try:
        import exudyn
        import exudyn.itemInterface as items
    except ImportError as exc:
        raise ImportError(EXUDYN_MISSING) from exc
    return exudyn, items


@dataclass(frozen=True, eq=False)
class CrosscheckHistory:
    """Histories of one Exudyn run, sampled at the output times.

    ``t`` [s], hub angle ``theta`` [rad] and speed ``theta_dot`` [rad/s], tip
    deformation in the floating frame ``u_tip``, ``v_tip`` [m]; the discretisation (``elements``, time
    ``step`` [s], ``rotary_inertia``) and the cost (``wall_time`` [s] of the
    solver, ``steps`` taken, ``newton_iterations``).
    """

    t: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    u_tip: np.ndarray
    v_tip: np.ndarray
    elements: int
    step: float
    rotary_inertia: bool
    wall_time: float
    steps: int
    newton_iterations: int
    metadata: dict = field(default_factory=dict)


def _element_properties(beam: Beam, elements: int, points: int = 4, edges=None):
    """Element averages of the section properties (Gauss–Legendre, ``points`` per element).

    ``edges``: the element boundaries as fractions of the length (default ``elements`` equal elements).
    """
    g, w = np.polynomial.legendre.leggauss(points)
    edges = np.linspace(0.0, 1.0, elements + 1) if edges is None else np.asarray(edges, float)
    xi = edges[:-1, None] + 0.5 * (g[None, :] + 1.0) * np.diff(edges)[:, None]
    p = beam.properties(xi.ravel())
    avg = lambda a: 0.5 * (np.asarray(a).reshape(elements, points) @ w)  # noqa: E731
    return {
        "mass": avg(p.mass), "axial": avg(p.axial_stiffness), "bending": avg(p.bending_stiffness),
        "shear": avg(p.shear_stiffness), "rotary": avg(p.rotary_inertia),
    }


def _mesh_edges(length: float, elements: int, point_masses) -> np.ndarray:
    """Element boundaries (fractions of the length): ``elements`` equal elements, plus a node at every
    point mass that does not already sit on one (a point mass is lumped on a node)."""
    edges = np.linspace(0.0, 1.0, elements + 1)
    spacing = 1.0 / elements
    for pm in point_masses:
        xi = float(pm.position) / length
        if np.min(np.abs(edges - xi)) > 1e-9 * spacing:
            edges = np.sort(np.append(edges, xi))
    return edges


def _check_point_masses(point_masses, length: float):
    """Refuse what the cross-check does not model: an offset centre of mass, a mass beyond the tip."""
    for k, pm in enumerate(point_masses):
        if pm.offset != 0.0:
            # an offset centre needs a second rigid body welded to the node; not built (yet)
            raise CaseError(f"point_mass[{k}].offset", pm.offset,
                            "the Exudyn cross-check models point masses on the beam axis only (offset = 0)")
        if pm.position > length * (1.0 + 1e-12):
            raise CaseError(f"point_mass[{k}].position", pm.position, f"lies beyond the tip (length {length:g} m)")


def _check_loads(loads: Loads, free: bool):
    """Refuse the loads the cross-check does not model, naming the key (module docstring, "Loads")."""
    for name in ("gravity", "tip_force", "tip_moment", "distributed_force"):
        if getattr(loads, name + "_table") is not None:
            raise CaseError(f"loads.{name}_table", "(table)",
                            "the Exudyn cross-check models constant loads only (no time tables)")
    if any(v != 0.0 for v in loads.distributed_force):
        raise CaseError("loads.distributed_force", list(loads.distributed_force),
                        "the Exudyn cross-check does not model a distributed force")
    if any(v != 0.0 for v in loads.tip_force):
        if loads.tip_force_frame == "follower" or (loads.tip_force_frame == "floating" and free):
            raise CaseError("loads.tip_force_frame", loads.tip_force_frame,
                            "the Exudyn cross-check models an inertial tip force (or a floating one under a "
                            "prescribed motion)")


def _check_root(root: RootCondition, free: bool):
    """Refuse a hinge on a free hub (the cross-check models a hinge under a prescribed motion only)."""
    if root.hinged and free:
        raise CaseError("root.kind", root.kind,
                        "the Exudyn cross-check models a hinged root under a prescribed motion only")


def _initial_hub_state(motion):
    if isinstance(motion, FreeHub):
        return float(motion.initial_angle), float(motion.initial_speed)
    theta, theta_dot, _ = motion(0.0)
    return float(theta), float(theta_dot)


def _static_state(exu, build):
    """Per-node coordinates of the static equilibrium at t = 0 with the hub held at its initial angle: the
    ``"steady"`` start from rest under gravity and constant loads (samtb.solve.integrate.starting_state).

    Exudyn's Newton static solver on the same beam, loads applied in 10 load steps (the geometrically
    nonlinear droop), increment tolerance as in the dynamic run.
    """
    sc, mbs, nodes, _ = build(True, None)
    ss = exu.SimulationSettings()
    st = ss.staticSolver
    st.numberOfLoadSteps = 10
    st.verboseMode = 0
    st.newton.residualMode = 1       # the increment test, as in the dynamic run (why: module docstring)
    st.newton.relativeTolerance = NEWTON_TOLERANCE
    st.newton.absoluteTolerance = NEWTON_TOLERANCE
    ss.solution.file.write = False
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    try:
        ok = mbs.SolveStatic(ss)
    except Exception as exc:
        raise SimulationError(f"exudyn: the static solve for the steady start failed ({exc})", 0.0, None) from None
    if not ok:
        raise SimulationError("exudyn: the static solve for the steady start failed", 0.0, None)
    return [list(np.asarray(mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates), float)) for n in nodes]


def _add_pd(exu, items, mbs, motion: PDHub, nodes, props, h_els, beam: Beam):
    r"""The PD/PID torque with strain feedback on the free hub (:meth:`PDHub.law`).

    A coordinate spring-damper between the ground and the root node's rotation (= the hub angle, the root
    is clamped) whose user function gets the angle and rate, u = theta and v = theta_dot, and returns the
    connector force f; the generalised force on theta is -f, so f = -tau(t, theta, theta_dot, z, M_r).

    * Integral z = \int_0^t (theta_ref - theta) dt: one ODE1 coordinate (``NodeGenericODE1`` with an
      ``ObjectGenericODE1`` whose right-hand side is the error), integrated with the rest by Exudyn's
      implicit solver.
    * Root moment M_r = EI(0) psi'(0): the element curvatures (psi_1 - psi_0)/h_1 and (psi_2 - psi_1)/h_2
      sit at the element midpoints (one-point integration); extrapolated linearly to s = 0 (O(h^2)),
      times EI(0) (samtb.solve.kernels.root_moment_row).

    z and the rotations are read from the current iterate (``GetNodeOutput``); the Jacobian lacks these
    couplings, which modified Newton's increment test absorbs (they are small: ki and g are feedback gains).
    """
    law = motion.law
    n_fix = mbs.AddNode(items.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_fix = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=n_fix, coordinate=0))
    m_rot = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=2))
    coords = exu.OutputVariableType.Coordinates
    root_moment = lambda: 0.0  # noqa: E731
    if motion.strain_gain != 0.0:
        if len(nodes) < 3:
            raise ValueError("strain feedback in the Exudyn cross-check needs at least 2 elements")
        ei0 = float(beam.properties(np.zeros(1)).bending_stiffness[0])
        h1, h2 = float(h_els[0]), float(h_els[1])
        n0, n1, n2 = nodes[0], nodes[1], nodes[2]
        w1 = (h1 + 0.5 * h2) / (0.5 * (h1 + h2))      # linear extrapolation from h1/2 and h1 + h2/2 to 0

        def root_moment():
            p0, p1, p2 = (float(mbs.GetNodeOutput(n, coords)[2]) for n in (n0, n1, n2))
            k1, k2 = (p1 - p0) / h1, (p2 - p1) / h2
            return ei0 * (w1 * k1 + (1.0 - w1) * k2)
    integral = lambda: 0.0  # noqa: E731
    if motion.ki != 0.0:
        n_z = mbs.AddNode(items.NodeGenericODE1(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                                numberOfODE1Coordinates=1))
        root0 = nodes[0]
        mbs.AddObject(items.ObjectGenericODE1(
            nodeNumbers=[n_z], systemMatrix=np.zeros((1, 1)), rhsVector=[0.0],
            rhsUserFunction=lambda mbs_, t, item, q: [motion.reference(t)[0] - float(mbs.GetNodeOutput(root0, coords)[2])],
        ))

        def integral():
            return float(np.ravel(mbs.GetNodeOutput(n_z, coords))[0])
    mbs.AddObject(items.ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[m_fix, m_rot], stiffness=0.0, damping=0.0,
        springForceUserFunction=lambda mbs_, t, item, u, v, k_, d_, off: -law(t, u, v, integral(), root_moment()),
    ))


def dynamic_settings(exu, t_end: float, step: float, rotary_inertia: bool):
    """Exudyn's time-integration settings of the cross-check (module docstring, "Time integration"):
    generalised-alpha with spectral radius :data:`SPECTRAL_RADIUS`, ``ceil(t_end / step)`` steps, modified
    Newton to :data:`NEWTON_TOLERANCE`, sensors recorded every step. Also used by
    benchmarks/bench_exudyn_curve.py, so the benchmark times the configuration the checks use."""
    n_steps = max(1, int(math.ceil(t_end / step - 1e-9)))
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.solverType = exu.DynamicSolverType.GeneralizedAlpha
    ti.endTime = t_end
    ti.numberOfSteps = n_steps
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = SPECTRAL_RADIUS
    # without rotary inertia the rotation coordinates carry no mass and Exudyn cannot solve for the
    # initial accelerations (it warns and uses zero); zero is exact for a start from rest with zero hub acceleration
    ti.generalizedAlpha.computeInitialAccelerations = bool(rotary_inertia)
    ti.newton.residualMode = 1
    ti.newton.relativeTolerance = NEWTON_TOLERANCE
    ti.newton.absoluteTolerance = NEWTON_TOLERANCE
    ti.newton.useModifiedNewton = True
    ti.newton.modifiedNewtonJacUpdatePerStep = True     # why: module docstring, "Time integration"
    ti.adaptiveStep = True          # only reduces the step when Newton fails (recorded in `steps`)
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.0   # every step; interpolated onto t_out below
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.show.statistics = False
    return ss


def exudyn_history(
    beam: Beam,
    hub: Hub,
    motion,
    duration: float,
    output_step: float,
    *,
    elements: int = 16,
    step: float = 1e-3,
    rotary_inertia: bool = True,
    t_eval=None,
    point_masses=(),
    loads: Loads | None = None,
    root: RootCondition | None = None,
    start: str = "rest",
    retardation_time: float = 0.0,
) -> CrosscheckHistory:
    """Simulate ``beam`` on ``hub`` under ``motion`` with Exudyn's geometrically exact 2D beam.

    ``motion`` is a prescribed motion (any callable ``motion(t) -> (theta,
    theta_dot, theta_ddot)``: :class:`~samtb.model.motion.SpinUp`,
    :class:`~samtb.model.motion.ConstantSpeed`, :class:`~samtb.model.motion.TabulatedMotion`,
    :class:`~samtb.model.motion.CallableMotion`, :class:`~samtb.model.motion.Slew`) or a
    :class:`~samtb.model.motion.FreeHub` (torque-driven, or a :class:`~samtb.model.motion.PDHub` without
    integral and strain feedback). ``point_masses``: :class:`~samtb.model.attachments.PointMass` objects on
    the axis (offset 0; a moment of inertia is allowed), each lumped on a node of the mesh
    (module docstring, "Point masses"). ``retardation_time`` η [s]: Kelvin–Voigt damping of every strain
    (docs/model.md §3.10): each element's bending, axial and shear damping coefficients are η EI, η EA and
    η κGA (Exudyn's ``bendingDamping``, ``axialDamping``, ``shearDamping``: the cut moment and forces
    η EI κ̇, η EA ε̇, η κGA γ̇, the same dissipation function ½∫η(EA ε̇² + EI κ̇² + κGA γ̇²) ds as samtb's).
    Outputs are sampled at ``t_eval`` or, by default, on the grid of
    :func:`samtb.simulate_model` (:func:`output_times`). The model, its
    driving and its integrator are described in the module docstring.

    Raises :class:`ImportError` (with an install hint) when exudyn is missing
    and :class:`samtb.SimulationError` when the integrator fails.
    """
    if not beam.has_shear_stiffness or (rotary_inertia and not beam.has_rotary_inertia):
        # Exudyn's beam is shear-deformable with rotary inertia: a table without them has no counterpart
        raise CaseError("beam.properties", "(table)", "the Exudyn cross-check needs the shear_stiffness and "
                        "rotary_inertia columns")
    exu, items = _import_exudyn()
    if int(elements) != elements or elements < 1:
        raise ValueError(f"elements must be an integer >= 1, got {elements!r}")
    elements = int(elements)
    if not np.isfinite(step) or step <= 0:
        raise ValueError(f"step must be a finite number > 0, got {step!r}")
    t_out = output_times(duration, output_step) if t_eval is None else np.asarray(t_eval, float)
    free = isinstance(motion, FreeHub)
    pd = isinstance(motion, PDHub)
    loads = Loads() if loads is None else loads
    root = CLAMPED if root is None else root
    _check_loads(loads, free)
    _check_root(root, free)
    if start not in ("rest", "steady"):
        raise ValueError(f"start must be 'rest' or 'steady', got {start!r}")
    eta = float(retardation_time)
    if not (np.isfinite(eta) and eta >= 0.0):
        raise ValueError(f"retardation_time must be a finite number >= 0 [s], got {retardation_time!r}")
    r0, length = float(hub.radius), float(beam.length)
    point_masses = tuple(point_masses)
    _check_point_masses(point_masses, length)
    edges = _mesh_edges(length, elements, point_masses)
    uniform = edges.size == elements + 1
    elements = edges.size - 1
    props = _element_properties(beam, elements, edges=edges)
    theta0, omega0 = _initial_hub_state(motion)
    if start == "steady" and omega0 != 0.0:
        raise CaseError("motion.start", start, "the Exudyn cross-check starts in equilibrium only from rest "
                        "(its static solve has no centrifugal load): give motion.start = \"rest\"")
    # (the uniform mesh is built exactly as before point masses existed: its numbers stay bit-identical)
    x_ref = r0 + (np.linspace(0.0, length, elements + 1) if uniform else length * edges)
    h_els = np.full(elements, length / elements) if uniform else length * np.diff(edges)
    angle = lambda t: float(motion(t)[0])  # noqa: E731
    rate_of = lambda t: float(motion(t)[1])  # noqa: E731

    def build(static: bool, initial):
        """The Exudyn system. ``static``: the equilibrium problem at t = 0 (hub held at theta0, no hub
        dynamics); ``initial``: per-node initial coordinates (None: the straight beam turned by theta0)."""
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        c0, s0 = math.cos(theta0), math.sin(theta0)
        nodes = []
        for k, x in enumerate(x_ref):
            # straight beam turned rigidly by theta0 and moving with the hub speed omega0: at rest relative to the hub
            nodes.append(mbs.AddNode(items.NodeRigidBody2D(
                referenceCoordinates=[float(x), 0.0, 0.0],
                initialCoordinates=[x * c0 - x, x * s0, theta0] if initial is None else list(initial[k]),
                initialVelocities=[-omega0 * x * s0, omega0 * x * c0, omega0],
            )))
        for e in range(elements):
            mbs.AddObject(items.ObjectBeamGeometricallyExact2D(
                nodeNumbers=[nodes[e], nodes[e + 1]], length=float(h_els[e]),
                massPerLength=float(props["mass"][e]),
                crossSectionInertia=float(props["rotary"][e]) if rotary_inertia else 0.0,
                bendingStiffness=float(props["bending"][e]), axialStiffness=float(props["axial"][e]),
                shearStiffness=float(props["shear"][e]),
                **({} if not eta else dict(bendingDamping=eta * float(props["bending"][e]),
                                           axialDamping=eta * float(props["axial"][e]),
                                           shearDamping=eta * float(props["shear"][e]))),
            ))
        lumped = np.zeros(elements + 1)      # the mass each node carries under gravity [kg]
        lumped[:-1] += 0.5 * props["mass"] * h_els
        lumped[1:] += 0.5 * props["mass"] * h_els
        for pm in point_masses:
            # a rigid body on the node: its centre is the axis point, its rotation the section's (psi_abs),
            # so mass and moment of inertia enter exactly as in docs/model.md §3.8 with offset 0
            k = int(np.argmin(np.abs(edges - float(pm.position) / length)))
            mbs.AddObject(items.ObjectRigidBody2D(nodeNumber=nodes[k], mass=float(pm.mass),
                                                  inertia=float(pm.moment_of_inertia)))
            lumped[k] += float(pm.mass)
        if loads.has_gravity:
            # the consistent load of a uniform weight on linear elements: rho A h g / 2 on each end node's
            # position (exact: the position interpolation is linear and independent of the rotation)
            gx, gy = loads.gravity
            for k, n in enumerate(nodes):
                m_k = mbs.AddMarker(items.MarkerNodePosition(nodeNumber=n))
                mbs.AddLoad(items.LoadForceVector(markerNumber=m_k, loadVector=[lumped[k] * gx, lumped[k] * gy, 0.0]))
        tip = nodes[-1]
        if any(v != 0.0 for v in loads.tip_force):
            f1, f2 = loads.tip_force
            m_tip = mbs.AddMarker(items.MarkerNodePosition(nodeNumber=tip))
            if loads.tip_force_frame == "inertial":
                mbs.AddLoad(items.LoadForceVector(markerNumber=m_tip, loadVector=[f1, f2, 0.0]))
            else:   # floating: turns with the prescribed hub angle (a free hub is refused by _check_loads)
                def floating(mbs_, t, load, f1=f1, f2=f2):
                    th = theta0 if static else angle(t)
                    c, s = math.cos(th), math.sin(th)
                    return [c * f1 - s * f2, s * f1 + c * f2, 0.0]
                mbs.AddLoad(items.LoadForceVector(markerNumber=m_tip, loadVector=[0.0, 0.0, 0.0],
                                                  loadVectorUserFunction=floating))
        if loads.tip_moment != 0.0:
            m_tr = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=tip))
            mbs.AddLoad(items.LoadTorqueVector(markerNumber=m_tr, loadVector=[0.0, 0.0, loads.tip_moment]))
        root_node = nodes[0]
        if free and not static:
            ground = mbs.AddObject(items.ObjectGround(referencePosition=[0.0, 0.0, 0.0]))
            m_ground = mbs.AddMarker(items.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
            # the hub and the clamped root section are one rigid body; with zero mass its inertia is the same
            # about every point, so it can sit on the root node while the axis point (-r0, 0) is pinned
            hub_body = mbs.AddObject(items.ObjectRigidBody2D(nodeNumber=root_node, mass=0.0,
                                                             inertia=float(hub.moment_of_inertia)))
            m_axis = mbs.AddMarker(items.MarkerBodyPosition(bodyNumber=hub_body, localPosition=[-r0, 0.0, 0.0]))
            mbs.AddObject(items.ObjectJointRevolute2D(markerNumbers=[m_ground, m_axis]))
            if pd:
                _add_pd(exu, items, mbs, motion, nodes, props, h_els, beam)
            else:
                torque = motion.torque
                m_root = mbs.AddMarker(items.MarkerNodeRigid(nodeNumber=root_node))
                mbs.AddLoad(items.LoadTorqueVector(
                    markerNumber=m_root, loadVector=[0.0, 0.0, 0.0],
                    loadVectorUserFunction=lambda mbs_, t, load: [0.0, 0.0, float(torque(t))],
                ))
        else:
            n_ground = mbs.AddNode(items.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
            m_ground = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
            th = (lambda t: theta0) if static else angle   # the static problem holds the hub at theta0
            offsets = (
                lambda mbs_, t, item, offset: r0 * (math.cos(th(t)) - 1.0),
                lambda mbs_, t, item, offset: r0 * math.sin(th(t)),
                lambda mbs_, t, item, offset: th(t),
            )
            for k, uf in enumerate(offsets[:2] if root.hinged else offsets):
                m_k = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=root_node, coordinate=k))
                mbs.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[m_ground, m_k], offsetUserFunction=uf))
            if root.hinged:
                # the hinge: root point on the hub (the two constraints above), section rotation free, a
                # rotational spring-damper on psi(0) = psi_abs - theta; force f on the connector, generalised
                # force -f on psi_abs: the restoring moment -(k psi(0) + c psi_dot(0)) of docs/model.md §3.10
                k_h, c_h = float(root.stiffness), float(root.damping)
                th_dot = (lambda t: 0.0) if static else rate_of
                m_rot = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=root_node, coordinate=2))
                mbs.AddObject(items.ObjectConnectorCoordinateSpringDamper(
                    markerNumbers=[m_ground, m_rot], stiffness=0.0, damping=0.0,
                    springForceUserFunction=lambda mbs_, t, item, u, v, k_, d_, off:
                        k_h * (u - th(t)) + c_h * (v - th_dot(t)),
                ))
        sensors = (
            mbs.AddSensor(items.SensorNode(nodeNumber=nodes[-1], storeInternal=True,
                                           outputVariableType=exu.OutputVariableType.Position)),
            mbs.AddSensor(items.SensorNode(nodeNumber=root_node, storeInternal=True,
                                           outputVariableType=exu.OutputVariableType.Coordinates)),
            mbs.AddSensor(items.SensorNode(nodeNumber=root_node, storeInternal=True,
                                           outputVariableType=exu.OutputVariableType.Coordinates_t)),
        )
        mbs.Assemble()
        return sc, mbs, nodes, sensors

    initial = None
    if start == "steady":
        initial = _static_state(exu, build)
    sc, mbs, nodes, (s_tip, s_root, s_rate) = build(False, initial)

    t_end = float(t_out[-1])
    ss = dynamic_settings(exu, t_end, step, rotary_inertia)

    clock = _time.perf_counter()
    try:
        ok = mbs.SolveDynamic(ss, storeSolver=True)
    except Exception as exc:  # Exudyn raises RuntimeError/ValueError from C++ on solver failure
        raise SimulationError(f"exudyn: the time integration failed ({exc})", float("nan"), None) from None
    wall = _time.perf_counter() - clock
    if not ok:
        raise SimulationError("exudyn: the time integration failed", float("nan"), None)
    solver = mbs.sys.get("dynamicSolver")
    newton = int(getattr(solver.it, "newtonStepsCount", 0)) if solver is not None else 0

    tip = np.asarray(mbs.GetSensorStoredData(s_tip))
    rot = np.asarray(mbs.GetSensorStoredData(s_root))
    rate = np.asarray(mbs.GetSensorStoredData(s_rate))
    t_rec = tip[:, 0]
    keep = np.concatenate([[True], np.diff(t_rec) > 1e-12 * max(1.0, t_end)])
    t_rec, tip, rot, rate = t_rec[keep], tip[keep], rot[keep], rate[keep]
    steps = t_rec.size - 1      # one record per accepted step, plus the initial state
    if t_rec[-1] < t_end - 1e-9 * max(1.0, t_end):
        raise SimulationError(f"exudyn: the integration stopped at t = {t_rec[-1]:.6g} s", float(t_rec[-1]), None)
    theta, theta_dot = rot[:, 3], rate[:, 3]
    if root.hinged:     # the root node turns with the section, not the hub: the prescribed angle
        theta = np.array([angle(t) for t in t_rec])
        theta_dot = np.array([rate_of(t) for t in t_rec])
    c, s = np.cos(theta), np.sin(theta)
    x_f = c * tip[:, 1] + s * tip[:, 2]
    y_f = -s * tip[:, 1] + c * tip[:, 2]
    sample = lambda a: CubicSpline(t_rec, a)(t_out)  # noqa: E731
    return CrosscheckHistory(
        t=t_out, theta=sample(theta), theta_dot=sample(theta_dot), u_tip=sample(x_f - r0 - length), v_tip=sample(y_f),
        elements=elements, step=float(t_end / ss.timeIntegration.numberOfSteps), rotary_inertia=bool(rotary_inertia),
        wall_time=wall, steps=steps, newton_iterations=newton,
        metadata={"exudyn": str(getattr(exu, "__version__", "unknown")),
                  "spectral_radius": SPECTRAL_RADIUS, "newton_tolerance": NEWTON_TOLERANCE},
    )


def compare(t_a, v_a, t_b, v_b) -> dict:
    """Difference of two histories on the times of ``a`` that ``b`` covers (``b`` interpolated linearly).

    Returns ``max_abs`` = max |a - b|, ``rms`` (root mean square of a - b),
    ``max_ref`` = max |a| (``a`` is the reference) and ``rel_max`` = max_abs / max_ref.
    """
    t_a, v_a = np.asarray(t_a, float), np.asarray(v_a, float)
    t_b, v_b = np.asarray(t_b, float), np.asarray(v_b, float)
    if t_a.shape != v_a.shape or t_b.shape != v_b.shape or t_a.ndim != 1 or t_b.ndim != 1:
        raise ValueError("compare needs two 1-D histories (t, v) of matching lengths")
    tol = 1e-9 * max(1.0, float(np.max(np.abs(t_b))))
    inside = (t_a >= t_b[0] - tol) & (t_a <= t_b[-1] + tol)
    if not np.any(inside):
        raise ValueError("the two histories share no time interval")
    diff = v_a[inside] - np.interp(t_a[inside], t_b, v_b)
    max_abs = float(np.max(np.abs(diff)))
    max_ref = float(np.max(np.abs(v_a[inside])))
    return {
        "max_abs": max_abs,
        "rms": float(np.sqrt(np.mean(diff * diff))),
        "max_ref": max_ref,
        "rel_max": max_abs / max_ref if max_ref > 0 else math.inf,
    }


@dataclass(frozen=True)
class RefinementLevel:
    """One level of :func:`converged_history`: its discretisation, cost and change from the previous level.

    ``change`` = max |v_tip - v_tip(previous)| [m] and ``relative_change`` = change / max |v_tip|
    (NaN on the first level); ``u_change`` the same for u_tip.
    """

    elements: int
    step: float
    wall_time: float
    max_v: float
    change: float
    relative_change: float
    u_change: float


@dataclass(frozen=True)
class RefinementRecord:
    """The refinement sequence of :func:`converged_history` and whether it met ``tolerance``."""

    levels: tuple[RefinementLevel, ...]
    tolerance: float
    converged: bool

    def table(self) -> str:
        """The record as aligned text, one level per line."""
        lines = [f"{'elements':>8} {'step [s]':>10} {'max|v| [m]':>12} {'max|dv| [m]':>12} {'rel':>10} {'wall [s]':>8}"]
        for lv in self.levels:
            # the first level has no previous one to change from: a dash, not "nan"
            first = math.isnan(lv.change)
            change = f"{'—':>12}" if first else f"{lv.change:12.3g}"
            rel = f"{'—':>10}" if first else f"{lv.relative_change:10.3g}"
            lines.append(f"{lv.elements:8d} {lv.step:10.3g} {lv.max_v:12.6g} {change} {rel} {lv.wall_time:8.2f}")
        return "\n".join(lines)


def converged_history(
    beam: Beam,
    hub: Hub,
    motion,
    duration: float,
    output_step: float,
    *,
    elements: int = 16,
    step: float = 4e-3,
    tolerance: float = 1e-4,
    max_levels: int = 5,
    rotary_inertia: bool = True,
    point_masses=(),
    loads: Loads | None = None,
    root: RootCondition | None = None,
    start: str = "rest",
    retardation_time: float = 0.0,
) -> tuple[CrosscheckHistory, RefinementRecord]:
    """Refine the Exudyn model until its tip deflection has converged.

    Starting from (``elements``, ``step``), every level doubles the elements
    and halves the time step (space and time errors are both :math:`O(h^2)`,
    so each level cuts the error about fourfold) until the largest change of
    ``v_tip`` between two levels is at most ``tolerance`` * max |v_tip|, or
    ``max_levels`` runs have been made. With :math:`O(h^2)` convergence the
    remaining error of the finest level is about a third of the last change.

    ``loads``, ``root``, ``start``, ``retardation_time``: as for :func:`exudyn_history`.
    Returns the finest history and the :class:`RefinementRecord`
    (``converged`` is False when ``max_levels`` ran out first).
    """
    if not (0 < tolerance < 1):
        raise ValueError(f"tolerance must lie in (0, 1), got {tolerance!r}")
    if int(max_levels) != max_levels or max_levels < 2:
        raise ValueError(f"max_levels must be an integer >= 2, got {max_levels!r}")
    levels = []
    previous = None
    converged = False
    ne, dt = int(elements), float(step)
    for _ in range(int(max_levels)):
        hist = exudyn_history(beam, hub, motion, duration, output_step, elements=ne, step=dt,
                              rotary_inertia=rotary_inertia, point_masses=point_masses, loads=loads, root=root,
                              start=start, retardation_time=retardation_time)
        max_v = float(np.max(np.abs(hist.v_tip)))
        if previous is None:
            change = rel = u_change = math.nan
        else:
            change = float(np.max(np.abs(hist.v_tip - previous.v_tip)))
            u_change = float(np.max(np.abs(hist.u_tip - previous.u_tip)))
            rel = change / max_v if max_v > 0 else math.inf
        levels.append(RefinementLevel(ne, hist.step, hist.wall_time, max_v, change, rel, u_change))
        previous = hist
        if rel <= tolerance:
            converged = True
            break
        ne, dt = 2 * ne, 0.5 * dt
    return previous, RefinementRecord(tuple(levels), float(tolerance), converged)
