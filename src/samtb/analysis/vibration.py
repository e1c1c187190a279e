r"""Free vibration of the rotating beam: bending-only (chordwise, flapwise) and coupled chordwise problems.

Three linear eigenproblems are built on the beam description of the time model
(:class:`samtb.model.beam.Beam`, :class:`samtb.model.beam.Hub`) and on its shape families
and quadrature (:mod:`samtb.model.bases`, :mod:`samtb.model.quadrature`).

``bending`` -- chordwise (in-plane) bending only (paper §3, eqs. 28–34)
    The transverse displacement is the integral of the slope,
    :math:`w(s) = \int_0^s \alpha\,d\tau = \psi(s)A` with
    :math:`\psi = \int_0^s\Phi_\alpha` (the cumulative operator), and
    linearising about steady rotation :math:`\Omega` gives
    :math:`\tilde M\ddot A + \tilde K A = 0` with

    .. math::

        \tilde M = \int_0^l \rho A\,\psi^T\psi\,ds, \qquad
        \tilde K = \int_0^l EI\,\Phi_{\psi}'^T\Phi_{\psi}'\,ds
            + \int_0^l \kappa GA\,\Phi_\gamma^T\Phi_\gamma\,ds
            + \Omega^2\Big[\int_0^l \hat N\,\Phi_\alpha^T\Phi_\alpha\,ds
            - \int_0^l \rho A\,\psi^T\psi\,ds\Big],
        \qquad \hat N(s) = \int_s^l \rho A\,(R + \tau)\,d\tau

    (paper eqs. 29–30; the garbled shear term of eqs. 30/33 is replaced by the
    exact condensation below). The last term, the in-plane softening, is what
    makes this the *chordwise* problem: for a shear-free beam
    :math:`\omega_c^2 = \omega_f^2 - \Omega^2` exactly (MODEL.md §7).

``flapwise`` -- bending out of the plane of rotation
    The same without the softening term. With rotary inertia the section
    rotation :math:`\psi_r = \alpha - \gamma` carries
    :math:`T_r = \tfrac12\int\rho I\dot\psi_r^2\,ds` and, because the section turns
    about an axis normal to the spin axis, the centrifugal term
    :math:`-\tfrac12\Omega^2\int\rho I\psi_r^2\,ds` (the :math:`\rho I\Omega^2\psi`
    term of Banerjee 2001, *J. Sound Vib.* 247(1), 97–115). The classical
    rotating-beam tables (Wright et al. 1982; Banerjee 2000, 2001) are flapwise.

Timoshenko shear (both bending problems)
    :math:`U = \tfrac12\int EI\psi_r'^2 + \kappa GA\gamma^2\,ds` on the fields of
    the time model: the default basis discretises :math:`\psi_r` (zero at the
    root) and :math:`\alpha` (free at the root, so the clamp
    :math:`\psi_r(0) = 0` is exact while :math:`\gamma(0)` is free); the paper
    basis discretises :math:`\alpha` and :math:`\gamma` with eq. 8 sines (which
    force :math:`\gamma(0) = 0` and converge slowly, MODEL.md §8). The
    inertia-free coordinates are condensed exactly,
    :math:`K_A = K_{AA} - K_{AC}K_{CC}^{-1}K_{CA}` (MODEL.md §3); with rotary
    inertia they are dynamic and the eigenproblem is solved in (A, C). In
    dimensionless form the shear parameter is
    :math:`E_0I_0/(\kappa G_0A_0l^2) = (E/\kappa G)/S^2`, :math:`S = l/\sqrt{I_0/A_0}`
    (MODEL.md §6: the printed eq. 33 lacks it).

``coupled`` -- the full planar SAMTB model linearised about its steady state
    :func:`linearise` and :func:`coupled_modes`: a gyroscopic eigenproblem
    :math:`M\ddot x + G\dot x + Kx = 0` in bending and stretch.

Dimensionless variables (paper eq. 26; MODEL.md §6): :math:`\sigma = R/l`,
:math:`\lambda^2 = \rho_0A_0l^4\Omega^2/(E_0I_0)`, frequencies
:math:`\omega\sqrt{\rho_0A_0l^4/(E_0I_0)}`. A dimensionless case is solved as the
beam with :math:`\rho_0 = E_0 = l = A_0 = 1` and :math:`I_0 = 1/S^2` (or
:math:`I_0 = 1` for the shear-free bending problems, which depend only on the
ratios): :func:`dimensionless_system`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np
import scipy.linalg

from samtb.model.bases import field_bases
from samtb.model.beam import Beam, Hub
from samtb.model.materials import Polynomial
from samtb.model.equations import Model, ModelOptions, _integrands, build_model
from samtb.model.quadrature import AxialQuadrature, gauss_elements
from samtb.model.sections import TaperedSection
from samtb.solve.statics import StaticError, relative_rest_tangent, steady_state

__all__ = [
    "BendingProblem", "bending_problem", "BendingModes",
    "Linearisation", "linearise", "steady_state_newton", "CoupledModes", "coupled_modes", "CoupledProblem",
    "ModeSet", "DimensionlessSystem", "dimensionless_system", "CaseSystem", "case_system", "sweep",
    "FrequencyTable", "case_frequencies", "mac_matrix", "MODELS", "REFERENCES",
]

MODELS = ("bending", "coupled", "flapwise")
#: States a coupled model can be linearised about: the steady stretched equilibrium (consistent), or the
#: undeformed configuration (the convention of Yoo & Shin 1998 and Hamza-Cherif & Houmat 2004).
REFERENCES = ("steady", "undeformed")
Plane = Literal["chordwise", "flapwise"]
SHAPE_POINTS = 41


def _sym(a: np.ndarray) -> np.ndarray:
    return 0.5 * (a + a.T)


def _gauss_on_prefix(xi: np.ndarray, order: int):
    """Points and weights of a Gauss rule on each [0, xi_j]: (len(xi), order) arrays."""
    t, w = np.polynomial.legendre.leggauss(order)
    tau = 0.5 * (t + 1.0)
    return xi[:, None] * tau[None, :], 0.5 * xi[:, None] * w[None, :]


def _normalise_shapes(shapes: np.ndarray) -> np.ndarray:
    """Columns scaled to unit maximum modulus, sign (real part) such that the tip value is >= 0."""
    scale = np.max(np.abs(shapes), axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    out = shapes / scale
    tip = out[-1].real
    return out * np.where(tip < 0, -1.0, 1.0)


# ---------------------------------------------------------------------------------------------
# Bending-only problems (chordwise and flapwise)
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BendingModes:
    """Eigen-solution of a bending problem at one speed.

    ``eigenvalues`` are :math:`\\omega^2` [(rad/s)^2] ascending; ``frequencies``
    :math:`\\omega` [rad/s] (NaN where :math:`\\omega^2 < 0`: buckled by the
    softening); ``vectors`` the coordinates (columns, mass-normalised);
    ``shapes`` the transverse displacement at ``BendingProblem.xi_shape``
    (columns, unit maximum, tip >= 0).
    """

    speed: float
    eigenvalues: np.ndarray
    frequencies: np.ndarray
    vectors: np.ndarray
    shapes: np.ndarray


@dataclass(frozen=True, eq=False)
class BendingProblem:
    r""":math:`M\ddot x + (K_0 + \Omega^2K_2)x = 0` of a bending problem, split by the dependence on the speed.

    Coordinates ``x = [A]`` (shear condensed) or ``[A, C]`` (C dynamic: rotary
    inertia with shear). ``mass`` is positive definite, all three symmetric.
    """

    beam: Beam
    hub: Hub
    plane: str
    theory: str
    basis: str
    modes: int
    rotary_inertia: bool
    mass: np.ndarray
    stiffness: np.ndarray
    centrifugal: np.ndarray
    n_alpha: int
    shape_map: np.ndarray          # (len(xi_shape), n): transverse displacement [m per coordinate]
    xi_shape: np.ndarray

    @property
    def size(self) -> int:
        return self.mass.shape[0]

    def stiffness_at(self, speed: float) -> np.ndarray:
        return self.stiffness + speed * speed * self.centrifugal

    def solve(self, speed: float, count: int | None = None) -> BendingModes:
        """The lowest ``count`` eigenpairs at hub speed ``speed`` [rad/s] (paper eq. 34)."""
        k = self.stiffness_at(speed)
        n = self.size
        count = n if count is None else int(count)
        if not 1 <= count <= n:
            raise ValueError(f"modes = {count}: must lie in 1..{n} (the number of generalised coordinates)")
        try:
            # Solve the reciprocal problem M x = (1/omega^2) K x: K is well conditioned (orthonormal
            # slope derivatives) while the mass of the doubly integrated shapes is not (cond ~1e7 at 14
            # modes), so eigh(M, K) keeps omega^2 at round-off where eigh(K, M) loses ~cond(M) eps.
            mu, vec = scipy.linalg.eigh(self.mass, k, subset_by_index=(n - count, n - 1), check_finite=False)
            lam, vec = 1.0 / mu[::-1], vec[:, ::-1]
            vec = vec / np.sqrt(np.einsum("ij,ik,kj->j", vec, self.mass, vec))[None, :]
        except np.linalg.LinAlgError:       # K indefinite: some omega^2 < 0
            lam, vec = scipy.linalg.eigh(k, self.mass, subset_by_index=(0, count - 1), check_finite=False)
        freq = np.sqrt(np.where(lam >= 0.0, lam, np.nan))
        return BendingModes(float(speed), lam, freq, vec, _normalise_shapes(self.shape_map @ vec))

    def frequencies(self, speeds, count: int) -> np.ndarray:
        """(n_speeds, count) natural frequencies [rad/s] at hub speeds ``speeds`` [rad/s]."""
        speeds = np.atleast_1d(np.asarray(speeds, float))
        return np.array([self.solve(w, count).frequencies for w in speeds]).reshape(speeds.size, count)


def bending_problem(
    beam: Beam,
    hub: Hub = Hub(),
    *,
    plane: Plane = "chordwise",
    theory: str = "euler-bernoulli",
    modes: int = 10,
    basis: str = "default",
    rotary_inertia: bool = False,
    quadrature: AxialQuadrature | None = None,
    elements: int = 4,
    points: int | None = None,
) -> BendingProblem:
    r"""Assemble the bending problem of ``beam`` on ``hub`` (paper eqs. 28–30; see the module docstring).

    ``theory`` is "euler-bernoulli" or "timoshenko"; ``modes`` the basis size
    per field (as ``[model] modes``); ``basis`` "default" (polynomial) or
    "paper" (eq. 8 sines). The integrals use the composite Gauss rule of the
    time model (``elements`` x ``points``), and its cumulative operator gives
    :math:`\psi = \int_0^s\Phi_\alpha` and :math:`\hat N = \int_s^l\rho A(R+\tau)d\tau`.
    """
    if plane not in ("chordwise", "flapwise"):
        raise ValueError(f"plane must be 'chordwise' or 'flapwise', got {plane!r}")
    if theory not in ("euler-bernoulli", "timoshenko"):
        raise ValueError(f"theory = {theory!r}: the bending problems need 'euler-bernoulli' or 'timoshenko'")
    modes = int(modes)
    bases = field_bases(basis, theory, modes)
    if quadrature is None:
        quadrature = gauss_elements(elements, points if points is not None else max(12, modes + 8))
    xi, wq, cum = quadrature.xi, quadrature.weights, quadrature.cumulative
    length = beam.length
    props = beam.properties(xi)
    wl = wq * length
    m = xi.size

    pa, da = bases.alpha.evaluate(xi)              # slope alpha = w'
    na = pa.shape[1]
    w_a = length * (cum[:m] @ pa)                  # w = int_0^s alpha, (m, na) [m]
    zero = np.zeros((m, na))
    # section rotation psi_r, its derivative [1/m] and the shear angle on (A, C)
    if bases.condensed is None:                    # Euler-Bernoulli: psi_r = alpha, gamma = 0
        psi, dpsi, gam, nc = pa, da / length, zero, 0
    else:
        pc, dc = bases.condensed.evaluate(xi)
        nc = pc.shape[1]
        if bases.condensed_field == "psi":         # psi_r = Phi_c C, gamma = alpha - psi_r
            psi, dpsi, gam = np.hstack([zero, pc]), np.hstack([zero, dc / length]), np.hstack([pa, -pc])
        else:                                      # gamma = Phi_c C, psi_r = alpha - gamma
            psi, dpsi, gam = np.hstack([pa, -pc]), np.hstack([da, -dc]) / length, np.hstack([zero, pc])
    n_full = na + nc

    def gram(f, weight):
        return f.T @ ((wl * weight)[:, None] * f)

    k0 = gram(dpsi, props.bending_stiffness)
    if nc:
        k0 = k0 + gram(gam, props.shear_stiffness)
    # N(s) = int_s^l rho A (R + tau) dtau = int_0^l - int_0^s: both spectrally exact per element
    f_n = props.mass * (hub.radius + length * xi)
    n_hat = length * (wq @ f_n - cum[:m] @ f_n)
    mass_w = gram(w_a, props.mass)                 # int rho A w^T w
    k2 = np.zeros((n_full, n_full))
    k2[:na, :na] = gram(pa, n_hat)                 # int N w'^2: centrifugal stiffening
    if plane == "chordwise":
        k2[:na, :na] -= mass_w                     # -int rho A w^2: in-plane softening
    mass = np.zeros((n_full, n_full))
    mass[:na, :na] = mass_w
    if rotary_inertia:
        r = gram(psi, props.rotary_inertia)
        mass += r
        if plane == "flapwise":
            k2 -= r                                # -Omega^2 int rho I psi_r^2 (Banerjee 2001)

    if nc and not rotary_inertia:
        # C carries no inertia and no speed-dependent term: condense it exactly (Schur complement)
        kcc, kca = k0[na:, na:], k0[na:, :na]
        k0 = k0[:na, :na] - kca.T @ scipy.linalg.solve(kcc, kca, assume_a="pos")
        k2, mass = k2[:na, :na], mass[:na, :na]
    n_dyn = mass.shape[0]

    xs = np.linspace(0.0, 1.0, SHAPE_POINTS)
    pts, wts = _gauss_on_prefix(xs, max(24, 2 * modes + 8))
    ps, _ = bases.alpha.evaluate(pts.ravel())
    shape_map = np.zeros((xs.size, n_dyn))
    shape_map[:, :na] = length * np.einsum("jk,jki->ji", wts, ps.reshape(pts.shape + (na,)))
    arrays = dict(mass=_sym(mass), stiffness=_sym(k0), centrifugal=_sym(k2), shape_map=shape_map, xi_shape=xs)
    for a in arrays.values():
        a.setflags(write=False)
    return BendingProblem(beam=beam, hub=hub, plane=plane, theory=theory, basis=basis, modes=modes,
                          rotary_inertia=bool(rotary_inertia), n_alpha=na, **arrays)


# ---------------------------------------------------------------------------------------------
# Coupled chordwise problem: the full planar model linearised about its steady state
# ---------------------------------------------------------------------------------------------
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
    ``residual`` is :math:`h_q(q_{ref}, 0, \Omega)` (zero at the steady state).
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


def steady_state_newton(model: Model, speed: float, q0=None, tol: float = 1e-13, max_iter: int = 30) -> np.ndarray:
    """:func:`samtb.solve.statics.steady_state` (Newton with the analytic tangent), failing as a one-line ValueError."""
    try:
        return steady_state(model, speed, q0=q0, tol=tol, max_iter=max_iter)
    except StaticError as exc:
        raise ValueError(str(exc)) from None   # the command line reports it as one line


def linearise(model: Model, speed: float, q_ref=None, reference: str = "steady") -> Linearisation:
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
    """
    if reference not in REFERENCES:
        raise ValueError(f"reference must be one of {REFERENCES}, got {reference!r}")
    speed = float(speed)
    if reference == "undeformed":
        q = np.zeros(model.n)
    else:
        q = steady_state_newton(model, speed) if q_ref is None else np.asarray(q_ref, float)
    r, kt, kin, mass = relative_rest_tangent(model, q, speed)
    nt, n = model.n_translational, model.n
    mw = model.node_mass
    jx, jy = kin.jx, kin.jy
    wjx, wjy = mw[:, None] * jx, mw[:, None] * jy
    g = np.zeros((n, n))
    g[:nt, :nt] = 2.0 * speed * (jy.T @ wjx - jx.T @ wjy)
    ax, tr = np.zeros((n, n)), np.zeros((n, n))
    ax[:nt, :nt] = jx.T @ wjx
    tr[:nt, :nt] = jy.T @ wjy
    return Linearisation(speed=speed, q_ref=q, reference=reference, mass=mass[1:, 1:], stiffness=_sym(kt),
                         gyroscopic=g, axial_mass=ax, transverse_mass=tr,
                         rotary_mass=np.array(model.rot_mass, dtype=float), residual=r)


