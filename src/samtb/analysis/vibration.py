"""Free vibration of the rotating beam: the public names of :mod:`samtb.analysis.bending`,
:mod:`samtb.analysis.coupled` and :mod:`samtb.analysis.frequencies` in one place.

``samtb.vibration`` (samtb 0.1) and ``samtb.analysis.vibration`` keep working: this module only
re-exports. The equations are stated in the modules that implement them:

* :mod:`samtb.analysis.bending` -- chordwise and flapwise bending-only problems (paper §3, eqs. 28–34);
* :mod:`samtb.analysis.coupled` -- the planar model linearised about its steady state (gyroscopic);
* :mod:`samtb.analysis.frequencies` -- cases (dimensionless or dimensional), speeds, frequency tables;
* :mod:`samtb.analysis.registry` -- the choice lists (:data:`MODELS`, :data:`REFERENCES`).

``sweep`` is the deprecated name of :func:`~samtb.analysis.frequencies.frequencies_over_speeds`
(it clashed with the :mod:`samtb.sweep` package).
"""

from __future__ import annotations

import warnings

from samtb.analysis.bending import BendingModes, BendingProblem, bending_problem, bending_problem_from_model
from samtb.analysis.coupled import (
    CoupledModes, CoupledProblem, Linearisation, coupled_modes, linearise, mac_matrix, steady_state_newton,
)
from samtb.analysis.frequencies import (
    CaseSystem, DimensionlessSystem, FrequencyTable, ModeSet, case_bending_problem, case_frequencies, case_model,
    case_system, dimensionless_system, frequencies_over_speeds,
)
from samtb.analysis.registry import MODELS, REFERENCES
from samtb.analysis.shapes import SHAPE_POINTS

__all__ = [
    "BendingProblem", "bending_problem", "bending_problem_from_model", "BendingModes",
    "Linearisation", "linearise", "steady_state_newton", "CoupledModes", "coupled_modes", "CoupledProblem",
    "ModeSet", "DimensionlessSystem", "dimensionless_system", "CaseSystem", "case_system",
    "frequencies_over_speeds", "sweep", "FrequencyTable", "case_frequencies", "mac_matrix", "MODELS", "REFERENCES",
    "case_bending_problem", "case_model", "SHAPE_POINTS",
]


def sweep(system: CaseSystem, model: str, hub_speeds, count: int, reference: str = "steady") -> list[ModeSet]:
    """Deprecated name of :func:`samtb.analysis.frequencies.frequencies_over_speeds`."""
    warnings.warn("samtb.analysis.vibration.sweep is deprecated: use "
                  "samtb.analysis.frequencies.frequencies_over_speeds", DeprecationWarning, stacklevel=2)
    return frequencies_over_speeds(system, model, hub_speeds, count, reference)
