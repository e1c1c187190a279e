r"""Coupled free vibration: the full planar SAMTB model linearised about a state of relative rest.

:func:`linearise` turns the equations of motion of a discretised time model
(:meth:`samtb.model.equations.Model.mass_and_bias`, hub speed held) into the gyroscopic
eigenproblem :math:`M\ddot x + G\dot x + Kx = 0` in bending and stretch, about the steady
stretched equilibrium (:func:`samtb.solve.statics.steady_state`) or the undeformed state;
:func:`coupled_modes` solves it. :class:`CoupledProblem` follows a model over hub speeds, and
:func:`mac_matrix` is the modal assurance criterion that compares its modes
(:mod:`samtb.analysis.campbell` tracks branches with it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from samtb.analysis.registry import REFERENCES
from samtb.analysis.shapes import symmetric_part
from samtb.common.errors import CaseError
from samtb.model.equations import Model, _integrands
from samtb.model.quadrature import gauss_on_prefix
from samtb.solve.statics import StaticError, loaded_rest_tangent, relative_rest_tangent, steady_state

__all__ = ["Linearisation", "steady_state_newton", "linearise", "CoupledModes", "coupled_modes", "mac_matrix",
           "CoupledProblem"]


@dataclass(frozen=True, eq=False)
class Linearisation:
    r"""The gyroscopic linearisation :math:`M\ddot x + G\dot x + Kx = 0` of a :class:`~samtb.model.equations.Model`.

    About ``q_ref`` at hub speed ``speed`` (held): ``mass`` =
    :math:`\mathcal M_{qq}(q_{ref})`, ``stiffness`` = :math:`\partial h_q/\partial q`
    (symmetric), ``gyroscopic`` = :math:`\partial h_q/\partial\dot q`
    (skew-symmetric). ``axial_mass``, ``transverse_mass`` and ``rotary_mass``
    split the kinetic energy of a relative velocity into
    :math:`\int\rho A\dot x_f^2`, :math:`\int\rho A\dot y_f^2` (floating-frame
    components) and :math:`\int\rho I\dot\psi^2`; they sum to ``mass``.
    ``residual`` is :math:`h_q(q_{ref}, 0, \Omega)` (zero at the steady state). ``hub_coupling`` is
    :math:`\mathcal M_{q\theta}(q_{ref})`, the flexible rows' coupling to the hub acceleration (the generalised
    force of a unit :math:`\ddot\theta` is its negative).
    ``damping`` is the damping matrix :math:`C = \partial^2R/\partial\dot q^2 = \eta K_0 + c\,gg^T`
    (``Model.damping``: ``K_0`` the material stiffness, :math:`c` a hinge damper, docs/model.md §3.10; the strains are linear in the coordinates, so
    it is the same about any reference; docs/model.md §3.7), zero without damping: the eigenproblem
    is then :math:`M\ddot x + (G + C)\dot x + Kx = 0`.
    """

    speed: float
    q_ref: np.ndarray
    reference: str
    mass: np.ndarray
    stiffness: np.ndarray
    gyroscopic: np.ndarray
    axial_mass: np.ndarray
    transverse_mass: np.ndarray
    rotary_mass: np.ndarray
    residual: np.ndarray
    damping: np.ndarray | None = None
    hub_coupling: np.ndarray | None = None

    @property
    def damped(self) -> bool:
        return self.damping is not None and bool(np.any(self.damping))


def steady_state_newton(model: Model, speed: float, q0=None, tol: float = 1e-13, max_iter: int = 30, *,
                        theta: float = 0.0) -> np.ndarray:
    """:func:`samtb.solve.statics.steady_state` (Newton with the analytic tangent), failing as a one-line ValueError.

    With loads (``model.loads``) the equilibrium under them at hub angle ``theta`` [rad] (docs/model.md §3.9)."""
    try:
        if model.loads.active:
            return steady_state(model, speed, q0=q0, tol=tol, max_iter=max_iter, theta=theta)
        return steady_state(model, speed, q0=q0, tol=tol, max_iter=max_iter)
    except StaticError as exc:
        raise ValueError(str(exc)) from None   # the command line reports it as one line


def linearise(model: Model, speed: float, q_ref=None, reference: str = "steady", *, theta: float = 0.0) -> Linearisation:
    r"""Linearise :meth:`Model.mass_and_bias` about a state of relative rest at hub speed ``speed`` (held).

    The equations :math:`\mathcal M_{qq}\ddot q + \mathcal M_{q\theta}\ddot\theta + h_q(q,\dot q,\dot\theta) = 0`
    with :math:`\dot\theta = \Omega`, :math:`\ddot\theta = 0`, perturbed about
    :math:`(q_{ref}, 0)`, give :math:`M\ddot x + G\dot x + Kx = 0` with
    :math:`M = \mathcal M_{qq}(q_{ref})` (the :math:`\partial\mathcal M/\partial q\,\ddot q`
    term vanishes at rest), :math:`K = \partial h_q/\partial q` (analytic, see
    :func:`_tangent`) and, from the Coriolis terms :math:`(-2\Omega\dot y, 2\Omega\dot x)`
    of the bias, :math:`G = 2\Omega\int\rho A(J_y^TJ_x - J_x^TJ_y)\,ds`; the
    convective terms are quadratic in :math:`\dot q` and drop out.

    ``reference`` "steady" (default) linearises about the steady stretched
    equilibrium :math:`q_s` (:func:`steady_state_newton`; ``q_ref`` may pass
    it in); "undeformed" about :math:`q = 0`, which keeps the centrifugal
    stiffening of the undeformed geometry and drops every O(:math:`\varepsilon_s`)
    change of geometry by the steady stretch: the linear model of Yoo & Shin
    (1998) and Hamza-Cherif & Houmat (2004).

    Gravity and external loads (``model.loads``, docs/model.md §3.9): the reference is the equilibrium
    under them at hub angle ``theta`` [rad] (the constant loads at t = 0) and ``K`` adds the load stiffness
    :math:`-\partial Q_q/\partial q` (:func:`samtb.model.loads.load_stiffness`): the geometric stiffness of
    gravity's pre-stress and, for a follower force, its non-symmetric circulatory part, which is kept
    (``K`` is then not symmetric). At speed under gravity the state is not a steady one (gravity turns
    in the floating frame): the linearisation is then the one frozen at the angle ``theta``.
    """
    if reference not in REFERENCES:
        raise CaseError("reference", reference, f"must be one of {REFERENCES}")
    speed = float(speed)
    if reference == "undeformed":
        q = np.zeros(model.n)
    else:
        q = steady_state_newton(model, speed, theta=theta) if q_ref is None else np.asarray(q_ref, float)
    loads = model.loads
    if loads.active:
        r, kt, kin, mass = loaded_rest_tangent(model, q, speed, theta, 0.0)
    else:
        r, kt, kin, mass = relative_rest_tangent(model, q, speed)
    circulatory = loads.active and loads.tip_force_frame == "follower" and any(loads.tip_force)
    nt, n = model.n_translational, model.n
    mw = model.node_mass
    jx, jy = kin.jx, kin.jy
    wjx, wjy = mw[:, None] * jx, mw[:, None] * jy
    g = np.zeros((n, n))
    g[:nt, :nt] = 2.0 * speed * (jy.T @ wjx - jx.T @ wjy)
    ax, tr = np.zeros((n, n)), np.zeros((n, n))
    ax[:nt, :nt] = jx.T @ wjx
    tr[:nt, :nt] = jy.T @ wjy
    rot = np.array(model.rot_mass, dtype=float)
    _add_point_mass_parts(model, q, speed, g, ax, tr, rot)
    return Linearisation(speed=speed, q_ref=q, reference=reference, mass=mass[1:, 1:],
                         stiffness=kt if circulatory else symmetric_part(kt),
                         gyroscopic=g, axial_mass=ax, transverse_mass=tr,
                         rotary_mass=rot, residual=r,
                         damping=(np.array(model.damping, dtype=float) if model.damped
                                  else np.zeros_like(model.stiffness)),
                         hub_coupling=np.array(mass[1:, 0], dtype=float))


def _add_point_mass_parts(model: Model, q: np.ndarray, speed: float, g, ax, tr, rot) -> None:
    r"""The point masses' share of :math:`G` and of the split mass, added in place (docs/model.md §3.8).

    As for a beam node: :math:`G \mathrel{+}= 2\Omega\,m(J_y^TJ_x - J_x^TJ_y)` with the Jacobians of the
    centres (:meth:`~samtb.model.equations.Model.point_mass_kinematics`), axial :math:`mJ_x^TJ_x`,
    transverse :math:`mJ_y^TJ_y` and rotary :math:`J\,\Psi_p^T\Psi_p`; their stiffness is in the tangent
    (:func:`samtb.solve.statics.relative_rest_tangent`).
    """
    if not model.point_masses:
        return
    p = model.point_mass_kinematics(q)
    mp = np.array([pm.mass for pm in model.point_masses], float)
    jp = np.array([pm.moment_of_inertia for pm in model.point_masses], float)
    wjx, wjy = mp[:, None] * p.jx, mp[:, None] * p.jy
    g += 2.0 * speed * (p.jy.T @ wjx - p.jx.T @ wjy)
    ax += p.jx.T @ wjx
    tr += p.jy.T @ wjy
    rot += model.point_mass_psi.T @ (jp[:, None] * model.point_mass_psi)


@dataclass(frozen=True)
class CoupledModes:
    r"""Gyroscopic modes at one speed: frequencies [rad/s] ascending, complex shapes (columns), participation.

    ``bending_participation`` is each mode's share of kinetic energy in transverse
    translation and section rotation, ``axial_participation`` the share in axial
    translation (floating frame); they sum to one. ``real_parts`` are the real
    parts of the eigenvalues: ~0 for a stable undamped system, > 0 for the
    divergence beyond the first axial frequency (whose frequency is then 0).
    With structural damping (``Linearisation.damping``) ``frequencies`` are the damped frequencies
    :math:`|\mathrm{Im}\,\lambda|`, ``natural_frequencies`` :math:`|\lambda|` and
    ``damping_ratios`` :math:`\zeta = -\mathrm{Re}\,\lambda/|\lambda|` (so
    :math:`\lambda = -\zeta\omega_n \pm i\omega_n\sqrt{1-\zeta^2}`); without damping the ratios are 0
    and the natural frequencies are the frequencies.
    """

    speed: float
    frequencies: np.ndarray
    vectors: np.ndarray
    bending_participation: np.ndarray
    axial_participation: np.ndarray
    real_parts: np.ndarray
    linearisation: Linearisation
    damping_ratios: np.ndarray | None = None
    natural_frequencies: np.ndarray | None = None


def coupled_modes(lin: Linearisation, count: int | None = None) -> CoupledModes:
    r"""Solve the gyroscopic QEP :math:`(\lambda^2M + \lambda G + K)x = 0` by its first-order form.

    With :math:`z = (x, \lambda x)`,
    :math:`\lambda z = \begin{pmatrix}0 & I\\ -M^{-1}K & -M^{-1}G\end{pmatrix}z`
    (``scipy.linalg.eig``). Eigenvalues come in pairs :math:`\pm i\omega`; the
    frequencies are :math:`|\mathrm{Im}\,\lambda|` of one of each pair.
    Shapes are normalised to unit modal mass :math:`x^HMx = 1`, with the
    largest coordinate real and positive.

    With structural damping the QEP is :math:`(\lambda^2M + \lambda(G + C) + K)x = 0`; the pairs are
    :math:`-\zeta\omega_n \pm i\omega_d`. A mode damped beyond critical (:math:`\zeta \ge 1`: two real
    negative eigenvalues, no oscillation, e.g. the stretch modes under a large retardation time) has no
    frequency and is not listed; asking for more modes than oscillate is an error naming ``count``.
    """
    m, k, g = lin.mass, lin.stiffness, lin.gyroscopic
    n = m.shape[0]
    every = count is None
    count = n if every else int(count)
    if not 1 <= count <= n:
        raise CaseError("count", count, f"must lie in 1..{n} (the number of generalised coordinates)")
    cho = scipy.linalg.cho_factor(m, check_finite=False)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -scipy.linalg.cho_solve(cho, k, check_finite=False)
    damped = lin.damped
    a[n:, n:] = -scipy.linalg.cho_solve(cho, g + lin.damping if damped else g, check_finite=False)
    lam, z = scipy.linalg.eig(a, check_finite=False)
    # one of each pair: the upper half-plane; a real (divergent) pair has Im = 0 exactly: keep Re >= 0
    keep = np.flatnonzero((lam.imag > 0) | ((lam.imag == 0) & (lam.real >= 0)))
    if damped and keep.size < count and every:
        count = keep.size
    elif damped and keep.size < count:
        raise CaseError("count", count, f"only {keep.size} modes oscillate (the others are damped beyond critical)")
    keep = keep[np.argsort(np.abs(lam[keep].imag), kind="stable")][:count]
    lam, x = lam[keep], z[:n, keep]
    x = x / np.sqrt(np.einsum("ij,ik,kj->j", x.conj(), m, x).real)[None, :]
    piv = np.argmax(np.abs(x), axis=0)
    cols = np.arange(x.shape[1])
    x = x * (np.abs(x[piv, cols]) / x[piv, cols])[None, :]
    e_ax = np.einsum("ij,ik,kj->j", x.conj(), lin.axial_mass, x).real
    e_tr = np.einsum("ij,ik,kj->j", x.conj(), lin.transverse_mass + lin.rotary_mass, x).real
    tot = e_ax + e_tr
    if damped:
        natural = np.abs(lam)
        ratios = -lam.real / natural
    else:
        natural, ratios = np.abs(lam.imag), np.zeros(lam.size)
    return CoupledModes(speed=lin.speed, frequencies=np.abs(lam.imag), vectors=x, bending_participation=e_tr / tot,
                        axial_participation=e_ax / tot, real_parts=lam.real, linearisation=lin,
                        damping_ratios=ratios, natural_frequencies=natural)


def mac_matrix(a: np.ndarray, b: np.ndarray, weight: np.ndarray | None = None) -> np.ndarray:
    r"""Modal assurance criterion :math:`|a_i^HWb_j|^2/((a_i^HWa_i)(b_j^HWb_j))` between the columns of ``a``, ``b``."""
    wa = a if weight is None else weight @ a
    wb = b if weight is None else weight @ b
    cross = a.conj().T @ wb
    na = np.einsum("ij,ij->j", a.conj(), wa).real
    nb = np.einsum("ij,ij->j", b.conj(), wb).real
    return np.abs(cross) ** 2 / np.outer(na, nb)


@dataclass(frozen=True, eq=False)
class CoupledProblem:
    """A :class:`~samtb.model.equations.Model` swept over hub speeds, the steady state warm-started from the last speed."""

    model: Model
    reference: str = "steady"

    def solve(self, speed: float, count: int | None = None, q0=None) -> CoupledModes:
        q = steady_state_newton(self.model, speed, q0) if self.reference == "steady" else None
        return coupled_modes(linearise(self.model, speed, q, self.reference), count)

    def sweep(self, speeds, count: int | None = None) -> list[CoupledModes]:
        out, q = [], None
        for w in np.atleast_1d(np.asarray(speeds, float)):
            if self.reference == "steady":
                q = steady_state_newton(self.model, w, q)
            out.append(coupled_modes(linearise(self.model, w, q, self.reference), count))
        return out

    def transverse_map(self, q_ref: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """(len(xi), n) linear map from a perturbation of the coordinates to the transverse displacement y(xi) [m]."""
        return _position_map(self.model, q_ref, xi)[1]


_PREFIX_CACHE: dict = {}


def _prefix_bases(model: Model, xi: np.ndarray):
    """Basis values on Gauss rules over every [0, xi_j] (cached per model and grid: they do not depend on speed)."""
    key = (id(model), xi.tobytes())
    hit = _PREFIX_CACHE.get(key)
    if hit is not None and hit[0] is model:
        return hit[1]
    pts, wts = gauss_on_prefix(xi, model.quadrature_points_for_shape)
    fa, _ = model.bases.alpha.evaluate(pts.ravel())
    fe, _ = model.bases.epsilon.evaluate(pts.ravel())
    value = (pts.shape, (model.beam.length * wts).ravel(), fa, fe)
    if len(_PREFIX_CACHE) > 32:
        _PREFIX_CACHE.clear()
    _PREFIX_CACHE[key] = (model, value)
    return value


def _position_map(model: Model, q: np.ndarray, xi: np.ndarray):
    """d(x, y)(xi)/dq at arbitrary ``xi`` (Gauss rule on each [0, xi]): two (len(xi), n) arrays [m]."""
    na, nt, n = model.n_alpha, model.n_translational, model.n
    shape, w, fa, fe = _prefix_bases(model, np.asarray(xi, float))
    alpha, eps = fa @ q[:na], fe @ q[na:nt]
    _, _, fxa, fxe, fya, fye, *_ = _integrands(model.kinematics_kind, alpha, eps)
    out = []
    for da, de in ((fxa, fxe), (fya, fye)):
        g = np.zeros((fa.shape[0], n))
        g[:, :na] = (w * da)[:, None] * fa
        g[:, na:nt] = (w * de)[:, None] * fe
        out.append(g.reshape(shape + (n,)).sum(axis=1))
    return out