@dataclass(frozen=True)
class CoupledModes:
    """Gyroscopic modes at one speed: frequencies [rad/s] ascending, complex shapes (columns), participation.

    ``bending_participation`` is each mode's share of kinetic energy in transverse
    translation and section rotation, ``axial_participation`` the share in axial
    translation (floating frame); they sum to one. ``real_parts`` are the real
    parts of the eigenvalues: ~0 for a stable undamped system, > 0 for the
    divergence beyond the first axial frequency (whose frequency is then 0).
    """

    speed: float
    frequencies: np.ndarray
    vectors: np.ndarray
    bending_participation: np.ndarray
    axial_participation: np.ndarray
    real_parts: np.ndarray
    linearisation: Linearisation


def coupled_modes(lin: Linearisation, count: int | None = None) -> CoupledModes:
    r"""Solve the gyroscopic QEP :math:`(\lambda^2M + \lambda G + K)x = 0` by its first-order form.

    With :math:`z = (x, \lambda x)`,
    :math:`\lambda z = \begin{pmatrix}0 & I\\ -M^{-1}K & -M^{-1}G\end{pmatrix}z`
    (``scipy.linalg.eig``). Eigenvalues come in pairs :math:`\pm i\omega`; the
    frequencies are :math:`|\mathrm{Im}\,\lambda|` of one of each pair.
    Shapes are normalised to unit modal mass :math:`x^HMx = 1`, with the
    largest coordinate real and positive.
    """
    m, k, g = lin.mass, lin.stiffness, lin.gyroscopic
    n = m.shape[0]
    count = n if count is None else int(count)
    if not 1 <= count <= n:
        raise ValueError(f"modes = {count}: must lie in 1..{n} (the number of generalised coordinates)")
    cho = scipy.linalg.cho_factor(m, check_finite=False)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -scipy.linalg.cho_solve(cho, k, check_finite=False)
    a[n:, n:] = -scipy.linalg.cho_solve(cho, g, check_finite=False)
    lam, z = scipy.linalg.eig(a, check_finite=False)
    # one of each pair: the upper half-plane; a real (divergent) pair has Im = 0 exactly: keep Re >= 0
    keep = np.flatnonzero((lam.imag > 0) | ((lam.imag == 0) & (lam.real >= 0)))
    keep = keep[np.argsort(np.abs(lam[keep].imag), kind="stable")][:count]
    lam, x = lam[keep], z[:n, keep]
    x = x / np.sqrt(np.einsum("ij,ik,kj->j", x.conj(), m, x).real)[None, :]
    piv = np.argmax(np.abs(x), axis=0)
    cols = np.arange(x.shape[1])
    x = x * (np.abs(x[piv, cols]) / x[piv, cols])[None, :]
    e_ax = np.einsum("ij,ik,kj->j", x.conj(), lin.axial_mass, x).real
    e_tr = np.einsum("ij,ik,kj->j", x.conj(), lin.transverse_mass + lin.rotary_mass, x).real
    tot = e_ax + e_tr
    return CoupledModes(speed=lin.speed, frequencies=np.abs(lam.imag), vectors=x, bending_participation=e_tr / tot,
                        axial_participation=e_ax / tot, real_parts=lam.real, linearisation=lin)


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
    pts, wts = _gauss_on_prefix(xi, model.quadrature_points_for_shape)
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


