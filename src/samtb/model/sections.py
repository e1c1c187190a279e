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

__all__ = ["TaperedSection", "FunctionSection", "TabulatedSection", "StationError", "TABLE_COLUMNS",
           "REQUIRED_COLUMNS", "DEFAULT_AXIAL_STIFFNESS_RATIO"]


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


#: The columns of a property table (:class:`TabulatedSection`), in SI units: the required ones first.
TABLE_COLUMNS = {
    "span": "m", "mass_per_length": "kg/m", "bending_stiffness": "N m^2", "axial_stiffness": "N",
    "shear_stiffness": "N", "rotary_inertia": "kg m", "flapwise_bending_stiffness": "N m^2",
}
REQUIRED_COLUMNS = ("span", "mass_per_length", "bending_stiffness")
#: Default of :attr:`TabulatedSection.axial_stiffness_ratio`: EA = ratio * EI / l^2 when no EA is tabulated.
DEFAULT_AXIAL_STIFFNESS_RATIO = 1.0e4


class StationError(ValueError):
    """A bad cell of a property table: ``station`` (0-based row of data), ``column`` and the reason."""

    def __init__(self, station: int, column: str, reason: str):
        self.station, self.column, self.reason = station, column, reason
        super().__init__(f"station {station}, column {column}: {reason}")


