r"""Assumed-mode shape functions for the slope, stretch and shear fields.

The SAMTB fields are expanded as (paper eq. 7)

.. math::

    \alpha(s,t) = \Phi_\alpha(s) A(t), \quad
    \varepsilon(s,t) = \Phi_\varepsilon(s) B(t), \quad
    z(s,t) = \Phi_z(s) C(t),

where :math:`z` is the field that carries no inertia and is condensed out:
the shear angle :math:`\gamma` in the paper, the section rotation
:math:`\psi = \alpha - \gamma` in samtb's default. The clamp is the essential
condition :math:`\psi(0) = 0`; :math:`\varepsilon` and :math:`\gamma` need none.

Two sets are offered (:func:`field_bases`):

``paper``
    Every field uses :math:`\phi_i = \sin((i - \tfrac12)\pi\xi)/\sqrt2`
    (paper eq. 8) and :math:`z = \gamma`. It forces :math:`\varepsilon(0) =
    \gamma(0) = 0` where the centrifugal strain and the shear strain are
    largest, and every :math:`\phi_i''(0) = 0`: algebraic convergence only.

``default``
    Polynomials, which converge spectrally for smooth fields.
    :math:`\varepsilon`: shifted Legendre :math:`P_k(2\xi - 1)`, free at both ends.
    Slope-type fields that vanish at the root use integrated Legendre
    functions :math:`\sqrt{2k+1}\int_0^\xi P_k(2t-1)\,dt` (their derivatives
    are orthonormal, which keeps the bending stiffness well conditioned).
    Euler–Bernoulli: :math:`\alpha` in that root-vanishing space.
    Timoshenko: :math:`z = \psi` in that space, and :math:`\alpha` in the same
    space plus the constant, so :math:`\alpha(0) = \gamma(0)` is free while
    :math:`\psi(0) = 0` holds exactly and the thin-beam limit
    :math:`\gamma \to 0` is representable with no locking.

Hinged root (``root="hinged"``, :mod:`samtb.model.root`): :math:`\psi(0)` is free, so the
root-vanishing space of the section rotation gets the constant, the rigid rotation about the hinge
(:class:`WithConstant`): Euler–Bernoulli :math:`\alpha`, Timoshenko :math:`z = \psi` (and
:math:`\alpha` keeps its constant, so :math:`\gamma = \alpha - \psi` is still free at the root).
The paper's sines vanish at the root in every field, so they cannot represent a hinge: that
combination is refused. Clamped bases are unchanged (docs/model.md §3.10).

A :class:`ShapeFamily` evaluates values and :math:`\xi`-derivatives at given
points; :class:`FieldBases` bundles the three families of a model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.polynomial import legendre as npleg

__all__ = [
    "ShapeFamily",
    "Sine",
    "Legendre",
    "IntegratedLegendre",
    "WithConstant",
    "FieldBases",
    "field_bases",
    "BASES",
]

BASES = ("default", "paper")


class ShapeFamily:
    """A row of shape functions of ``xi = s/l``; ``evaluate`` returns values and d/dxi."""

    size: int

    def evaluate(self, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - interface
        raise NotImplementedError

    def root(self) -> np.ndarray:
        return self.evaluate(np.zeros(1))[0][0]


#: :func:`evaluate_at`'s values, keyed on the family and the points
_AT: dict = {}
_AT_SIZE = 256


#: :func:`evaluate_at` evaluates a family at least this wide and keeps its first columns
WIDE = 8


def _widened(family: ShapeFamily) -> ShapeFamily:
    """The same family with at least :data:`WIDE` functions: the families are hierarchical, the first ``size``
    functions of a wider one are the family's own (bit for bit: each column is its own polynomial or sine)."""
    if isinstance(family, WithConstant):
        return WithConstant(_widened(family.family))
    if isinstance(family, (Sine, Legendre, IntegratedLegendre)):
        return type(family)(max(family.size, WIDE))
    return family


