r"""Time integration of the SAMTB equations of motion.

The second-order system :math:`\mathcal M(q)\ddot q = Q(q, \dot q, t)`
(:mod:`samtb.model.equations`) is integrated in first-order form with an L-stable
implicit Runge–Kutta method (Radau IIA of order 5, Hairer & Wanner 1996).
Two engines run the same method: ``compiled`` (:mod:`samtb.solve.radau`, a numba
port of :class:`scipy.integrate.Radau`, over the compiled right-hand side of
:mod:`samtb.solve.kernels`) and ``scipy`` (scipy's stepper driven from Python over
the numpy model, for any motion). Both take the same difference Jacobian
(:func:`samtb.solve.radau.difference_jacobian`, compiled inside the kernel) and
derive the output histories (torque, root loads, energies) by the same compiled
function, :func:`samtb.solve.kernels.outputs`. The axial modes are
2–4 orders of magnitude faster than the bending modes; an L-stable method
lets the step follow the bending dynamics while those modes sit at their
quasi-static (centrifugal) values.

State layout: prescribed hub ``y = [q, q_dot]``; free hub
``y = [theta, q, theta_dot, q_dot]``; a PID law (:class:`~samtb.model.motion.PDHub` with ``ki``) appends the
integral of its error ``z`` [rad s] last. A damped model (``ModelOptions.retardation_time`` > 0)
appends the dissipated energy ``D`` [J], :math:`\dot D = \eta\dot q^TK\dot q`
(docs/model.md §3.7): integrated with the motion, under the same error control, it is as
accurate as the motion itself, whereas a quadrature of the sampled power would add the error of
the output grid to the energy balance.

Error control and Jacobian. The coordinates differ in scale by orders of
magnitude (slope coefficients ~1e-2 rad, stretch coefficients ~1e-5), so the
absolute tolerance is a vector scaled to the expected response of each field
(:class:`Tolerances`, :func:`response_scales`), and the
Jacobian is a forward difference with a step per component,
:math:`h_k = \sqrt{\epsilon}\max(|y_k|, a_k/r)`, where :math:`a_k/r` is the
magnitude at which the error test turns from absolute to relative: a single
relative step would be noise on the strain coordinates (docs/model.md §8).

A run that fails (step size underflow, non-finite state, divergence of the
beam) raises :class:`SimulationError` that says when and why and carries
the result up to that time.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np
import scipy.linalg

from samtb.common.errors import SimulationError, SimulationInterrupted
from samtb.model.loads import generalised_forces
from samtb.solve import kernels, radau
from samtb.model.equations import Model
from samtb.model.motion import ConstantSpeed, FreeHub, Motion, PDHub, Slew
from samtb.solve.control import SensorReader, call_controller, call_derivative, is_stateful
from samtb.solve.results import SimulationResult, SolverStats
from samtb.solve.statics import relative_rest_tangent, steady_state

__all__ = ["simulate_model", "SimulationError", "Tolerances", "steady_state", "response_scales", "STARTS",
           "initial_hub_speed", "default_start", "starting_state"]

#: scipy's steppers by name (scipy.integrate is imported by the scipy engine only: ~0.3 s of start-up)
_SOLVERS = ("Radau", "BDF")
#: The integration engines, the one list from which the case-file schema and the CLI build their choices.
ENGINES = ("auto", "compiled", "scipy")
#: The starting states of a run (:func:`starting_state`), the one list the case-file schema takes its choices from.
STARTS = ("steady", "rest")


@dataclass(frozen=True)
class Tolerances:
    """Error-control tolerances.

    ``rtol`` is relative. The absolute tolerances are per field: ``atol_slope``
    [rad] for slope and shear coefficients, ``atol_strain`` [-] for stretch
    coefficients, ``atol_angle`` [rad] for a free hub's angle; ``None`` (the
    default) scales them to the expected response (:func:`response_scales`),
    ``atol = rtol * fraction * scale``, so that a beam deflecting by 1e-4 m
    and one deflecting by 1 m are integrated to the same relative accuracy.
    Velocity tolerances are the position ones times ``rate`` [1/s] (``None``:
    the first natural frequency of the beam at rest, which makes a velocity
    error count as much as the displacement error it would cause).
    """

    rtol: float = 1e-6
    atol_slope: float | None = None
    atol_strain: float | None = None
    rate: float | None = None
    atol_angle: float | None = None
    fraction: float = 0.1


def response_scales(model: Model, motion: Motion, duration: float, static=None) -> tuple[float, float, float]:
    r"""Magnitudes of slope [rad] and strain [-] to expect, and the first natural frequency [rad/s].

    A linear static solve at rest, :math:`Kq = J(0)^T f`, under the largest inertial
    load of the motion: transverse :math:`\rho A\,|\ddot\theta|_{max}(r_0 + s)` and
    axial :math:`\rho A\,\dot\theta^2_{max}(r_0 + s)`. A free hub's acceleration is
    estimated from its torque and the rigid inertia. The frequency is the lowest of
    :math:`K\phi = \omega^2 M(0)\phi` over the slope coordinates. ``static``: :func:`_static_response` of the
    same arguments when the caller has it.
    """
    q, mass = _static_response(model, motion, duration) if static is None else static
    sl = model.slices
    slope = float(np.abs(model.phi_alpha @ q[sl["alpha"]]).max())
    strain = float(np.abs(model.phi_epsilon @ q[sl["epsilon"]]).max())
    a = sl["alpha"]
    evals = scipy.linalg.eigh(model.stiffness[a, a], mass[1:, 1:][a, a], eigvals_only=True, subset_by_index=[0, 0])
    omega1 = float(np.sqrt(max(evals[0], 0.0)))
    return slope, strain, omega1


def _static_response(model: Model, motion: Motion, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """The static response q of :func:`response_scales` and the mass matrix at rest."""
    n = model.n
    zero = np.zeros(n)
    mass, _ = model.mass_and_bias(zero, zero, 0.0)
    ts = np.linspace(0.0, duration, 401)
    if isinstance(motion, PDHub):
        speed, acc = _pd_scales(motion, ts, mass[0, 0])
    elif isinstance(motion, FreeHub):
        tau = np.abs([motion.torque(t) for t in ts])
        acc = tau.max() / mass[0, 0]
        speed = abs(motion.initial_speed) + np.trapezoid(tau, ts) / mass[0, 0]
    else:
        hub = np.array([motion(t) for t in ts])
        speed, acc = np.abs(hub[:, 1]).max(), np.abs(hub[:, 2]).max()
    kin = model.kinematics(zero, zero)
    m = model.node_mass.size
    x = kin.x[:m]
    load = model.node_mass * x
    force = kin.jy.T @ (acc * load) + kin.jx.T @ (speed**2 * load)
    full = np.zeros(n)
    full[: model.n_translational] = force
    k = model.stiffness
    if model.psi_root is not None:
        # a free hinge has a rigid mode (K singular): scale the tolerances as if a spring EI(0)/l held it
        k = k + (model.properties_at_nodes.bending_stiffness[0] / model.beam.length) * np.outer(
            model.psi_root, model.psi_root)
    if model.loads.active:
        full += _load_scale(model, motion, duration)
    return np.linalg.solve(k, full), mass


def _load_scale(model: Model, motion: Motion, duration: float) -> np.ndarray:
    """The largest |Q_q| of the loads at the undeformed state over the run (41 samples), per coordinate."""
    zero = np.zeros(model.n)
    kin = model.kinematics(zero, zero)
    out = np.zeros(model.n)
    for t in np.linspace(0.0, duration, 41):
        theta = motion.initial_angle if isinstance(motion, FreeHub) else motion(t)[0]
        terms = generalised_forces(model, zero, float(theta), float(t), kin)
        out = np.maximum(out, np.abs((terms.gravity + terms.explicit)[1:]))
    return out


def _pd_scales(motion: PDHub, ts: np.ndarray, inertia: float) -> tuple[float, float]:
    """Hub speed [rad/s] and acceleration [rad/s^2] to expect under a PD law: the reference's, or for a step
    the rigid second-order response (peak acceleration kp |D| / J, speed |D| sqrt(kp / J)), the
    acceleration bounded by torque_limit / J."""
    change = abs(motion.target - motion.initial_angle)
    if motion.slew_time > 0:
        rate = np.array([motion.reference(t)[1] for t in ts])
        speed, acc = np.abs(rate).max(), np.abs(np.diff(rate) / np.diff(ts)).max()
    else:
        speed, acc = change * np.sqrt(motion.kp / inertia), motion.kp * change / inertia
    return abs(motion.initial_speed) + speed, min(acc, motion.torque_limit / inertia)


def _dissipation_atol(model: Model, tol: Tolerances, q0, qd0, static) -> float:
    """Absolute tolerance [J] of the dissipated-energy state: ``rtol * fraction`` of the larger of the
    strain energy of the static response (``static``: :func:`_static_response`, as :func:`response_scales`
    takes it) and the elastic energy of the initial state (a free decay has no hub load), so that D is held to
    the relative accuracy of the motion."""
    q, mass = static
    k = model.stiffness
    e_ref = max(0.5 * q @ k @ q, 0.5 * q0 @ k @ q0 + 0.5 * qd0 @ mass[1:, 1:] @ qd0, 1e-30)
    return tol.rtol * tol.fraction * e_ref


def _work_atol(model: Model, motion: Motion, tol: Tolerances, q0, static) -> float:
    """Absolute tolerance [J] of the external-work state: ``rtol * fraction`` of the larger of the strain
    energy of the static response (``static``: :func:`_static_response`, loads included) and the work of the
    loads' hub moment over one radian."""
    q, _ = static
    k = model.stiffness
    zero = np.zeros(model.n)
    theta = motion.initial_angle if isinstance(motion, FreeHub) else motion(0.0)[0]
    hub = abs(float(generalised_forces(model, zero, float(theta), 0.0).explicit[0]))
    e_ref = max(0.5 * q @ k @ q, 0.5 * q0 @ k @ q0, hub, 1e-30)
    return tol.rtol * tol.fraction * e_ref


