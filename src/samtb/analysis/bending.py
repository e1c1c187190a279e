r"""Bending-only free vibration of the rotating beam: the chordwise and flapwise eigenproblems.

Both problems are built on the discretised time model (:func:`samtb.model.equations.build_model`):
its bases, its axial quadrature (:mod:`samtb.model.quadrature`), its section properties at the
nodes, its strain energy and its maps of the section rotation :math:`\psi_r`. Only the inertia of
the transverse displacement and the centrifugal terms of a steady spin are added here.

``chordwise`` -- in-plane bending (paper §3, eqs. 28–34)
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
    :math:`\omega_c^2 = \omega_f^2 - \Omega^2` exactly (docs/model.md §7).

``flapwise`` -- bending out of the plane of rotation
    The same without the softening term. With rotary inertia the section
    rotation :math:`\psi_r = \alpha - \gamma` carries
    :math:`T_r = \tfrac12\int\rho I\dot\psi_r^2\,ds` and, because the section turns
    about an axis normal to the spin axis, the centrifugal term
    :math:`-\tfrac12\Omega^2\int\rho I\psi_r^2\,ds` (the :math:`\rho I\Omega^2\psi`
    term of Banerjee 2001, *J. Sound Vib.* 247(1), 97–115). The classical
    rotating-beam tables (Wright et al. 1982; Banerjee 2000, 2001) are flapwise.

Timoshenko shear (both planes)
    :math:`U = \tfrac12\int EI\psi_r'^2 + \kappa GA\gamma^2\,ds`, the bending part of the
    time model's strain energy :math:`\tfrac12 q^TKq` (``Model.stiffness``): the default
    basis discretises :math:`\psi_r` (zero at the root) and :math:`\alpha` (free at the
    root, so the clamp :math:`\psi_r(0) = 0` is exact while :math:`\gamma(0)` is free); the
    paper basis discretises :math:`\alpha` and :math:`\gamma` with eq. 8 sines (which force
    :math:`\gamma(0) = 0` and converge slowly, docs/model.md §8). Without rotary inertia the
    inertia-free coordinates are condensed exactly by the model,
    :math:`K_A = K_{AA} - K_{AC}K_{CC}^{-1}K_{CA}` (docs/model.md §3); with rotary inertia they
    are dynamic and the eigenproblem is solved in (A, C). In dimensionless form the shear
    parameter is :math:`E_0I_0/(\kappa G_0A_0l^2) = (E/\kappa G)/S^2`,
    :math:`S = l/\sqrt{I_0/A_0}` (docs/model.md §6: the printed eq. 33 lacks it).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from samtb.analysis.registry import BENDING_THEORIES, PLANES
from samtb.analysis.shapes import normalise_shapes, shape_grid, symmetric_part
from samtb.common.errors import CaseError
from samtb.model.beam import Beam, Hub
from samtb.model.equations import Model, ModelOptions, build_model
from samtb.model.quadrature import gauss_on_prefix

__all__ = ["BendingModes", "BendingProblem", "bending_problem", "bending_problem_from_model", "BENDING_DEFAULTS"]

#: The discretisation of :func:`bending_problem` when no ``options`` are given: Euler–Bernoulli,
#: 10 modes per field (the time model's own defaults are Timoshenko with 5).
BENDING_DEFAULTS = ModelOptions(theory="euler-bernoulli", modes=10)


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
    ``model`` is the time model the problem was built from.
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
    model: Model | None = None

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
            raise CaseError("count", count, f"must lie in 1..{n} (the number of generalised coordinates)")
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
        return BendingModes(float(speed), lam, freq, vec, normalise_shapes(self.shape_map @ vec))

    def frequencies(self, speeds, count: int) -> np.ndarray:
        """(n_speeds, count) natural frequencies [rad/s] at hub speeds ``speeds`` [rad/s]."""
        speeds = np.atleast_1d(np.asarray(speeds, float))
        return np.array([self.solve(w, count).frequencies for w in speeds]).reshape(speeds.size, count)


def bending_problem(
    beam: Beam,
    hub: Hub = Hub(),
    *,
    plane: str = "chordwise",
    options: ModelOptions | None = None,
    theory: str | None = None,
    modes: int | None = None,
    basis: str | None = None,
    rotary_inertia: bool | None = None,
    elements: int | None = None,
    points: int | None = None,
    point_masses=(),
) -> BendingProblem:
    r"""Assemble the bending problem of ``beam`` on ``hub`` (paper eqs. 28–30; see the module docstring).

    The discretisation is ``options`` (a :class:`~samtb.model.equations.ModelOptions`, as for the
    time model: theory "euler-bernoulli" or "timoshenko", basis size, basis, rotary inertia and
    quadrature). Without ``options`` the keywords ``theory``, ``modes``, ``basis``,
    ``rotary_inertia``, ``elements``, ``points`` give it, each defaulting to
    :data:`BENDING_DEFAULTS`. ``point_masses`` are :class:`~samtb.model.attachments.PointMass` objects on the
    beam (docs/model.md §3.8). The problem is built from the time model
    (:func:`bending_problem_from_model` of :func:`~samtb.model.equations.build_model`).
    """
    given = {k: v for k, v in dict(theory=theory, modes=modes, basis=basis, rotary_inertia=rotary_inertia,
                                    elements=elements, points=points).items() if v is not None}
    if options is None:
        options = replace(BENDING_DEFAULTS, **given)
    elif given:
        raise TypeError(f"bending_problem: give either options or the keywords {sorted(given)}, not both")
    return bending_problem_from_model(build_model(beam, hub, options, point_masses=point_masses), plane)


def _add_point_masses(model: Model, plane: str, idx: np.ndarray, mass: np.ndarray, k2: np.ndarray) -> None:
    r"""The point masses' share of the bending problem, added in place (docs/model.md §3.8, §6).

    A point mass :math:`(m, J, d)` at :math:`s_p` moves transversely by :math:`u = w(s_p) + d\,\psi_p`
    (its centre, linearised) and turns with the section, :math:`\psi_p`; its centre lies at radius
    :math:`R_c = r_0 + s_p + d`. From :math:`T = \tfrac12 m\dot u^2 + \tfrac12 J\dot\psi_p^2` and the
    quadratic part of its centrifugal potential :math:`-\tfrac12 m\Omega^2 x_c^2`, with
    :math:`x_c = r_0 + s_p - \tfrac12\int_0^{s_p} w'^2 + d\cos\psi_p`:

    * mass :math:`m\,u^Tu + J\,\psi_p^T\psi_p`;
    * stiffening :math:`m\Omega^2R_c` added to :math:`\hat N(s)` for :math:`s < s_p`, and
      :math:`m\Omega^2R_c\,d\,\psi_p^T\psi_p` (the offset arm's own foreshortening);
    * chordwise: the in-plane softening :math:`-m\Omega^2u^Tu` (from :math:`-\tfrac12 m\Omega^2 y_c^2`);
    * flapwise: :math:`-\Omega^2J\psi_p^T\psi_p`, the term of the sections' :math:`\rho I`
      (module docstring), the body's inertia about the flap axis taken as :math:`J` like a section's.
    """
    if not model.point_masses:
        return
    na = model.n_alpha
    pa = model.phi_alpha
    r0 = model.hub.radius
    for p, row, psi in zip(model.point_masses, model.point_mass_rows, model.point_mass_psi[:, idx]):
        u = np.zeros(idx.size)
        u[:na] = row @ pa                          # w(s_p) = int_0^{s_p} alpha
        u += p.offset * psi
        radius = r0 + p.position + p.offset
        mass += p.mass * np.outer(u, u) + p.moment_of_inertia * np.outer(psi, psi)
        k2[:na, :na] += p.mass * radius * (pa.T @ (row[:, None] * pa))   # N-hat += m R_c on s < s_p
        k2 += p.mass * radius * p.offset * np.outer(psi, psi)
        if plane == "chordwise":
            k2 -= p.mass * np.outer(u, u)
        else:
            k2 -= p.moment_of_inertia * np.outer(psi, psi)


def bending_problem_from_model(model: Model, plane: str = "chordwise") -> BendingProblem:
    r"""The bending problem in ``plane`` of a discretised time model (module docstring).

    From the model: the quadrature (nodes :math:`\xi_i`, weights, cumulative operator), the
    section properties at the nodes, the slope basis :math:`\Phi_\alpha`, the bending block of
    the stiffness (shear already condensed when ``C`` is inertia-free) and the map of the section
    rotation :math:`\psi_r` (rotary inertia). Built here: :math:`w = l\,\mathcal C\Phi_\alpha A`
    by the cumulative operator :math:`\mathcal C`, its mass :math:`\int\rho A\,w^Tw`, the tension
    :math:`\hat N = \int_s^l\rho A(R+\tau)\,d\tau = \int_0^l - \int_0^s` (both spectrally exact per
    element) and the centrifugal terms.
    """
    if plane not in PLANES:
        raise CaseError("plane", plane, f"must be one of {PLANES}")
    opts = model.options
    if opts.theory not in BENDING_THEORIES:
        raise CaseError("theory", opts.theory, f"the bending problems need one of {BENDING_THEORIES}")
    plane_beam = model.beam.in_plane(plane)
    if plane_beam is not model.beam:
        # a table with its own flapwise_bending_stiffness: the same discretisation with that stiffness
        model = build_model(plane_beam, model.hub, opts, point_masses=model.point_masses)
    quad = model.quadrature
    xi, wq, cum = quad.xi, quad.weights, quad.cumulative
    beam, hub = model.beam, model.hub
    length = beam.length
    props = model.properties_at_nodes
    wl = wq * length
    m = xi.size

    def gram(f, weight):
        return f.T @ ((wl * weight)[:, None] * f)

    pa = model.phi_alpha                           # slope alpha = w'
    na = model.n_alpha
    # the bending coordinates of the model's q = [A, B, C]: A, and C when it is dynamic
    idx = np.r_[0:na, model.n_translational:model.n]
    n_dyn = idx.size
    w_a = length * (cum[:m] @ pa)                  # w = int_0^s alpha, (m, na) [m]
    k0 = model.stiffness[np.ix_(idx, idx)]         # int EI psi_r'^2 + kappa G A gamma^2
    f_n = props.mass * (hub.radius + length * xi)
    n_hat = length * (wq @ f_n - cum[:m] @ f_n)
    mass_w = gram(w_a, props.mass)                 # int rho A w^T w
    k2 = np.zeros((n_dyn, n_dyn))
    k2[:na, :na] = gram(pa, n_hat)                 # int N w'^2: centrifugal stiffening
    if plane == "chordwise":
        k2[:na, :na] -= mass_w                     # -int rho A w^2: in-plane softening
    mass = np.zeros((n_dyn, n_dyn))
    mass[:na, :na] = mass_w
    if opts.rotary_inertia:
        r = gram(model.psi_map[:, idx], props.rotary_inertia)
        mass += r
        if plane == "flapwise":
            k2 -= r                                # -Omega^2 int rho I psi_r^2 (Banerjee 2001)
    _add_point_masses(model, plane, idx, mass, k2)

    xs = shape_grid()
    pts, wts = gauss_on_prefix(xs, model.quadrature_points_for_shape)
    ps, _ = model.bases.alpha.evaluate(pts.ravel())
    shape_map = np.zeros((xs.size, n_dyn))
    shape_map[:, :na] = length * np.einsum("jk,jki->ji", wts, ps.reshape(pts.shape + (na,)))
    arrays = dict(mass=symmetric_part(mass), stiffness=symmetric_part(k0), centrifugal=symmetric_part(k2),
                  shape_map=shape_map, xi_shape=xs)
    for a in arrays.values():
        a.setflags(write=False)
    return BendingProblem(beam=beam, hub=hub, plane=plane, theory=opts.theory, basis=opts.basis,
                          modes=int(opts.modes), rotary_inertia=bool(opts.rotary_inertia), n_alpha=na,
                          model=model, **arrays)
