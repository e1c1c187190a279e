"""The physical description of the system: a rigid hub carrying a cantilevered beam.

This is the top of samtb's data flow (description -> discretised model ->
solver -> results). Nothing here knows about modes or time integration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

from samtb.model.materials import FunctionMaterial, Homogeneous, Polynomial, PowerLaw
from samtb.model.sections import FunctionSection, TaperedSection

__all__ = ["Hub", "Beam", "SectionProperties"]

Material = Union[Homogeneous, PowerLaw, Polynomial, FunctionMaterial]
Section = Union[TaperedSection, FunctionSection]


@dataclass(frozen=True)
class Hub:
    """Rigid hub turning about a fixed axis: radius [m] and moment of inertia [kg m^2]."""

    radius: float = 0.0
    moment_of_inertia: float = 0.0

    def __post_init__(self):
        if not np.isfinite(self.radius) or self.radius < 0:
            raise ValueError(f"hub radius must be a finite number >= 0, got {self.radius!r}")
        if not np.isfinite(self.moment_of_inertia) or self.moment_of_inertia < 0:
            raise ValueError(f"hub moment_of_inertia must be a finite number >= 0, got {self.moment_of_inertia!r}")


@dataclass(frozen=True)
class SectionProperties:
    """Sectional properties sampled at ``xi``: mass per length [kg/m], EA [N], EI [N m^2], kappa G A [N], rho I [kg m]."""

    xi: np.ndarray
    mass: np.ndarray
    axial_stiffness: np.ndarray
    bending_stiffness: np.ndarray
    shear_stiffness: np.ndarray
    rotary_inertia: np.ndarray


@dataclass(frozen=True)
class Beam:
    """A straight cantilever of ``length`` [m] with a section law, a material law and a shear factor kappa.

    The shear stiffness is the usual :math:`\\kappa G A` (kappa = 5/6 for a
    rectangle); the paper writes ``G A / k`` (docs/model.md §2).
    """

    length: float
    section: Section
    material: Material
    shear_factor: float = 5.0 / 6.0

    def __post_init__(self):
        if not np.isfinite(self.length) or self.length <= 0:
            raise ValueError(f"beam length must be a finite number > 0, got {self.length!r}")
        if not np.isfinite(self.shear_factor) or self.shear_factor <= 0:
            raise ValueError(f"shear_factor must be a finite number > 0, got {self.shear_factor!r}")

    def properties(self, xi) -> SectionProperties:
        xi = np.asarray(xi, float)
        area, inertia = self.section.at(xi)
        rho, e, g = self.material.at(xi)
        props = SectionProperties(
            xi=xi,
            mass=rho * area,
            axial_stiffness=e * area,
            bending_stiffness=e * inertia,
            shear_stiffness=self.shear_factor * g * area,
            rotary_inertia=rho * inertia,
        )
        for name in ("mass", "axial_stiffness", "bending_stiffness", "shear_stiffness"):
            v = getattr(props, name)
            if not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise ValueError(f"beam {name.replace('_', ' ')} must be finite and > 0 along the beam")
        return props

    @property
    def mass(self) -> float:
        """Total beam mass [kg] (Gauss quadrature, 40 points)."""
        t, w = np.polynomial.legendre.leggauss(40)
        xi = 0.5 * (t + 1.0)
        return float(0.5 * self.length * w @ self.properties(xi).mass)
