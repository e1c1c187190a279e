r"""Material laws along the beam axis: density, Young's modulus and shear modulus of ``xi = s/l``.

Every material is a small immutable object with one vectorised method,
``at(xi) -> (rho, E, G)``: density [kg/m^3], Young's modulus [Pa] and shear
modulus [Pa], each an array of the shape of ``xi``.

* :class:`Homogeneous`: constants (fields ``density``, ``youngs_modulus``,
  ``poisson_ratio``; property ``shear``); ``G = E / (2 (1 + nu))`` unless
  ``shear_modulus_value`` is given.
* :class:`PowerLaw`: the two-phase axial law of paper eq. 24, written with
  named ends, :math:`P(\xi) = (P_\mathrm{tip} - P_\mathrm{root})\,\xi^N + P_\mathrm{root}`
  for each of :math:`\rho, E, G`. The paper prints it with ceramic at the
  root (its "case 2"); case 1 swaps the ends.
* :class:`Polynomial`: paper eq. 27, :math:`\rho = \rho_0\sum a_i\xi^i`,
  :math:`E = E_0\sum b_i\xi^i`, with ``G = E / modulus_ratio`` pointwise.
* :class:`FunctionMaterial`: three user callables of ``xi`` (fields ``density``,
  ``youngs_modulus``, ``shear_modulus``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["Homogeneous", "PowerLaw", "Polynomial", "FunctionMaterial"]


def _check_positive(name: str, value: float) -> None:
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class Homogeneous:
    """A homogeneous isotropic material. SI units: kg/m^3 and Pa."""

    density: float
    youngs_modulus: float
    poisson_ratio: float = 0.3
    shear_modulus_value: float | None = None

    def __post_init__(self):
        _check_positive("density", self.density)
        _check_positive("youngs_modulus", self.youngs_modulus)
        if not (-1.0 < self.poisson_ratio < 0.5):
            raise ValueError(f"poisson_ratio must lie in (-1, 0.5), got {self.poisson_ratio!r}")
        if self.shear_modulus_value is not None:
            _check_positive("shear_modulus", self.shear_modulus_value)

    @property
    def shear(self) -> float:
        """Shear modulus G [Pa]."""
        if self.shear_modulus_value is not None:
            return float(self.shear_modulus_value)
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    def at(self, xi):
        xi = np.asarray(xi, float)
        return np.full(xi.shape, self.density), np.full(xi.shape, self.youngs_modulus), np.full(xi.shape, self.shear)


@dataclass(frozen=True)
class PowerLaw:
    r"""Axial two-phase power law :math:`P(\xi) = (P_{tip} - P_{root})\xi^N + P_{root}` (paper eq. 24)."""

    root: Homogeneous
    tip: Homogeneous
    index: float

    def __post_init__(self):
        if not np.isfinite(self.index) or self.index < 0:
            raise ValueError(f"index must be a finite number >= 0, got {self.index!r}")

    def at(self, xi):
        xi = np.asarray(xi, float)
        f = xi**self.index          # 0**0 == 1: N = 0 is the pure tip material
        mix = lambda pr, pt: (pt - pr) * f + pr  # noqa: E731
        return (
            mix(self.root.density, self.tip.density),
            mix(self.root.youngs_modulus, self.tip.youngs_modulus),
            mix(self.root.shear, self.tip.shear),
        )


@dataclass(frozen=True)
class Polynomial:
    r"""Paper eq. 27: :math:`\rho = \rho_0 \sum_i a_i \xi^i`, :math:`E = E_0 \sum_i b_i \xi^i`, ``G = E/modulus_ratio``.

    ``modulus_ratio`` is E/G (not E/(kappa G)); the shear correction factor
    belongs to the beam.
    """

    density_coefficients: tuple[float, ...]
    modulus_coefficients: tuple[float, ...]
    density_scale: float = 1.0
    modulus_scale: float = 1.0
    modulus_ratio: float = 2.6

    def at(self, xi):
        xi = np.asarray(xi, float)
        rho = self.density_scale * np.polynomial.polynomial.polyval(xi, self.density_coefficients)
        e = self.modulus_scale * np.polynomial.polynomial.polyval(xi, self.modulus_coefficients)
        return rho, e, e / self.modulus_ratio


@dataclass(frozen=True)
class FunctionMaterial:
    """User-supplied vectorised callables of ``xi`` returning kg/m^3, Pa, Pa."""

    density: Callable[[np.ndarray], np.ndarray]
    youngs_modulus: Callable[[np.ndarray], np.ndarray]
    shear_modulus: Callable[[np.ndarray], np.ndarray]

    def at(self, xi):
        xi = np.asarray(xi, float)
        b = lambda f: np.broadcast_to(np.asarray(f(xi), float), xi.shape)  # noqa: E731
        return b(self.density), b(self.youngs_modulus), b(self.shear_modulus)
