r"""Cross-section laws along the beam axis: area ``A(xi)`` [m^2] and in-plane second moment ``I(xi)`` [m^4].

Linear taper (paper Fig. 4) with *named* ratios, tip dimension over root dimension:

* ``depth_ratio`` :math:`R_d` for the section dimension that lies in the plane
  of bending (the one cubed in ``I``),
* ``width_ratio`` :math:`R_w` for the other one,

.. math::

    A(\xi) = A_0\,d(\xi)\,w(\xi), \qquad I(\xi) = I_0\,d(\xi)^3\,w(\xi), \qquad
    d = 1 - \xi + \xi R_d, \quad w = 1 - \xi + \xi R_w .

The paper calls its ratios ``Rh`` (height) and ``Rb`` (width) without saying
which lies in the plane of bending, and its studies disagree (docs/model.md §4, §6):
its eq. 33 cubes ``Rb``. ``I`` is the second moment about the axis normal to
the plane of motion.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["TaperedSection", "FunctionSection"]


@dataclass(frozen=True)
class TaperedSection:
    """Linearly tapered section: root area [m^2], root second moment [m^4], tip/root ratios."""

    area: float
    second_moment: float
    depth_ratio: float = 1.0
    width_ratio: float = 1.0

    def __post_init__(self):
        for name in ("area", "second_moment", "depth_ratio", "width_ratio"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")

    def at(self, xi):
        xi = np.asarray(xi, float)
        d = 1.0 - xi + xi * self.depth_ratio
        w = 1.0 - xi + xi * self.width_ratio
        return self.area * d * w, self.second_moment * d**3 * w


@dataclass(frozen=True)
class FunctionSection:
    """User-supplied vectorised callables ``A(xi)`` [m^2] and ``I(xi)`` [m^4]."""

    area: Callable[[np.ndarray], np.ndarray]
    second_moment: Callable[[np.ndarray], np.ndarray]

    def at(self, xi):
        xi = np.asarray(xi, float)
        b = lambda f: np.broadcast_to(np.asarray(f(xi), float), xi.shape)  # noqa: E731
        return b(self.area), b(self.second_moment)
