r"""Compiled (numba) right-hand side of the SAMTB equations of motion, and the derived outputs of both engines.

The equations of :meth:`samtb.model.equations.Model.mass_and_bias` — the mass
matrix :math:`\int\rho A\,L^TL\,ds` and bias :math:`\int\rho A\,L^Tb\,ds + Kq`
assembled from the cumulative-integration operator — written as one
compiled function (:func:`_assemble`), so that a compiled integrator (:mod:`samtb.solve.radau`)
can call it without returning to Python. The numpy method is the readable reference
and the source of the equations; :func:`_assemble` is its compiled twin, the same arithmetic
in explicit loops, and ``tests/solve/test_kernels.py`` holds both equal to round-off.

:func:`outputs` (torque, root loads, energies, ...) is the one implementation of the derived
histories: both engines of :mod:`samtb.solve.integrate` call it, with the hub motion sampled
at the output times by the caller.

Hub motions and torques known to the kernel (others use the numpy path for the integration):

* prescribed: spin-up (paper eq. 23), constant speed and the rest-to-rest slew (every profile);
* free hub: constant torque and the smooth sin^2 pulse;
* feedback: the PD/PID law of :class:`~samtb.model.motion.PDHub` (:func:`~samtb.model.motion.pd_law`,
  its reference :func:`~samtb.model.motion.pd_reference`), the torque computed from the state.

Their closed forms are the scalar functions of :mod:`samtb.model.motion`
(:func:`~samtb.model.motion.spin_up_law`, :func:`~samtb.model.motion.constant_speed_law`,
:func:`~samtb.model.motion.slew_law`, :func:`~samtb.model.motion.sine_pulse_law`), which the motion objects call and which are
compiled here: one source. numba's on-disk cache checks only the file of the cached function,
so after editing those laws, touch this file (or clear ``__pycache__``) to recompile the kernels.

``pack(model, motion)`` gathers a model and a motion into a :class:`KernelArgs` record, the
named fields the kernels read; the state layout is the one of :mod:`samtb.solve.integrate`
(prescribed ``[q, q_dot]``, free ``[theta, q, theta_dot, q_dot]``; a damped model appends the
dissipated energy, ``[..., D]``, :math:`\dot D = \dot q^TD\dot q` with the damping matrix
:math:`D = \eta K_\mathrm{material} + c\,gg^T`, docs/model.md §3.7, §3.10; a loaded model the external
work ``[..., W]`` (§3.9); a PID law appends the integral of its error last, ``[..., z]``,
:math:`\dot z = \theta_{ref} - \theta`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from samtb.model.equations import Model
from samtb.model.loads import FRAMES, TABLE_NAMES, psi_tip_row, table_factor
from samtb.model.motion import (ConstantSpeed, FreeHub, PDHub, Slew, SpinUp, _Constant, _SinePulse, constant_speed_law,
                                pd_law, sine_pulse_law, slew_law, spin_up_law)
from samtb.model.shaping import MAX_IMPULSES

try:  # numba is optional: without it samtb keeps its numpy/scipy path
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    HAVE_NUMBA = False

    def njit(*args, **kwargs):
        def wrap(f):
            return f
        return wrap if not (args and callable(args[0])) else args[0]

__all__ = ["HAVE_NUMBA", "supported", "pack", "pack_outputs", "hub_law", "rhs", "check", "mass_and_bias",
           "outputs", "embedded_residuals", "newmark", "hub_history", "compiled_cache_present", "KernelArgs",
           "OutputArgs", "HubLaw", "OUTPUT_COLUMNS"]

# Codes of the axial kinematics (Model.kinematics_kind); numba freezes module-level integers as constants.
EXACT, HYBRID, LINEAR = 0, 1, 2
KINEMATICS_CODES = {"exact": EXACT, "hybrid": HYBRID, "linear": LINEAR}

# Codes of the hub laws the kernel evaluates. NO_LAW: a motion only Python evaluates (the scipy
# engine); the record then serves :func:`outputs`, which takes the hub motion as samples.
NO_LAW, SPIN_UP, CONSTANT_SPEED, CONSTANT_TORQUE, SINE_PULSE, SLEW, PD = -1, 0, 1, 2, 3, 4, 5


class HubLaw(NamedTuple):
    """A hub law by code and its parameters (unused ones 0).

    ``SPIN_UP``: ``omega`` [rad/s], ``ramp_time`` [s]; ``CONSTANT_SPEED``: ``omega``, ``angle`` [rad];
    ``CONSTANT_TORQUE``: ``torque`` [N m]; ``SINE_PULSE``: ``torque`` (amplitude), ``pulse_duration`` [s];
    ``SLEW``: ``angle`` (the change Δ) [rad], ``slew_time`` [s], ``start_time`` [s], ``profile`` (the code of
    :data:`samtb.model.motion.SLEW_PROFILES`), ``accel_fraction`` [-] (the accelerating fraction as
    :func:`~samtb.model.motion.slew_law` takes it: 1/2 for bang-bang); a shaped slew adds ``impulses``
    (the shaper's impulse count, 0 unshaped), ``amplitudes`` and ``shifts`` [s] (the shaper's impulses, padded
    with zeros to :data:`samtb.model.shaping.MAX_IMPULSES`: a fixed-size tuple keeps one numba type).
    ``PD`` (:class:`~samtb.model.motion.PDHub`): the reference is ``ref_start`` [rad] + the slew by ``angle``
    over ``slew_time`` (0: a step) with ``profile``, ``accel_fraction`` and the impulses (one unit impulse
    unshaped); gains ``kp`` [N m/rad], ``kd`` [N m s/rad], ``ki`` [N m/(rad s)], ``torque_limit`` [N m] (inf:
    none), ``strain_gain`` [-].
    """

    kind: int
    omega: float = 0.0
    ramp_time: float = 0.0
    angle: float = 0.0
    torque: float = 0.0
    pulse_duration: float = 0.0
    slew_time: float = 0.0
    start_time: float = 0.0
    profile: int = 0
    accel_fraction: float = 0.0
    impulses: int = 0
    amplitudes: tuple = (0.0,) * MAX_IMPULSES
    shifts: tuple = (0.0,) * MAX_IMPULSES
    kp: float = 0.0                  # N m/rad
    kd: float = 0.0                  # N m s/rad
    ki: float = 0.0                  # N m/(rad s); != 0 appends the integral of the error to the state
    torque_limit: float = math.inf   # N m
    strain_gain: float = 0.0         # N m per N m of elastic root bending moment
    ref_start: float = 0.0           # rad, where the PD reference starts


_NONE1 = np.zeros(0)
_NONE2 = np.zeros((0, 2))


class KernelArgs(NamedTuple):
    """What the compiled kernels read, by name (a numba-typed record: one compilation per field types).

    Scalars are coerced to one Python type each (bool, int, float) so that every model has the same
    numba type. ``blocks`` (E, p, p) and ``weights`` (E, p) are the diagonal blocks and the element
    weights of the block lower-triangular cumulative operator (:func:`_cumulate`).
    """

    kinematics: int            # EXACT, HYBRID or LINEAR
    n_alpha: int
    n_epsilon: int
    n: int                     # flexible coordinates
    free: bool                 # state layout: free hub [theta, q, theta_dot, q_dot], else [q, q_dot]
    hub_radius: float          # r0 [m]
    hub_inertia: float         # J_h [kg m^2]
    rot_hub: float             # int rho I ds [kg m^2] (0 without rotary inertia)
    max_slope: float           # divergence limit of check() [rad]
    retardation_time: float    # Kelvin–Voigt eta [s]; > 0 appends the dissipated energy to the state
    law: HubLaw
    phi_alpha: np.ndarray
    phi_epsilon: np.ndarray
    blocks: np.ndarray
    weights: np.ndarray
    node_mass: np.ndarray
    stiffness: np.ndarray
    rot_mass: np.ndarray
    rot_coupling: np.ndarray
    # point masses (docs/model.md §3.8), empty without them: one entry (row) per point mass
    pm_mass: np.ndarray = np.zeros(0)          # (P,) m [kg]
    pm_inertia: np.ndarray = np.zeros(0)       # (P,) J about the centre [kg m^2]
    pm_offset: np.ndarray = np.zeros(0)        # (P,) d [m]
    pm_rows: np.ndarray = np.zeros((0, 0))     # (P, m) r(s_p) - r(0) = rows @ f [m]
    pm_psi: np.ndarray = np.zeros((0, 0))      # (P, n) psi(s_p) = pm_psi @ q [rad]
    # gravity and external loads (docs/model.md §3.9, samtb.model.loads); loaded appends the external work W [J]
    loaded: bool = False
    gravity: tuple = (0.0, 0.0)              # (gX, gY) [m/s^2], inertial frame
    tip_force: tuple = (0.0, 0.0)            # (F1, F2) [N] in the frame tip_frame
    tip_frame: int = 0                       # index in samtb.model.loads.FRAMES
    tip_moment: float = 0.0                  # [N m]
    distributed_force: tuple = (0.0, 0.0)    # (q1, q2) [N/m], floating frame
    node_x0: np.ndarray = _NONE1             # undeformed x of the nodes [m] (the gravity datum)
    node_length: np.ndarray = _NONE1         # w l of the nodes [m] (the distributed force)
    psi_tip: np.ndarray = _NONE1             # d psi(l)/dq (n,)
    load_tables: tuple = (_NONE2,) * 4       # (rows, 2) [t s, factor] of TABLE_NAMES; no rows: factor 1
    # constant damping matrix D [N m s, N s] of R = 1/2 qdot^T D qdot (eta K_material + hinge c g g^T,
    # docs/model.md §3.7, §3.10); (0, 0) undamped. A damped model appends the dissipated energy to the state.
    damping: np.ndarray = np.zeros((0, 0))
    root_moment_row: np.ndarray = np.zeros(0)   # (n,) EI(0) psi'(0) per q [N m]: the elastic root moment (PD law)


class OutputArgs(NamedTuple):
    """The model arrays only :func:`outputs` reads."""

    rot_nodes: np.ndarray       # rho I w l at the nodes (empty without rotary inertia)
    psi_map: np.ndarray
    psi_slope_root: np.ndarray
    ei0: float                  # EI at the root [N m^2]
    length: float               # l [m]
    hinge_stiffness: float = 0.0  # hinge spring k [N m/rad] (docs/model.md §3.10)
    psi_root: np.ndarray = np.zeros(0)  # psi(0) = psi_root @ q [rad]; empty for a clamped root


def compiled_cache_present() -> bool:
    """Whether numba's on-disk cache of the kernels exists (else the next compiled run compiles them first)."""
    from pathlib import Path

    cache = Path(__file__).with_name("__pycache__")
    return any(cache.glob("radau._radau_core-*.nbi")) and any(cache.glob("kernels.rhs-*.nbi"))