def _needs_scales(tol: Tolerances) -> bool:
    """Whether the absolute tolerances need :func:`response_scales` (some are not given)."""
    return tol.atol_slope is None or tol.atol_strain is None or tol.rate is None


def _atol_vector(model: Model, motion: Motion, duration: float, tol: Tolerances, static) -> np.ndarray:
    free = isinstance(motion, FreeHub)
    need = _needs_scales(tol)
    slope, strain, omega1 = response_scales(model, motion, duration, static) if need else (0.0, 0.0, 0.0)
    # floors: a motion without loads (constant speed from rest, zero torque) still gets sane tolerances
    a_slope = tol.atol_slope if tol.atol_slope is not None else tol.rtol * tol.fraction * max(slope, 1e-6)
    a_strain = tol.atol_strain if tol.atol_strain is not None else tol.rtol * tol.fraction * max(strain, 1e-9)
    rate = tol.rate if tol.rate is not None else max(omega1, 1.0 / duration)
    sl = model.slices
    a = np.empty(model.n)
    a[sl["alpha"]] = a_slope
    a[sl["epsilon"]] = a_strain
    if "condensed" in sl:
        a[sl["condensed"]] = a_slope
    if free:
        a = np.concatenate([[tol.atol_angle if tol.atol_angle is not None else a_slope], a])
    return np.concatenate([a, a * rate])