# ---------------------------------------------------------------------------------------------
# Cases: dimensionless and dimensional; the common sweep
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DimensionlessSystem:
    r"""A dimensionless case as a beam: :math:`\rho_0 = E_0 = l = A_0 = 1`, :math:`I_0 = 1/S^2` (or 1).

    ``speed_scale`` turns :math:`\lambda` into this beam's hub speed
    (:math:`\Omega = \lambda\sqrt{I_0}`); ``frequency_scale`` turns its
    frequencies into dimensionless ones (:math:`\omega/\sqrt{I_0}`).
    """

    beam: Beam
    hub: Hub
    rotary_inertia: bool
    speed_scale: float
    frequency_scale: float


def dimensionless_system(d, theory: str, model: str = "bending") -> DimensionlessSystem:
    """Beam and hub of a ``[dimensionless]`` table (:class:`samtb.io.case.DimensionlessIn`).

    ``mass`` (a_i) multiplies A(xi)/A0 and ``stiffness`` (b_i) multiplies I(xi)/I0
    and EA; the taper cubes ``depth_ratio`` (the dimension in the plane of the
    bending analysed) and ``width_ratio`` enters linearly. The shear stiffness
    is ``E A / modulus_ratio`` (``modulus_ratio`` = E/(kappa G)) and the rotary
    inertia ``rho I``.
    """
    from samtb.io.case import _MISSING, CaseError

    shear = theory == "timoshenko"
    if d.slenderness is None:
        need = ("theory = 'timoshenko'" if shear else "the coupled model" if model == "coupled"
                else "rotary_inertia = true" if d.rotary_inertia else None)
        if need:
            raise CaseError("dimensionless.slenderness", _MISSING,
                            f"required by {need} (it sets the shear parameter, EA/EI and rho I/rho A)")
    if shear and d.modulus_ratio is None:
        raise CaseError("dimensionless.modulus_ratio", _MISSING, "required by theory = 'timoshenko' (E/(kappa G))")
    if not d.mass:
        raise CaseError("dimensionless.mass", list(d.mass), "needs at least one coefficient")
    if not d.stiffness:
        raise CaseError("dimensionless.stiffness", list(d.stiffness), "needs at least one coefficient")
    i0 = 1.0 / d.slenderness**2 if d.slenderness is not None else 1.0
    material = Polynomial(tuple(d.mass), tuple(d.stiffness), 1.0, 1.0, d.modulus_ratio or 2.6)
    beam = Beam(1.0, TaperedSection(1.0, i0, d.depth_ratio, d.width_ratio), material, shear_factor=1.0)
    probe = np.linspace(0.0, 1.0, 201)
    rho, e, _ = material.at(probe)
    if np.any(rho <= 0):
        raise CaseError("dimensionless.mass", list(d.mass), "the density polynomial must be > 0 on [0, 1]")
    if np.any(e <= 0):
        raise CaseError("dimensionless.stiffness", list(d.stiffness), "the modulus polynomial must be > 0 on [0, 1]")
    return DimensionlessSystem(beam, Hub(d.hub_radius), bool(d.rotary_inertia), float(np.sqrt(i0)),
                               float(1.0 / np.sqrt(i0)))