def supported(motion) -> bool:
    """Whether the compiled kernel knows this hub motion."""
    if isinstance(motion, (SpinUp, ConstantSpeed, Slew, PDHub)):
        return True
    if isinstance(motion, FreeHub):
        return isinstance(motion.torque, (_Constant, _SinePulse))
    return False


def hub_law(motion, *, strict: bool = True) -> HubLaw:
    """The :class:`HubLaw` of ``motion``; an unsupported motion raises ValueError, or is ``NO_LAW`` if not ``strict``."""
    if isinstance(motion, SpinUp):
        return HubLaw(SPIN_UP, omega=float(motion.omega), ramp_time=float(motion.ramp_time))
    if isinstance(motion, ConstantSpeed):
        return HubLaw(CONSTANT_SPEED, omega=float(motion.omega), angle=float(motion.angle))
    if isinstance(motion, Slew):
        shaping = {}
        if motion.shaper is not None:
            pad = (0.0,) * (MAX_IMPULSES - len(motion.shaper.amplitudes))
            shaping = dict(impulses=len(motion.shaper.amplitudes),
                           amplitudes=tuple(float(a) for a in motion.shaper.amplitudes) + pad,
                           shifts=tuple(float(d) for d in motion.shaper.times) + pad)
        return HubLaw(SLEW, angle=float(motion.angle), slew_time=float(motion.slew_time),
                      start_time=float(motion.start_time), profile=int(motion.code),
                      accel_fraction=float(motion.fraction), **shaping)
    if isinstance(motion, PDHub):
        amps, times = motion.impulses
        pad = (0.0,) * (MAX_IMPULSES - len(amps))
        return HubLaw(PD, angle=float(motion.target - motion.initial_angle), slew_time=float(motion.slew_time),
                      profile=int(motion.code), accel_fraction=float(motion.fraction), impulses=len(amps),
                      amplitudes=amps + pad, shifts=times + pad, kp=float(motion.kp), kd=float(motion.kd),
                      ki=float(motion.ki), torque_limit=float(motion.torque_limit),
                      strain_gain=float(motion.strain_gain), ref_start=float(motion.initial_angle))
    if isinstance(motion, FreeHub) and isinstance(motion.torque, _Constant):
        return HubLaw(CONSTANT_TORQUE, torque=float(motion.torque.value))
    if isinstance(motion, FreeHub) and isinstance(motion.torque, _SinePulse):
        return HubLaw(SINE_PULSE, torque=float(motion.torque.amplitude),
                      pulse_duration=float(motion.torque.duration))
    if strict:
        raise ValueError(f"the compiled kernel does not support the motion {motion!r}")
    return HubLaw(NO_LAW)


def pack(model: Model, motion, max_slope: float = math.pi, *, strict: bool = True) -> KernelArgs:
    """The kernel arguments of ``model`` under ``motion`` (``strict=False``: any motion, for :func:`outputs`)."""
    c = np.ascontiguousarray
    # The cumulative operator is block lower triangular: a dense product wastes (elements - 1)/elements
    # of its flops. Keep the diagonal blocks (E, p, p) and the element weights (E, p) instead.
    blocks, weights = model.cumulative_blocks
    loads = model.loads
    extra = {}
    if loads.active:
        extra = dict(loaded=True, gravity=tuple(loads.gravity), tip_force=tuple(loads.tip_force),
                     tip_frame=FRAMES.index(loads.tip_force_frame), tip_moment=float(loads.tip_moment),
                     distributed_force=tuple(loads.distributed_force),
                     node_x0=c(model.hub.radius + model.beam.length * model.quadrature.xi, dtype=float),
                     node_length=c(model.quadrature.weights * model.beam.length, dtype=float),
                     psi_tip=c(psi_tip_row(model), dtype=float),
                     load_tables=tuple(loads.table_array(name) for name in TABLE_NAMES))
    return KernelArgs(
        kinematics=KINEMATICS_CODES[model.kinematics_kind], n_alpha=int(model.n_alpha),
        n_epsilon=int(model.n_epsilon), n=int(model.n), free=isinstance(motion, FreeHub),
        hub_radius=float(model.hub.radius), hub_inertia=float(model.hub.moment_of_inertia),
        rot_hub=float(model.rot_hub), max_slope=float(max_slope),
        retardation_time=float(model.options.retardation_time), law=hub_law(motion, strict=strict),
        phi_alpha=c(model.phi_alpha), phi_epsilon=c(model.phi_epsilon), blocks=c(blocks), weights=c(weights),
        node_mass=c(model.node_mass), stiffness=c(model.stiffness), rot_mass=c(model.rot_mass),
        rot_coupling=c(model.rot_coupling), **extra,
        pm_mass=np.array([p.mass for p in model.point_masses], float),
        pm_inertia=np.array([p.moment_of_inertia for p in model.point_masses], float),
        pm_offset=np.array([p.offset for p in model.point_masses], float),
        pm_rows=c(model.point_mass_rows, dtype=float).reshape(len(model.point_masses), model.node_mass.size),
        pm_psi=c(model.point_mass_psi, dtype=float).reshape(len(model.point_masses), model.n),
        # a writable copy either way: numba types read-only arrays apart (one kernel type for every model)
        damping=np.array(model.damping, dtype=float, order="C") if model.damped else np.zeros((0, 0)),
        root_moment_row=c(root_moment_row(model)),
    )