def initial_hub_speed(motion: Motion) -> float:
    r"""The hub speed :math:`\dot\theta(0)` [rad/s] a run starts with: a free hub's ``initial_speed``, else the
    speed the prescribed law gives at t = 0 (any callable ``motion(t) -> (theta, theta_dot, theta_ddot)``)."""
    if isinstance(motion, FreeHub):
        return float(motion.initial_speed)
    return float(motion(0.0)[1])


def initial_hub_angle(motion: Motion) -> float:
    r"""The hub angle :math:`\theta(0)` [rad] a run starts with: a free hub's ``initial_angle``, else the prescribed
    law's angle at t = 0 (where gravity acts: the loaded equilibrium depends on it)."""
    if isinstance(motion, FreeHub):
        return float(motion.initial_angle)
    return float(motion(0.0)[0])


def default_start(model: Model, motion: Motion) -> str:
    r"""The start a run takes when none is asked for: ``"steady"`` when the undeformed beam is not an
    equilibrium at the initial hub speed, else ``"rest"``.

    The test is the residual of the very equation :func:`starting_state` solves for ``"steady"``,
    :math:`h_q(0, 0, \dot\theta(0))` (:func:`samtb.solve.statics.relative_rest_tangent`), evaluated at the
    undeformed beam: exactly zero at zero speed (a spin-up, a slew, a free hub from rest: their results
    are those of the undeformed start, bit for bit), the centrifugal load at any other speed (a constant
    speed, a free hub with ``initial_speed``, a table whose :math:`\dot\theta(0) \ne 0`), so that a load
    added to that equation makes its runs start in equilibrium too. A :class:`ConstantSpeed` with
    ``steady_start=False`` starts at rest.
    """
    if isinstance(motion, ConstantSpeed) and not motion.steady_start:
        return "rest"
    residual = relative_rest_tangent(model, np.zeros(model.n), initial_hub_speed(motion))[0]
    if model.loads.active:   # gravity and the loads at t = 0 (docs/model.md §3.9)
        residual = residual - model.load_forces(np.zeros(model.n), initial_hub_angle(motion), 0.0)[1:]
    # a comparison, not `!= 0`: a model whose matrices overflow (NaN) starts at rest and fails where it always did
    return "steady" if np.any(np.abs(residual) > 0.0) else "rest"


def starting_state(model: Model, motion: Motion, start: str) -> tuple[np.ndarray, np.ndarray]:
    r"""Flexible coordinates and rates ``(q, q_dot)`` at t = 0 for ``start`` in :data:`STARTS`.

    ``"steady"``: the equilibrium of relative rest at the initial hub speed
    :math:`\Omega_0 = \dot\theta(0)` (:func:`initial_hub_speed`), :math:`h_q(q, 0, \Omega_0) = 0`
    (:func:`samtb.solve.statics.steady_state`), with :math:`\dot q = 0`: the stretched beam turning rigidly,
    as if it had always turned at :math:`\Omega_0`. ``"rest"``: the undeformed beam, :math:`q = \dot q = 0`.
    With loads (``model.loads``) it is the equilibrium under gravity and the loads at the start angle
    :math:`\theta(0)` and t = 0 as well (quasi-static at speed under gravity).
    The hub starts at its own initial angle and speed either way. This is the one place a run's
    equilibrium start is computed: a load that statics learns to balance belongs in that call.
    """
    if start not in STARTS:
        raise ValueError(f"start must be one of {STARTS}, got {start!r}")
    zero = np.zeros(model.n)
    if start == "rest":
        return zero, zero.copy()
    if model.loads.active:   # the equilibrium under gravity and the loads at the start angle and t = 0
        return steady_state(model, initial_hub_speed(motion), theta=initial_hub_angle(motion)), zero
    return steady_state(model, initial_hub_speed(motion)), zero


