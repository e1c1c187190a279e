r"""Input shapers: impulse sequences that cancel the residual vibration of one mode.

A shaper is a sequence of impulses :math:`(A_i, t_i)` with :math:`\sum A_i = 1`; a reference
:math:`\theta(t)` is shaped by convolving it with them, :math:`\theta_s(t) = \sum_i A_i\,\theta(t - t_i)`
(:class:`samtb.model.motion.Slew` with ``shaper``; docs/model.md §5). A linear oscillator of natural
frequency :math:`\omega` and damping ratio :math:`\zeta` left vibrating with amplitude :math:`a_0` by
:math:`\theta` is left with :math:`a_0\,V` by :math:`\theta_s`, where the *percentage vibration*

.. math::

    V(\omega, \zeta) = e^{-\zeta\omega t_N}\Big|\sum_i A_i\,e^{(\zeta\omega + i\omega_d)t_i}\Big|,
    \qquad \omega_d = \omega\sqrt{1 - \zeta^2}

(:func:`percentage_vibration`; the superposition of the shifted responses). With
:math:`K = \exp(-\zeta\pi/\sqrt{1-\zeta^2})` and the damped period :math:`T_d = 2\pi/\omega_d`:

* ZV (Singer & Seering 1990, "Preshaping command inputs to reduce system vibration", J. Dyn. Sys.
  Meas. Control 112, 76–82): :math:`A = [1, K]/(1 + K)`, :math:`t = [0, T_d/2]`; undamped,
  :math:`V = |\cos(\pi r/2)|` at the frequency ratio :math:`r = \omega/\omega_s`;
* ZVD (same paper, zero derivative of V in ω): :math:`A = [1, 2K, K^2]/(1 + K)^2`,
  :math:`t = [0, T_d/2, T_d]`; undamped :math:`V = \cos^2(\pi r/2)`;
* EI, extra-insensitive (Singhose, Seering & Singer 1994, "Residual vibration reduction using vector
  diagrams to generate shaped inputs", J. Mech. Design 116, 654–659), the undamped design with the
  tolerable vibration :math:`V_{tol}` (5 %): :math:`A = [(1+V_{tol})/4, (1-V_{tol})/2, (1+V_{tol})/4]`,
  :math:`t = [0, T/2, T]`; V = V_tol at the design frequency and 0 at two frequencies either side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Shaper", "SHAPERS", "MAX_IMPULSES", "zv", "zvd", "ei", "shaper", "percentage_vibration"]

#: Most impulses a shaper may have (the compiled kernel carries a fixed number).
MAX_IMPULSES = 4
#: EI's tolerable vibration at the design frequency (Singhose et al. 1994).
EI_VTOL = 0.05


@dataclass(frozen=True)
class Shaper:
    """An impulse sequence: ``amplitudes`` [-] summing to 1 at ``times`` [s] (ascending, the first 0).

    ``name``, ``frequency`` [rad/s] and ``damping`` [-] record the design.
    """

    name: str
    frequency: float
    damping: float
    amplitudes: tuple[float, ...]
    times: tuple[float, ...]

    def __post_init__(self):
        if not 1 <= len(self.amplitudes) == len(self.times) <= MAX_IMPULSES:
            raise ValueError(f"a shaper needs 1..{MAX_IMPULSES} impulses, each with one time")
        if abs(sum(self.amplitudes) - 1.0) > 1e-12:
            raise ValueError(f"shaper amplitudes must sum to 1, got {sum(self.amplitudes)!r}")
        if self.times[0] != 0.0 or any(b < a for a, b in zip(self.times, self.times[1:])):
            raise ValueError("shaper times must start at 0 and not decrease")

    @property
    def duration(self) -> float:
        """The time of the last impulse [s]: what the shaper adds to a manoeuvre."""
        return self.times[-1]

    def metadata(self) -> dict:
        """The entries a result records: ``shaper``, ``shaper_frequency`` [rad/s], ``shaper_damping``,
        ``shaper_duration`` [s]."""
        return {"shaper": self.name, "shaper_frequency": self.frequency, "shaper_damping": self.damping,
                "shaper_duration": self.duration}

    def describe(self) -> str:
        """One line for a summary, e.g. ``zv at omega = 15.5 rad/s, zeta = 0: 2 impulses over 0.203 s``."""
        return (f"{self.name} at omega = {self.frequency:.6g} rad/s, zeta = {self.damping:g}: "
                f"{len(self.times)} impulses over {self.duration:.6g} s")


def _check(omega: float, zeta: float):
    if not (math.isfinite(omega) and omega > 0):
        raise ValueError(f"shaper frequency must be a finite number > 0, got {omega!r}")
    if not (math.isfinite(zeta) and 0.0 <= zeta < 1.0):
        raise ValueError(f"shaper damping ratio must lie in [0, 1), got {zeta!r}")
    root = math.sqrt(1.0 - zeta * zeta)
    return math.exp(-zeta * math.pi / root), 2.0 * math.pi / (omega * root)


def zv(omega: float, zeta: float = 0.0) -> Shaper:
    """Zero-vibration shaper for ``omega`` [rad/s], ``zeta`` (module docstring)."""
    k, td = _check(omega, zeta)
    return Shaper("zv", omega, zeta, (1.0 / (1.0 + k), k / (1.0 + k)), (0.0, td / 2.0))


def zvd(omega: float, zeta: float = 0.0) -> Shaper:
    """Zero-vibration-and-derivative shaper for ``omega`` [rad/s], ``zeta`` (module docstring)."""
    k, td = _check(omega, zeta)
    s = (1.0 + k) ** 2
    return Shaper("zvd", omega, zeta, (1.0 / s, 2.0 * k / s, k * k / s), (0.0, td / 2.0, td))


def ei(omega: float, zeta: float = 0.0, vtol: float = EI_VTOL) -> Shaper:
    """Extra-insensitive shaper (undamped design, ``vtol`` at ``omega``; module docstring)."""
    _, td = _check(omega, zeta)
    if zeta != 0.0:
        raise ValueError(f"the EI shaper is the undamped design: its damping ratio must be 0, got {zeta!r}")
    return Shaper("ei", omega, zeta, ((1.0 + vtol) / 4.0, (1.0 - vtol) / 2.0, (1.0 + vtol) / 4.0),
                  (0.0, td / 2.0, td))


#: Shaper names, as the case file spells them.
SHAPERS = {"zv": zv, "zvd": zvd, "ei": ei}


def shaper(name: str, omega: float, zeta: float = 0.0) -> Shaper:
    """The shaper ``name`` (``"zv"``, ``"zvd"`` or ``"ei"``) for ``omega`` [rad/s] and ``zeta``."""
    if name not in SHAPERS:
        raise ValueError(f"shaper must be one of {tuple(SHAPERS)}, got {name!r}")
    return SHAPERS[name](omega, zeta)


def percentage_vibration(s: Shaper, omega, zeta: float = 0.0):
    r"""Residual vibration left by ``s`` on an oscillator of ``omega`` [rad/s] (array) and ``zeta``,
    relative to one unit impulse: :math:`V` of the module docstring."""
    w = np.asarray(omega, float)
    a, t = np.asarray(s.amplitudes), np.asarray(s.times)
    wd = w * math.sqrt(1.0 - zeta * zeta)
    terms = a * np.exp(np.multiply.outer(zeta * w, t - t[-1]) + 1j * np.multiply.outer(wd, t))
    return np.abs(terms.sum(axis=-1))