@dataclass(frozen=True, eq=False)
class TabulatedSection:
    r"""Distributed properties given at stations along the span, linearly interpolated between them.

    Unlike :class:`TaperedSection` this is the whole sectional description (it replaces the
    material too): give it to :class:`~samtb.model.beam.Beam` with no material.

    Parameters
    ----------
    span : sequence of float
        Station positions [m] from the root: first 0, non-decreasing. A span repeated once
        (two consecutive equal values) is a discontinuity: the first row is the value just
        inboard, the second just outboard. The last span is the beam length.
    mass_per_length : :math:`\rho A` [kg/m];  bending_stiffness : :math:`EI` in the plane of motion [N m^2].
    axial_stiffness : :math:`EA` [N], or None: then :math:`EA(s) = R\,EI(s)/l^2` with
        ``R = axial_stiffness_ratio`` (default :data:`DEFAULT_AXIAL_STIFFNESS_RATIO` = 1e4). For a solid
        rectangle of depth h, :math:`EA\,l^2/EI = 12 (l/h)^2`, so 1e4 is a slenderness
        :math:`l/h \approx 29`; the first axial frequency is then about :math:`0.45\sqrt R \approx 45`
        times the first bending one, so the axial field is nearly rigid, as blade codes assume.
    shear_stiffness : :math:`\kappa G A` [N], or None: Euler–Bernoulli only (a Timoshenko model is refused).
    rotary_inertia : :math:`\rho I` [kg m], or None (zero; a model with rotary inertia is refused).
    flapwise_bending_stiffness : out-of-plane :math:`EI` [N m^2] for the flapwise problem, or None (= in-plane).

    Between stations every property is linear in :math:`s`; the axial quadrature puts element
    boundaries on the stations (:attr:`stations`), so the energy integrals are exact
    (docs/model.md §4.1).
    """

    span: tuple
    mass_per_length: tuple
    bending_stiffness: tuple
    axial_stiffness: tuple | None = None
    shear_stiffness: tuple | None = None
    rotary_inertia: tuple | None = None
    flapwise_bending_stiffness: tuple | None = None
    axial_stiffness_ratio: float = DEFAULT_AXIAL_STIFFNESS_RATIO

    def __post_init__(self):
        names = [n for n in TABLE_COLUMNS if getattr(self, n) is not None]
        for n in names:
            v = np.array(getattr(self, n), dtype=float).ravel()
            v.setflags(write=False)
            object.__setattr__(self, n, v)
        s = self.span
        if s.size < 2:
            raise StationError(max(s.size - 1, 0), "span", f"needs at least 2 stations, got {s.size}")
        for n in names:
            v = getattr(self, n)
            if v.size != s.size:
                raise StationError(min(v.size, s.size) - 1, n, f"has {v.size} values for {s.size} stations")
            bad = np.flatnonzero(~np.isfinite(v))
            if bad.size:
                raise StationError(int(bad[0]), n, f"must be a finite number, got {v[bad[0]]!r}")
        if s[0] != 0.0:
            raise StationError(0, "span", f"the first station must be at the root (0), got {s[0]!r}")
        ds = np.diff(s)
        bad = np.flatnonzero(ds < 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise StationError(i, "span", f"must not decrease: {s[i]!r} after {s[i - 1]!r}")
        rep = np.flatnonzero(ds == 0)
        if rep.size:
            i = int(rep[0]) + 1
            if i == 1 or i == s.size - 1:
                raise StationError(i, "span", f"a repeated span {s[i]!r} (a step) must be inside the beam, not at an end")
            if np.any(np.diff(rep) == 1):
                i = int(rep[np.flatnonzero(np.diff(rep) == 1)[0]]) + 2
                raise StationError(i, "span", f"a span may be repeated once (a step), {s[i]!r} appears three times")
        for n in names:
            if n == "span":
                continue
            v = getattr(self, n)
            bad = np.flatnonzero(v < 0) if n == "rotary_inertia" else np.flatnonzero(v <= 0)
            if bad.size:
                op = ">= 0" if n == "rotary_inertia" else "> 0"
                raise StationError(int(bad[0]), n, f"must be {op}, got {v[bad[0]]!r}")
        if not np.isfinite(self.axial_stiffness_ratio) or self.axial_stiffness_ratio <= 0:
            raise ValueError(f"axial_stiffness_ratio must be a finite number > 0, got {self.axial_stiffness_ratio!r}")

    @property
    def length(self) -> float:
        """The last span [m]: the beam length."""
        return float(self.span[-1])

    @property
    def stations(self) -> np.ndarray:
        """The distinct stations as ``xi = s / l`` in [0, 1]: where the properties may have kinks or steps."""
        return np.unique(self.span) / self.length

    def interpolate(self, column: str, s) -> np.ndarray:
        """Column ``column`` linearly interpolated at spans ``s`` [m] (right-continuous at a step)."""
        values = getattr(self, column)
        s = np.asarray(s, float)
        span = self.span
        k = np.clip(np.searchsorted(span, s, side="right") - 1, 0, span.size - 2)
        # at a step span[k] == span[k+1] only for s exactly at the step; take the outboard value
        h = span[k + 1] - span[k]
        t = np.where(h > 0, (s - span[k]) / np.where(h > 0, h, 1.0), 1.0)
        return (1.0 - t) * values[k] + t * values[k + 1]

    def sectional(self, xi) -> dict:
        """The sectional properties at ``xi = s/l``: mass [kg/m], EA [N], EI [N m^2], kappa G A [N], rho I [kg m]."""
        s = np.asarray(xi, float) * self.length
        ei = self.interpolate("bending_stiffness", s)
        if self.axial_stiffness is not None:
            ea = self.interpolate("axial_stiffness", s)
        else:
            ea = self.axial_stiffness_ratio * ei / self.length**2
        zero = np.zeros(s.shape)
        return dict(
            mass=self.interpolate("mass_per_length", s),
            axial_stiffness=ea,
            bending_stiffness=ei,
            shear_stiffness=self.interpolate("shear_stiffness", s) if self.shear_stiffness is not None else zero,
            rotary_inertia=self.interpolate("rotary_inertia", s) if self.rotary_inertia is not None else zero,
        )

    def flapwise(self) -> "TabulatedSection":
        """This table with ``flapwise_bending_stiffness`` as the bending stiffness (itself when there is none).

        The default axial stiffness stays that of the in-plane table, so only the bending stiffness changes.
        """
        if self.flapwise_bending_stiffness is None:
            return self
        ea = self.axial_stiffness
        if ea is None:
            ea = self.axial_stiffness_ratio * self.bending_stiffness / self.length**2
        return TabulatedSection(self.span, self.mass_per_length, self.flapwise_bending_stiffness, ea,
                                self.shear_stiffness, self.rotary_inertia, None, self.axial_stiffness_ratio)

    @property
    def mass(self) -> float:
        """Total mass [kg]: the exact integral of the piecewise-linear mass per length (trapezoids)."""
        m = self.mass_per_length
        return float(np.sum(0.5 * (m[1:] + m[:-1]) * np.diff(self.span)))
