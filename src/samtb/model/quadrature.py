r"""Quadrature and cumulative integration along the beam axis.

The SAMTB position field is an integral of the deformation fields,

.. math::

    x(s) = r_0 + \int_0^s (1+\varepsilon)\cos\alpha \,d\tau, \qquad
    y(s) = \int_0^s (1+\varepsilon)\sin\alpha \,d\tau ,

(paper eq. 2), and every energy is an integral over :math:`s \in [0, l]`.
Both are discretised on one set of points: the axis is cut into elements,
each carrying a Gauss–Legendre rule of ``points`` nodes.

* ``weights @ f`` integrates ``f`` (sampled at the nodes) over ``[0, 1]``;
* ``cumulative @ f`` gives :math:`\int_0^{\xi_i} f\,d\xi` at every node and,
  in its last row, at the tip :math:`\xi = 1`.

Within an element the cumulative rows integrate the degree ``points - 1``
interpolant exactly (spectral integration, Greengard 1991), so the operator
is exact for piecewise polynomials of that degree and spectrally accurate
for smooth integrands. Everything here is in the dimensionless coordinate
:math:`\xi = s/l`; callers scale by ``l``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as npleg

__all__ = ["AxialQuadrature", "gauss_elements", "QuadratureRule", "quadrature_rule", "gauss_on_prefix"]


@dataclass(frozen=True, eq=False)
class AxialQuadrature:
    """Nodes, weights and cumulative-integration operator on ``xi in [0, 1]``.

    Attributes
    ----------
    xi : (m,) ndarray
        Nodes, increasing, strictly inside ``(0, 1)``.
    weights : (m,) ndarray
        Weights of :math:`\\int_0^1 f\\,d\\xi \\approx \\sum_i w_i f(\\xi_i)`.
    cumulative : (m + 1, m) ndarray
        Row ``i < m``: weights of :math:`\\int_0^{\\xi_i} f\\,d\\xi`; last row:
        the full integral (equal to ``weights``).
    breaks : (e + 1,) ndarray
        Element end points.
    """

    xi: np.ndarray
    weights: np.ndarray
    cumulative: np.ndarray
    breaks: np.ndarray

    @property
    def size(self) -> int:
        return self.xi.size


def _local_cumulative(nodes: np.ndarray) -> np.ndarray:
    """Matrix ``Q`` with ``(Q f)_i = int_{-1}^{t_i} p(t) dt``, ``p`` the interpolant of ``f``.

    The interpolant is expanded in Legendre polynomials (Vandermonde solve);
    each polynomial is integrated analytically from -1.
    """
    p = nodes.size
    vander = npleg.legvander(nodes, p - 1)          # f = V c
    to_coef = np.linalg.inv(vander)                  # c = V^-1 f (p <= 30: well conditioned)
    integrated = npleg.legint(to_coef, lbnd=-1.0, axis=0)   # coefficients of int_{-1}^t
    return npleg.legvander(nodes, p) @ integrated


def gauss_elements(elements: int = 4, points: int = 12, root_grading: float = 1.0,
                   stations=None) -> AxialQuadrature:
    """Composite Gauss–Legendre rule with a spectral cumulative-integration operator.

    Parameters
    ----------
    elements : int
        Number of elements along the axis.
    points : int
        Gauss points per element; exact for polynomials of degree ``2*points - 1``
        per element (integration) and ``points - 1`` (cumulative integration).
    root_grading : float
        Ratio of the last element's length to the first's (geometric grading);
        values > 1 cluster elements at the root, where centrifugal tension
        makes a boundary layer of width ~ sqrt(EI/N) at high spin.
    stations : array of float in [0, 1], optional
        Points where the integrands have kinks or steps (the stations of a property table,
        :attr:`samtb.model.beam.Beam.stations`). They are added to the element boundaries, so
        every element lies inside one station interval, where a piecewise-linear property is
        one polynomial and each element's Gauss rule integrates it exactly. Without stations
        the rule is the one above, unchanged.

    The rules are cached per process (their arrays are read-only): every size of a model asks for the same one.
    """
    key = None if stations is None else tuple(float(s) for s in np.asarray(stations, float).ravel())
    return _gauss_elements(int(elements), int(points), float(root_grading), key)


@lru_cache(maxsize=64)
def _gauss_elements(elements: int, points: int, root_grading: float, stations) -> AxialQuadrature:
    """:func:`gauss_elements` (``stations`` a tuple or None)."""
    if elements < 1 or points < 2:
        raise ValueError("gauss_elements needs elements >= 1 and points >= 2")
    if root_grading <= 0:
        raise ValueError("root_grading must be > 0")
    if elements == 1 or root_grading == 1.0:
        lengths = np.full(elements, 1.0 / elements)
    else:
        r = root_grading ** (1.0 / (elements - 1))
        lengths = r ** np.arange(elements)
        lengths /= lengths.sum()
    breaks = np.concatenate([[0.0], np.cumsum(lengths)])
    breaks[-1] = 1.0
    if stations is not None:
        breaks = _merge_breaks(breaks, np.asarray(stations, float))
        lengths = np.diff(breaks)
        elements = lengths.size

    t, wt = npleg.leggauss(points)
    q_local = _local_cumulative(t)
    m = elements * points
    xi = np.empty(m)
    w = np.empty(m)
    cum = np.zeros((m + 1, m))
    for e in range(elements):           # runs once per rule, not per evaluation
        h = lengths[e]
        sl = slice(e * points, (e + 1) * points)
        xi[sl] = breaks[e] + 0.5 * h * (t + 1.0)
        w[sl] = 0.5 * h * wt
        cum[sl, sl] = 0.5 * h * q_local
        cum[(e + 1) * points :, sl] = w[sl]     # later nodes see the whole element
    cum[m, :] = w
    for arr in (xi, w, cum, breaks):
        arr.setflags(write=False)
    return AxialQuadrature(xi=xi, weights=w, cumulative=cum, breaks=breaks)


def _merge_breaks(breaks: np.ndarray, stations: np.ndarray) -> np.ndarray:
    """The union of element ``breaks`` and ``stations`` in [0, 1]; a station within 1e-12 of a break is that break."""
    if np.any(~np.isfinite(stations)) or np.any(stations < 0.0) or np.any(stations > 1.0):
        raise ValueError("quadrature stations must lie in [0, 1]")
    merged = np.unique(np.concatenate([breaks, stations]))
    keep = np.concatenate([[True], np.diff(merged) > 1e-12])
    merged = merged[keep]
    merged[0], merged[-1] = 0.0, 1.0
    if merged.size >= 2 and merged[-1] - merged[-2] <= 1e-12:   # a station just short of the tip
        merged = np.delete(merged, -2)
    return merged


@dataclass(frozen=True)
class QuadratureRule:
    """How many Gauss points a basis of a given size needs (:func:`quadrature_rule`).

    Attributes
    ----------
    points : int
        Gauss points per element of the axial rule (:func:`gauss_elements`).
    prefix_points : int
        Gauss points of the rule mapped onto each :math:`[0, \\xi]` (:func:`gauss_on_prefix`) that
        integrates a field from the root to an arbitrary point (mode shapes, the deformed axis).
    """

    points: int
    prefix_points: int


def quadrature_rule(modes: int, points: int | None = None) -> QuadratureRule:
    r"""The quadrature of a basis of ``modes`` shapes per field; ``points`` overrides the axial rule.

    The energy integrands are products of two shapes (degree about ``modes`` each in the default
    basis, :mod:`samtb.model.bases`) and the section properties. The axial rule takes
    ``max(12, modes + 8)`` points per element, exact for polynomials of degree
    :math:`2\,\text{modes} + 15` on every element: the products of two shapes with polynomial
    properties of degree up to 15 are integrated exactly, and smooth (non-polynomial) integrands
    spectrally. A prefix rule integrates over a single interval :math:`[0, \xi]` (no elements), so
    it takes ``max(24, 2 * modes + 8)`` points, exact to degree :math:`4\,\text{modes} + 15`.

    This is the one place the rule is written: the time model (:func:`samtb.model.equations.build_model`)
    and the vibration analyses (:mod:`samtb.analysis`) both take it from here.
    """
    modes = int(modes)
    return QuadratureRule(points=int(points) if points is not None else max(12, modes + 8),
                          prefix_points=max(24, 2 * modes + 8))


def gauss_on_prefix(xi: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    r"""Gauss–Legendre rules of ``order`` points on every interval :math:`[0, \xi_j]`.

    Returns ``(points, weights)``, both of shape ``(len(xi), order)``, with
    :math:`\int_0^{\xi_j} f\,d\xi \approx \sum_k w_{jk} f(p_{jk})`: the nodes
    :math:`t_k` of :func:`numpy.polynomial.legendre.leggauss` mapped by
    :math:`p = \xi_j (t + 1)/2`, weights scaled by :math:`\xi_j/2`.
    """
    xi = np.asarray(xi, float)
    t, w = npleg.leggauss(order)
    tau = 0.5 * (t + 1.0)
    return xi[:, None] * tau[None, :], 0.5 * xi[:, None] * w[None, :]
