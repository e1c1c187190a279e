"""The plan of a study: its cases, each validated, and the distinct runs, each named by a hash.

Role in the sweep: :mod:`samtb.sweep.study` reads a study file into a :class:`~samtb.sweep.study.Study`;
this module expands it (:func:`plan_study`, called by :meth:`Study.plan`) into a :class:`Plan` of
:class:`StudyCase` points and :class:`Run` units of work; :mod:`samtb.sweep.executor` computes the runs
and :mod:`samtb.sweep.dataset` assembles them.

A run is named by :func:`config_hash`, the SHA-256 of the canonical JSON (:func:`canonical_json`) of
everything that changes its numbers -- the complete case, the analysis, its options and the samtb
version -- so that equal runs share one entry of the :class:`~samtb.sweep.store.CaseStore`, whichever
study asks for them.

Imports :mod:`samtb.io.case` (case validation) and :mod:`samtb.common`; it knows a study only
through the attributes it reads (``shape``, ``axes``, ``analyses``, ``options``, ``case_data``).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from samtb import __version__
from samtb.common.errors import MISSING, CaseError, SimulationError
from samtb.io.case import case_from_dict

if TYPE_CHECKING:
    from samtb.sweep.study import Study

__all__ = ["Run", "StudyCase", "Plan", "plan_study", "canonical_json", "config_hash"]


# --------------------------------------------------------------------------- hashing
def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return str(value)


def canonical_json(value) -> str:
    """Deterministic JSON: sorted keys, no whitespace, shortest round-trip floats, ASCII only."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=True,
                      default=_json_default)


def config_hash(case: dict, analysis: str, options: dict | None = None) -> str:
    r"""The store key of one run: 64 lowercase hex digits.

    .. math:: h = \mathrm{SHA256}\big(\mathrm{canonical\_json}(\{\text{samtb\_version}, \text{analysis},
              \text{options}, \text{case}\})\big)

    The case's display name is not part of it: only what changes the numbers is.
    """
    doc = {"samtb_version": __version__, "analysis": analysis, "options": options or {}, "case": case}
    return hashlib.sha256(canonical_json(doc).encode("ascii")).hexdigest()


# --------------------------------------------------------------------------- one-line messages
def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line, as a failed run records it."""
    text = " ".join(str(exc).split())
    if isinstance(exc, CaseError):
        return text
    if isinstance(exc, SimulationError):
        return f"simulation failed at t = {exc.time:.6g} s: {text}" if text else f"simulation failed at t = {exc.time:.6g} s"
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


# --------------------------------------------------------------------------- the plan
@dataclass(frozen=True)
class Run:
    """One unit of work: an analysis of one case, named by the hash of its full configuration."""

    hash: str
    analysis: str
    options: dict
    case: dict
    name: str
    invalid: str | None = None   # the one-line validation error, if the case is invalid

    def payload(self) -> dict:
        """The plain data :func:`samtb.sweep.executor.run_task` takes (it travels to the workers)."""
        return {"hash": self.hash, "analysis": self.analysis, "options": self.options, "case": self.case,
                "name": self.name, "samtb_version": __version__}


@dataclass(frozen=True)
class StudyCase:
    """One point of the study: its index along the study dimensions and its runs (one per analysis)."""

    position: int
    index: tuple
    name: str
    data: dict
    runs: dict
    error: str | None = None


@dataclass(frozen=True)
class Plan:
    """The expanded study: cases in C order over ``shape``, and the distinct runs."""

    study: "Study"
    cases: tuple
    runs: tuple      # distinct runs (several cases may share one)

    @property
    def shape(self) -> tuple:
        return self.study.shape

    @property
    def invalid(self) -> list[StudyCase]:
        return [c for c in self.cases if c.error]


def _validate(data: dict, name: str, analyses: tuple) -> CaseError | None:
    """The validation error of one case (None when valid): :func:`case_from_dict`, plus the tables a simulation needs."""
    try:
        case = case_from_dict(data, name=name)
        if "simulate" in analyses:
            for table, present in (("beam", case.beam), ("motion", case.motion), ("simulation", case.simulation)):
                if present is None:
                    raise CaseError(table, MISSING, f"a simulation needs a [{table}] table")
    except CaseError as exc:
        return exc
    except Exception as exc:  # noqa: BLE001 - a validator that slips: still this case's one-line error
        return CaseError("", MISSING, one_line(exc))
    return None


def plan_study(study: "Study") -> Plan:
    """Expand the axes of ``study``, validate every case, hash every run.

    Raises :class:`CaseError` when every case is invalid (then the study itself is:
    the message names the key, prefixed ``base.`` when no axis sets it).
    """
    cases, runs, seen, errors = [], [], {}, []
    for position, index in enumerate(np.ndindex(*study.shape) if study.shape else [()]):
        data, name = study.case_data(index)
        error = _validate(data, name, study.analyses)
        if error is not None:
            errors.append(error)
        case_runs = {}
        for analysis in study.analyses:
            options = study.options(analysis)
            key = config_hash(data, analysis, options)
            run = Run(key, analysis, options, data, name, None if error is None else str(error))
            case_runs[analysis] = run
            if key not in seen:
                seen[key] = run
                runs.append(run)
        cases.append(StudyCase(position, tuple(int(i) for i in index), name, data, case_runs,
                               None if error is None else str(error)))
    if len(errors) == len(cases):
        exc = errors[0]
        touched = bool(exc.key) and any(
            exc.key == a.key or exc.key.startswith(a.key + ".") or a.key.startswith(exc.key + ".")
            for a in study.axes)
        if touched:
            raise CaseError(exc.key, exc.value, f"{exc.reason} (every case of the study is invalid)")
        raise CaseError(f"base.{exc.key}" if exc.key else "base", exc.value, exc.reason)
    return Plan(study, tuple(cases), tuple(runs))