@dataclass(frozen=True)
class CaseSystem:
    """What a case gives a frequency analysis: beam, hub, options, scales and default speeds."""

    name: str
    beam: Beam
    hub: Hub
    options: ModelOptions
    rotary_inertia: bool
    dimensionless: bool
    speed_scale: float
    frequency_scale: float
    speeds: tuple


def case_system(case, model: str = "bending") -> CaseSystem:
    """Resolve a :class:`~samtb.io.case.Case` (dimensionless or dimensional) for a frequency analysis."""
    from samtb.io.case import CaseError

    if model not in MODELS:
        raise CaseError("--model", model, f"must be one of {MODELS}")
    opts = case.options
    if model != "coupled" and opts.theory not in ("euler-bernoulli", "timoshenko"):
        raise CaseError("model.theory", opts.theory, f"the {model} problem needs 'euler-bernoulli' or 'timoshenko'")
    if case.dimensionless is not None:
        d = case.dimensionless
        ds = dimensionless_system(d, opts.theory, model)
        return CaseSystem(case.name, ds.beam, ds.hub, opts, ds.rotary_inertia or opts.rotary_inertia, True,
                          ds.speed_scale, ds.frequency_scale, tuple(d.speeds))
    if case.beam is None:
        raise CaseError("beam", None, "a frequency analysis needs a [beam] or a [dimensionless] table")
    speeds = tuple(case.vibration.speeds) if case.vibration is not None else (0.0,)
    return CaseSystem(case.name, case.beam, case.hub, opts, opts.rotary_inertia, False, 1.0, 1.0, speeds)


