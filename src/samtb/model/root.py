r"""The condition at the root of the beam: clamped to the hub, or hinged with a rotational spring and damper.

``clamped`` (default)
    The section rotation relative to the hub vanishes at the root, :math:`\psi(0) = 0`: an
    essential condition, built into the default bases (:mod:`samtb.model.bases`).
``hinged``
    The root point still sits on the hub at the radius :math:`r_0` (the hinge offset of an
    articulated blade), but :math:`\psi(0)` is free. A rotational spring of stiffness
    :math:`k` [N m/rad] and a damper :math:`c` [N m s/rad] act between hub and section:

    .. math::

        U_h = \tfrac12 k\,\psi(0)^2, \qquad R_h = \tfrac12 c\,\dot\psi(0)^2

    are added to the strain energy and to the dissipation function of Lagrange's equations
    (docs/model.md §3.10). The natural condition they give is :math:`EI\psi'(0) = k\psi(0) + c\dot\psi(0)`;
    a stiffness :math:`k \to \infty` recovers the clamp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["RootCondition", "ROOT_KINDS", "CLAMPED"]

#: The root conditions a case may ask for (``[root] kind``).
ROOT_KINDS = ("clamped", "hinged")


@dataclass(frozen=True)
class RootCondition:
    """``kind`` ("clamped" or "hinged"), hinge spring ``stiffness`` [N m/rad] and ``damping`` [N m s/rad] (both >= 0)."""

    kind: str = "clamped"
    stiffness: float = 0.0
    damping: float = 0.0

    def __post_init__(self):
        if self.kind not in ROOT_KINDS:
            raise ValueError(f"root kind must be one of {ROOT_KINDS}, got {self.kind!r}")
        for name in ("stiffness", "damping"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"root {name} must be a finite number >= 0, got {v!r}")
            if v and self.kind == "clamped":
                raise ValueError(f"root {name} applies only to a hinged root (kind = 'hinged'), got {v!r}")

    @property
    def hinged(self) -> bool:
        return self.kind == "hinged"


#: The default: a cantilever clamped to the hub.
CLAMPED = RootCondition()
