"""What the analysis tests share: the normalised check and the dimensionless beam of the frequency tables."""

from __future__ import annotations

import numpy as np

from samtb.model.beam import Beam
from samtb.model.materials import Polynomial
from samtb.model.sections import TaperedSection


def check(value, ref, rtol=0.0, atol=0.0):
    """Assert max |value - ref| / (atol + rtol |ref|) <= 1 and return that normalised error."""
    value, ref = np.asarray(value, float), np.asarray(ref, float)
    err = np.max(np.abs(value - ref) / (atol + rtol * np.abs(ref)))
    assert err <= 1.0, f"normalised error {err:.3g}: {value} vs {ref}"
    return err


def dl_beam(mass=(1.0,), stiffness=(1.0,), depth_ratio=1.0, width_ratio=1.0, slenderness=None, modulus_ratio=2.6):
    """A dimensionless beam: rho0 = E0 = l = A0 = 1, I0 = 1/S^2 (or 1), kappa G A = E A / modulus_ratio."""
    i0 = 1.0 / slenderness**2 if slenderness else 1.0
    beam = Beam(1.0, TaperedSection(1.0, i0, depth_ratio, width_ratio),
                Polynomial(tuple(mass), tuple(stiffness), 1.0, 1.0, modulus_ratio), 1.0)
    return beam, i0