def case_bending_problem(system: CaseSystem, model: str) -> BendingProblem:
    """The bending problem ("bending" = chordwise, or "flapwise") of a resolved case."""
    o = system.options
    return bending_problem(system.beam, system.hub, plane="flapwise" if model == "flapwise" else "chordwise",
                           theory=o.theory, modes=o.modes, basis=o.basis, rotary_inertia=system.rotary_inertia,
                           elements=o.elements, points=o.points)


def case_model(system: CaseSystem) -> Model:
    """The time model of a resolved case (for the coupled analysis)."""
    o = system.options
    opts = ModelOptions(theory=o.theory, modes=o.modes, basis=o.basis, rotary_inertia=system.rotary_inertia,
                        elements=o.elements, points=o.points, root_grading=o.root_grading)
    return build_model(system.beam, system.hub, opts)


@dataclass(frozen=True)
class ModeSet:
    """Modes at one speed in a form every model shares (physical units: rad/s).

    ``vectors`` (n, k) coordinates, ``weight`` (n, n) the mass matrix for MAC,
    ``shapes`` (k, SHAPE_POINTS) transverse displacement at ``xi`` (unit
    maximum, tip >= 0), ``bending_participation`` (coupled model only).
    """

    speed: float
    frequencies: np.ndarray
    vectors: np.ndarray
    weight: np.ndarray
    shapes: np.ndarray
    bending_participation: np.ndarray | None = None
    real_parts: np.ndarray | None = None