class _System:
    """First-order right-hand side (numpy path) that counts its evaluations."""

    def __init__(self, model: Model, motion: Motion, controller=None):
        self.model = model
        self.motion = motion
        self.free = isinstance(motion, FreeHub)
        self.n = model.n
        self.nfev = 0
        self.loaded = model.loads.active
        self.controller = controller
        self.sensors = SensorReader(model, motion) if controller is not None else None
        # a PID law integrates its error as the last state (not with a controller: it replaces the law)
        self.integral = controller is None and isinstance(motion, PDHub) and motion.integral
        # a StatefulController's state: the last m entries of the state vector (after everything else)
        self.stateful = controller is not None and is_stateful(controller)
        self.n_controller = (np.asarray(controller.initial_state, float).size if self.stateful else 0)
        if isinstance(motion, PDHub):
            self._moment_row = kernels.root_moment_row(model)

    def torque(self, t, y, sensors=None):
        """The free hub's torque [N m] at ``t`` in the state ``y``: the controller's, the PD law's, or torque(t).

        ``sensors``: the controller's sensors at (t, y) if already read."""
        n = self.n
        if self.controller is not None:
            state = y[y.size - self.n_controller :] if self.stateful else None
            return call_controller(self.controller, t, self.sensors(t, y) if sensors is None else sensors, state)
        if isinstance(self.motion, PDHub):
            z = y[-1] if self.integral else 0.0
            return self.motion.law(t, y[0], y[n + 1], z, self._moment_row @ y[1 : n + 1])
        return self.motion.torque(t)

    def __call__(self, t, y):
        self.nfev += 1
        n, model = self.n, self.model
        terms = forces = None
        if self.free:
            th_d = y[n + 1]
            q, qd = y[1 : n + 1], y[n + 2 : 2 * n + 2]
            if self.loaded:
                terms = generalised_forces(model, q, y[0], t)
                forces = terms.gravity + terms.explicit
            sensors = self.sensors(t, y) if self.controller is not None else None   # read once per evaluation
            thdd, qdd = model.accelerations_free(q, qd, th_d, self.torque(t, y, sensors), forces)
            out = [[th_d], qd, [thdd], qdd]
            if self.stateful:   # the controller's dynamics, appended last below
                controller_rate = call_derivative(self.controller, t, sensors, y[y.size - self.n_controller :])
        else:
            q, qd = y[:n], y[n : 2 * n]
            th, th_d, th_dd = self.motion(t)
            if self.loaded:
                terms = generalised_forces(model, q, th, t)
                forces = terms.gravity + terms.explicit
            qdd, _ = model.accelerations_prescribed(q, qd, th_d, th_dd, forces)
            out = [qd, qdd]
        if model.damped:
            out.append([model.dissipation_rate(qd)])
        if self.loaded:   # the external work W (docs/model.md §3.9): Q_explicit . v + dV/dt
            out.append([terms.explicit[0] * th_d + terms.explicit[1:] @ qd + terms.potential_rate])
        if self.integral:  # last: the integral of the PID error
            out.append([self.motion.reference(t)[0] - y[0]])
        if self.stateful:  # last: a StatefulController's state
            out.append(controller_rate)
        return np.concatenate(out)


def _hub_history(motion: Motion, t: np.ndarray, args: kernels.KernelArgs, ns=kernels) -> np.ndarray:
    """The hub motion at the output times as :func:`samtb.solve.kernels.outputs` takes it.

    A law the kernel knows is evaluated compiled (:func:`samtb.solve.kernels.hub_history`), any
    other by the motion object; both evaluate the laws of :mod:`samtb.model.motion`.
    """
    if args.law.kind != kernels.NO_LAW:
        return _kernel(ns, "hub_history")(args, t)
    if args.free:
        return np.array([float(motion.torque(ti)) for ti in t], dtype=float).reshape(t.size, 1)
    return np.array([motion(ti) for ti in t], dtype=float).reshape(t.size, 3)


def _kernel(ns, name):
    """``name`` from the kernels module or from an interpreted namespace of it (:mod:`samtb.solve.interpreted`)."""
    return ns[name] if isinstance(ns, dict) else getattr(ns, name)