def root_moment_row(model: Model) -> np.ndarray:
    """(n,) row r with the elastic root bending moment M_r = EI(0) psi'(0) = r @ q [N m] (as :func:`outputs`);
    at a hinge the moment its spring transmits, k psi(0) (docs/model.md §3.10)."""
    if model.psi_root is not None:
        return float(model.options.root.stiffness) * np.asarray(model.psi_root, float)
    ei0 = float(model.beam.properties(np.zeros(1)).bending_stiffness[0])
    return ei0 * np.asarray(model.psi_slope_root, float)


def pack_outputs(model: Model) -> OutputArgs:
    """The :class:`OutputArgs` of ``model``."""
    length = float(model.beam.length)
    if model.rot_hub:
        rot = model.beam.properties(model.quadrature.xi).rotary_inertia * model.quadrature.weights * length
    else:
        rot = np.zeros(0)
    ei0 = float(model.beam.properties(np.zeros(1)).bending_stiffness[0])
    c = np.ascontiguousarray
    hinge = {} if model.psi_root is None else dict(hinge_stiffness=float(model.root.stiffness),
                                                   psi_root=np.array(model.psi_root, dtype=float))
    return OutputArgs(rot_nodes=c(rot, dtype=float), psi_map=c(model.psi_map),
                      psi_slope_root=c(model.psi_slope_root), ei0=ei0, length=length, **hinge)


_spin_up = njit(cache=True)(spin_up_law)
_constant_speed = njit(cache=True)(constant_speed_law)
_sine_pulse = njit(cache=True)(sine_pulse_law)
_slew = njit(cache=True)(slew_law)
_table_factor = njit(cache=True)(table_factor)
_pd_law = njit(cache=True)(pd_law)


@njit(cache=True)
def _shaped_slew(law, t):
    """samtb.model.motion.shaped_slew_law compiled: the same sum, in the same order (bit for bit)."""
    th = thd = thdd = 0.0
    for i in range(law.impulses):
        x, xd, xdd = _slew(law.angle, law.slew_time, law.start_time + law.shifts[i], law.profile,
                           law.accel_fraction, t)
        th += law.amplitudes[i] * x
        thd += law.amplitudes[i] * xd
        thdd += law.amplitudes[i] * xdd
    return th, thd, thdd


@njit(cache=True)
def _prescribed(law, t):
    """(theta, theta_dot, theta_ddot) of a prescribed law at ``t``."""
    if law.kind == SPIN_UP:
        return _spin_up(law.omega, law.ramp_time, t)
    if law.kind == SLEW and law.impulses > 0:
        return _shaped_slew(law, t)
    if law.kind == SLEW:
        return _slew(law.angle, law.slew_time, law.start_time, law.profile, law.accel_fraction, t)
    return _constant_speed(law.omega, law.angle, t)


@njit(cache=True)
def _torque(law, t):
    """Torque [N m] of a free hub's law at ``t``."""
    if law.kind == CONSTANT_TORQUE:
        return law.torque
    return _sine_pulse(law.torque, law.pulse_duration, t)


@njit(cache=True)
def _pd_reference(law, t):
    """samtb.model.motion.pd_reference compiled: the same sum, in the same order (bit for bit)."""
    if law.slew_time == 0.0:
        return law.ref_start + law.angle, 0.0
    th = thd = 0.0
    for i in range(law.impulses):
        x, xd, _ = _slew(law.angle, law.slew_time, law.shifts[i], law.profile, law.accel_fraction, t)
        th += law.amplitudes[i] * x
        thd += law.amplitudes[i] * xd
    return law.ref_start + th, thd


@njit(cache=True)
def _pd_torque(args, t, y, q):
    """Torque [N m] of the PD law at ``t`` for the free-hub state ``y`` (its flexible coordinates ``q``):
    samtb.model.motion.PDHub.law compiled (the integral of the error is the last state when ki != 0)."""
    law = args.law
    n = args.n
    ref, ref_dot = _pd_reference(law, t)
    integral = y[y.size - 1] if law.ki != 0.0 else 0.0
    moment = 0.0
    for j in range(n):
        moment += args.root_moment_row[j] * q[j]
    return _pd_law(law.kp, law.kd, law.ki, law.torque_limit, law.strain_gain, ref - y[0], ref_dot - y[n + 1],
                   integral, moment)


@njit(cache=True)
def hub_history(args, t):
    """The hub motion at the times ``t`` as :func:`outputs` takes it: (theta, theta_dot, theta_ddot) rows
    for a prescribed motion, one torque column for a free hub."""
    if args.free:
        drive = np.empty((t.size, 1))
        for i in range(t.size):
            # a PD law's torque depends on the state: outputs() computes it there (0 here)
            drive[i, 0] = 0.0 if args.law.kind == PD else _torque(args.law, t[i])
        return drive
    drive = np.empty((t.size, 3))
    for i in range(t.size):
        th, thd, thdd = _prescribed(args.law, t[i])
        drive[i, 0] = th
        drive[i, 1] = thd
        drive[i, 2] = thdd
    return drive


@njit(cache=True)
def _cumulate(blocks, weights, g):
    """``cumulative @ g`` for the block lower-triangular operator of :mod:`samtb.model.quadrature`
    (a (p x p) @ (p x k) product per element: large enough for BLAS to pay), a new (E p + 1, k) array.

    Each element's product is written by BLAS straight into its rows of the result and the running
    integral of the elements before (kept in the last row) added in a loop, where a copy of the element's
    rows, the product and the sum were temporaries; the same arithmetic in the same order (bit for bit).
    """
    e, p = weights.shape
    k = g.shape[1]
    last = e * p
    out = np.empty((last + 1, k))
    for c in range(k):
        out[last, c] = 0.0                 # the running integral, kept in the last row
    for i in range(e):
        base = i * p
        np.dot(blocks[i], g[base : base + p], out[base : base + p])
        for r in range(p):
            for c in range(k):
                out[base + r, c] += out[last, c]
        offset = weights[i] @ g[base : base + p]     # this element's integral (BLAS, as before)
        for c in range(k):
            out[last, c] += offset[c]
    return out