def _solver(system: CaseSystem, model: str, reference: str = "steady"):
    """A function hub speed [rad/s] -> ModeSet (warm-started for the coupled model), and the basis size."""
    xi = np.linspace(0.0, 1.0, SHAPE_POINTS)
    if model in ("bending", "flapwise"):
        prob = case_bending_problem(system, model)

        def solve(w, count, state=None):
            s = prob.solve(w, count)
            return ModeSet(float(w), s.frequencies, s.vectors, prob.mass, s.shapes.T), None

        return solve, prob.size
    cp = CoupledProblem(case_model(system), reference)
    mdl = cp.model

    def solve(w, count, state=None):
        q = steady_state_newton(mdl, w, state) if reference == "steady" else None
        s = coupled_modes(linearise(mdl, w, q, reference), count)
        v = cp.transverse_map(s.linearisation.q_ref, xi) @ s.vectors
        v = v * np.exp(-1j * np.angle(v[np.argmax(np.abs(v), axis=0), np.arange(v.shape[1])]))[None, :]
        shapes = _normalise_shapes(v.real).T
        return ModeSet(float(w), s.frequencies, s.vectors, s.linearisation.mass, shapes,
                       s.bending_participation, s.real_parts), q

    return solve, mdl.n


def sweep(system: CaseSystem, model: str, hub_speeds, count: int, reference: str = "steady") -> list[ModeSet]:
    """ModeSets of the lowest ``count`` modes at each hub speed [rad/s] (physical units)."""
    solve, size = _solver(system, model, reference)
    if not 1 <= count <= size:
        from samtb.io.case import CaseError

        raise CaseError("--modes", count, f"must lie in 1..{size} (the basis size; raise [model] modes for more)")
    out, state = [], None
    for w in np.atleast_1d(np.asarray(hub_speeds, float)):
        s, state = solve(w, count, state)
        out.append(s)
    return out


