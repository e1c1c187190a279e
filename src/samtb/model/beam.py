"""The physical description of the system: a rigid hub carrying a cantilevered beam.

This is the top of samtb's data flow (description -> discretised model ->
solver -> results). Nothing here knows about modes or time integration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

from samtb.model.materials import FunctionMaterial, Homogeneous, Polynomial, PowerLaw
from samtb.model.sections import FunctionSection, TabulatedSection, TaperedSection

__all__ = ["Hub", "Beam", "SectionProperties"]

Material = Union[Homogeneous, PowerLaw, Polynomial, FunctionMaterial]
Section = Union[TaperedSection, FunctionSection, TabulatedSection]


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

    With a :class:`~samtb.model.sections.TabulatedSection` the section carries the distributed
    properties themselves: ``material`` must be None, ``shear_factor`` is not used (the table gives
    :math:`\\kappa G A`) and ``length`` must equal the table's last span (docs/model.md §4.1).
    """

    length: float
    section: Section
    material: Material | None = None
    shear_factor: float = 5.0 / 6.0

    def __post_init__(self):
        if not np.isfinite(self.length) or self.length <= 0:
            raise ValueError(f"beam length must be a finite number > 0, got {self.length!r}")
        if not np.isfinite(self.shear_factor) or self.shear_factor <= 0:
            raise ValueError(f"shear_factor must be a finite number > 0, got {self.shear_factor!r}")
        if self.tabulated:
            if self.material is not None:
                raise ValueError("a beam with a TabulatedSection takes no material (the table gives the properties)")
            if abs(self.length - self.section.length) > 1e-9 * self.section.length:
                raise ValueError(f"beam length {self.length!r} must equal the table's last span {self.section.length!r}")
        elif self.material is None:
            raise ValueError("a beam needs a material unless its section is a TabulatedSection")

    @property
    def tabulated(self) -> bool:
        """Whether the properties come from a table (:class:`~samtb.model.sections.TabulatedSection`)."""
        return isinstance(self.section, TabulatedSection)

    @property
    def stations(self) -> np.ndarray | None:
        """Where the properties have kinks, as ``xi = s/l`` (the table's stations), or None for smooth laws."""
        return self.section.stations if self.tabulated else None

    @property
    def has_shear_stiffness(self) -> bool:
        """False only for a table with no ``shear_stiffness`` column (Euler–Bernoulli models only)."""
        return not self.tabulated or self.section.shear_stiffness is not None

    @property
    def has_rotary_inertia(self) -> bool:
        """False only for a table with no ``rotary_inertia`` column (models without rotary inertia only)."""
        return not self.tabulated or self.section.rotary_inertia is not None

    def in_plane(self, plane: str) -> "Beam":
        """The beam whose bending stiffness is that of ``plane`` ("chordwise" or "flapwise").

        Only a table has a separate ``flapwise_bending_stiffness``; every other beam is returned as is.
        """
        if plane != "flapwise" or not self.tabulated or self.section.flapwise_bending_stiffness is None:
            return self
        return Beam(self.length, self.section.flapwise(), None, self.shear_factor)

    def properties(self, xi) -> SectionProperties:
        xi = np.asarray(xi, float)
        if self.tabulated:
            props = SectionProperties(xi=xi, **self.section.sectional(xi))
            checked = ("mass", "axial_stiffness", "bending_stiffness") + (
                ("shear_stiffness",) if self.section.shear_stiffness is not None else ())
        else:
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
            checked = ("mass", "axial_stiffness", "bending_stiffness", "shear_stiffness")
        for name in checked:
            v = getattr(props, name)
            if not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise ValueError(f"beam {name.replace('_', ' ')} must be finite and > 0 along the beam")
        return props

    @property
    def mass(self) -> float:
        """Total beam mass [kg] (Gauss quadrature, 40 points; a table's exact piecewise-linear integral)."""
        if self.tabulated:
            return self.section.mass
        t, w = np.polynomial.legendre.leggauss(40)
        xi = 0.5 * (t + 1.0)
        return float(0.5 * self.length * w @ self.properties(xi).mass)
