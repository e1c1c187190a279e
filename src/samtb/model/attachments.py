r"""Rigid bodies attached to the beam: point masses (docs/model.md §3.8).

A :class:`PointMass` is a rigid body of mass :math:`m` and moment of inertia :math:`J` (about its
centre, normal to the plane of motion) fixed to the section at arc length :math:`s_p`; its centre
lies ``offset`` :math:`d` beyond the attachment point along the section's axis direction, so in the
floating frame

.. math::

    c = r(s_p) + d\,(\cos\psi_p, \sin\psi_p), \qquad \psi_p = \psi(s_p),

with :math:`r` the deformed axis (docs/model.md §1) and :math:`\psi` the section rotation
(:math:`\psi = \alpha` for Euler–Bernoulli). Its kinetic energy is
:math:`T_p = \tfrac12 m|v_c|^2 + \tfrac12 J(\dot\theta + \dot\psi_p)^2`. The equations it adds are
assembled in :meth:`samtb.model.equations.Model.point_mass_kinematics` and
``Model._add_point_masses``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["PointMass"]


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class PointMass:
    """A point mass on the beam.

    Attributes
    ----------
    position : float
        Arc length of the attachment point from the root [m], ``0 < position <= length``
        (``= length``: a tip mass; checked against the beam by :func:`~samtb.model.equations.build_model`).
    mass : float
        Mass [kg], > 0.
    moment_of_inertia : float
        Moment of inertia about its centre, normal to the plane [kg m^2], >= 0 (default 0).
    offset : float
        Distance of the centre of mass beyond the attachment point along the section's axis
        direction [m], >= 0 (default 0).
    """

    position: float
    mass: float
    moment_of_inertia: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        if not (_finite(self.position) and self.position > 0):
            raise ValueError(f"point mass position must be a finite number > 0 [m], got {self.position!r}")
        if not (_finite(self.mass) and self.mass > 0):
            raise ValueError(f"point mass mass must be a finite number > 0 [kg], got {self.mass!r}")
        if not (_finite(self.moment_of_inertia) and self.moment_of_inertia >= 0):
            raise ValueError("point mass moment_of_inertia must be a finite number >= 0 [kg m^2], "
                             f"got {self.moment_of_inertia!r}")
        if not (_finite(self.offset) and self.offset >= 0):
            raise ValueError(f"point mass offset must be a finite number >= 0 [m], got {self.offset!r}")