def _outputs(model: Model, motion: Motion, t: np.ndarray, states: np.ndarray, *,
             args: kernels.KernelArgs | None = None, system: "_System | None" = None, ns=kernels) -> dict:
    """Derived histories at the output times, for both engines: :func:`samtb.solve.kernels.outputs`.

    ``args``: the kernel record the compiled engine integrated with (default: packed here, for any
    motion).
    """
    if args is None:
        args = kernels.pack(model, motion, strict=False)
    t = np.ascontiguousarray(t, dtype=float)
    states = np.ascontiguousarray(states, dtype=float)
    if system is not None and system.controller is not None:   # the controller's torque, from the samples
        drive = np.array([system.torque(ti, yi) for ti, yi in zip(t, states)], dtype=float).reshape(t.size, 1)
    else:
        drive = _hub_history(motion, t, args, ns)
    table = _kernel(ns, "outputs")(args, kernels.pack_outputs(model), t, states, drive)
    out = {name: table[:, k].copy() for k, name in enumerate(kernels.OUTPUT_COLUMNS)}
    n = model.n
    off = 1 if args.free else 0
    out["q"] = states[:, off : off + n].copy()
    out["q_dot"] = states[:, 2 * off + n : 2 * off + 2 * n].copy()
    return out


@dataclass(frozen=True, eq=False)
class IntegrationSetup:
    """One integration as both engines run it: the system, its initial state and the error control.

    ``atol`` and ``jac_scale`` are per state component; ``jac_scale`` is the step floor of the
    difference Jacobian (:func:`samtb.solve.radau.difference_jacobian`), ``atol / rtol``.
    """

    system: _System
    y0: np.ndarray
    duration: float
    t_eval: np.ndarray
    rtol: float
    atol: np.ndarray
    jac_scale: np.ndarray
    max_step: float
    max_slope: float
    method: str
    progress: Callable[[float], None] | None = None

    @property
    def model(self) -> Model:
        return self.system.model

    @property
    def alpha_rows(self) -> slice:
        """The slope coefficients A in the state vector."""
        return slice(1, self.model.n_alpha + 1) if self.system.free else slice(0, self.model.n_alpha)


class _Outcome(NamedTuple):
    """What an engine hands back: the samples it filled, where it stopped and why, its counts."""

    samples: np.ndarray
    filled: int
    t_stop: float
    failure: str | None
    steps: int
    rhs_evaluations: int
    jacobian_evaluations: int
    lu_decompositions: int
    interrupted: bool = False     # stopped by KeyboardInterrupt (Ctrl-C, or SIGTERM made one by the CLI)
    compile_time: float = 0.0     # s spent compiling the compiled engine (0 when loaded from cache), not integrating


def output_times(duration: float, output_step: float) -> np.ndarray:
    """The output grid [s] of :func:`simulate_model`: the multiples of ``output_step`` up to ``duration``, and
    ``duration`` itself when it is not one of them (within 1e-12 of it counts as one)."""
    if not np.isfinite(duration) or duration <= 0:
        raise ValueError(f"duration must be a finite number > 0, got {duration!r}")
    if output_step is None or not np.isfinite(output_step) or output_step <= 0:
        raise ValueError(f"output_step must be a finite number > 0, got {output_step!r}")
    count = int(np.floor(duration / output_step + 1e-9)) + 1
    # k * step can round past the duration (35 x 0.01 s is 0.35000000000000003 > 0.35): the last time is then it
    t = np.minimum(np.arange(count) * output_step, duration)
    if t[-1] < duration - 1e-12 * duration:
        t = np.append(t, duration)
    return t


