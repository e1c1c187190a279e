"""What the eigenproblems share: the grid of reported mode shapes, their normalisation, symmetric parts.

A mode shape is reported as the transverse displacement at :data:`SHAPE_POINTS` equally spaced
points :math:`\\xi = s/l \\in [0, 1]` (:func:`shape_grid`), scaled to unit maximum modulus with a
non-negative tip (:func:`normalise_shapes`), so shapes of different models and speeds compare directly.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SHAPE_POINTS", "shape_grid", "normalise_shapes", "symmetric_part"]

#: Points of the reported mode shapes, root and tip included.
SHAPE_POINTS = 41


def shape_grid() -> np.ndarray:
    """The :data:`SHAPE_POINTS` equally spaced points of :math:`[0, 1]` the mode shapes are reported at."""
    return np.linspace(0.0, 1.0, SHAPE_POINTS)


def normalise_shapes(shapes: np.ndarray) -> np.ndarray:
    """Columns scaled to unit maximum modulus, sign (real part) such that the tip value is >= 0."""
    scale = np.max(np.abs(shapes), axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    out = shapes / scale
    tip = out[-1].real
    return out * np.where(tip < 0, -1.0, 1.0)


def symmetric_part(a: np.ndarray) -> np.ndarray:
    r""":math:`\tfrac12(A + A^T)`: removes the round-off asymmetry of a product :math:`F^TWF` before ``eigh``."""
    return 0.5 * (a + a.T)