@njit(cache=True, inline="always")
def _integrands(kind, a, e):
    """f_x, f_y of the theory's axial kinematics at one node and their first and second partial derivatives
    (fx, fy, fx_a, fx_e, fy_a, fy_e, fx_aa, fx_ae, fy_aa, fy_ae): the compiled twin of
    :func:`samtb.model.equations._integrands`, shared by every kernel that integrates along the beam."""
    if kind == EXACT:
        ca, sa = math.cos(a), math.sin(a)
        st = 1.0 + e
        return st * ca, st * sa, -st * sa, ca, st * ca, sa, -st * ca, -sa, -st * sa, ca
    if kind == HYBRID:
        return 1.0 + e - 0.5 * a * a, a, -a, 1.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0
    return 1.0 + e, a, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0


@njit(cache=True)
def _assemble(args, q, qd, theta_dot):
    """Mass matrix, bias and the kinematics they came from: (mass, h, x, y, jx, jy, xd, yd, xc, yc, tip).

    The compiled twin of :meth:`samtb.model.equations.Model.mass_and_bias` (the source: same
    equations, same order of the integrand columns; held equal by ``tests/solve/test_kernels.py``).
    """
    kind, na, ne, n = args.kinematics, args.n_alpha, args.n_epsilon, args.n
    pa, pe, mw, stiff = args.phi_alpha, args.phi_epsilon, args.node_mass, args.stiffness
    nt = na + ne
    m = pa.shape[0]
    k = 4 + 2 * nt
    g = np.empty((m, k))
    for i in range(m):
        a = 0.0
        e = 0.0
        ad = 0.0
        ed = 0.0
        for j in range(na):
            a += pa[i, j] * q[j]
            ad += pa[i, j] * qd[j]
        for j in range(ne):
            e += pe[i, j] * q[na + j]
            ed += pe[i, j] * qd[na + j]
        fx, fy, fxa, fxe, fya, fye, fxaa, fxae, fyaa, fyae = _integrands(kind, a, e)
        g[i, 0] = fx
        g[i, 1] = fy
        g[i, 2] = (fxaa * ad + 2.0 * fxae * ed) * ad
        g[i, 3] = (fyaa * ad + 2.0 * fyae * ed) * ad
        for j in range(na):
            g[i, 4 + j] = fxa * pa[i, j]
            g[i, 4 + nt + j] = fya * pa[i, j]
        for j in range(ne):
            g[i, 4 + na + j] = fxe * pe[i, j]
            g[i, 4 + nt + na + j] = fye * pe[i, j]
    ig = _cumulate(args.blocks, args.weights, g)
    r0 = args.hub_radius
    w = theta_dot
    x = np.empty(m)
    y = np.empty(m)
    xc = np.empty(m)
    yc = np.empty(m)
    xd = np.empty(m)
    yd = np.empty(m)
    jx = np.empty((m, nt))
    jy = np.empty((m, nt))
    for i in range(m):
        x[i] = r0 + ig[i, 0]
        y[i] = ig[i, 1]
        xc[i] = ig[i, 2]
        yc[i] = ig[i, 3]
        sx = 0.0
        sy = 0.0
        for j in range(nt):
            jx[i, j] = ig[i, 4 + j]
            jy[i, j] = ig[i, 4 + nt + j]
            sx += jx[i, j] * qd[j]
            sy += jy[i, j] * qd[j]
        xd[i] = sx
        yd[i] = sy
    mass = np.zeros((n + 1, n + 1))
    h = np.zeros(n + 1)
    m00 = args.hub_inertia + args.rot_hub
    h0 = 0.0
    for i in range(m):
        wi = mw[i]
        xi, yi = x[i], y[i]
        bx = xc[i] - 2.0 * w * yd[i] - w * w * xi
        by = yc[i] + 2.0 * w * xd[i] - w * w * yi
        m00 += wi * (xi * xi + yi * yi)
        h0 += wi * (xi * by - yi * bx)
        for a in range(nt):
            ja, ka = wi * jx[i, a], wi * jy[i, a]
            mass[0, 1 + a] += xi * ka - yi * ja
            h[1 + a] += bx * ja + by * ka
    # the flexible block sum_i w_i (jx_i jx_i^T + jy_i jy_i^T), summed over the nodes in the order the upper
    # triangle always was (bit for bit), but over full rows of fixed length into a work array: twice the
    # flops, yet 25-35 % less time at 8-10 modes (benchmarks/bench_rhs.py); the upper triangle is then
    # copied into both halves, so the matrix the Cholesky solve reads is exactly symmetric
    mqq = np.zeros((nt, nt))
    for i in range(m):
        wi = mw[i]
        for a in range(nt):
            ja, ka = wi * jx[i, a], wi * jy[i, a]
            for b in range(nt):
                mqq[a, b] += ja * jx[i, b] + ka * jy[i, b]
    mass[0, 0] = m00
    h[0] = h0
    for a in range(nt):
        mass[1 + a, 0] = mass[0, 1 + a]
        for b in range(a, nt):
            mass[1 + a, 1 + b] = mqq[a, b]
            mass[1 + b, 1 + a] = mqq[a, b]
    if args.rot_hub != 0.0:
        mass[1:, 1:] += args.rot_mass
        mass[0, 1:] += args.rot_coupling
        mass[1:, 0] += args.rot_coupling
    damp = args.damping
    damped = damp.shape[0] != 0
    for a in range(n):
        s = 0.0
        for b in range(n):
            s += stiff[a, b] * q[b]
        h[1 + a] += s
        if damped:   # dR/dqdot, R = 1/2 qdot^T D qdot (docs/model.md §3.7, §3.10)
            sd = 0.0
            for b in range(n):
                sd += damp[a, b] * qd[b]
            h[1 + a] += sd
    _add_point_masses(args, q, qd, w, mass, h)
    tip = (r0 + ig[m, 0], ig[m, 1])
    return mass, h, x, y, jx, jy, xd, yd, xc, yc, tip


@njit(cache=True)
def _point_mass_kinematics(args, q, qd):
    """Compiled twin of :meth:`samtb.model.equations.Model.point_mass_kinematics` (one state):
    (x, y, jx, jy, xd, yd, xc, yc, psi, psi_dot) of the centres, jx and jy (P, n)."""
    kind, na, ne, n = args.kinematics, args.n_alpha, args.n_epsilon, args.n
    pa, pe, rows, prow = args.phi_alpha, args.phi_epsilon, args.pm_rows, args.pm_psi
    npm = args.pm_mass.size
    m = pa.shape[0]
    x = np.full(npm, args.hub_radius)
    y = np.zeros(npm)
    xc = np.zeros(npm)
    yc = np.zeros(npm)
    jx = np.zeros((npm, n))
    jy = np.zeros((npm, n))
    for i in range(m):
        a = 0.0
        e = 0.0
        ad = 0.0
        ed = 0.0
        for j in range(na):
            a += pa[i, j] * q[j]
            ad += pa[i, j] * qd[j]
        for j in range(ne):
            e += pe[i, j] * q[na + j]
            ed += pe[i, j] * qd[na + j]
        fx, fy, fxa, fxe, fya, fye, fxaa, fxae, fyaa, fyae = _integrands(kind, a, e)
        for p in range(npm):
            r = rows[p, i]
            if r == 0.0:     # a node beyond s_p
                continue
            x[p] += r * fx
            y[p] += r * fy
            xc[p] += r * (fxaa * ad + 2.0 * fxae * ed) * ad
            yc[p] += r * (fyaa * ad + 2.0 * fyae * ed) * ad
            for j in range(na):
                jx[p, j] += r * fxa * pa[i, j]
                jy[p, j] += r * fya * pa[i, j]
            for j in range(ne):
                jx[p, na + j] += r * fxe * pe[i, j]
                jy[p, na + j] += r * fye * pe[i, j]
    psi = np.zeros(npm)
    psid = np.zeros(npm)
    xd = np.zeros(npm)
    yd = np.zeros(npm)
    for p in range(npm):
        for j in range(n):
            psi[p] += prow[p, j] * q[j]
            psid[p] += prow[p, j] * qd[j]
        d = args.pm_offset[p]
        co, si = math.cos(psi[p]), math.sin(psi[p])
        x[p] += d * co
        y[p] += d * si
        xc[p] -= d * co * psid[p] * psid[p]
        yc[p] -= d * si * psid[p] * psid[p]
        for j in range(n):
            jx[p, j] -= d * si * prow[p, j]
            jy[p, j] += d * co * prow[p, j]
            xd[p] += jx[p, j] * qd[j]
            yd[p] += jy[p, j] * qd[j]
    return x, y, jx, jy, xd, yd, xc, yc, psi, psid