def simulate_model(
    model: Model,
    motion: Motion,
    duration: float,
    output_step: float | None = None,
    *,
    t_eval=None,
    tolerances: Tolerances = Tolerances(),
    method: str = "Radau",
    max_step: float = np.inf,
    initial_q=None,
    initial_q_dot=None,
    max_slope: float = np.pi,
    progress=None,
    metadata: dict | None = None,
    engine: str = "auto",
    start: str | None = None,
    controller=None,
    interpreted: bool = False,
) -> SimulationResult:
    """Integrate ``model`` under ``motion`` over ``[0, duration]`` s and sample every ``output_step`` s.

    Parameters
    ----------
    initial_q, initial_q_dot : arrays or None
        Flexible coordinates and rates at t = 0, given instead of ``start`` (what is not given is zero).
    start : one of :data:`STARTS`, {"steady", "rest"}, or None
        The initial state (:func:`starting_state`): ``"steady"`` the equilibrium of relative rest at the
        initial hub speed, ``"rest"`` the undeformed beam; ``None`` (default): :func:`default_start`,
        ``"steady"`` whenever the undeformed beam is not an equilibrium at the initial speed. The result's
        ``metadata["start"]`` records the start used (``"given"`` with ``initial_q``/``initial_q_dot``) and
        ``metadata["start_speed"]`` the initial hub speed [rad/s].
    max_step : float
        Largest step [s]; a :class:`~samtb.model.motion.Slew` bounds it further by its own
        :attr:`~samtb.model.motion.Slew.max_step` (a quarter of the profile's shortest phase).
    max_slope : float
        A run stops with :class:`SimulationError` when the slope angle anywhere
        exceeds this [rad]: the beam has folded over, the model diverged.
    progress : callable(t) or None
        Called with the time reached: after each accepted step (scipy engine), every 0.2 s of wall time
        while the compiled engine runs (in a thread, without the GIL) and once at the end.
        A KeyboardInterrupt during the integration (either engine) stops it after the current step and
        raises :class:`samtb.common.errors.SimulationInterrupted` carrying the result up to there.
    engine : one of :data:`ENGINES`, {"auto", "compiled", "scipy"}
        "compiled" runs the whole integration in numba (:mod:`samtb.solve.radau`, the same
        Radau IIA as scipy's); "scipy" steps :class:`scipy.integrate.Radau` from
        Python; "auto" takes the compiled engine when numba is installed and the
        hub motion is one the kernel knows (:func:`samtb.solve.kernels.supported`).
    controller : callable(t, sensors) -> torque [N m], a StatefulController, or None
        Drives a free hub (``motion`` a :class:`~samtb.model.motion.FreeHub` or
        :class:`~samtb.model.motion.PDHub`, whose law it then replaces) from Python at every right-hand-side
        evaluation (:mod:`samtb.solve.control`; the scipy engine). Raising or returning a non-finite torque
        stops the run with :class:`samtb.solve.control.ControllerError` naming the time. A
        :class:`samtb.solve.control.StatefulController` (``initial_state``, ``derivative``, ``torque``) has its
        state integrated as the last entries of the state vector.
    interpreted : bool
        With engine "scipy" only: run no numba code, the derived outputs by the kernels' Python source
        over the numpy assembly (:mod:`samtb.solve.interpreted`; equal to the compiled ones to round-off,
        ~1 s for 3001 samples): a first run that need not wait for numba's compilation.
    """
    if not np.isfinite(duration) or duration <= 0:
        raise ValueError(f"duration must be a finite number > 0, got {duration!r}")
    t_eval = output_times(duration, output_step) if t_eval is None else np.asarray(t_eval, float)
    if controller is not None:
        if not isinstance(motion, FreeHub):
            raise ValueError(f"a controller drives a free hub (FreeHub or PDHub motion), not {type(motion).__name__}")
        if not (callable(controller) or is_stateful(controller)):
            raise ValueError(f"controller must be callable as f(t, sensors) -> torque or a StatefulController "
                             f"(initial_state, derivative, torque), got {controller!r}")
        if engine == "compiled":
            raise ValueError("a Python controller runs on engine 'scipy' (or 'auto'), not 'compiled'")
    system = _System(model, motion, controller)
    n = model.n
    if initial_q is not None or initial_q_dot is not None:
        if start is not None:
            raise ValueError(f"give either start ({start!r}) or initial_q/initial_q_dot, not both")
        start = "given"
        q0 = np.zeros(n) if initial_q is None else np.asarray(initial_q, float)
        qd0 = np.zeros(n) if initial_q_dot is None else np.asarray(initial_q_dot, float)
    else:
        if start is None:
            start = default_start(model, motion)
        q0, qd0 = starting_state(model, motion, start)
    metadata = {**(metadata or {}), "start": start, "start_speed": initial_hub_speed(motion)}
    if system.free:
        y0 = np.concatenate([[motion.initial_angle], q0, [motion.initial_speed], qd0])
    else:
        y0 = np.concatenate([q0, qd0])
    if model.damped:
        y0 = np.append(y0, 0.0)
    if model.loads.active:
        y0 = np.append(y0, 0.0)       # the external work W [J]
    if system.integral:
        y0 = np.append(y0, 0.0)   # the integral of the PID error starts at 0 (the last state)
    if system.stateful:
        y0 = np.append(y0, np.asarray(controller.initial_state, float))
    if system.free:
        mass0, _ = model.mass_and_bias(q0, qd0, motion.initial_speed)
        d = 1.0 / np.sqrt(np.diag(mass0))
        if np.linalg.eigvalsh(d[:, None] * mass0 * d[None, :])[0] < 1e-10:   # Jacobi-scaled: unit diagonal
            raise ValueError(
                "the mass matrix of this free-hub system is singular: with hub radius 0, no hub inertia and no "
                "rotary inertia, the hub angle and the beam's root shear rotation are the same motion; give "
                "hub.moment_of_inertia > 0, hub.radius > 0 or model.rotary_inertia = true") from None
    if isinstance(motion, Slew):
        # a slew starts after a rest over which the adaptive step grows freely, and the bang-bang and
        # trapezoidal profiles jump in theta_ddot: bound the step by a quarter of the shortest phase
        # so that the error test samples every phase of the profile (none is stepped over)
        max_step = min(max_step, motion.max_step)
    # the static response under the motion's largest loads, which the tolerances scale by: formed once (each of
    # the three scales below took its own, 41 load evaluations each with loads)
    static = (_static_response(model, motion, duration)
              if _needs_scales(tolerances) or model.damped or model.loads.active else None)
    atol = _atol_vector(model, motion, duration, tolerances, static)
    if model.damped:
        atol = np.append(atol, _dissipation_atol(model, tolerances, q0, qd0, static))
    if model.loads.active:
        atol = np.append(atol, _work_atol(model, motion, tolerances, q0, static))
    if system.integral:   # z [rad s]: the angle's tolerance held over the run
        atol = np.append(atol, atol[0] * duration)
    if system.stateful:   # the controller's own scale, or the hub angle's
        scale = getattr(controller, "state_atol", None)
        atol = np.append(atol, np.broadcast_to(atol[0] if scale is None else np.asarray(scale, float),
                                               (system.n_controller,)))
    jac_scale = atol / tolerances.rtol
    if method not in _SOLVERS:
        raise ValueError(f"method must be one of {tuple(_SOLVERS)}, got {method!r}")
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    compiled_ok = method == "Radau" and kernels.HAVE_NUMBA and kernels.supported(motion) and controller is None
    if engine == "compiled" and not compiled_ok:
        raise ValueError("engine 'compiled' needs numba, method 'Radau' and a spin-up, constant-speed, slew, "
                         "constant-torque or pulse-torque hub; use engine 'auto' or 'scipy'")
    compiled = engine != "scipy" and compiled_ok
    if interpreted and compiled:
        raise ValueError("interpreted=True runs no compiled code: it needs engine 'scipy'")
    # the kernel record, packed once for the integration (compiled engine) and the derived outputs
    args = kernels.pack(model, motion, max_slope, strict=compiled)
    if controller is not None:   # outputs() must take the controller's torque, not a PD law's
        args = args._replace(law=kernels.HubLaw(kernels.NO_LAW))
    setup = IntegrationSetup(system=system, y0=y0, duration=float(duration), t_eval=t_eval, rtol=tolerances.rtol,
                             atol=atol, jac_scale=jac_scale, max_step=max_step, max_slope=max_slope, method=method,
                             progress=progress)
    start = _time.perf_counter()
    run = _run_compiled(setup, args) if compiled else _run_scipy(setup)
    wall = _time.perf_counter() - start - run.compile_time
    stats = SolverStats(
        method=f"{method} (compiled)" if compiled else method, steps=run.steps,
        rhs_evaluations=run.rhs_evaluations, jacobian_evaluations=run.jacobian_evaluations,
        lu_decompositions=run.lu_decompositions, wall_time=wall,
        status="failed" if run.failure or run.interrupted else "success",
        message=run.failure or ("interrupted" if run.interrupted else ""), compile_time=run.compile_time,
    )
    t_out = t_eval[: run.filled]
    ns = kernels
    if interpreted:   # no numba compilation: the same kernels run as Python (samtb.solve.interpreted)
        from samtb.solve.interpreted import interpreted_kernels

        ns = interpreted_kernels(model)
    out = _outputs(model, motion, t_out, run.samples[: run.filled], args=args, system=system, ns=ns)
    # the states after the motion's: [D] (damped), [W] (loaded), [z] (PID) (see the module docstring)
    d_col = 2 * (n + system.free)
    w_col = d_col + (1 if model.damped else 0)
    out["dissipated_energy"] = (run.samples[: run.filled, d_col].copy() if model.damped
                                else np.zeros(t_out.size))
    if model.loads.active:   # gravity's potential from the state, the external work from its own state
        states = np.ascontiguousarray(run.samples[: run.filled], dtype=float)
        drive = _hub_history(motion, np.ascontiguousarray(t_out, dtype=float), args, ns)
        out["potential_energy"] = _kernel(ns, "load_histories")(args, np.ascontiguousarray(t_out, dtype=float), states,
                                                         drive)
        out["external_work"] = run.samples[: run.filled, w_col].copy()
    result = SimulationResult(model=model, t=t_out, stats=stats, metadata=dict(metadata or {}), **out)
    if run.interrupted:
        raise SimulationInterrupted(f"simulation interrupted at t = {run.t_stop:.6g} s", run.t_stop, result)
    if run.failure is not None:
        raise SimulationError(f"simulation stopped at t = {run.t_stop:.6g} s: {run.failure}", run.t_stop, result)
    return result