@dataclass(frozen=True)
class FrequencyTable:
    """Natural frequencies of a case over speeds, lowest first (sorted by frequency at each speed).

    ``speeds`` (n_speeds,) and ``frequencies`` (n_speeds, K) are dimensionless
    (lambda and omega sqrt(rho0 A0 l^4/(E0 I0))) when ``dimensionless`` is true,
    otherwise rad/s (``frequencies_hz`` gives Hz). ``bending_participation``
    (coupled model): each mode's bending share of kinetic energy. ``shapes``
    (n_speeds, K, len(xi)): transverse mode shapes (unit maximum, tip >= 0).
    """

    model: str
    theory: str
    speeds: np.ndarray
    frequencies: np.ndarray
    dimensionless: bool
    bending_participation: np.ndarray | None = None
    xi: np.ndarray | None = None
    shapes: np.ndarray | None = None
    basis_size: int = 0
    reference: str | None = None

    @property
    def units(self) -> str:
        return "dimensionless" if self.dimensionless else "rad/s"

    @property
    def frequencies_hz(self) -> np.ndarray | None:
        return None if self.dimensionless else self.frequencies / (2.0 * np.pi)

    @property
    def count(self) -> int:
        return self.frequencies.shape[1]

    @property
    def columns(self) -> list[str]:
        cols = ["speed", "mode", "frequency"]
        if not self.dimensionless:
            cols.append("frequency_hz")
        if self.bending_participation is not None:
            cols.append("bending_participation")
        return cols

    def rows(self):
        """CSV rows in the order of :attr:`columns`; mode = 1..K, lowest first."""
        for i, s in enumerate(self.speeds):
            for j in range(self.count):
                row = [float(s), j + 1, float(self.frequencies[i, j])]
                if not self.dimensionless:
                    row.append(float(self.frequencies[i, j] / (2.0 * np.pi)))
                if self.bending_participation is not None:
                    row.append(float(self.bending_participation[i, j]))
                yield row