def evaluate_at(family: ShapeFamily, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``family.evaluate(xi)`` as read-only arrays, from one evaluation of the widened family (:func:`_widened`)
    cached per process on (family, xi): a model's quadrature nodes are the same for every size, and the
    automatic choice of modes builds several sizes (docs/model.md §8.5)."""
    xi = np.ascontiguousarray(xi, dtype=float)
    wide = _widened(family)
    key = (wide, xi.tobytes())
    hit = _AT.get(key)
    if hit is None:
        hit = tuple(np.array(a, dtype=float) for a in wide.evaluate(xi))
        for a in hit:
            a.setflags(write=False)
        if len(_AT) >= _AT_SIZE:
            _AT.pop(next(iter(_AT)))
        _AT[key] = hit
    return hit[0][:, : family.size], hit[1][:, : family.size]


@dataclass(frozen=True)
class Sine(ShapeFamily):
    r"""Paper eq. 8: :math:`\phi_i(\xi) = \sin((i - 1/2)\pi\xi)/\sqrt{2}`, ``i = 1..size``."""

    size: int

    def evaluate(self, xi):
        k = (np.arange(1, self.size + 1) - 0.5) * np.pi
        arg = np.multiply.outer(np.asarray(xi, float), k)
        return np.sin(arg) / np.sqrt(2.0), k * np.cos(arg) / np.sqrt(2.0)


@dataclass(frozen=True)
class Legendre(ShapeFamily):
    r"""Shifted Legendre polynomials :math:`P_k(2\xi - 1)`, ``k = 0..size-1``."""

    size: int

    def evaluate(self, xi):
        t = 2.0 * np.asarray(xi, float) - 1.0
        eye = np.eye(self.size)
        values = npleg.legval(t, eye).T if self.size > 1 else np.ones((t.size, 1))
        deriv = 2.0 * npleg.legval(t, npleg.legder(eye, axis=0)).T if self.size > 1 else np.zeros((t.size, 1))
        return values.reshape(t.size, self.size), deriv.reshape(t.size, self.size)


@dataclass(frozen=True)
class IntegratedLegendre(ShapeFamily):
    r""":math:`\sqrt{2k+1}\int_0^\xi P_k(2t-1)\,dt`, ``k = 0..size-1``: zero at the root,
    derivatives orthonormal on [0, 1]."""

    size: int

    def evaluate(self, xi):
        t = 2.0 * np.asarray(xi, float) - 1.0
        scale = np.sqrt(2.0 * np.arange(self.size) + 1.0)
        eye = np.diag(scale)
        # d/dxi = 2 d/dt, so int_0^xi P(2t'-1) dt' = 1/2 int_{-1}^t P dt.
        integ = 0.5 * npleg.legint(eye, lbnd=-1.0, axis=0)
        values = npleg.legval(t, integ).T
        deriv = npleg.legval(t, eye).T
        return values.reshape(t.size, self.size), deriv.reshape(t.size, self.size)


@dataclass(frozen=True)
class WithConstant(ShapeFamily):
    """The constant function 1 followed by the functions of ``family``."""

    family: ShapeFamily

    @property
    def size(self) -> int:  # type: ignore[override]
        return self.family.size + 1

    def evaluate(self, xi):
        v, d = self.family.evaluate(xi)
        n = v.shape[0]
        return np.hstack([np.ones((n, 1)), v]), np.hstack([np.zeros((n, 1)), d])


@dataclass(frozen=True)
class FieldBases:
    """Shape families of one model.

    Attributes
    ----------
    alpha, epsilon : ShapeFamily
        Slope angle and stretch strain (fields with inertia).
    condensed : ShapeFamily or None
        The inertia-free field, ``None`` for Euler–Bernoulli.
    condensed_field : {"psi", "gamma"} or None
        Which field ``condensed`` is: section rotation or shear angle.
    """

    name: str
    alpha: ShapeFamily
    epsilon: ShapeFamily
    condensed: ShapeFamily | None
    condensed_field: Literal["psi", "gamma"] | None


def field_bases(name: str, theory: str, modes: int, root: str = "clamped") -> FieldBases:
    r"""The bases of ``name`` ("default" or "paper") for ``theory`` with ``modes`` per field.

    ``root`` "clamped" (default: :math:`\psi(0) = 0` built in) or "hinged" (:math:`\psi(0)` free:
    the constant added to the section-rotation family; module docstring).
    """
    if modes < 1:
        raise ValueError(f"modes must be >= 1, got {modes}")
    if root not in ("clamped", "hinged"):
        raise ValueError(f"root must be 'clamped' or 'hinged', got {root!r}")
    shear = theory == "timoshenko"
    if root == "hinged":
        if name == "paper":
            raise ValueError("root.kind = 'hinged' needs model.basis = 'default': the paper's sines (eq. 8) "
                             "vanish at the root and cannot rotate about the hinge")
        if name != "default":
            raise ValueError(f"unknown basis {name!r}; expected one of {BASES}")
        if shear:    # psi(0) free: the constant in psi; alpha keeps its constant (gamma(0) free)
            return FieldBases(name, WithConstant(IntegratedLegendre(modes)), Legendre(modes),
                              WithConstant(IntegratedLegendre(modes)), "psi")
        return FieldBases(name, WithConstant(IntegratedLegendre(modes)), Legendre(modes), None, None)
    if name == "paper":
        return FieldBases(
            name, Sine(modes), Sine(modes), Sine(modes) if shear else None, "gamma" if shear else None
        )
    if name == "default":
        if shear:
            return FieldBases(
                name, WithConstant(IntegratedLegendre(modes)), Legendre(modes), IntegratedLegendre(modes), "psi"
            )
        return FieldBases(name, IntegratedLegendre(modes), Legendre(modes), None, None)
    raise ValueError(f"unknown basis {name!r}; expected one of {BASES}")
