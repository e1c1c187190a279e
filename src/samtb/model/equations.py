r"""The discretised SAMTB model: mass matrix and generalised forces from the energies.

Kinematics (paper eqs. 1–2, docs/model.md §1). In the floating frame O1-xy that
turns with the hub angle :math:`\theta`, the beam axis point at arc length
:math:`s` is

.. math::

    x(s) = r_0 + \int_0^s (1+\varepsilon)\cos\alpha\,d\tau, \qquad
    y(s) = \int_0^s (1+\varepsilon)\sin\alpha\,d\tau,

and its inertial velocity, in floating components, is
:math:`v = (\dot x - \dot\theta y,\ \dot y + \dot\theta x)`.

Energies (paper eqs. 3, 6; docs/model.md §2):

.. math::

    T &= \tfrac12 J_h\dot\theta^2 + \tfrac12\int_0^l \rho A\,|v|^2 ds
         + \tfrac12\int_0^l \rho I(\dot\theta + \dot\psi)^2 ds \quad\text{(last term optional)},\\
    U &= \tfrac12\int_0^l \left[EA\,\varepsilon^2 + EI\,\psi'^2 + \kappa G A\,\gamma^2\right] ds,
    \qquad \psi = \alpha - \gamma .

The paper's :math:`\cos\gamma` factor in :math:`T` is dropped (it is
:math:`O(\gamma^2)` and has no physical basis), and :math:`GA/k` is read as
:math:`\kappa GA`.

Discretisation. :math:`\alpha = \Phi_\alpha A`, :math:`\varepsilon = \Phi_\varepsilon B`,
:math:`z = \Phi_z C` with :math:`z` the inertia-free field (:mod:`samtb.model.bases`).
``U`` is exactly quadratic, :math:`U = \tfrac12 q^T K q` with a constant ``K``.
Without rotary inertia ``C`` carries no inertia, so :math:`\partial U/\partial C = 0`
is linear and is condensed exactly: :math:`C = R A`,
:math:`R = -K_{CC}^{-1}K_{CA}`, :math:`K_A = K_{AA} + K_{AC}R`.
With rotary inertia ``C`` is a dynamic coordinate.

Equations of motion. With generalised velocities :math:`(\dot\theta, \dot q)`
the velocity is :math:`v = L(q)\,(\dot\theta, \dot q)`, :math:`L = [(-y, x)^T \mid J]`,
:math:`J = \partial(x, y)/\partial q`. Lagrange's equations (equivalently
Kane's, the same for holonomic systems) give

.. math::

    \mathcal M(q)\begin{pmatrix}\ddot\theta\\ \ddot q\end{pmatrix} + h(q, \dot q, \dot\theta)
    = \begin{pmatrix}\tau\\ 0\end{pmatrix}, \qquad
    \mathcal M = \int_0^l \rho A\,L^T L\,ds + \mathcal M_\mathrm{rot}, \qquad
    h = \int_0^l \rho A\,L^T b\,ds + \begin{pmatrix}0\\ Kq\end{pmatrix},

where :math:`b` is the part of the acceleration not proportional to
:math:`(\ddot\theta, \ddot q)`:

.. math::

    b_x = \ddot x_c - 2\dot\theta\dot y - \dot\theta^2 x, \qquad
    b_y = \ddot y_c + 2\dot\theta\dot x - \dot\theta^2 y,

with the convective terms :math:`\ddot x_c = \int_0^s(-2\dot\varepsilon\sin\alpha\,\dot\alpha
- (1+\varepsilon)\cos\alpha\,\dot\alpha^2)d\tau`, :math:`\ddot y_c = \int_0^s(2\dot\varepsilon\cos\alpha\,\dot\alpha
- (1+\varepsilon)\sin\alpha\,\dot\alpha^2)d\tau`. This replaces the printed
eqs. 11–22, whose typos are listed in docs/model.md §3; tests check it against
finite differences of ``T`` and ``U``.

All integrals use :class:`samtb.model.quadrature.AxialQuadrature`: one matrix
product with the cumulative operator gives the position, the Jacobian and
the convective terms at every node; there is no Python loop over nodes or modes.

Coordinate layout: ``q = [A (n_alpha), B (n_epsilon), C (n_condensed, only with
rotary inertia and shear)]``; the hub angle is separate.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import scipy.linalg

from samtb.model.attachments import PointMass
from samtb.model.bases import FieldBases, evaluate_at, field_bases
from samtb.model.beam import Beam, Hub
from samtb.model.loads import Loads
from samtb.model.quadrature import AxialQuadrature, gauss_elements, quadrature_rule
from samtb.model.root import CLAMPED, RootCondition

__all__ = ["ModelOptions", "Model", "Kinematics", "PointMassKinematics", "build_model", "THEORIES", "KINEMATICS"]

#: Axial kinematics of each theory: the integrands of x(s) - r0 and y(s).
#: "exact" is the slope-angle model, f = (1+eps)(cos alpha, sin alpha) (paper eq. 2);
#: "hybrid" the first-order approximate coupling model in hybrid coordinates
#: (Liu & Hong; the paper's ref. [9]): f = (1 + eps - alpha^2/2, alpha), whose
#: foreshortening term -1/2 int w'^2 carries the dynamic stiffening;
#: "linear" the zero-order floating-frame model, f = (1 + eps, alpha), which has
#: none and diverges on the Kane spin-up above ~7 rad/s (Kane et al. 1987).
KINEMATICS = {"timoshenko": "exact", "euler-bernoulli": "exact", "hybrid": "hybrid", "linear": "linear"}

#: The theories a case may ask for (``[model] theory``): the one registry, from which case-file validation is built.
THEORIES = tuple(KINEMATICS)


def _integrands(kind: str, alpha: np.ndarray, eps: np.ndarray):
    """f_x, f_y and their first and second partial derivatives at the nodes.

    Returns (fx, fy, fx_a, fx_e, fy_a, fy_e, fx_aa, fx_ae, fy_aa, fy_ae); f_ee = 0 in every theory.
    """
    if kind == "exact":
        ca, sa = np.cos(alpha), np.sin(alpha)
        st = 1.0 + eps
        return st * ca, st * sa, -st * sa, ca, st * ca, sa, -st * ca, -sa, -st * sa, ca
    one, zero = np.ones_like(alpha), np.zeros_like(alpha)
    if kind == "hybrid":
        return 1.0 + eps - 0.5 * alpha * alpha, alpha, -alpha, one, one, zero, -one, zero, zero, zero
    return 1.0 + eps, alpha, zero, one, one, zero, zero, zero, zero, zero


@dataclass(frozen=True)
class ModelOptions:
    """Discretisation choices.

    theory : "timoshenko" (SAMTB, with shear), "euler-bernoulli" (gamma = 0, the slope-angle
        model of the paper's refs. [13], [21]), or the comparison models "hybrid" and
        "linear" (Euler–Bernoulli bending, approximate kinematics: :data:`KINEMATICS`).
    modes : assumed modes per field.
    basis : "default" (polynomial, spectral convergence) or "paper" (eq. 8 sines).
    rotary_inertia : add 1/2 int rho I (theta_dot + psi_dot)^2 ds (not in the paper).
    elements, points : axial quadrature (``points=None``: :func:`samtb.model.quadrature.quadrature_rule`).
    root_grading : last/first element length ratio (> 1 refines the root).
    retardation_time : Kelvin–Voigt retardation time eta [s] of the structural damping
        (docs/model.md §3.7): every strain carries eta times its rate, the dissipation function
        is R = 1/2 eta qdot^T K qdot and the generalised damping force -eta K qdot. 0 (default):
        undamped, the arithmetic of the undamped model unchanged.
    root : the root condition (:class:`samtb.model.root.RootCondition`): clamped (default) or hinged with
        a rotational spring and damper (docs/model.md §3.10).
    """

    theory: str = "timoshenko"
    modes: int = 5
    basis: str = "default"
    rotary_inertia: bool = False
    elements: int = 4
    points: int | None = None
    root_grading: float = 1.0
    retardation_time: float = 0.0
    root: RootCondition = CLAMPED

    def __post_init__(self):
        if not isinstance(self.root, RootCondition):
            raise ValueError(f"root must be a RootCondition, got {self.root!r}")
        eta = self.retardation_time
        if not (isinstance(eta, (int, float)) and np.isfinite(eta) and eta >= 0):
            raise ValueError(f"retardation_time must be a finite number >= 0 [s], got {eta!r}")
        if self.theory not in THEORIES:
            raise ValueError(f"theory must be one of {THEORIES}, got {self.theory!r}")
        if int(self.modes) != self.modes or self.modes < 1:
            raise ValueError(f"modes must be an integer >= 1, got {self.modes!r}")

    @property
    def quadrature_points(self) -> int:
        return quadrature_rule(self.modes, self.points).points


@dataclass(frozen=True, eq=False)
class Kinematics:
    """Position, Jacobian and velocity-dependent acceleration at the quadrature nodes (floating frame).

    ``x, y`` have one more entry than the nodes: the tip. ``jx, jy`` are
    d(x, y)/d(A, B) at the nodes; ``xd, yd`` the relative velocities;
    ``xc, yc`` the convective accelerations.
    """

    x: np.ndarray
    y: np.ndarray
    jx: np.ndarray
    jy: np.ndarray
    xd: np.ndarray
    yd: np.ndarray
    xc: np.ndarray
    yc: np.ndarray


@dataclass(frozen=True, eq=False)
class PointMassKinematics:
    r"""Centres of the point masses (docs/model.md §3.8), floating frame; one entry per point mass.

    ``x, y`` [m] the centre :math:`c = r(s_p) + d(\cos\psi_p, \sin\psi_p)`; ``jx, jy`` (P, n)
    :math:`\partial c/\partial q`; ``xd, yd`` [m/s] the relative velocity :math:`J\dot q`;
    ``xc, yc`` [m/s^2] the convective acceleration (the part of :math:`\ddot c_\mathrm{rel}` not
    proportional to :math:`\ddot q`); ``psi`` [rad], ``psi_dot`` [rad/s] the section rotation at
    :math:`s_p`, whose Jacobian is the constant ``Model.point_mass_psi``. Leading axes are the batch
    axes of ``q``.
    """

    x: np.ndarray
    y: np.ndarray
    jx: np.ndarray
    jy: np.ndarray
    xd: np.ndarray
    yd: np.ndarray
    xc: np.ndarray
    yc: np.ndarray
    psi: np.ndarray
    psi_dot: np.ndarray


#: :meth:`Model.cumulate` takes the block form from this many elements of the axial rule on
BLOCKED_ELEMENTS = 12


@dataclass(frozen=True, eq=False)
class Model:
    """A discretised hub–beam system; build it with :func:`build_model`.

    Every array is built once; the per-evaluation methods only multiply them.
    """

    beam: Beam
    hub: Hub
    options: ModelOptions
    bases: FieldBases
    quadrature: AxialQuadrature
    n_alpha: int
    n_epsilon: int
    n_condensed: int
    condensed_dynamic: bool
    phi_alpha: np.ndarray          # (m, na) at nodes
    phi_epsilon: np.ndarray        # (m, ne)
    node_mass: np.ndarray          # (m,) rho A * l * w  [kg]
    cumulative: np.ndarray         # (m+1, m) * l  [m]
    stiffness: np.ndarray          # (n, n) [N m or N]: U = 1/2 q^T K q
    recovery: np.ndarray           # (nc, na): C = R A when condensed (empty otherwise)
    psi_map: np.ndarray            # (m, n): psi at nodes = psi_map @ q
    psi_slope_map: np.ndarray      # (m, n): psi' [1/m]
    gamma_map: np.ndarray          # (m, n)
    psi_slope_root: np.ndarray     # (n,) psi'(0)
    gamma_root: np.ndarray         # (n,) gamma(0)
    properties_at_nodes: object
    rot_mass: np.ndarray           # (n, n) int rho I Psi^T Psi
    rot_coupling: np.ndarray       # (n,) int rho I Psi
    rot_hub: float                 # int rho I
    point_masses: tuple = ()       # PointMass, in the order given (docs/model.md §3.8)
    point_mass_rows: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (P, m): r(s_p) - r(0) = row @ f [m]
    point_mass_psi: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))   # (P, n): psi(s_p) = row @ q
    loads: Loads = Loads()         # gravity and external loads (docs/model.md §3.9); default: none
    damping: np.ndarray | None = None   # (n, n) [N m s or N s]: R = 1/2 qdot^T D qdot; None undamped (§3.7, §3.10)
    psi_root: np.ndarray | None = None  # (n,) psi(0) = psi_root @ q [rad]; None for a clamped root

    # ----------------------------------------------------------------- layout
    @property
    def n(self) -> int:
        """Number of flexible (dynamic) coordinates."""
        return self.n_alpha + self.n_epsilon + (self.n_condensed if self.condensed_dynamic else 0)

    @property
    def n_translational(self) -> int:
        return self.n_alpha + self.n_epsilon

    @property
    def slices(self) -> dict[str, slice]:
        na, ne = self.n_alpha, self.n_epsilon
        out = {"alpha": slice(0, na), "epsilon": slice(na, na + ne)}
        if self.condensed_dynamic:
            out["condensed"] = slice(na + ne, self.n)
        return out

    # ------------------------------------------------------------ kinematics
    def kinematics(self, q: np.ndarray, qd: np.ndarray) -> Kinematics:
        """Position, Jacobian, velocity and convective acceleration (one matrix product).

        With the axial integrands :math:`f_x(\\alpha, \\varepsilon)`, :math:`f_y` of the
        theory (:data:`KINEMATICS`), :math:`x = r_0 + \\int_0^s f_x`, :math:`y = \\int_0^s f_y`,
        :math:`J = \\int_0^s \\partial f/\\partial(A, B)` and
        :math:`\\ddot x_c = \\int_0^s (f_{x,\\alpha\\alpha}\\dot\\alpha^2 + 2f_{x,\\alpha\\varepsilon}\\dot\\alpha\\dot\\varepsilon)`.

        ``q`` and ``qd`` may carry leading batch axes (e.g. all output times at once); a batch's cumulative
        integrals are a stack of matrix products (``matmul`` broadcasting, which measured faster than one
        large ``tensordot`` at every batch size tried).
        """
        na, ne = self.n_alpha, self.n_epsilon
        nt = na + ne
        pa, pe = self.phi_alpha, self.phi_epsilon
        alpha = q[..., :na] @ pa.T
        eps = q[..., na:nt] @ pe.T
        ad = qd[..., :na] @ pa.T
        ed = qd[..., na:nt] @ pe.T
        fx, fy, fxa, fxe, fya, fye, fxaa, fxae, fyaa, fyae = _integrands(self.kinematics_kind, alpha, eps)
        m = pa.shape[0]
        g = np.empty(alpha.shape + (4 + 2 * nt,))
        g[..., 0] = fx
        g[..., 1] = fy
        g[..., 2] = (fxaa * ad + 2.0 * fxae * ed) * ad
        g[..., 3] = (fyaa * ad + 2.0 * fyae * ed) * ad
        g[..., 4 : 4 + na] = fxa[..., None] * pa
        g[..., 4 + na : 4 + nt] = fxe[..., None] * pe
        g[..., 4 + nt : 4 + nt + na] = fya[..., None] * pa
        g[..., 4 + nt + na :] = fye[..., None] * pe
        ig = self.cumulate(g)
        jx = ig[..., :m, 4 : 4 + nt]
        jy = ig[..., :m, 4 + nt :]
        qt = qd[..., :nt, None]
        return Kinematics(
            x=self.hub.radius + ig[..., 0], y=ig[..., 1], jx=jx, jy=jy,
            xd=(jx @ qt)[..., 0], yd=(jy @ qt)[..., 0], xc=ig[..., :m, 2], yc=ig[..., :m, 3],
        )

    @cached_property
    def cumulative_blocks(self) -> tuple[np.ndarray, np.ndarray]:
        """(blocks (E, p, p), weights (E, p)) of the block lower-triangular :attr:`cumulative` (m = E p nodes, p
        per element, :func:`samtb.model.quadrature.gauss_elements`): the integral up to a node of element e is
        its element's ``blocks[e]`` row plus the whole integrals ``weights[e'] @ g`` of the elements before; the
        tip row is the sum of them all. The compiled kernels and :meth:`cumulate` take it in this form."""
        pts = self.options.quadrature_points
        cum = self.cumulative
        # the elements of the rule actually built: a property table adds its stations as breaks (docs/model.md §4.1)
        e = cum.shape[1] // pts
        blocks = np.stack([cum[i * pts : (i + 1) * pts, i * pts : (i + 1) * pts] for i in range(e)])
        return np.ascontiguousarray(blocks), np.ascontiguousarray(cum[-1].reshape(e, pts))

    def cumulate(self, g: np.ndarray) -> np.ndarray:
        """``cumulative @ g`` (g (..., m, k), leading batch axes): the cumulative integrals at the nodes and the
        tip, (..., m + 1, k).

        A rule of many elements (a property table's stations, :data:`BLOCKED_ELEMENTS` or more) takes the
        block form (:attr:`cumulative_blocks`: one (p x p) product per element and a running sum over the
        elements, as the compiled kernels do), where the dense product would spend (E - 1)/E of its flops on
        zeros (examples/nrel5mw_blade.toml: 51 elements, 1428 nodes, 10 times faster a state); a few elements
        take the dense product, cheaper in numpy's calls. The two agree to round-off
        (tests/model/test_cumulate.py)."""
        blocks, weights = self.cumulative_blocks
        e, pts = weights.shape
        if e < BLOCKED_ELEMENTS:
            return self.cumulative @ g
        k = g.shape[-1]
        batch = g.shape[:-2]
        ge = g.reshape(batch + (e, pts, k))
        local = blocks @ ge                                      # (..., E, p, k): within each element
        running = np.cumsum((weights[:, None, :] @ ge)[..., 0, :], axis=-2)   # through each element
        out = np.empty(batch + (e * pts + 1, k))
        out[..., :pts, :] = local[..., 0, :, :]
        out[..., pts : e * pts, :] = (local[..., 1:, :, :] + running[..., :-1, None, :]).reshape(
            batch + ((e - 1) * pts, k))
        out[..., -1, :] = running[..., -1, :]
        return out

    def tip_jacobian(self, q: np.ndarray) -> np.ndarray:
        """d(x, y)(l)/dq, shape (2, n): the generalised force of a tip load F is ``J^T F``.

        ``q`` may carry leading batch axes: (..., 2, n)."""
        na, nt = self.n_alpha, self.n_translational
        q = np.asarray(q, float)
        if q.ndim == 1:      # one state: the products as they always were (its numbers unchanged to the bit)
            alpha = self.phi_alpha @ q[:na]
            eps = self.phi_epsilon @ q[na:nt]
        else:
            alpha = q[..., :na] @ self.phi_alpha.T
            eps = q[..., na:nt] @ self.phi_epsilon.T
        _, _, fxa, fxe, fya, fye, *_ = _integrands(self.kinematics_kind, alpha, eps)
        row = self.cumulative[-1]
        out = np.zeros(q.shape[:-1] + (2, self.n))
        out[..., 0, :na] = row @ (fxa[..., None] * self.phi_alpha)
        out[..., 0, na:nt] = row @ (fxe[..., None] * self.phi_epsilon)
        out[..., 1, :na] = row @ (fya[..., None] * self.phi_alpha)
        out[..., 1, na:nt] = row @ (fye[..., None] * self.phi_epsilon)
        return out

    @property
    def kinematics_kind(self) -> str:
        return KINEMATICS[self.options.theory]

    # ------------------------------------------------------ equations of motion
    def mass_and_bias(self, q, qd, theta_dot, kin: Kinematics | None = None):
        r"""Full mass matrix :math:`\mathcal M` (hub first) and bias :math:`h` of the module equation.

        Returns ``(M, h)`` of shapes ``(..., n+1, n+1)`` and ``(..., n+1)`` with
        ``M @ [theta_ddot, q_ddot] + h = [tau, 0]``; leading axes of ``q``, ``qd``
        and ``theta_dot`` are batch axes.

        Damping (docs/model.md §3.7, §3.10): the dissipation function :math:`R = \tfrac12\dot q^TD\dot q`
        with the constant :math:`D = \eta K_\mathrm{material} + c\,g g^T` (Kelvin–Voigt with the
        retardation time :math:`\eta`, and the hinge damper :math:`c`, :math:`g = \partial\psi(0)/\partial q`)
        adds :math:`\partial R/\partial\dot q = D\dot q` to the flexible rows of ``h``
        (``K`` the condensed stiffness when the shear field is condensed: exact, §3.7).

        This readable numpy form is the source of the equations; :func:`samtb.solve.kernels._assemble`
        is its compiled twin (explicit loops, one state), held equal to round-off by
        ``tests/solve/test_kernels.py``.
        """
        k = self.kinematics(q, qd) if kin is None else kin
        nt = self.n_translational
        mw = self.node_mass
        m = mw.size
        x, y = k.x[..., :m], k.y[..., :m]
        n = self.n
        batch = x.shape[:-1]
        mass = np.zeros(batch + (n + 1, n + 1))
        wjx = mw[:, None] * k.jx
        wjy = mw[:, None] * k.jy
        mass[..., 1 : nt + 1, 1 : nt + 1] = np.swapaxes(k.jx, -1, -2) @ wjx + np.swapaxes(k.jy, -1, -2) @ wjy
        coupling = (x[..., None, :] @ wjy - y[..., None, :] @ wjx)[..., 0, :]
        mass[..., 0, 1 : nt + 1] = coupling
        mass[..., 1 : nt + 1, 0] = coupling
        mass[..., 0, 0] = self.hub.moment_of_inertia + (x * x + y * y) @ mw + self.rot_hub
        if self.rot_hub:
            mass[..., 1:, 1:] += self.rot_mass
            mass[..., 0, 1:] += self.rot_coupling
            mass[..., 1:, 0] += self.rot_coupling
        w = np.asarray(theta_dot, float)[..., None]
        bx = k.xc - 2.0 * w * k.yd - w * w * x
        by = k.yc + 2.0 * w * k.xd - w * w * y
        h = np.empty(batch + (n + 1,))
        h[..., 0] = (x * by - y * bx) @ mw
        h[..., 1:] = q @ self.stiffness        # K is symmetric
        if self.damping is not None:           # dR/dqdot of R = 1/2 qdot^T D qdot (docs/model.md §3.7, §3.10)
            h[..., 1:] += qd @ self.damping
        h[..., 1 : nt + 1] += (bx[..., None, :] @ wjx + by[..., None, :] @ wjy)[..., 0, :]
        self._add_point_masses(mass, h, q, qd, theta_dot)
        return mass, h

    # ------------------------------------------------------------ point masses
    def point_mass_kinematics(self, q, qd=None) -> PointMassKinematics:
        r"""Centres of the point masses, their Jacobians and accelerations (docs/model.md §3.8).

        The attachment point is :math:`r(s_p) = (r_0, 0) + \int_0^{s_p} f\,d\tau`, the integral
        taken by ``point_mass_rows`` (the sum of the axial rule's weights over the elements before
        :math:`s_p`, which :func:`build_model` makes an element boundary: exact to the rule's accuracy
        of the full integral); the section rotation :math:`\psi_p` = ``point_mass_psi @ q``. With the
        offset :math:`d` and :math:`e = (\cos\psi_p, \sin\psi_p)`,
        :math:`e^\perp = (-\sin\psi_p, \cos\psi_p)`:

        .. math::

            c = r(s_p) + d\,e, \qquad
            \frac{\partial c}{\partial q} = J_r(s_p) + d\,e^\perp\,\frac{\partial\psi_p}{\partial q},
            \qquad \ddot c_\mathrm{conv} = \ddot r_\mathrm{conv}(s_p) - d\,e\,\dot\psi_p^2 .

        The inertial position is :math:`R(\theta)c`, its velocity :math:`R(\theta)L_c(\dot\theta, \dot q)`
        with :math:`L_c = [(-y_c, x_c)^T \mid \partial c/\partial q]`: this is the hook for loads on
        the masses (a force :math:`F` in floating components has the generalised force
        :math:`L_c^TF`). ``qd`` defaults to zero.
        """
        q = np.asarray(q, float)
        qd = np.zeros_like(q) if qd is None else np.asarray(qd, float)
        na, ne, n = self.n_alpha, self.n_epsilon, self.n
        nt = na + ne
        pa, pe, rows = self.phi_alpha, self.phi_epsilon, self.point_mass_rows
        alpha = q[..., :na] @ pa.T
        eps = q[..., na:nt] @ pe.T
        ad = qd[..., :na] @ pa.T
        ed = qd[..., na:nt] @ pe.T
        fx, fy, fxa, fxe, fya, fye, fxaa, fxae, fyaa, fyae = _integrands(self.kinematics_kind, alpha, eps)
        d = np.array([p.offset for p in self.point_masses], float)
        psi = q @ self.point_mass_psi.T
        psid = qd @ self.point_mass_psi.T
        co, si = np.cos(psi), np.sin(psi)
        batch = q.shape[:-1]
        jx = np.zeros(batch + (rows.shape[0], n))
        jy = np.zeros_like(jx)
        jx[..., :na] = np.einsum("...i,pi,ij->...pj", fxa, rows, pa)
        jx[..., na:nt] = np.einsum("...i,pi,ij->...pj", fxe, rows, pe)
        jy[..., :na] = np.einsum("...i,pi,ij->...pj", fya, rows, pa)
        jy[..., na:nt] = np.einsum("...i,pi,ij->...pj", fye, rows, pe)
        jx -= (d * si)[..., None] * self.point_mass_psi
        jy += (d * co)[..., None] * self.point_mass_psi
        return PointMassKinematics(
            x=self.hub.radius + fx @ rows.T + d * co, y=fy @ rows.T + d * si, jx=jx, jy=jy,
            xd=np.einsum("...pj,...j->...p", jx, qd), yd=np.einsum("...pj,...j->...p", jy, qd),
            xc=((fxaa * ad + 2.0 * fxae * ed) * ad) @ rows.T - d * co * psid * psid,
            yc=((fyaa * ad + 2.0 * fyae * ed) * ad) @ rows.T - d * si * psid * psid,
            psi=psi, psi_dot=psid,
        )

    def _add_point_masses(self, mass, h, q, qd, theta_dot) -> None:
        r"""Add the point masses' terms to ``mass`` and ``h`` in place (docs/model.md §3.8).

        From :math:`T_p = \tfrac12 m|L_c u|^2 + \tfrac12 J(\dot\theta + \Psi_p\dot q)^2`,
        :math:`u = (\dot\theta, \dot q)`, :math:`\Psi_p = \partial\psi_p/\partial q` (constant),
        Lagrange's equations give (as for a beam node, module docstring)

        .. math::

            \mathcal M \mathrel{+}= m\,L_c^TL_c + J\,(1, \Psi_p)^T(1, \Psi_p), \qquad
            h \mathrel{+}= m\,L_c^Tb_c, \qquad
            b_c = \ddot c_\mathrm{conv} + 2\dot\theta(-\dot y_c, \dot x_c) - \dot\theta^2 c,

        with :math:`L_c = [(-y_c, x_c)^T \mid \partial c/\partial q]`
        (:meth:`point_mass_kinematics`); :math:`\psi_p` is linear in ``q``, so :math:`J` adds no bias.
        """
        if not self.point_masses:
            return
        p = self.point_mass_kinematics(q, qd)
        mp = np.array([pm.mass for pm in self.point_masses], float)
        jp = np.array([pm.moment_of_inertia for pm in self.point_masses], float)
        ps = self.point_mass_psi
        w = np.asarray(theta_dot, float)[..., None]
        bx = p.xc - 2.0 * w * p.yd - w * w * p.x
        by = p.yc + 2.0 * w * p.xd - w * w * p.y
        mass[..., 0, 0] += (p.x * p.x + p.y * p.y) @ mp + jp.sum()
        coupling = (np.einsum("...p,...pj->...j", mp * p.x, p.jy) - np.einsum("...p,...pj->...j", mp * p.y, p.jx)
                    + jp @ ps)
        mass[..., 0, 1:] += coupling
        mass[..., 1:, 0] += coupling
        mass[..., 1:, 1:] += (np.einsum("...pi,p,...pj->...ij", p.jx, mp, p.jx)
                              + np.einsum("...pi,p,...pj->...ij", p.jy, mp, p.jy) + ps.T @ (jp[:, None] * ps))
        h[..., 0] += (p.x * by - p.y * bx) @ mp
        h[..., 1:] += np.einsum("...p,...pj->...j", mp * bx, p.jx) + np.einsum("...p,...pj->...j", mp * by, p.jy)

    def point_mass_centrifugal_hessian(self, q) -> np.ndarray:
        r""":math:`\partial^2V_p/\partial q^2` of :math:`V_p = \tfrac12\sum m(x_c^2 + y_c^2)` at ``q`` (one state), (n, n).

        The point masses' share of the relative-rest tangent (:func:`samtb.solve.statics.relative_rest_tangent`):
        :math:`\sum m\,[J_x^TJ_x + J_y^TJ_y + x_c\,\partial^2x_c/\partial q^2 + y_c\,\partial^2y_c/\partial q^2]`,
        with :math:`\partial^2x_c/\partial q^2 = \sum_j R_{pj}\,\partial^2f_x/\partial q^2|_j - d\cos\psi_p\,\Psi_p^T\Psi_p`
        (and :math:`\sin` for :math:`y`). Zero without point masses.
        """
        n, na, nt = self.n, self.n_alpha, self.n_translational
        out = np.zeros((n, n))
        if not self.point_masses:
            return out
        p = self.point_mass_kinematics(q)
        mp = np.array([pm.mass for pm in self.point_masses], float)
        d = np.array([pm.offset for pm in self.point_masses], float)
        pa, pe = self.phi_alpha, self.phi_epsilon
        alpha, eps = pa @ q[:na], pe @ q[na:nt]
        *_, fxaa, fxae, fyaa, fyae = _integrands(self.kinematics_kind, alpha, eps)
        cx = (mp * p.x) @ self.point_mass_rows
        cy = (mp * p.y) @ self.point_mass_rows
        out += p.jx.T @ (mp[:, None] * p.jx) + p.jy.T @ (mp[:, None] * p.jy)
        out[:na, :na] += pa.T @ ((cx * fxaa + cy * fyaa)[:, None] * pa)
        cross = pa.T @ ((cx * fxae + cy * fyae)[:, None] * pe)
        out[:na, na:nt] += cross
        out[na:nt, :na] += cross.T
        ps = self.point_mass_psi
        out -= ps.T @ ((mp * d * (p.x * np.cos(p.psi) + p.y * np.sin(p.psi)))[:, None] * ps)
        return out

    def load_forces(self, q, theta, t) -> np.ndarray:
        """Generalised forces (n+1,) of gravity and the external loads at (q, theta, t), hub row first
        (:func:`samtb.model.loads.generalised_forces`; docs/model.md §3.9): they join the right-hand side,
        ``M a + h = (tau, 0) + Q``. Batched as that function: ``q`` (..., n) with ``theta`` [rad] and ``t`` [s]
        scalars or arrays broadcastable to its batch axes give (..., n+1)."""
        from samtb.model.loads import generalised_forces

        terms = generalised_forces(self, q, theta, t)
        return terms.gravity + terms.explicit

    def accelerations_prescribed(self, q, qd, theta_dot, theta_ddot, forces=None):
        """q_ddot and the driving torque [N m] for a prescribed hub motion (``forces``: the generalised
        load forces of :meth:`load_forces`, or None)."""
        mass, h = self.mass_and_bias(q, qd, theta_dot)
        if forces is not None:
            h = h - forces
        rhs = -h[1:] - mass[1:, 0] * theta_ddot
        qdd = scipy.linalg.solve(mass[1:, 1:], rhs, assume_a="pos", check_finite=False)
        torque = mass[0, 0] * theta_ddot + mass[0, 1:] @ qdd + h[0]
        return qdd, torque

    def accelerations_free(self, q, qd, theta_dot, torque, forces=None):
        """(theta_ddot, q_ddot) for a free hub driven by ``torque`` [N m] (``forces``: as
        :meth:`accelerations_prescribed`)."""
        mass, h = self.mass_and_bias(q, qd, theta_dot)
        if forces is not None:
            h = h - forces
        rhs = -h
        rhs[0] += torque
        acc = scipy.linalg.solve(mass, rhs, assume_a="pos", check_finite=False)
        return acc[0], acc[1:]

    # --------------------------------------------------------------- energies
    def kinetic_energy(self, q, qd, theta_dot) -> float:
        mass, _ = self.mass_and_bias(q, qd, theta_dot)
        v = np.concatenate([[theta_dot], qd])
        return 0.5 * float(v @ mass @ v)

    def strain_energy(self, q) -> float:
        return 0.5 * float(q @ self.stiffness @ q)

    @property
    def retardation_time(self) -> float:
        """Kelvin–Voigt retardation time eta [s] (0: undamped)."""
        return float(self.options.retardation_time)

    @property
    def root(self) -> RootCondition:
        """The root condition (clamped or hinged, docs/model.md §3.10)."""
        return self.options.root

    @property
    def damped(self) -> bool:
        """Whether the model dissipates (structural damping or a hinge damper): R = 1/2 qdot^T D qdot."""
        return self.damping is not None

    def dissipation_rate(self, qd) -> np.ndarray:
        """Power dissipated by the damping [W]: 2R = qdot^T D qdot (docs/model.md §3.7, §3.10)."""
        qd = np.asarray(qd, float)
        if self.damping is None:
            return 0.0 * np.einsum("...i,...i->...", qd, qd)
        return np.einsum("...i,ij,...j->...", qd, self.damping, qd)

    def angular_momentum(self, q, qd, theta_dot) -> float:
        """Angular momentum about the hub axis [kg m^2/s]: dT/d(theta_dot)."""
        mass, _ = self.mass_and_bias(q, qd, theta_dot)
        return float(mass[0, 0] * theta_dot + mass[0, 1:] @ qd)

    # ------------------------------------------------------------- recovery
    def full_coefficients(self, q):
        """(A, B, C) with C recovered by the exact condensation when it is not dynamic."""
        na, ne = self.n_alpha, self.n_epsilon
        a, b = q[..., :na], q[..., na : na + ne]
        if self.n_condensed == 0:
            c = q[..., :0]
        elif self.condensed_dynamic:
            c = q[..., na + ne :]
        else:
            c = a @ self.recovery.T
        return a, b, c

    def shape(self, q, xi=None):
        """Deformed axis in the floating frame at ``xi`` (default: root, nodes, tip): (s, x, y) [m]."""
        if xi is None:
            k = self.kinematics(q, np.zeros_like(q))
            s = self.beam.length * np.concatenate([[0.0], self.quadrature.xi, [1.0]])
            return s, np.concatenate([[self.hub.radius], k.x]), np.concatenate([[0.0], k.y])
        xi = np.atleast_1d(np.asarray(xi, float))
        # integrate with a quadrature mapped onto [0, xi_j] for each requested point
        t, w = np.polynomial.legendre.leggauss(self.quadrature_points_for_shape)
        tau = 0.5 * (t + 1.0)
        pts = xi[:, None] * tau[None, :]
        fa, _ = self.bases.alpha.evaluate(pts.ravel())
        fe, _ = self.bases.epsilon.evaluate(pts.ravel())
        na, ne = self.n_alpha, self.n_epsilon
        alpha = (fa @ q[:na]).reshape(pts.shape)
        eps = (fe @ q[na : na + ne]).reshape(pts.shape)
        fx, fy, *_ = _integrands(self.kinematics_kind, alpha, eps)
        scale = 0.5 * self.beam.length * xi[:, None] * w[None, :]
        x = self.hub.radius + np.sum(scale * fx, axis=1)
        y = np.sum(scale * fy, axis=1)
        return self.beam.length * xi, x, y

    @property
    def quadrature_points_for_shape(self) -> int:
        return quadrature_rule(self.options.modes).prefix_points


def _point_mass_stations(beam: Beam, point_masses) -> np.ndarray | None:
    """The quadrature stations (``xi``) of ``beam`` with the positions of ``point_masses`` added (checked on the beam)."""
    for i, p in enumerate(point_masses):
        if not isinstance(p, PointMass):
            raise TypeError(f"point_masses[{i}] must be a PointMass, got {p!r}")
        if p.position > beam.length * (1.0 + 1e-12):
            raise ValueError(f"point mass position {p.position!r} lies beyond the tip (beam length {beam.length!r})")
    if not point_masses:
        return beam.stations
    # each position an element boundary: the cumulative row at s_p is then a sum of whole elements
    xi = [min(p.position / beam.length, 1.0) for p in point_masses]
    return np.unique(np.concatenate([[] if beam.stations is None else beam.stations, xi]))


def _point_mass_rows(point_masses, bases, quad, length, to_dyn):
    """(rows (P, m), psi rows (P, n)): r(s_p) - r(0) = rows @ f and psi(s_p) = psi rows @ q (docs/model.md §3.8)."""
    m = quad.xi.size
    rows = np.zeros((len(point_masses), m))
    psi_rows = []
    for i, p in enumerate(point_masses):
        xi = min(p.position / length, 1.0)
        ends = quad.breaks[np.abs(quad.breaks - xi) <= 1e-12]
        if ends.size != 1:
            raise AssertionError(f"point mass at xi = {xi} is not an element boundary")
        rows[i] = np.where(quad.xi < ends[0], quad.weights, 0.0) * length
        pa, _ = evaluate_at(bases.alpha, np.array([xi]))
        if bases.condensed is None:
            pc = np.zeros((1, 0))
            psi_a, psi_c = pa, pc
        else:
            pc, _ = evaluate_at(bases.condensed, np.array([xi]))
            psi_a, psi_c = (np.zeros_like(pa), pc) if bases.condensed_field == "psi" else (pa, -pc)
        psi_rows.append(to_dyn(psi_a, psi_c)[0])
    psi = np.array(psi_rows) if psi_rows else None
    return rows, psi


def build_model(beam: Beam, hub: Hub = Hub(), options: ModelOptions = ModelOptions(), *,
                point_masses=(), loads: Loads = Loads(), root: RootCondition | None = None) -> Model:
    r"""Discretise ``beam`` on ``hub`` with ``options``: sample the fields, build K, condense the shear.

    ``point_masses``: :class:`~samtb.model.attachments.PointMass` objects on the beam (docs/model.md §3.8);
    each position becomes an element boundary of the axial rule. ``loads``: gravity and external loads
    (:class:`samtb.model.loads.Loads`, docs/model.md §3.9). ``root`` (default ``options.root``, clamped)
    replaces the root condition of ``options``: a hinge frees :math:`\psi(0)` in the bases and adds its
    spring to ``K`` and its damper to ``D`` (docs/model.md §3.10). The defaults leave the model as it was.
    """
    if not isinstance(loads, Loads):
        raise TypeError(f"loads must be a samtb.model.loads.Loads, got {type(loads).__name__}")
    opts = options if root is None else replace(options, root=root)
    point_masses = tuple(point_masses)
    hinge = opts.root
    bases = field_bases(opts.basis, opts.theory, int(opts.modes), hinge.kind)
    if opts.theory == "timoshenko" and not beam.has_shear_stiffness:
        raise ValueError("the timoshenko theory needs a shear stiffness: the property table has no shear_stiffness")
    if opts.rotary_inertia and not beam.has_rotary_inertia:
        raise ValueError("rotary_inertia needs the property table's rotary_inertia column")
    # a table's stations become element boundaries: its piecewise-linear properties are integrated exactly
    quad = gauss_elements(opts.elements, opts.quadrature_points, opts.root_grading,
                          stations=_point_mass_stations(beam, point_masses))
    length = beam.length
    props = beam.properties(quad.xi)
    wl = quad.weights * length

    pa, dpa = evaluate_at(bases.alpha, quad.xi)
    pe, _ = evaluate_at(bases.epsilon, quad.xi)
    dpa = dpa / length
    na, ne = pa.shape[1], pe.shape[1]

    shear = bases.condensed is not None
    if shear:
        pc, dpc = evaluate_at(bases.condensed, quad.xi)
        dpc = dpc / length
        nc = pc.shape[1]
        zero_a = np.zeros_like(pa)
        if bases.condensed_field == "psi":      # psi = Phi_c C, gamma = alpha - psi
            psi_a, psi_c, dpsi_a, dpsi_c = zero_a, pc, np.zeros_like(dpa), dpc
            gam_a, gam_c = pa, -pc
        else:                                    # gamma = Phi_c C, psi = alpha - gamma
            psi_a, psi_c, dpsi_a, dpsi_c = pa, -pc, dpa, -dpc
            gam_a, gam_c = np.zeros_like(pa), pc
        (r_a0, d_a0), (r_c0, d_c0) = (evaluate_at(f, np.zeros(1)) for f in (bases.alpha, bases.condensed))
        r_a0, r_c0 = r_a0[0], r_c0[0]
        g_root_a, g_root_c = (r_a0, -r_c0) if bases.condensed_field == "psi" else (np.zeros(na), r_c0)
        if bases.condensed_field == "psi":
            ps_root_a, ps_root_c = np.zeros(na), d_c0[0] / length
        else:
            ps_root_a, ps_root_c = d_a0[0] / length, -d_c0[0] / length
    else:
        nc = 0
        psi_a, psi_c = pa, np.zeros((pa.shape[0], 0))
        dpsi_a, dpsi_c = dpa, np.zeros((pa.shape[0], 0))
        gam_a, gam_c = np.zeros_like(pa), np.zeros((pa.shape[0], 0))
        _, d_a0 = evaluate_at(bases.alpha, np.zeros(1))
        ps_root_a, ps_root_c = d_a0[0] / length, np.zeros(0)
        g_root_a, g_root_c = np.zeros(na), np.zeros(0)

    # Strain energy on (A, C): int EI psi'^2 + kGA gamma^2; on B: int EA eps^2.
    dpsi = np.hstack([dpsi_a, dpsi_c])
    gam = np.hstack([gam_a, gam_c])
    k_ac = dpsi.T @ ((wl * props.bending_stiffness)[:, None] * dpsi) + gam.T @ ((wl * props.shear_stiffness)[:, None] * gam)
    k_b = pe.T @ ((wl * props.axial_stiffness)[:, None] * pe)

    dynamic_c = shear and opts.rotary_inertia
    if hinge.hinged:
        # psi(0) on (A, C): U_h = 1/2 k psi(0)^2 joins U before the condensation (docs/model.md §3.10)
        psi0_a = np.zeros(na) if shear else evaluate_at(bases.alpha, np.zeros(1))[0][0]
        psi0_c = evaluate_at(bases.condensed, np.zeros(1))[0][0] if shear else np.zeros(0)
        psi0 = np.concatenate([psi0_a, psi0_c])
        k_material = k_ac
        k_ac = k_ac + hinge.stiffness * np.outer(psi0, psi0)
        eta = opts.retardation_time
        if shear and not dynamic_c and (hinge.damping or (eta and hinge.stiffness)):
            # the condensed psi would obey K_CA A + K_CC C + d/dt(...) = 0: a first-order law, not C = R A
            raise ValueError(
                "root.damping (or [damping] with root.stiffness) on a hinged Timoshenko beam needs "
                "model.rotary_inertia = true (psi then has inertia) or model.theory = 'euler-bernoulli': "
                "the condensed section rotation cannot carry a damper (docs/model.md §3.10)")
    if shear and not dynamic_c:
        kcc = k_ac[na:, na:]
        kca = k_ac[na:, :na]
        recovery = -scipy.linalg.solve(kcc, kca, assume_a="pos")
        k_alpha = k_ac[:na, :na] + k_ac[:na, na:] @ recovery
        k_alpha = 0.5 * (k_alpha + k_alpha.T)
        # maps onto dynamic coordinates [A, B]
        to_dyn = lambda ma, mc: np.hstack([ma + mc @ recovery, np.zeros((ma.shape[0], ne))])  # noqa: E731
        n = na + ne
        stiffness = np.zeros((n, n))
        stiffness[:na, :na] = k_alpha
        stiffness[na:, na:] = k_b
    else:
        recovery = np.zeros((nc, na)) if shear else np.zeros((0, na))
        n = na + ne + (nc if dynamic_c else 0)

        def to_dyn(ma, mc):
            out = np.zeros((ma.shape[0], n))
            out[:, :na] = ma
            if dynamic_c:
                out[:, na + ne :] = mc
            return out

        stiffness = np.zeros((n, n))
        stiffness[:na, :na] = k_ac[:na, :na]
        stiffness[na : na + ne, na : na + ne] = k_b
        if dynamic_c:
            stiffness[:na, na + ne :] = k_ac[:na, na:]
            stiffness[na + ne :, :na] = k_ac[na:, :na]
            stiffness[na + ne :, na + ne :] = k_ac[na:, na:]

    damping = psi_root = None
    if hinge.hinged:
        psi_root = to_dyn(np.atleast_2d(psi0_a), np.atleast_2d(psi0_c))[0]
        if shear and not dynamic_c:
            # condensed: eta > 0 only without a spring, so K is the material stiffness (exact, §3.7)
            damping = opts.retardation_time * stiffness if opts.retardation_time else None
        elif opts.retardation_time or hinge.damping:
            # D = eta K_material + c g g^T on the dynamic coordinates (A, B[, C]): no condensation here
            k_mat = np.zeros((n, n))
            k_mat[:na, :na] = k_material[:na, :na]
            k_mat[na : na + ne, na : na + ne] = k_b
            if dynamic_c:
                k_mat[:na, na + ne :] = k_material[:na, na:]
                k_mat[na + ne :, :na] = k_material[na:, :na]
                k_mat[na + ne :, na + ne :] = k_material[na:, na:]
            damping = opts.retardation_time * k_mat + hinge.damping * np.outer(psi_root, psi_root)
    elif opts.retardation_time:
        damping = opts.retardation_time * stiffness    # Kelvin–Voigt: D = eta K (docs/model.md §3.7)

    psi_map = to_dyn(psi_a, psi_c)
    psi_slope_map = to_dyn(dpsi_a, dpsi_c)
    gamma_map = to_dyn(gam_a, gam_c)
    psi_slope_root = to_dyn(ps_root_a[None, :], np.atleast_2d(ps_root_c))[0]
    gamma_root = to_dyn(np.atleast_2d(g_root_a), np.atleast_2d(g_root_c))[0]

    if opts.rotary_inertia:
        wri = wl * props.rotary_inertia
        rot_mass = psi_map.T @ (wri[:, None] * psi_map)
        rot_coupling = wri @ psi_map
        rot_hub = float(wri.sum())
    else:
        rot_mass, rot_coupling, rot_hub = np.zeros((n, n)), np.zeros(n), 0.0

    pm_rows, pm_psi = _point_mass_rows(point_masses, bases, quad, length, to_dyn)
    arrays = dict(
        point_mass_rows=pm_rows, point_mass_psi=np.zeros((0, n)) if pm_psi is None else pm_psi,
        phi_alpha=pa, phi_epsilon=pe, node_mass=wl * props.mass, cumulative=quad.cumulative * length,
        stiffness=stiffness, recovery=recovery, psi_map=psi_map, psi_slope_map=psi_slope_map,
        gamma_map=gamma_map, psi_slope_root=psi_slope_root, gamma_root=gamma_root,
        rot_mass=rot_mass, rot_coupling=rot_coupling,
    )
    if damping is not None:
        arrays["damping"] = damping
    if psi_root is not None:
        arrays["psi_root"] = psi_root
    for a in arrays.values():
        a.setflags(write=False)
    return Model(
        beam=beam, hub=hub, options=opts, bases=bases, quadrature=quad,
        n_alpha=na, n_epsilon=ne, n_condensed=nc, condensed_dynamic=dynamic_c,
        properties_at_nodes=props, rot_hub=rot_hub, point_masses=point_masses, loads=loads, **arrays,
    )