@njit(cache=True)
def _add_point_masses(args, q, qd, w, mass, h):
    """The point masses' terms of ``mass`` and ``h``, added in place: compiled twin of
    ``Model._add_point_masses`` (M += m L_c^T L_c + J (1, Psi)^T (1, Psi), h += m L_c^T b_c)."""
    npm = args.pm_mass.size
    if npm == 0:
        return
    n = args.n
    x, y, jx, jy, xd, yd, xc, yc, _, _ = _point_mass_kinematics(args, q, qd)
    prow = args.pm_psi
    for p in range(npm):
        mp, jp = args.pm_mass[p], args.pm_inertia[p]
        bx = xc[p] - 2.0 * w * yd[p] - w * w * x[p]
        by = yc[p] + 2.0 * w * xd[p] - w * w * y[p]
        mass[0, 0] += mp * (x[p] * x[p] + y[p] * y[p]) + jp
        h[0] += mp * (x[p] * by - y[p] * bx)
        for a in range(n):
            cpl = mp * (x[p] * jy[p, a] - y[p] * jx[p, a]) + jp * prow[p, a]
            mass[0, 1 + a] += cpl
            mass[1 + a, 0] += cpl
            h[1 + a] += mp * (bx * jx[p, a] + by * jy[p, a])
            for b in range(n):
                mass[1 + a, 1 + b] += mp * (jx[p, a] * jx[p, b] + jy[p, a] * jy[p, b]) + jp * prow[p, a] * prow[p, b]


@njit(cache=True)
def _point_mass_root_loads(args, q, qd, thd, thdd, qdd):
    r"""The point masses' inertial forces summed at the root: (sum m a_x, sum m a_y, moment about the root).

    :math:`a = J_c\ddot q + b_c + \ddot\theta(-y_c, x_c)` (floating components); the moment
    :math:`\sum m((x_c - r_0)a_y - y_ca_x) + J(\ddot\theta + \Psi_p\ddot q)` (docs/model.md §3.8).
    """
    npm = args.pm_mass.size
    fx = 0.0
    fy = 0.0
    mom = 0.0
    if npm == 0:
        return fx, fy, mom
    x, y, jx, jy, xd, yd, xc, yc, _, _ = _point_mass_kinematics(args, q, qd)
    for p in range(npm):
        ax = xc[p] - 2.0 * thd * yd[p] - thdd * y[p] - thd * thd * x[p]
        ay = yc[p] + 2.0 * thd * xd[p] + thdd * x[p] - thd * thd * y[p]
        psidd = 0.0
        for j in range(args.n):
            ax += jx[p, j] * qdd[j]
            ay += jy[p, j] * qdd[j]
            psidd += args.pm_psi[p, j] * qdd[j]
        mp = args.pm_mass[p]
        fx += mp * ax
        fy += mp * ay
        mom += mp * ((x[p] - args.hub_radius) * ay - y[p] * ax) + args.pm_inertia[p] * (thdd + psidd)
    return fx, fy, mom


@njit(cache=True)
def _spd_solve(a, b):
    """Solve a x = b for a symmetric positive definite ``a`` (Cholesky, explicit loops; n <= ~60): a new x."""
    x = b.copy()
    _spd_solve_inplace(a, 0, x, np.empty((b.size, b.size)))
    return x


@njit(cache=True)
def _spd_solve_inplace(a, off, v, c):
    """``v <- A^-1 v`` for the symmetric positive definite trailing block ``A = a[off:, off:]`` (read in
    place: no copy of the block), by its Cholesky factor ``A = C C^T`` built in the work array ``c``
    (at least v.size square). Forward and back substitution overwrite ``v`` (each entry is read before
    it is overwritten): the same arithmetic, in the same order, as a solve into new arrays. A block
    that is not positive definite (round-off) is solved by LU with pivoting."""
    n = v.size
    for j in range(n):
        s = a[off + j, off + j]
        for k in range(j):
            s -= c[j, k] * c[j, k]
        if not s > 0.0:
            v[:] = np.linalg.solve(np.ascontiguousarray(a[off:, off:]), v.copy())
            return
        d = math.sqrt(s)
        c[j, j] = d
        for i in range(j + 1, n):
            s = a[off + i, off + j]
            for k in range(j):
                s -= c[i, k] * c[j, k]
            c[i, j] = s / d
    for i in range(n):
        s = v[i]
        for k in range(i):
            s -= c[i, k] * v[k]
        v[i] = s / c[i, i]
    for i in range(n - 1, -1, -1):
        s = v[i]
        for k in range(i + 1, n):
            s -= c[k, i] * v[k]
        v[i] = s / c[i, i]


@njit(cache=True)
def mass_and_bias(args, q, qd, theta_dot):
    """Compiled twin of :meth:`samtb.model.equations.Model.mass_and_bias` (the source), for one state."""
    out = _assemble(args, q, qd, theta_dot)
    return out[0], out[1]


@njit(cache=True)
def _dissipation_rate(args, qd):
    """qdot^T D qdot [W], the rate of the dissipated energy (the last state of a damped model)."""
    damp = args.damping
    s = 0.0
    for a in range(args.n):
        r = 0.0
        for b in range(args.n):
            r += damp[a, b] * qd[b]
        s += qd[a] * r
    return s