def _divergence_message(slope: float, limit: float) -> str:
    return f"the beam diverged: slope angle reached {slope:.3g} rad (limit {limit:.3g})"


def _run_scipy(setup: IntegrationSetup) -> _Outcome:
    """Step scipy's solver from Python, sampling the dense output at ``setup.t_eval``."""
    system, model, t_eval, y0 = setup.system, setup.model, setup.t_eval, setup.y0
    njev = 0

    def jac(t, y):
        nonlocal njev
        njev += 1
        return radau.difference_jacobian(system, t, y, system(t, y), setup.jac_scale)

    import scipy.integrate

    solver = getattr(scipy.integrate, setup.method)(system, 0.0, y0, setup.duration, rtol=setup.rtol, atol=setup.atol, jac=jac,
                                    max_step=setup.max_step)
    samples = np.empty((t_eval.size, y0.size))
    filled = 0
    if t_eval[0] <= 0.0:
        samples[0] = y0
        filled = 1
    steps = 0
    failure = None
    interrupted = False
    alpha_rows = setup.alpha_rows
    while solver.status == "running":
        try:
            message = solver.step()
        except (np.linalg.LinAlgError, FloatingPointError, ValueError) as exc:
            failure = f"the equations could not be evaluated ({exc})"
            break
        except KeyboardInterrupt:   # the samples filled so far are those of the accepted steps
            interrupted = True
            break
        if solver.status == "failed":
            failure = message or "step size became too small"
            break
        steps += 1
        y = solver.y
        if not np.all(np.isfinite(y)):
            failure = "the state became non-finite"
            break
        slope = np.max(np.abs(model.phi_alpha @ y[alpha_rows]))
        if slope > setup.max_slope:
            failure = _divergence_message(slope, setup.max_slope)
            break
        try:
            stop = np.searchsorted(t_eval, solver.t, side="right")
            if stop > filled:
                samples[filled:stop] = solver.dense_output()(t_eval[filled:stop]).T
                filled = stop
            if setup.progress is not None:
                setup.progress(solver.t)
        except KeyboardInterrupt:
            interrupted = True
            break
    t_stop = float(t_eval[filled - 1]) if interrupted and filled else float(solver.t)
    return _Outcome(samples, filled, t_stop, failure, steps, system.nfev, njev, getattr(solver, "nlu", 0),
                    interrupted)


