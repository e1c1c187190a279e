"""The two errors a user meets: bad input (:class:`CaseError`) and a run that failed (:class:`SimulationError`).

The library raises :class:`CaseError` with the *case key* (``beam.length``, ``model.modes``) or the
argument of the function that was given a bad value, never a command-line flag: the command line
translates keys into its flags and exit codes (:mod:`samtb.cli`).
"""

from __future__ import annotations

from typing import Any

__all__ = ["CaseError", "MISSING", "SimulationError"]


class _Missing:
    """The ``value`` of a :class:`CaseError` for a key or table that is absent."""

    def __repr__(self) -> str:
        return "(missing)"


MISSING = _Missing()


class CaseError(ValueError):
    """Invalid input: ``key`` is the dotted case key (or argument name), ``value`` what was given.

    ``str(error)`` is one line, ``key = value: reason``, e.g. ``beam.length = -8.0: must be > 0``.
    """

    def __init__(self, key: str, value: Any, reason: str):
        self.key, self.value, self.reason = key, value, reason
        super().__init__(f"{key} = {value!r}: {reason}" if key else reason)


class SimulationError(RuntimeError):
    """A simulation that could not finish. ``time`` [s] is where it stopped; ``result`` holds what was computed."""

    def __init__(self, message: str, time: float, result=None):
        super().__init__(message)
        self.time = time
        self.result = result