def _speeds_of(system: CaseSystem, speeds) -> np.ndarray:
    from samtb.io.case import CaseError

    out = np.asarray(system.speeds if speeds is None else speeds, float).ravel()
    if out.size == 0 or not np.all(np.isfinite(out)) or np.any(out < 0):
        raise CaseError("--speeds", out.tolist(), "must be one or more finite numbers >= 0")
    return out


def case_frequencies(case, *, model: str = "bending", count: int = 3, speeds: Sequence[float] | None = None,
                     reference: str = "steady") -> FrequencyTable:
    """The lowest ``count`` natural frequencies of ``case`` at ``speeds`` (default: the case's speeds).

    ``model``: "bending" (chordwise bending only, paper §3), "flapwise", or
    "coupled" (the planar model linearised about ``reference``, see
    :func:`linearise`). Speeds and frequencies are dimensionless (lambda,
    omega) for a ``[dimensionless]`` case, rad/s otherwise; the basis size is
    the case's ``[model] modes``. This is the entry point of the parameter sweeps.
    """
    from samtb.io.case import CaseError

    if reference not in REFERENCES:
        raise CaseError("--about", reference, f"must be one of {REFERENCES}")
    system = case_system(case, model)
    speeds = _speeds_of(system, speeds)
    sets = sweep(system, model, speeds * system.speed_scale, int(count), reference)
    freq = np.array([s.frequencies for s in sets]) * system.frequency_scale
    part = np.array([s.bending_participation for s in sets]) if model == "coupled" else None
    shapes = np.array([s.shapes for s in sets])
    size = sets[0].vectors.shape[0]
    return FrequencyTable(model, system.options.theory, speeds, freq, system.dimensionless, part,
                          np.linspace(0.0, 1.0, SHAPE_POINTS), shapes, size,
                          reference if model == "coupled" else None)