_COMPILED_FAILURES = {1: "step size became too small", 2: "the state became non-finite",
                      3: "the Newton iteration met a singular matrix"}


def _run_compiled(setup: IntegrationSetup, args: kernels.KernelArgs) -> _Outcome:
    """The whole integration in one compiled call (:mod:`samtb.solve.radau` over :mod:`samtb.solve.kernels`).

    The kernels are compiled (or loaded from numba's cache) first, timed apart (``compile_time``). The call
    then runs in a worker thread without the GIL while this thread reports progress every 0.2 s and
    takes a KeyboardInterrupt: it asks the core to stop after its current step (``radau`` control array)
    and returns what was computed, flagged ``interrupted``. The core takes the same steps whether it is
    watched or not, so a result is bit-identical to an unwatched run's.
    """
    import threading

    from samtb.solve import warm

    model = setup.model
    begin = _time.perf_counter()
    compiled_now = radau.prepare(kernels.rhs, kernels.check, args)
    # a load from numba's cache stays in the solver's time, as it always was; a compilation is reported apart
    compile_time = _time.perf_counter() - begin if compiled_now else 0.0
    if not warm.cache_warm():
        warm.mark_warm()   # the integrator is in numba's cache now: the next `samtb simulate` uses it
    control = np.zeros(radau.CONTROL_SIZE)
    box = {}

    def work():
        try:
            box["run"] = radau.radau_integrate(kernels.rhs, kernels.check, args, 0.0, setup.y0, setup.duration,
                                               setup.t_eval, setup.rtol, setup.atol, setup.jac_scale,
                                               setup.max_step, 0.0, control)
        except BaseException as exc:   # re-raised in the calling thread
            box["error"] = exc
        finally:
            done.set()

    # waiting on an Event, not on Thread.join: a join interrupted by KeyboardInterrupt can leave the
    # thread reported dead while it still runs (CPython 3.11)
    done = threading.Event()
    worker = threading.Thread(target=work, name="samtb-radau", daemon=True)
    worker.start()
    interrupted = False
    while not done.is_set():
        try:
            if not done.wait(0.2) and setup.progress is not None and not interrupted:
                setup.progress(float(control[radau.CONTROL_T]))
        except KeyboardInterrupt:
            interrupted = True
            control[radau.CONTROL_STOP] = 1.0   # the core ends after its current step (status 4)
    worker.join()
    if "error" in box:
        raise box["error"]
    run = box["run"]
    interrupted = interrupted and run.status == 4
    failure = None
    if run.status >= 10:
        last = run.samples[run.n_filled - 1] if run.n_filled else setup.y0
        # the stopping state itself is past the limit; the last sample is the last one kept
        slope = float(np.max(np.abs(model.phi_alpha @ last[setup.alpha_rows])))
        failure = _divergence_message(max(setup.max_slope, slope), setup.max_slope)
    elif run.status != 0 and not interrupted:
        failure = _COMPILED_FAILURES.get(run.status, f"the compiled integrator failed (status {run.status})")
    if setup.progress is not None and not interrupted:
        setup.progress(run.t_reached)
    t_stop = float(setup.t_eval[run.n_filled - 1]) if interrupted and run.n_filled else float(run.t_reached)
    return _Outcome(run.samples, int(run.n_filled), t_stop, failure, int(run.n_steps), int(run.n_fev),
                    int(run.n_jev), int(run.n_lu), interrupted, compile_time)
