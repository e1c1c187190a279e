"""Stage 1: the description of the system and its discretisation.

Description (SI units, immutable): :mod:`~samtb.model.beam` (the beam and the hub),
:mod:`~samtb.model.sections`, :mod:`~samtb.model.materials`, :mod:`~samtb.model.motion`
(prescribed or free hub). Discretisation: :mod:`~samtb.model.bases` (assumed modes per
field), :mod:`~samtb.model.quadrature` (the axial rule, from the number of modes),
:mod:`~samtb.model.equations` (the :class:`Model`: mass matrix and generalised forces
assembled from the energies). Imports only :mod:`samtb.common`.
"""

from samtb.model.attachments import PointMass
from samtb.model.equations import THEORIES, Model, ModelOptions, build_model

__all__ = ["THEORIES", "Model", "ModelOptions", "build_model", "PointMass"]
