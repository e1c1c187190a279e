"""The choice lists of the vibration analyses, written once: models, bending planes, theories, references.

The library validates against these and the command line builds its ``click.Choice`` lists and
help from them (:mod:`samtb.cli.vibration`). This module imports nothing, so the command line can
read it without loading numpy or scipy.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["VibrationModel", "VIBRATION_MODELS", "MODELS", "PLANES", "BENDING_THEORIES", "REFERENCES"]


@dataclass(frozen=True)
class VibrationModel:
    """One eigenproblem a case can be analysed with.

    ``plane`` is the bending plane of a bending-only problem (:func:`samtb.analysis.bending.bending_problem`),
    ``None`` for the coupled model (:func:`samtb.analysis.coupled.linearise`); ``summary`` is the
    one-line description the command line shows.
    """

    name: str
    plane: str | None
    summary: str


#: name -> model, in the order the error messages and ``--help`` list them.
VIBRATION_MODELS = {m.name: m for m in (
    VibrationModel("bending", "chordwise", "chordwise bending only (paper §3)"),
    VibrationModel("coupled", None, "the planar model linearised about its steady state (bending, stretch, Coriolis)"),
    VibrationModel("flapwise", "flapwise", "bending out of the plane of rotation (the classical tables)"),
)}
MODELS = tuple(VIBRATION_MODELS)
#: Bending planes: in the plane of rotation (with the centrifugal softening) or out of it.
PLANES = ("chordwise", "flapwise")
#: Theories of the bending-only problems (the comparison kinematics "hybrid" and "linear" have no bending-only form).
BENDING_THEORIES = ("euler-bernoulli", "timoshenko")
#: States a coupled model can be linearised about: the steady stretched equilibrium (consistent), or the
#: undeformed configuration (the convention of Yoo & Shin 1998 and Hamza-Cherif & Houmat 2004).
REFERENCES = ("steady", "undeformed")
