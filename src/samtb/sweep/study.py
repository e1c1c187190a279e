"""Study files: the schema of a parameter study and its parsing into a :class:`Study`.

Role in the sweep (see ``docs/sweeps.md``): a *study* (TOML) is a base case -- every table of a case
file nested under ``[base]`` -- plus ``[axes]``, dotted case keys mapped to lists of values, combined
as a Cartesian product or zipped (``[sweep] combine``), and the analyses to run on every case: time
simulations (``"simulate"``) and/or frequency analyses (``"frequencies"``,
:func:`samtb.analysis.vibration.case_frequencies`).

The stages of a sweep, one module each:

1. here, :func:`study_from_dict` / :func:`load_study` validate the study file (unknown tables or keys,
   a bad ``combine``, zip axes of unequal length, an axis key that is not in the case schema, ...: a
   one-line :class:`~samtb.common.errors.CaseError` naming the study key, e.g. ``axes."motion.omega"``);
2. :meth:`Study.plan` (:mod:`samtb.sweep.plan`) expands the axes into cases, validates each one and
   names every run by the hash of its configuration;
3. :func:`samtb.sweep.executor.execute` runs the runs missing from the store (:mod:`samtb.sweep.store`);
4. :func:`samtb.sweep.dataset.assemble` builds one :class:`xarray.Dataset` of the study, and
   :func:`samtb.sweep.plot.plot_study` draws a metric of it.

The case schema is read only through the public lookup of :mod:`samtb.io.case` (:data:`CASE_TABLES`,
:func:`~samtb.io.case.is_case_key`, :func:`~samtb.io.case.case_table_keys`, ...). Imports
:mod:`samtb.io.case`, :mod:`samtb.solve.results` (the names of the histories) and :mod:`samtb.common`.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal, Optional, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from samtb.analysis.registry import MODELS
from samtb.common.errors import MISSING, CaseError
from samtb.io.case import (CASE_TABLES, DEFAULT_KINDS, TABLE_KINDS, case_table_keys, is_case_key, parse_table,
                           read_toml)
from samtb.solve.results import CSV_COLUMNS
from samtb.sweep.plan import Plan, canonical_json, plan_study

__all__ = ["ANALYSES", "HISTORIES", "MAX_CASES", "Axis", "Study", "FrequenciesIn", "SweepIn", "load_study", "study_from_dict",
           "value_label"]

ANALYSES = ("simulate", "frequencies")
#: Histories of a simulation that go into the study Dataset (time is the ``t`` dimension).
HISTORIES = tuple(c for c in CSV_COLUMNS if c != "t")
_STUDY_TABLES = ("base", "axes", "sweep")
#: The most cases a study may expand to unless the caller allows more (``max_cases``, ``samtb sweep --max-cases``):
#: a plan holds every case in memory (a few kB each), and ten thousand runs are hours of computing.
MAX_CASES = 10_000
#: Names of the study Dataset that an axis dimension may not take.
_RESERVED_DIMS = {"t", "mode", "speed", "speed_index", "case", "status", "error", "frequency", "wall_time",
                  "solver_steps", "failed_at"} | set(HISTORIES) | {f"{a}_hash" for a in ANALYSES}


# --------------------------------------------------------------------------- study file schema
class _StrictIn(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class FrequenciesIn(_StrictIn):
    """``[sweep.frequencies]``: options of :func:`samtb.analysis.vibration.case_frequencies`."""

    model: Literal[MODELS] = "bending"
    count: Annotated[int, Field(ge=1, le=40)] = 3
    speeds: Optional[list[Annotated[float, Field(ge=0)]]] = None


class SweepIn(_StrictIn):
    combine: Literal["product", "zip"] = "product"
    analysis: Union[Literal["simulate", "frequencies"], list[Literal["simulate", "frequencies"]]] = "simulate"
    name: Optional[str] = None
    frequencies: FrequenciesIn = FrequenciesIn()


class _Short(list):
    """A list whose repr is abbreviated, so that error messages stay one short line."""

    def __repr__(self):
        if len(self) <= 6:
            return list.__repr__(self)
        head = ", ".join(repr(v) for v in self[:3])
        return f"[{head}, ... ({len(self)} values)]"


def _axis_key(key: str) -> str:
    return f'axes."{key}"'


# --------------------------------------------------------------------------- the study
@dataclass(frozen=True)
class Axis:
    """One study axis: the dotted case ``key``, its ``values``, and its dimension name in the Dataset."""

    key: str
    values: tuple
    dim: str

    @property
    def labels(self) -> list[str]:
        return [value_label(v) for v in self.values]

    def coordinate(self) -> np.ndarray:
        """The values as a coordinate array (numbers, strings or booleans; JSON text for tables and arrays)."""
        vals = list(self.values)
        if all(isinstance(v, bool) for v in vals):
            return np.array(vals, dtype=bool)
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            if all(isinstance(v, int) for v in vals):
                return np.array(vals, dtype=np.int64)
            return np.array(vals, dtype=float)
        if all(isinstance(v, str) for v in vals):
            return np.array(vals, dtype=object)
        return np.array([canonical_json(v) for v in vals], dtype=object)


def value_label(value) -> str:
    """A short readable form of an axis value: ``4`` for 4.0, JSON for tables and arrays."""
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (bool, int, str)):
        return str(value)
    return canonical_json(value)


@dataclass(frozen=True)
class Study:
    """A validated study: base case (nested dicts), axes, combination, analyses and their options."""

    name: str
    base: dict
    axes: tuple
    combine: str
    analyses: tuple
    frequencies: FrequenciesIn
    source: dict = field(default_factory=dict, repr=False)

    @property
    def dims(self) -> tuple:
        if not self.axes:
            return ()
        if self.combine == "zip":
            return ("case",)
        return tuple(a.dim for a in self.axes)

    @property
    def shape(self) -> tuple:
        if not self.axes:
            return ()
        if self.combine == "zip":
            return (len(self.axes[0].values),)
        return tuple(len(a.values) for a in self.axes)

    @property
    def size(self) -> int:
        """The number of cases, counted from the axis lengths (exact integers: nothing is expanded)."""
        return math.prod(self.shape)

    def describe(self) -> str:
        if not self.axes:
            return "1 case"
        if self.combine == "zip":
            return f"{self.size} cases: {', '.join(a.dim for a in self.axes)} zipped"
        return f"{self.size} cases: " + " x ".join(f"{len(a.values)} {a.dim}" for a in self.axes)

    def options(self, analysis: str) -> dict:
        if analysis == "frequencies":
            f = self.frequencies
            return {"model": f.model, "count": f.count, "speeds": f.speeds}
        return {}

    def case_data(self, index: tuple) -> tuple[dict, str]:
        """The full case (nested dicts) at ``index`` and a readable name such as ``omega=4,index=0.5``."""
        data = copy.deepcopy(self.base)
        names = []
        for axis, value in self._values_at(index):
            _set_key(data, axis.key, copy.deepcopy(value))
            names.append(f"{axis.dim}={value_label(value)}")
        return data, ",".join(names) or self.name

    def _values_at(self, index: tuple):
        if self.combine == "zip":
            return [(a, a.values[index[0]]) for a in self.axes]
        return [(a, a.values[i]) for a, i in zip(self.axes, index)]

    def check_size(self, max_cases: int | None = MAX_CASES):
        """Raise :class:`CaseError` (key ``max_cases``, value the count) when the study has more than
        ``max_cases`` cases (None: no limit). Counts from the axis lengths, expands nothing."""
        if max_cases is not None and self.size > max_cases:
            raise CaseError("max_cases", max_cases,
                            f"the study has {self.describe()}: more than this limit "
                            f"(raise it, or use fewer axis values)")

    def plan(self, max_cases: int | None = MAX_CASES) -> Plan:
        """Expand the axes, validate every case, hash every run (:func:`samtb.sweep.plan.plan_study`).

        Refuses (:meth:`check_size`) a study of more than ``max_cases`` cases before expanding it.
        Raises :class:`CaseError` when every case is invalid (then the study itself is:
        the message names the key, prefixed ``base.`` when no axis sets it).
        """
        self.check_size(max_cases)
        return plan_study(self)


def _set_key(data: dict, key: str, value):
    parts = key.split(".")
    node = data
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


def _flatten_axes(table: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            if not v:
                raise CaseError(_axis_key(key), v, "must be an array of values")
            out.update(_flatten_axes(v, key + "."))
        else:
            out[key] = v
    return out


def study_from_dict(data: dict, name: str = "study") -> Study:
    """Validate a study given as nested dictionaries (the parsed TOML); raise a one-line :class:`CaseError`."""
    if not isinstance(data, dict):
        raise CaseError("", data, "a study must be a table of tables")
    for key in data:
        if key not in _STUDY_TABLES:
            if key in CASE_TABLES and not any(k in data for k in _STUDY_TABLES):
                raise CaseError("", None, "this is a case file: use samtb simulate (a study file has "
                                          f"the tables {_STUDY_TABLES})")
            raise CaseError(key, data[key], f"unknown table (expected one of {_STUDY_TABLES})")
    if "base" not in data:
        raise CaseError("base", MISSING, "required table is missing (the base case: [base.beam], ...)")
    base = data["base"]
    if not isinstance(base, dict):
        raise CaseError("base", base, "must be a table")
    for key, table in base.items():
        if key not in CASE_TABLES:
            raise CaseError(f"base.{key}", table, f"unknown table (expected one of {CASE_TABLES})")
        if not isinstance(table, dict):
            raise CaseError(f"base.{key}", table, "must be a table")
    sweep_raw = data.get("sweep", {})
    if isinstance(sweep_raw, dict) and "analysis" in sweep_raw:
        _check_analysis(sweep_raw["analysis"])
    sweep = parse_table(SweepIn, sweep_raw, "sweep")
    analyses = (sweep.analysis,) if isinstance(sweep.analysis, str) else tuple(dict.fromkeys(sweep.analysis))
    if not analyses:
        raise CaseError("sweep.analysis", [], f"needs at least one of {ANALYSES}")
    axes_raw = data.get("axes", {})
    if not isinstance(axes_raw, dict):
        raise CaseError("axes", axes_raw, "must be a table of dotted case keys -> arrays of values")
    axes_flat = _flatten_axes(axes_raw)
    _check_axes(base, axes_flat, sweep.combine)
    dims = _dimension_names(list(axes_flat))
    axes = tuple(Axis(k, tuple(v), dims[k]) for k, v in axes_flat.items())
    study_name = sweep.name or name
    return Study(study_name, base, axes, sweep.combine, analyses, sweep.frequencies, source=data)


def _check_analysis(value):
    """``sweep.analysis``: one of :data:`ANALYSES` or an array of them (checked here so that the error names
    the key itself, not pydantic's label of a union member)."""
    values = value if isinstance(value, list) else [value]
    for v in values:
        if not isinstance(v, str) or v not in ANALYSES:
            raise CaseError("sweep.analysis", value, f"must be one of {ANALYSES} or an array of them")


def _same_number_key(value):
    """A comparison key under which 4 and 4.0 are equal (they are one coordinate value), recursively."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return canonical_json(value)
    if isinstance(value, (int, float)):
        return canonical_json(float(value))
    if isinstance(value, list):
        return "[" + ",".join(_same_number_key(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(f"{canonical_json(k)}:{_same_number_key(v)}" for k, v in sorted(value.items())) + "}"
    return canonical_json(value)


def _check_axes(base: dict, axes: dict, combine: str):
    keys = list(axes)
    for key, values in axes.items():
        shown = _Short(values) if isinstance(values, list) else values
        if not isinstance(values, list):
            raise CaseError(_axis_key(key), values, "must be an array of values")
        if not values:
            raise CaseError(_axis_key(key), shown, "must have at least one value")
        parts = key.split(".")
        if any(not p for p in parts):
            raise CaseError(_axis_key(key), shown, "is not a dotted case key such as 'motion.omega'")
        table = parts[0]
        if table not in CASE_TABLES:
            raise CaseError(_axis_key(key), shown, f"unknown case table {table!r} (expected one of {CASE_TABLES})")
        kinds = _axis_kinds(table, base, axes)
        if not is_case_key(key, kinds):
            where = ".".join(parts[:-1])
            kind_note = f" (kind {', '.join(sorted(map(repr, kinds)))})" if kinds and len(parts) == 2 else ""
            known = case_table_keys(key, kinds)
            has = f"[{where}]{kind_note} has keys: {', '.join(known)}" if known else f"{where!r} is not a table"
            raise CaseError(_axis_key(key), shown, f"not a key of the case schema ({has})")
        # the base must leave room for the key: every intermediate must be a table
        node = base
        for i, part in enumerate(parts[:-1]):
            if not isinstance(node, dict):
                break
            node = node.get(part)
            if node is None:
                break
            if not isinstance(node, dict):
                raise CaseError(_axis_key(key), shown,
                                f"base.{'.'.join(parts[:i + 1])} = {node!r} is not a table, so it has no key {parts[i + 1]!r}")
        for other in keys:
            if other != key and other.startswith(key + "."):
                raise CaseError(_axis_key(other), _Short(axes[other]), f"overlaps the axis {key!r}")
        if combine == "product":
            labels = [_same_number_key(v) for v in values]
            if len(set(labels)) != len(labels):
                first = {}
                for v, lab in zip(values, labels):
                    if lab in first:
                        same = "" if repr(first[lab]) == repr(v) else f" ({first[lab]!r} and {v!r} are the same value)"
                        raise CaseError(_axis_key(key), shown, f"value {v!r} appears twice{same}")
                    first[lab] = v
    if combine == "zip" and axes:
        lengths = {k: len(v) for k, v in axes.items()}
        first = keys[0]
        for key in keys[1:]:
            if lengths[key] != lengths[first]:
                raise CaseError(_axis_key(key), _Short(axes[key]),
                                f"zip needs axes of equal length: {lengths[key]} values, but {first!r} has {lengths[first]}")


def _axis_kinds(table: str, base: dict, axes: dict) -> set | None:
    """The kinds the table ``[table]`` takes in the study: the base's and those its axes set (None: no kinds)."""
    if table not in TABLE_KINDS:
        return None
    default = DEFAULT_KINDS[table]
    kinds = set()
    base_table = base.get(table)
    if isinstance(base_table, dict) and isinstance(base_table.get("kind", default), (str, type(None))):
        kinds.add(base_table.get("kind", default))   # a list or table as kind: refused when the cases are made
    kind_axis = axes.get(f"{table}.kind")
    if isinstance(kind_axis, list):
        kinds |= {k for k in kind_axis if isinstance(k, str)}
    whole = axes.get(table)
    if isinstance(whole, list):
        kinds |= {v.get("kind", default) for v in whole
                  if isinstance(v, dict) and isinstance(v.get("kind", default), (str, type(None)))}
    kinds.discard(None)
    return kinds


def _dimension_names(keys: list[str]) -> dict[str, str]:
    """Last component of the dotted key when unique and not reserved, else the full key with ``_`` for dots."""
    last = [k.split(".")[-1] for k in keys]
    names = {}
    for key, short in zip(keys, last):
        if last.count(short) == 1 and short not in _RESERVED_DIMS and short.isidentifier():
            names[key] = short
        else:
            names[key] = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in key)
    return names


def load_study(path) -> Study:
    """Read and validate the study file at ``path``."""
    return study_from_dict(read_toml(path), name=Path(path).stem)