@njit(cache=True)
def _tip_jacobian(args, q):
    """d(x, y)(l)/dq (2, n): the tip row of the cumulative integral (Model.tip_jacobian compiled)."""
    kind, na, ne, n = args.kinematics, args.n_alpha, args.n_epsilon, args.n
    pa, pe = args.phi_alpha, args.phi_epsilon
    e_count, p = args.weights.shape
    out = np.zeros((2, n))
    for i in range(pa.shape[0]):
        w = args.weights[i // p, i % p]
        a = 0.0
        e = 0.0
        for j in range(na):
            a += pa[i, j] * q[j]
        for j in range(ne):
            e += pe[i, j] * q[na + j]
        _, _, fxa, fxe, fya, fye, _, _, _, _ = _integrands(kind, a, e)
        for j in range(na):
            out[0, j] += w * fxa * pa[i, j]
            out[1, j] += w * fya * pa[i, j]
        for j in range(ne):
            out[0, na + j] += w * fxe * pe[i, j]
            out[1, na + j] += w * fye * pe[i, j]
    return out


@njit(cache=True)
def _external(args, t, theta, q, x, y, jx, jy, tip):
    """Compiled twin of :func:`samtb.model.loads.generalised_forces` (the source; docs/model.md §3.9):
    (gravity forces (n+1,), explicit-load forces (n+1,), resultant (Fx, Fy, M) on the beam about the root
    point, potential V [J], dV/dt at fixed state [W])."""
    n, nt = args.n, args.n_alpha + args.n_epsilon
    m = x.size
    tabs = args.load_tables
    fg, rg = _table_factor(tabs[0], t)
    ff, _ = _table_factor(tabs[1], t)
    fm, _ = _table_factor(tabs[2], t)
    fd, _ = _table_factor(tabs[3], t)
    c, s = math.cos(theta), math.sin(theta)
    r0 = args.hub_radius
    grav = np.zeros(n + 1)
    expl = np.zeros(n + 1)
    res = np.zeros(3)
    gx, gy = args.gravity
    gfx, gfy = c * gx + s * gy, -s * gx + c * gy
    mw = args.node_mass
    sx = 0.0
    sy = 0.0
    mom = 0.0
    v1 = 0.0
    for i in range(m):
        mx, my = mw[i] * gfx, mw[i] * gfy
        for a in range(nt):
            grav[1 + a] += jx[i, a] * mx + jy[i, a] * my
        grav[0] += x[i] * my - y[i] * mx
        v1 += -(x[i] * mx + y[i] * my) + gx * mw[i] * args.node_x0[i]
        sx += mx
        sy += my
        mom += (x[i] - r0) * my - y[i] * mx
    npm = args.pm_mass.size
    if npm != 0 and (gx != 0.0 or gy != 0.0):   # the point masses' centres (samtb.model.loads._point_mass_gravity)
        px, py, pjx, pjy, _, _, _, _, _, _ = _point_mass_kinematics(args, q, np.zeros(n))
        for p in range(npm):
            mx, my = args.pm_mass[p] * gfx, args.pm_mass[p] * gfy
            for a in range(n):
                grav[1 + a] += pjx[p, a] * mx + pjy[p, a] * my
            grav[0] += px[p] * my - py[p] * mx
            # the datum: the undeformed centre at theta = 0, x0 = r0 + s_p + d (s_p = the row's weights summed)
            x0 = r0 + args.pm_offset[p]
            for i in range(m):
                x0 += args.pm_rows[p, i]
            v1 += -(px[p] * mx + py[p] * my) + gx * args.pm_mass[p] * x0
            sx += mx
            sy += my
            mom += (px[p] - r0) * my - py[p] * mx
    for k in range(n + 1):
        grav[k] *= fg
    res[0] += fg * sx
    res[1] += fg * sy
    res[2] += fg * mom
    f1, f2 = ff * args.tip_force[0], ff * args.tip_force[1]
    moment = fm * args.tip_moment
    if f1 != 0.0 or f2 != 0.0 or moment != 0.0:
        jt = _tip_jacobian(args, q)
        prow = args.psi_tip
        if args.tip_frame == 0:        # inertial: F_f = R(theta)^T F
            ffx, ffy = c * f1 + s * f2, -s * f1 + c * f2
        elif args.tip_frame == 1:      # floating
            ffx, ffy = f1, f2
        else:                          # follower: F_f = R(psi(l)) F
            psi = 0.0
            for a in range(n):
                psi += prow[a] * q[a]
            cp, sp = math.cos(psi), math.sin(psi)
            ffx, ffy = cp * f1 - sp * f2, sp * f1 + cp * f2
        for a in range(n):
            expl[1 + a] += jt[0, a] * ffx + jt[1, a] * ffy + moment * prow[a]
        xl, yl = tip[0], tip[1]
        expl[0] += xl * ffy - yl * ffx + moment
        res[0] += ffx
        res[1] += ffy
        res[2] += (xl - r0) * ffy - yl * ffx + moment
    q1, q2 = fd * args.distributed_force[0], fd * args.distributed_force[1]
    if q1 != 0.0 or q2 != 0.0:
        wl = args.node_length
        sxw = 0.0
        syw = 0.0
        sw = 0.0
        for i in range(m):
            for a in range(nt):
                expl[1 + a] += (jx[i, a] * q1 + jy[i, a] * q2) * wl[i]
            sxw += x[i] * wl[i]
            syw += y[i] * wl[i]
            sw += wl[i]
        expl[0] += sxw * q2 - syw * q1
        res[0] += q1 * sw
        res[1] += q2 * sw
        res[2] += (sxw - r0 * sw) * q2 - syw * q1
    return grav, expl, res, fg * v1, rg * v1


@njit(cache=True)
def rhs(t, y, args):
    """First-order right-hand side dy/dt for the state layout of :mod:`samtb.solve.integrate`
    (a damped model carries the dissipated energy as its last state)."""
    n = args.n
    out = np.empty(y.size)
    damped = args.damping.shape[0] != 0
    if not args.free:
        q = y[:n].copy()
        qd = y[n : 2 * n].copy()
        th, thd, thdd = _prescribed(args.law, t)
        wrate = 0.0
        if args.loaded:
            mass, h, wrate = _load_bias(args, t, th, q, qd, thd)
        else:
            mass, h = mass_and_bias(args, q, qd, thd)
        qdd = out[n : 2 * n]            # the right-hand side, solved in place (no temporaries)
        for a in range(n):
            out[a] = qd[a]
            qdd[a] = -h[1 + a] - mass[1 + a, 0] * thdd
        _spd_solve_inplace(mass, 1, qdd, np.empty((n, n)))
        if damped:
            out[2 * n] = _dissipation_rate(args, qd)
        if args.loaded:
            out[y.size - 1] = wrate
        return out
    q = y[1 : n + 1].copy()
    thd = y[n + 1]
    qd = y[n + 2 : 2 * n + 2].copy()
    tau = _pd_torque(args, t, y, q) if args.law.kind == PD else _torque(args.law, t)
    wrate = 0.0
    if args.loaded:
        mass, h, wrate = _load_bias(args, t, y[0], q, qd, thd)
    else:
        mass, h = mass_and_bias(args, q, qd, thd)
    acc = out[n + 1 : 2 * n + 2]     # the right-hand side, solved in place (no temporaries)
    out[0] = thd
    for a in range(n + 1):
        acc[a] = -h[a]
    acc[0] += tau
    for a in range(n):
        out[1 + a] = qd[a]
    _spd_solve_inplace(mass, 0, acc, np.empty((n + 1, n + 1)))
    if damped:
        out[2 * n + 2] = _dissipation_rate(args, qd)
    pid = args.law.kind == PD and args.law.ki != 0.0
    if args.loaded:   # [..., D, W, z]: the work before the PID integral
        out[y.size - 2 if pid else y.size - 1] = wrate
    if pid:
        out[y.size - 1] = _pd_reference(args.law, t)[0] - y[0]   # z' = theta_ref - theta
    return out


@njit(cache=True)
def _load_bias(args, t, theta, q, qd, theta_dot):
    """Mass matrix, h - Q of the loads (:func:`_external`) and the rate of the external work [W],
    Q_explicit . (theta_dot, q_dot) + dV/dt (docs/model.md §3.9). The loads stay out of
    :func:`_assemble`, whose arithmetic is the unloaded model's; they reuse its kinematics."""
    asm = _assemble(args, q, qd, theta_dot)
    grav, expl, _, _, vrate = _external(args, t, theta, q, asm[2], asm[3], asm[4], asm[5], asm[10])
    out = asm[1] - (grav + expl)
    w = expl[0] * theta_dot + vrate
    for a in range(args.n):
        w += expl[1 + a] * qd[a]
    return asm[0], out, w


@njit(cache=True)
def load_histories(args, t, states, drive):
    """Potential energy V [J] of gravity at the output times (docs/model.md §3.9), one column; the
    hub angle from the state (free hub) or from ``drive`` (prescribed, as :func:`hub_history`)."""
    n = args.n
    out = np.zeros(t.size)
    for i in range(t.size):
        y = states[i]
        if args.free:
            th, q, thd, qd = y[0], y[1 : n + 1].copy(), y[n + 1], y[n + 2 : 2 * n + 2].copy()
        else:
            q, qd = y[:n].copy(), y[n : 2 * n].copy()
            th, thd = drive[i, 0], drive[i, 1]
        asm = _assemble(args, q, qd, thd)
        out[i] = _external(args, t[i], th, q, asm[2], asm[3], asm[4], asm[5], asm[10])[3]
    return out


@njit(cache=True)
def check(t, y, args):
    """1 when the slope angle anywhere exceeds the limit (the beam has diverged), else 0."""
    start = 1 if args.free else 0
    alpha = args.phi_alpha @ np.ascontiguousarray(y[start : start + args.n_alpha])
    return 1 if np.max(np.abs(alpha)) > args.max_slope else 0


#: Columns of :func:`outputs`, in order (the derived histories of :mod:`samtb.solve.results`).
OUTPUT_COLUMNS = ("theta", "theta_dot", "theta_ddot", "u_tip", "v_tip", "torque", "root_axial_force",
                  "root_shear_force", "root_bending_moment", "root_bending_moment_elastic",
                  "kinetic_energy", "strain_energy", "angular_momentum")


@njit(cache=True)
def outputs(args, extra, t, states, drive):
    r"""Derived histories at the output times ``t`` from the sampled ``states`` (one row per time).

    The one implementation for both engines. ``args`` is a :class:`KernelArgs` (its hub law is not
    read: any motion), ``extra`` the :class:`OutputArgs`, ``drive`` the hub motion at ``t`` as
    :func:`hub_history` gives it (prescribed: theta, theta_dot, theta_ddot; free hub: the torque).

    The flexible accelerations follow from the equations of motion
    :math:`\mathcal M(\ddot\theta, \ddot q) + h = (\tau, 0)` (prescribed: :math:`\ddot q` and
    :math:`\tau`; free: :math:`\ddot\theta, \ddot q`); the inertial acceleration of the nodes,
    :math:`a = J\ddot q + b + \ddot\theta(-y, x)`, gives the root loads by force summation
    (the hub on the beam, about the root point, counter-clockwise; rotary inertia adds
    :math:`\int\rho I(\ddot\theta + \ddot\psi)ds` to the moment), :math:`EI(0)\psi'(0)` the
    elastic root moment (a hinged root: its spring moment :math:`k\psi(0)`, docs/model.md §3.10), :math:`\tfrac12 v^T\mathcal M v` and :math:`\tfrac12 q^TKq` the energies,
    :math:`(\mathcal M v)_0` the angular momentum. Columns in :data:`OUTPUT_COLUMNS`.
    """
    na, ne, n = args.n_alpha, args.n_epsilon, args.n
    nt = na + ne
    mw = args.node_mass
    stiff = args.stiffness
    rot_nodes = extra.rot_nodes
    r0 = args.hub_radius
    out = np.empty((t.size, len(OUTPUT_COLUMNS)))
    qdd = np.empty(n)                  # work arrays, allocated once for all samples
    acc = np.empty(n + 1)
    v = np.empty(n + 1)
    chol = np.empty((n + 1, n + 1))
    for i in range(t.size):
        y = states[i]
        if not args.free:
            q = y[:n].copy()
            qd = y[n : 2 * n].copy()
            th, thd, thdd = drive[i, 0], drive[i, 1], drive[i, 2]
            tau = 0.0
        else:
            th, q, thd, qd = y[0], y[1 : n + 1].copy(), y[n + 1], y[n + 2 : 2 * n + 2].copy()
            tau = _pd_torque(args, t[i], y, q) if args.law.kind == PD else drive[i, 0]
            thdd = 0.0
        mass, h, x, yy, jx, jy, xd, yd, xc, yc, tip = _assemble(args, q, qd, thd)
        ext = np.zeros(3)
        if args.loaded:   # the loads join the equations, and the root loads balance them too
            grav, expl, ext, _, _ = _external(args, t[i], th, q, x, yy, jx, jy, tip)
            h = h - (grav + expl)
        # the accelerations: the SPD solve of the RHS (:func:`_spd_solve_inplace`), into work arrays
        if not args.free:
            for a in range(n):
                qdd[a] = -h[1 + a] - mass[1 + a, 0] * thdd
            _spd_solve_inplace(mass, 1, qdd, chol)
            tau = mass[0, 0] * thdd + h[0]
            for a in range(n):
                tau += mass[0, 1 + a] * qdd[a]
        else:
            for a in range(n + 1):
                acc[a] = -h[a]
            acc[0] += tau
            _spd_solve_inplace(mass, 0, acc, chol)
            thdd = acc[0]
            for a in range(n):
                qdd[a] = acc[1 + a]
        # the nodes' inertial accelerations a = J qdd + b + thdd (-y, x), summed at the root (one pass)
        sax = 0.0
        say = 0.0
        moment = 0.0
        for k in range(x.size):
            axk = xc[k] - 2.0 * thd * yd[k] - thdd * yy[k] - thd * thd * x[k]
            ayk = yc[k] + 2.0 * thd * xd[k] + thdd * x[k] - thd * thd * yy[k]
            for j in range(nt):
                axk += jx[k, j] * qdd[j]
                ayk += jy[k, j] * qdd[j]
            sax += axk * mw[k]
            say += ayk * mw[k]
            moment += ((x[k] - r0) * ayk - yy[k] * axk) * mw[k]
        if rot_nodes.size:
            moment += (thdd + extra.psi_map @ qdd) @ rot_nodes
        pfx, pfy, pmom = _point_mass_root_loads(args, q, qd, thd, thdd, qdd)
        moment += pmom
        # energies and angular momentum from v = (theta_dot, q_dot): 1/2 v^T M v, (M v)_0, 1/2 q^T K q
        v[0] = thd
        for a in range(n):
            v[1 + a] = qd[a]
        kinetic = 0.0
        mv0 = 0.0
        for a in range(n + 1):
            r = 0.0
            for b in range(n + 1):
                r += mass[a, b] * v[b]
            kinetic += v[a] * r
            if a == 0:
                mv0 = r
        strain = 0.0
        for a in range(n):
            r = 0.0
            for b in range(n):
                r += stiff[a, b] * q[b]
            strain += q[a] * r
        out[i, 0] = th
        out[i, 1] = thd
        out[i, 2] = thdd
        out[i, 3] = tip[0] - r0 - extra.length
        out[i, 4] = tip[1]
        out[i, 5] = tau
        out[i, 6] = -sax - pfx
        out[i, 7] = -say - pfy
        out[i, 8] = -moment
        if args.loaded:   # the loads' share (kept out of the unloaded arithmetic: -0.0 stays -0.0)
            out[i, 6] += ext[0]
            out[i, 7] += ext[1]
            out[i, 8] += ext[2]
        out[i, 9] = extra.ei0 * (extra.psi_slope_root @ q)
        if extra.psi_root.size:    # a hinge transmits its spring moment k psi(0) (docs/model.md §3.10)
            out[i, 9] = extra.hinge_stiffness * (extra.psi_root @ q)
        out[i, 10] = 0.5 * kinetic
        out[i, 11] = 0.5 * strain
        out[i, 12] = mv0
    return out


@njit(cache=True)
def _loaded_mass_and_bias(args, t, theta, q, qd, theta_dot):
    r"""Mass matrix and bias of the equations :math:`\mathcal M a + h = (\tau, 0)` with the loads moved into
    the bias, :math:`h - (Q_{grav} + Q_{expl})` (:func:`_external`) when the model has loads: the
    composition :func:`outputs` solves (a new h; the unloaded h is :func:`_assemble`'s own)."""
    mass, h, x, y, jx, jy, _, _, _, _, tip = _assemble(args, q, qd, theta_dot)
    if args.loaded:
        grav, expl, _, _, _ = _external(args, t, theta, q, x, y, jx, jy, tip)
        h = h - (grav + expl)
    return mass, h


@njit(cache=True)
def embedded_residuals(small, big, idx, t, theta, q, qd, theta_dot, theta_ddot):
    r"""Residual of the N'-model's flexible equations at the N-model's states, and the N'-mass blocks.

    The compiled twin of the numpy path of :func:`samtb.analysis.aposteriori.residual_check` (the source;
    ``tests/analysis/test_aposteriori_fast.py`` holds both equal to round-off). Per sample ``i`` (the rows of
    ``t``, ``theta``, ``q``, ``qd``, ``theta_dot``, ``theta_ddot``, the N-model's output states with the run's
    hub motion), the N-model's flexible accelerations with the run's hub acceleration,

    .. math::

        \mathcal M_{qq}\ddot q = -(h_q - Q_q) - \mathcal M_{q\theta}\ddot\theta,

    embedded in the N'-coordinates (``Q[idx] = q``, other entries zero: the hierarchical bases of
    :func:`samtb.analysis.aposteriori.embed`) and put into the N'-model's flexible rows,

    .. math::

        r = \mathcal M'_{q\theta}\ddot\theta + \mathcal M'_{qq}\ddot Q + h'_q - Q'_q,

    :math:`Q_q` the load forces (:func:`_external`; none without loads), :math:`h` with the damping force
    (:func:`_assemble`). ``small``, ``big``: :class:`KernelArgs` of the N- and N'-models (their hub laws are
    not read). Returns (r (S, n'), :math:`\mathcal M'_{qq}` (S, n', n')).
    """
    count = t.size
    n, nb = small.n, big.n
    res = np.empty((count, nb))
    blocks = np.empty((count, nb, nb))
    qdd = np.empty(n)                    # work arrays, allocated once for all samples
    chol = np.empty((n, n))
    big_q = np.zeros(nb)                 # the embedded state: the entries outside idx stay zero
    big_qd = np.zeros(nb)
    big_qdd = np.zeros(nb)
    for i in range(count):
        qi = q[i].copy()
        qdi = qd[i].copy()
        thdd = theta_ddot[i]
        mass, h = _loaded_mass_and_bias(small, t[i], theta[i], qi, qdi, theta_dot[i])
        for a in range(n):
            qdd[a] = -h[1 + a] - mass[1 + a, 0] * thdd
        _spd_solve_inplace(mass, 1, qdd, chol)
        for a in range(n):
            big_q[idx[a]] = qi[a]
            big_qd[idx[a]] = qdi[a]
            big_qdd[idx[a]] = qdd[a]
        mass, h = _loaded_mass_and_bias(big, t[i], theta[i], big_q, big_qd, theta_dot[i])
        for a in range(nb):
            s = 0.0
            for b in range(nb):
                s += mass[1 + a, 1 + b] * big_qdd[b]
                blocks[i, a, b] = mass[1 + a, 1 + b]
            res[i, a] = mass[1 + a, 0] * thdd + s + h[1 + a]
    return res, blocks


@njit(cache=True)
def newmark(mass, damping, stiffness, force, rate, t, x0, gamma, beta, substeps):
    r"""Newmark's method for :math:`M(t)\ddot x + D\dot x + K(t) x = f(t)` on the samples ``t`` from ``x0``,
    :math:`\dot x = \ddot x = 0` (:math:`\gamma`, :math:`\beta` its parameters; Newmark 1959, Hughes 1987 §9.1),
    ``substeps`` steps per sample interval.

    The compiled twin of :func:`samtb.analysis.aposteriori._perturbation_loop` (the source: the same steps, the
    interval's matrices formed once as there; ``tests/analysis/test_aposteriori_fast.py`` holds the two equal).
    Each step, at
    :math:`s = j/m` of the interval :math:`[t_{i-1}, t_i]` (length :math:`H`, step :math:`h = H/m`), solves

    .. math::

        \left(K + \frac{\gamma}{\beta h}D + \frac{M}{\beta h^2}\right)x_{new} = f
            + M\left(\frac{x}{\beta h^2} + \frac{\dot x}{\beta h} + \left(\frac{1}{2\beta} - 1\right)\ddot x\right)
            + D\left(\frac{\gamma}{\beta h}x + \left(\frac\gamma\beta - 1\right)\dot x
            + h\left(\frac{\gamma}{2\beta} - 1\right)\ddot x\right),

    :math:`M = (1-s)M_{i-1} + sM_i`, :math:`K` likewise, :math:`f` the cubic Hermite interpolant of the samples'
    ``force`` and ``rate`` (:math:`\dot f`) (LU with pivoting: :math:`K` need not be symmetric), and then
    :math:`\ddot x_{new} = c_m x_{new} - p` with the predictor
    :math:`p = x/(\beta h^2) + \dot x/(\beta h) + (1/(2\beta) - 1)\ddot x` as the source does. ``mass``,
    ``stiffness``: (S, n, n); ``damping`` (n, n), zeros when undamped; ``force``, ``rate`` (S, n). Returns x at
    the samples (S, n).
    """
    g, b = gamma, beta
    count, n = force.shape
    out = np.zeros((count, n))
    x = x0.copy()
    xd = np.zeros(n)
    xdd = np.zeros(n)
    out[0] = x
    for i in range(1, count):
        span = t[i] - t[i - 1]
        h = span / substeps
        c_m, c_v, c_a = 1.0 / (b * h * h), 1.0 / (b * h), 0.5 / b - 1.0
        # M and K linear over the interval, f the cubic Hermite of (f, rate) at both ends
        m0 = np.ascontiguousarray(mass[i - 1])
        dm = mass[i] - mass[i - 1]
        a0 = stiffness[i - 1] + c_m * m0 + g / (b * h) * damping
        da = stiffness[i] - stiffness[i - 1] + c_m * dm
        for j in range(1, substeps + 1):
            s = j / substeps
            f = ((1.0 + 2.0 * s) * (1.0 - s) ** 2 * force[i - 1] + s * (1.0 - s) ** 2 * (span * rate[i - 1])
                 + s * s * (3.0 - 2.0 * s) * force[i] - s * s * (1.0 - s) * (span * rate[i]))
            p = c_m * x + c_v * xd + c_a * xdd          # Newmark's predictor
            rhs = (f + np.ascontiguousarray(m0 + s * dm) @ p
                   + damping @ (g / (b * h) * x + (g / b - 1.0) * xd + h * (0.5 * g / b - 1.0) * xdd))
            x = np.linalg.solve(a0 + s * da, rhs)
            xdd_new = c_m * x - p
            xd = xd + h * ((1.0 - g) * xdd + g * xdd_new)
            xdd = xdd_new
        out[i] = x
    return out
