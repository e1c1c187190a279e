"""Parameter studies: a base case, axes over case keys, parallel execution on Dask, one Dataset.

A *study* (TOML, see ``docs/sweeps.md``) is a base case -- every table of a case
file nested under ``[base]`` -- plus ``[axes]``, dotted case keys mapped to
lists of values, combined as a Cartesian product or zipped (``[sweep]``), and the
analyses to run on every case: time simulations (``"simulate"``) and/or
frequency analyses (``"frequencies"``, :mod:`samtb.analysis.vibration`).

The data flow:

1. :func:`study_from_dict` validates the study file (unknown tables or keys, a
   bad ``combine``, zip axes of unequal length, an axis key that is not in the
   case schema, ...: a one-line :class:`~samtb.io.case.CaseError` naming the key);
2. :meth:`Study.plan` expands the axes into cases, validates every case with
   :func:`samtb.case_from_dict` (an invalid axis value makes that case fail with
   its one-line message; a study whose every case is invalid is an invalid study)
   and names every run by :func:`config_hash`, the SHA-256 of its canonical JSON
   configuration and the samtb version;
3. :func:`execute` runs the runs missing from the :class:`~samtb.sweep.store.CaseStore`
   -- in-process, on a Dask ``LocalCluster`` of worker processes, or on a running
   Dask cluster -- and stores each result as it arrives (``as_completed``);
4. :func:`assemble` builds one :class:`xarray.Dataset` from the store, with the
   study axes as dimensions (and ``t``, or ``speed`` and ``mode``), and
   :func:`summary_table` the per-case summary (max |v_tip|, its time, final
   values, first frequencies).

:func:`run_task` is the unit of work shipped to the workers: it takes plain data
and returns plain data, so it runs unchanged in-process or on any machine that
has the same samtb installed.
"""

from __future__ import annotations

import copy
import hashlib
import importlib.util
import itertools
import json
import logging
import math
import os
import socket
import time
import traceback as _traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Callable, Literal, Optional, Union, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from samtb import __version__
from samtb.io import case as _config
from samtb.io.case import CaseError, case_from_dict, read_toml
from samtb.solve.results import CSV_COLUMNS, _UNITS
from samtb.sweep.store import STATUS_FAILED, STATUS_OK, CaseStore, Record, file_mode

__all__ = [
    "ANALYSES", "Axis", "Study", "StudyCase", "Run", "Plan", "Outcome", "load_study", "study_from_dict",
    "config_hash", "canonical_json", "run_task", "execute", "assemble", "summary_table", "write_summary_csv",
    "write_dataset", "metric", "METRIC_HELP", "THREAD_ENV", "default_store", "local_cluster", "open_study",
    "plot_study",
]

ANALYSES = ("simulate", "frequencies")
#: One BLAS/OpenMP thread per worker process: the workers are the parallelism.
THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "VECLIB_MAXIMUM_THREADS": "1", "NUMEXPR_NUM_THREADS": "1"}
#: Histories of a simulation that go into the study Dataset (time is the ``t`` dimension).
HISTORIES = tuple(c for c in CSV_COLUMNS if c != "t")
_STUDY_TABLES = ("base", "axes", "sweep")
_CASE_TABLES = _config._TABLES
_MISSING = getattr(_config, "MISSING", getattr(_config, "_MISSING", None))
_RESERVED_DIMS = {"t", "mode", "speed", "speed_index", "case", "status", "error", "frequency", "wall_time",
                  "solver_steps", "failed_at"} | set(HISTORIES) | {f"{a}_hash" for a in ANALYSES}


# --------------------------------------------------------------------------- study file schema
class _StrictIn(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class FrequenciesIn(_StrictIn):
    """``[sweep.frequencies]``: options of :func:`samtb.analysis.vibration.case_frequencies`."""

    model: str = "bending"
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


# --------------------------------------------------------------------------- schema introspection
def _submodels(annotation) -> list[type[BaseModel]]:
    """The pydantic models that may appear inside ``annotation`` (Optional, Union, Annotated, list...)."""
    found = []
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    for arg in get_args(annotation):
        found.extend(_submodels(arg))
    return found


_DEFAULT_KIND = {"material": "homogeneous", "motion": None}


def _table_models(table: str, kinds: set | None) -> list[type[BaseModel]]:
    variants = {"material": _config._MATERIALS, "motion": _config._MOTIONS}.get(table)
    if variants is None:
        single = {"hub": _config.HubIn, "beam": _config.BeamIn, "model": _config.ModelIn,
                  "simulation": _config.SimulationIn, "dimensionless": _config.DimensionlessIn,
                  "vibration": _config.VibrationIn}
        return [single[table]]
    if kinds and all(k in variants for k in kinds):
        return [variants[k] for k in kinds]
    return list(variants.values())


def _open_mapping(annotation) -> bool:
    """Whether ``annotation`` admits a free-form table (``dict[...]``), whose keys are checked later."""
    if annotation is dict or getattr(annotation, "__origin__", None) is dict:
        return True
    return any(_open_mapping(a) for a in get_args(annotation))


#: Fields validated as free-form tables by config.py and parsed later with one of these models.
_LATE_MODELS = {"torque": ("PulseIn", "TorqueTableIn")}


def _field_models(fld, name: str) -> list[type[BaseModel]]:
    models = _submodels(fld.annotation)
    for cls_name in _LATE_MODELS.get(name, ()):
        cls = getattr(_config, cls_name, None)
        if isinstance(cls, type) and issubclass(cls, BaseModel) and cls not in models:
            models.append(cls)
    return models


def _schema_has(models: list[type[BaseModel]], parts: list[str]) -> bool:
    if not parts:
        return True
    for model in models:
        fld = model.model_fields.get(parts[0])
        if fld is None:
            continue
        if len(parts) == 1:
            return True
        sub = _field_models(fld, parts[0])
        if _schema_has(sub, parts[1:]) or (not sub and _open_mapping(fld.annotation)):
            return True
    return False


def _models_at(models: list[type[BaseModel]], parts: list[str]) -> list[type[BaseModel]]:
    for part in parts:
        nxt = []
        for model in models:
            fld = model.model_fields.get(part)
            if fld is not None:
                nxt.extend(_field_models(fld, part))
        models = nxt
    return models


def _field_names(models) -> list[str]:
    names = []
    for m in models:
        names += [n for n in m.model_fields if n not in names]
    return names


# --------------------------------------------------------------------------- the study
@dataclass(frozen=True)
class Axis:
    """One study axis: the dotted case ``key``, its ``values``, and its dimension name in the Dataset."""

    key: str
    values: tuple
    dim: str

    @property
    def labels(self) -> list[str]:
        return [_label(v) for v in self.values]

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


def _label(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (bool, int, str)):
        return str(value)
    return canonical_json(value)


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
        return int(np.prod(self.shape)) if self.shape else 1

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
            names.append(f"{axis.dim}={_label(value)}")
        return data, ",".join(names) or self.name

    def _values_at(self, index: tuple):
        if self.combine == "zip":
            return [(a, a.values[index[0]]) for a in self.axes]
        return [(a, a.values[i]) for a, i in zip(self.axes, index)]

    def plan(self) -> Plan:
        """Expand the axes, validate every case, hash every run.

        Raises :class:`CaseError` when every case is invalid (then the study itself is:
        the message names the key, prefixed ``base.`` when no axis sets it).
        """
        cases, runs, seen, errors = [], [], {}, []
        for position, index in enumerate(np.ndindex(*self.shape) if self.shape else [()]):
            data, name = self.case_data(index)
            error = None
            try:
                case = case_from_dict(data, name=name)
                if "simulate" in self.analyses:
                    for table, present in (("beam", case.beam), ("motion", case.motion), ("simulation", case.simulation)):
                        if present is None:
                            raise CaseError(table, _MISSING, f"a simulation needs a [{table}] table")
            except CaseError as exc:
                error = exc
            except Exception as exc:  # noqa: BLE001 - a validator that slips: still this case's one-line error
                error = CaseError("", _MISSING, _one_line(exc))
            if error is not None:
                errors.append(error)
            case_runs = {}
            for analysis in self.analyses:
                options = self.options(analysis)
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
                for a in self.axes)
            if touched:
                raise CaseError(exc.key, exc.value, f"{exc.reason} (every case of the study is invalid)")
            raise CaseError(f"base.{exc.key}" if exc.key else "base", exc.value, exc.reason)
        return Plan(self, tuple(cases), tuple(runs))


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
            raise CaseError(key, data[key], f"unknown table (expected one of {_STUDY_TABLES})")
    if "base" not in data:
        raise CaseError("base", _MISSING, "required table is missing (the base case: [base.beam], ...)")
    base = data["base"]
    if not isinstance(base, dict):
        raise CaseError("base", base, "must be a table")
    for key, table in base.items():
        if key not in _CASE_TABLES:
            raise CaseError(f"base.{key}", table, f"unknown table (expected one of {_CASE_TABLES})")
        if not isinstance(table, dict):
            raise CaseError(f"base.{key}", table, "must be a table")
    sweep_raw = data.get("sweep", {})
    sweep = _config._parse(SweepIn, sweep_raw, "sweep")
    analyses = (sweep.analysis,) if isinstance(sweep.analysis, str) else tuple(dict.fromkeys(sweep.analysis))
    if not analyses:
        raise CaseError("sweep.analysis", [], f"needs at least one of {ANALYSES}")
    if "frequencies" in analyses and importlib.util.find_spec("samtb.analysis.vibration") is None:
        raise CaseError("sweep.analysis", sweep.analysis,
                        "'frequencies' needs the samtb.analysis.vibration module, which this installation lacks")
    axes_raw = data.get("axes", {})
    if not isinstance(axes_raw, dict):
        raise CaseError("axes", axes_raw, "must be a table of dotted case keys -> arrays of values")
    axes_flat = _flatten_axes(axes_raw)
    _check_axes(base, axes_flat, sweep.combine)
    dims = _dimension_names(list(axes_flat))
    axes = tuple(Axis(k, tuple(v), dims[k]) for k, v in axes_flat.items())
    study_name = sweep.name or name
    return Study(study_name, base, axes, sweep.combine, analyses, sweep.frequencies, source=data)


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
        if table not in _CASE_TABLES:
            raise CaseError(_axis_key(key), shown, f"unknown case table {table!r} (expected one of {_CASE_TABLES})")
        kinds = None
        if table in _DEFAULT_KIND:
            kinds = set()
            base_table = base.get(table)
            if isinstance(base_table, dict):
                kinds.add(base_table.get("kind", _DEFAULT_KIND[table]))
            kind_axis = axes.get(f"{table}.kind")
            if isinstance(kind_axis, list):
                kinds |= {k for k in kind_axis if isinstance(k, str)}
            whole = axes.get(table)
            if isinstance(whole, list):
                kinds |= {v.get("kind", _DEFAULT_KIND[table]) for v in whole if isinstance(v, dict)}
            kinds.discard(None)
        try:
            models = _table_models(table, kinds)
        except (AttributeError, KeyError):   # pragma: no cover - the schema moved: leave it to case validation
            models = None
        if models is not None and not _schema_has(models, parts[1:]):
            parent = _models_at(models, parts[1:-1])
            where = ".".join(parts[:-1])
            kind_note = f" (kind {', '.join(sorted(map(repr, kinds)))})" if kinds and len(parts) == 2 else ""
            known = _field_names(parent)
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
            labels = [canonical_json(v) for v in values]
            if len(set(labels)) != len(labels):
                dup = next(v for v, lab in zip(values, labels) if labels.count(lab) > 1)
                raise CaseError(_axis_key(key), shown, f"value {dup!r} appears twice")
    if combine == "zip" and axes:
        lengths = {k: len(v) for k, v in axes.items()}
        first = keys[0]
        for key in keys[1:]:
            if lengths[key] != lengths[first]:
                raise CaseError(_axis_key(key), _Short(axes[key]),
                                f"zip needs axes of equal length: {lengths[key]} values, but {first!r} has {lengths[first]}")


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
    """SHA-256 (hex) of the canonical JSON of the full configuration of one run and the samtb version.

    The case's display name is not part of it: only what changes the numbers is.
    """
    doc = {"samtb_version": __version__, "analysis": analysis, "options": options or {}, "case": case}
    return hashlib.sha256(canonical_json(doc).encode("ascii")).hexdigest()


# --------------------------------------------------------------------------- BLAS threads
_BLAS_CONTROLS = None


def _blas_controls() -> list:
    """(get, set) ctypes functions of every OpenBLAS loaded in this process (numpy's and scipy's)."""
    global _BLAS_CONTROLS
    if _BLAS_CONTROLS is not None:
        return _BLAS_CONTROLS
    controls = []
    try:
        import ctypes

        import scipy.linalg  # noqa: F401 - load scipy's BLAS too

        with open("/proc/self/maps") as fh:
            paths = sorted({line.split()[-1] for line in fh if "openblas" in line.lower() and "/" in line})
        for path in paths:
            lib = ctypes.CDLL(path)
            for prefix in ("scipy_openblas", "openblas"):
                for suffix in ("64_", ""):
                    get = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
                    put = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
                    if get is not None and put is not None:
                        get.restype = ctypes.c_int
                        put.argtypes = [ctypes.c_int]
                        controls.append((get, put))
                        break
                else:
                    continue
                break
    except Exception:  # noqa: BLE001 - not Linux, or an unknown BLAS: leave the threads alone
        controls = []
    _BLAS_CONTROLS = controls
    return controls


class single_blas_thread:
    """Context manager: one BLAS thread while a case runs, whatever the process's environment.

    A multithreaded BLAS sums in another order, which the adaptive integrator turns
    into differences of ~1e-10 relative: with one thread a case gives the same bits
    in-process, on a LocalCluster worker and on a remote worker. (``threadpoolctl``
    is used when installed; otherwise OpenBLAS is set directly through ctypes.)
    """

    def __enter__(self):
        self._limiter = None
        try:
            from threadpoolctl import threadpool_limits

            self._limiter = threadpool_limits(1)
            return self
        except ImportError:
            pass
        self._saved = [(get, put, get()) for get, put in _blas_controls()]
        for _, put, _ in self._saved:
            put(1)
        return self

    def __exit__(self, *exc):
        if self._limiter is not None:
            self._limiter.restore_original_limits()
            return False
        for _, put, n in self._saved:
            put(n)
        return False


# --------------------------------------------------------------------------- the unit of work
def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    if isinstance(exc, CaseError):
        return text
    from samtb.solve.integrate import SimulationError

    if isinstance(exc, SimulationError):
        return f"simulation failed at t = {exc.time:.6g} s: {text}" if text else f"simulation failed at t = {exc.time:.6g} s"
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def run_task(payload: dict) -> dict:
    """Run one analysis of one case (plain data in, plain data out); never raises for a failing case.

    Returns a dict with ``hash``, ``analysis``, ``status`` (``"ok"``/``"failed"``),
    ``arrays``, ``info``, ``error`` (one line) and ``traceback``.
    """
    start, cpu_start = time.perf_counter(), time.process_time()
    analysis = payload["analysis"]
    info = {"host": socket.gethostname(), "pid": os.getpid(), "samtb_version": __version__, "name": payload.get("name", "")}
    out = {"hash": payload["hash"], "analysis": analysis, "status": STATUS_OK, "arrays": {}, "info": info,
           "error": "", "traceback": ""}
    try:
        with single_blas_thread():
            out["arrays"], extra = _analyse(payload)
        info.update(extra)
    except Exception as exc:  # noqa: BLE001 - a failing case is a result, recorded with its message
        from samtb.solve.integrate import SimulationError

        out.update(status=STATUS_FAILED, arrays={}, error=_one_line(exc), traceback=_traceback.format_exc())
        if isinstance(exc, SimulationError):
            info["failed_at"] = float(exc.time)
    info["wall_time"] = time.perf_counter() - start
    info["cpu_time"] = time.process_time() - cpu_start
    return out


def _analyse(payload: dict) -> tuple[dict, dict]:
    """The arrays and the info of one run; raises what the analysis raises."""
    analysis = payload["analysis"]
    case = case_from_dict(payload["case"], name=payload.get("name", "case"))
    if analysis == "simulate":
        from samtb.api import simulate

        result = simulate(case)
        s = result.stats
        arrays = {name: np.asarray(values, dtype=float) for name, values in result.columns().items()}
        return arrays, dict(solver_method=s.method, solver_steps=int(s.steps), rhs_evaluations=int(s.rhs_evaluations),
                            jacobian_evaluations=int(s.jacobian_evaluations), solver_wall_time=float(s.wall_time))
    if analysis == "frequencies":
        from samtb.analysis.vibration import case_frequencies   # lazily: the module is optional

        opts = payload.get("options", {})
        table = case_frequencies(case, model=opts.get("model", "bending"), count=int(opts.get("count", 3)),
                                 speeds=opts.get("speeds"))
        speeds = np.atleast_1d(np.asarray(table.speeds, dtype=float))
        freqs = np.asarray(table.frequencies, dtype=float).reshape(speeds.size, -1)
        units = getattr(table, "units", None)
        return {"speed": speeds, "frequency": freqs}, ({"frequency_units": units} if isinstance(units, str) else {})
    raise ValueError(f"unknown analysis {analysis!r}")


def worker_version() -> str:
    """The samtb version of the process that runs this (used to check the workers of a cluster)."""
    return __version__


def _record(out: dict, run: Run) -> Record:
    info = dict(out.get("info", {}))
    info["config"] = run.case
    info["options"] = run.options
    return Record(hash=out["hash"], analysis=out["analysis"], status=out["status"], arrays=out.get("arrays", {}),
                  info=info, error=out.get("error", ""), traceback=out.get("traceback", ""))


# --------------------------------------------------------------------------- execution
@dataclass
class Outcome:
    """What :func:`execute` did: run counts, the lost runs (with the reason) and the wall time."""

    total: int = 0           # distinct runs of the study
    reused: int = 0          # found in the store
    pending: int = 0         # to compute in this session
    computed: int = 0        # computed now (ok or failed)
    failed: int = 0          # failures among computed and invalid ones recorded now
    invalid: int = 0         # invalid cases recorded now (no computation)
    lost: list = field(default_factory=list)   # (run, message): not stored, re-run to compute
    wall_time: float = 0.0
    executor: str = ""
    started: float = field(default_factory=time.perf_counter)

    @property
    def done(self) -> int:
        return self.computed + len(self.lost)

    @property
    def complete(self) -> bool:
        return not self.lost and self.computed >= self.pending

    def eta(self) -> float | None:
        elapsed = time.perf_counter() - self.started
        if self.done == 0:
            return None
        return elapsed / self.done * max(self.pending - self.done, 0)


def default_store(output) -> Path:
    """The store directory of a study result file: ``<output>.store`` beside it."""
    output = Path(output)
    return output.with_name(output.name + ".store")


def _pending_runs(plan: Plan, store: CaseStore, retry_failed: bool, outcome: Outcome) -> list[Run]:
    """The runs to do now: those not in the store (or unreadable there), and failed ones if ``retry_failed``.

    An invalid case stays recorded: its validation error does not change on a re-run.
    """
    present = store.keys()
    pending = []
    for run in plan.runs:
        rec = store.get(run.hash) if run.hash in present else None
        if rec is None or (retry_failed and not rec.ok and run.invalid is None):
            pending.append(run)
        else:
            outcome.reused += 1
    return pending


def execute(plan: Plan, store: CaseStore, *, workers: int = 1, scheduler: str | None = None,
            client=None, retry_failed: bool = False,
            on_record: Callable[[Record, Outcome], None] | None = None,
            progress: Callable[[Outcome], None] | None = None) -> Outcome:
    """Compute the runs of ``plan`` missing from ``store``, storing each one as it completes.

    ``workers = 1`` without ``scheduler``/``client`` runs in this process; ``workers > 1``
    starts a Dask ``LocalCluster`` of that many single-threaded worker processes;
    ``scheduler`` (an address such as ``tcp://host:8786``) connects to a running
    cluster; ``client`` uses an existing :class:`distributed.Client`. Invalid cases are
    recorded as failures without being run. A run whose worker dies too often (Dask's
    ``KilledWorker``) or whose connection is lost is *not* stored: it is reported in
    :attr:`Outcome.lost` and computed by the next call.
    """
    outcome = Outcome(total=len(plan.runs))
    pending = _pending_runs(plan, store, retry_failed, outcome)
    to_compute = []
    for run in pending:
        if run.invalid is not None:
            rec = Record(run.hash, run.analysis, STATUS_FAILED, {}, {"stage": "validation", "name": run.name,
                                                                    "config": run.case, "options": run.options,
                                                                    "samtb_version": __version__},
                         error=run.invalid)
            store.put(rec, overwrite=True)
            outcome.invalid += 1
            outcome.failed += 1
            if on_record:
                on_record(rec, outcome)
        else:
            to_compute.append(run)
    outcome.pending = len(to_compute)
    outcome.started = time.perf_counter()
    if progress:
        progress(outcome)

    def finish(run: Run, out: dict):
        rec = _record(out, run)
        store.put(rec, overwrite=True)
        outcome.computed += 1
        if not rec.ok:
            outcome.failed += 1
        if on_record:
            on_record(rec, outcome)
        if progress:
            progress(outcome)

    if not to_compute:
        outcome.executor = "none (all runs stored)"
    elif client is not None:
        outcome.executor = f"Dask cluster at {client.scheduler.address}"
        _run_dask(client, to_compute, finish, outcome, progress)
    elif scheduler is not None:
        with _connect(scheduler) as cl:
            _check_workers(cl)
            outcome.executor = f"Dask cluster at {scheduler}"
            _run_dask(cl, to_compute, finish, outcome, progress)
    elif min(workers, len(to_compute)) <= 1:
        outcome.executor = "in-process (serial)"
        for run in to_compute:
            finish(run, run_task(run.payload()))
    else:
        from dask.distributed import Client

        n = min(workers, len(to_compute))
        outcome.executor = f"Dask LocalCluster, {n} worker processes"
        with local_cluster(n) as cluster, Client(cluster) as cl:
            _run_dask(cl, to_compute, finish, outcome, progress)
    outcome.wall_time = time.perf_counter() - outcome.started
    return outcome


def local_cluster(n_workers: int, **kwargs):
    """A Dask ``LocalCluster`` of ``n_workers`` single-threaded processes with one BLAS thread each."""
    from dask.distributed import LocalCluster

    opts = dict(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None,
                silence_logs=logging.CRITICAL, env=dict(THREAD_ENV))
    opts.update(kwargs)
    return LocalCluster(**opts)


def _connect(address: str, timeout: str = "20s"):
    """A :class:`distributed.Client` of the running cluster at ``address``; a failure names ``--scheduler``."""
    from dask.distributed import Client

    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise CaseError("--scheduler", address, f"cannot connect to a Dask scheduler there ({_one_line(exc)})") from None


def _check_workers(client):
    try:
        versions = client.run(worker_version)
    except Exception as exc:  # noqa: BLE001
        raise CaseError("--scheduler", client.scheduler.address,
                        f"the workers cannot run samtb ({_one_line(exc)}); install samtb {__version__} on every worker") from None
    wrong = {w: v for w, v in versions.items() if v != __version__}
    if wrong:
        w, v = next(iter(wrong.items()))
        raise CaseError("--scheduler", client.scheduler.address,
                        f"worker {w} runs samtb {v}, this driver {__version__}: results would not match their keys")


def _run_dask(client, runs: list[Run], finish, outcome: Outcome, progress):
    from dask.distributed import as_completed

    futures = {}
    for run in runs:
        fut = client.submit(run_task, run.payload(), key=f"samtb-{run.analysis}-{run.hash}", pure=False)
        futures[fut.key] = (fut, run)
    try:
        for fut in as_completed([f for f, _ in futures.values()]):
            _, run = futures[fut.key]
            try:
                out = fut.result()
            except Exception as exc:  # noqa: BLE001 - lost to the infrastructure (KilledWorker, comm...)
                outcome.lost.append((run, _one_line(exc)))
                if progress:
                    progress(outcome)
                continue
            finally:
                fut.release()
            if out.get("info", {}).get("samtb_version") != __version__:
                outcome.lost.append((run, f"worker runs samtb {out.get('info', {}).get('samtb_version')}"))
                continue
            finish(run, out)
    finally:
        for fut, _ in futures.values():
            if not fut.done():
                fut.cancel()


# --------------------------------------------------------------------------- the Dataset
def _merge_times(times: list[np.ndarray]) -> tuple[np.ndarray, float]:
    if not times:
        return np.zeros(0), 0.0
    if all(t.shape == times[0].shape and np.array_equal(t, times[0]) for t in times):
        return times[0].copy(), 0.0
    joined = np.sort(np.concatenate(times))
    tol = 1e-9 * max(float(np.abs(joined).max()), 1.0)
    keep = np.concatenate([[True], np.diff(joined) > tol])
    return joined[keep], tol


def _place(common: np.ndarray, t: np.ndarray, tol: float) -> np.ndarray:
    idx = np.searchsorted(common, t - tol, side="left")
    idx = np.clip(idx, 0, common.size - 1)
    if not np.all(np.abs(common[idx] - t) <= tol):   # pragma: no cover - by construction
        raise RuntimeError("time merge failed")
    return idx


def assemble(plan: Plan, store: CaseStore):
    """One :class:`xarray.Dataset` of the study from the store (missing runs are NaN, status ``"missing"``)."""
    import xarray as xr

    study = plan.study
    dims, shape = study.dims, study.shape
    records = {run.hash: store.get(run.hash) for run in plan.runs}
    n = len(plan.cases)

    def grid(values, dtype=None):
        arr = np.asarray(values, dtype=dtype)
        return arr.reshape(shape + arr.shape[1:])

    status = np.empty(n, dtype=object)
    error = np.empty(n, dtype=object)
    for i, c in enumerate(plan.cases):
        recs = [records.get(r.hash) for r in c.runs.values()]
        if any(r is None for r in recs):
            status[i] = "missing"
        elif all(r.ok for r in recs):
            status[i] = STATUS_OK
        else:
            status[i] = STATUS_FAILED
        msgs = [(a, records[r.hash].error) for a, r in c.runs.items() if records.get(r.hash) and records[r.hash].error]
        if len(study.analyses) > 1:
            error[i] = "; ".join(f"{a}: {m}" for a, m in msgs)
        else:
            error[i] = "; ".join(m for _, m in msgs)

    data_vars = {
        "status": (dims, grid(status, object), {"long_name": "ok, failed or missing (re-run the sweep)"}),
        "error": (dims, grid(error, object), {"long_name": "one-line error message of a failed case"}),
    }
    for analysis in study.analyses:
        data_vars[f"{analysis}_hash"] = (dims, grid([c.runs[analysis].hash for c in plan.cases], object),
                                         {"long_name": f"store key (SHA-256 of the configuration) of the {analysis} run"})

    if "simulate" in study.analyses:
        sims = [records.get(c.runs["simulate"].hash) for c in plan.cases]
        ok = [r for r in sims if r is not None and r.ok and "t" in r.arrays]
        t, tol = _merge_times([r.arrays["t"] for r in ok])
        for name in HISTORIES:
            block = np.full((n, t.size), np.nan)
            for i, r in enumerate(sims):
                if r is not None and r.ok and "t" in r.arrays:
                    block[i, _place(t, r.arrays["t"], tol)] = r.arrays[name]
            data_vars[name] = (dims + ("t",), grid(block), {"units": _UNITS[name]})
        wall = [r.info.get("wall_time", np.nan) if r is not None else np.nan for r in sims]
        steps = [r.info.get("solver_steps", -1) if r is not None and r.ok else -1 for r in sims]
        failed_at = [r.info.get("failed_at", np.nan) if r is not None else np.nan for r in sims]
        data_vars["wall_time"] = (dims, grid(np.asarray(wall, float)), {"units": "s", "long_name": "wall time of the simulation"})
        data_vars["solver_steps"] = (dims, grid(np.asarray(steps, np.int32)), {"long_name": "accepted steps (-1: none)"})
        data_vars["failed_at"] = (dims, grid(np.asarray(failed_at, float)), {"units": "s", "long_name": "time where a failed simulation stopped"})
        time_coord = {"t": ("t", t, {"units": "s"})}
    else:
        time_coord = {}

    freq_coords = {}
    if "frequencies" in study.analyses:
        fr = [records.get(c.runs["frequencies"].hash) for c in plan.cases]
        ok = [r for r in fr if r is not None and r.ok and "frequency" in r.arrays]
        nspeed = max((r.arrays["frequency"].shape[0] for r in ok), default=0)
        nmode = max((r.arrays["frequency"].shape[1] for r in ok), default=0)
        shared = bool(ok) and all(np.array_equal(r.arrays["speed"], ok[0].arrays["speed"]) for r in ok)
        sdim = "speed" if shared else "speed_index"
        block = np.full((n, nspeed, nmode), np.nan)
        speeds = np.full((n, nspeed), np.nan)
        for i, r in enumerate(fr):
            if r is not None and r.ok and "frequency" in r.arrays:
                f = r.arrays["frequency"]
                block[i, :f.shape[0], :f.shape[1]] = f
                speeds[i, :f.shape[0]] = r.arrays["speed"]
        units = next((r.info["frequency_units"] for r in ok if "frequency_units" in r.info), None)
        attrs = {"long_name": "natural frequencies (samtb.analysis.vibration.case_frequencies)",
                 "model": study.frequencies.model}
        if units:
            attrs["units"] = units
        data_vars["frequency"] = (dims + (sdim, "mode"), grid(block), attrs)
        freq_coords["mode"] = ("mode", np.arange(1, nmode + 1, dtype=np.int32))
        if shared:
            freq_coords["speed"] = ("speed", ok[0].arrays["speed"], {"units": "rad/s"})
        else:
            data_vars["speed"] = (dims + (sdim,), grid(speeds), {"units": "rad/s"})

    coords = {}
    for axis in study.axes:
        attrs = {"case_key": axis.key, "long_name": axis.key}
        if study.combine == "zip":
            coords[axis.dim] = ("case", axis.coordinate(), attrs)
        else:
            coords[axis.dim] = (axis.dim, axis.coordinate(), attrs)
    if study.combine == "zip" and study.axes:
        coords["case"] = ("case", np.arange(shape[0], dtype=np.int32))
    coords.update(time_coord)
    coords.update(freq_coords)

    n_status = {s: int(np.sum(status == s)) for s in (STATUS_OK, STATUS_FAILED, "missing")}
    attrs = {
        "title": f"samtb parameter study {study.name}",
        "samtb_version": __version__,
        "study_name": study.name,
        "combine": study.combine,
        "analysis": ",".join(study.analyses),
        "axes": canonical_json([a.key for a in study.axes]),
        "axis_dims": canonical_json([[a.key, a.dim] for a in study.axes]),
        "base_case": canonical_json(study.base),
        "study": canonical_json(study.source),
        "cases": n,
        "cases_ok": n_status[STATUS_OK],
        "cases_failed": n_status[STATUS_FAILED],
        "cases_missing": n_status["missing"],
        "complete": int(n_status["missing"] == 0),
    }
    if "frequencies" in study.analyses:
        attrs["frequency_options"] = canonical_json(study.options("frequencies"))
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def write_dataset(ds, path) -> Path:
    """Write the study Dataset to NetCDF atomically (temporary file + rename)."""
    return _atomic_write(path, lambda tmp: ds.to_netcdf(tmp))


def _atomic_write(path, writer) -> Path:
    from samtb.common.files import atomic_write

    return atomic_write(path, writer)


# --------------------------------------------------------------------------- metrics and summary
METRIC_HELP = ("max_VAR (max over t of |VAR|), t_max_VAR (its time), final_VAR (last value), "
               "frequency_K (K-th frequency, at the first speed or --speed), or any per-case variable "
               "(wall_time, solver_steps); VAR one of " + ", ".join(HISTORIES))


def _last_valid(values: np.ndarray) -> np.ndarray:
    valid = ~np.isnan(values)
    has = valid.any(axis=-1)
    last = values.shape[-1] - 1 - np.argmax(valid[..., ::-1], axis=-1)
    out = np.take_along_axis(values, last[..., None], axis=-1)[..., 0]
    return np.where(has, out, np.nan)


def metric(ds, name: str, speed: float | None = None):
    """A per-case metric of a study Dataset as a DataArray over the study dimensions."""
    import xarray as xr

    def history(var):
        if var not in ds or "t" not in ds[var].dims:
            raise CaseError("--metric", name, f"{var!r} is not a time history of this study; choose from: {METRIC_HELP}")
        return ds[var]

    if name.startswith("t_max_"):
        da = history(name[6:])
        a = np.abs(da.values)
        allnan = np.all(np.isnan(a), axis=-1)
        idx = np.argmax(np.where(np.isnan(a), -np.inf, a), axis=-1)
        vals = np.where(allnan, np.nan, ds["t"].values[idx])
        out = xr.DataArray(vals, dims=da.dims[:-1], coords={k: v for k, v in da.coords.items() if "t" not in v.dims})
        return out.assign_attrs(units="s", long_name=f"time of max |{name[6:]}|")
    if name.startswith("max_"):
        da = history(name[4:])
        a = np.abs(da.values)
        allnan = np.all(np.isnan(a), axis=-1)
        vals = np.where(allnan, np.nan, np.max(np.where(np.isnan(a), -np.inf, a), axis=-1))
        out = xr.DataArray(vals, dims=da.dims[:-1], coords={k: v for k, v in da.coords.items() if "t" not in v.dims})
        return out.assign_attrs(units=da.attrs.get("units", ""), long_name=f"max |{name[4:]}|")
    if name.startswith("final_"):
        da = history(name[6:])
        out = xr.DataArray(_last_valid(da.values), dims=da.dims[:-1],
                           coords={k: v for k, v in da.coords.items() if "t" not in v.dims})
        return out.assign_attrs(units=da.attrs.get("units", ""), long_name=f"final {name[6:]}")
    if name.startswith("frequency_") and name[10:].isdigit():
        if "frequency" not in ds:
            raise CaseError("--metric", name, "this study has no frequency analysis")
        k = int(name[10:])
        f = ds["frequency"]
        if not 1 <= k <= f.sizes["mode"]:
            raise CaseError("--metric", name, f"mode must be 1..{f.sizes['mode']}")
        f = f.sel(mode=k)
        if "speed" in f.dims:
            f = f.isel(speed=0) if speed is None else f.sel(speed=speed, method="nearest")
        else:
            if speed is None:
                f = f.isel(speed_index=0)
            else:
                i = np.abs(ds["speed"] - speed).fillna(np.inf).argmin("speed_index")
                f = f.isel(speed_index=i)
        return f.drop_vars([c for c in ("mode", "speed") if c in f.coords]).assign_attrs(
            long_name=f"frequency {k}", units=ds["frequency"].attrs.get("units", ""))
    if name in ds.data_vars and set(ds[name].dims) <= set(ds["status"].dims):
        return ds[name]
    raise CaseError("--metric", name, f"unknown metric; choose from: {METRIC_HELP}")


def summary_table(ds) -> tuple[list[str], list[list]]:
    """Per-case summary rows: axis values, status, error, max |v_tip| and its time, final values, frequencies."""
    study_dims = ds["status"].dims
    axis_names = [dim for _, dim in json.loads(ds.attrs.get("axis_dims", "[]"))]
    columns = {name: ds[name] for name in axis_names}
    metrics = {}
    if "v_tip" in ds:
        for m in ("max_v_tip", "t_max_v_tip", "max_u_tip", "final_u_tip", "final_v_tip", "final_theta",
                  "final_theta_dot", "max_torque", "max_root_bending_moment"):
            metrics[m] = metric(ds, m)
        metrics["wall_time"] = ds["wall_time"]
    if "frequency" in ds:
        f = ds["frequency"]
        sdim = "speed" if "speed" in f.dims else "speed_index"
        nspeed = f.sizes[sdim]
        for j in range(nspeed):
            for k in range(f.sizes["mode"]):
                v = f.isel({sdim: j, "mode": k})
                if nspeed == 1:
                    label = f"frequency_{k + 1}"
                elif sdim == "speed":
                    label = f"frequency_{k + 1}_at_{float(ds['speed'][j]):g}"
                else:
                    label = f"frequency_{k + 1}_speed_{j}"
                metrics[label] = v
    header = ["case"] + axis_names + ["status"] + list(metrics) + ["error"]
    rows = []
    shape = tuple(ds.sizes[d] for d in study_dims)
    for pos, index in enumerate(np.ndindex(*shape) if shape else [()]):
        sel = dict(zip(study_dims, index))
        row = [pos]
        for name in axis_names:
            row.append(_scalar(columns[name].isel({d: i for d, i in sel.items() if d in columns[name].dims})))
        row.append(str(ds["status"].values[index]))
        for m, da in metrics.items():
            row.append(_scalar(da.isel({d: i for d, i in sel.items() if d in da.dims})))
        row.append(str(ds["error"].values[index]))
        rows.append(row)
    return header, rows


def _scalar(da):
    v = da.values[()]
    if isinstance(v, (np.floating, float)):
        return "" if math.isnan(v) else repr(float(v))
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.bool_,)):
        return bool(v)
    return v


def write_summary_csv(ds, path) -> Path:
    """The per-case summary as CSV, atomically."""
    import csv

    header, rows = summary_table(ds)

    def write(tmp):
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            w.writerows(rows)

    return _atomic_write(path, write)


# --------------------------------------------------------------------------- reading and plotting
def open_study(path):
    """Load a study Dataset written by :func:`write_dataset` (into memory; the file is closed)."""
    import xarray as xr

    path = Path(path)
    if not path.is_file():
        raise CaseError("DATASET", str(path), "file not found")
    try:
        with xr.open_dataset(path) as ds:
            ds = ds.load()
    except Exception as exc:  # noqa: BLE001
        raise CaseError("DATASET", str(path), f"not a readable NetCDF file ({_one_line(exc)})") from None
    if "status" not in ds or "samtb_version" not in ds.attrs:
        raise CaseError("DATASET", str(path), "not a samtb study Dataset (written by samtb sweep)")
    return ds


def _parse_value(text: str):
    try:
        return json.loads(text)
    except ValueError:
        return text


def _axis_names(ds) -> list[str]:
    return [dim for _, dim in json.loads(ds.attrs.get("axis_dims", "[]"))]


def _select(da, ds, name: str, raw):
    """Restrict ``da`` to the cases whose axis ``name`` equals ``raw`` (numbers to 1e-9 relative)."""
    value = _parse_value(raw) if isinstance(raw, str) else raw
    coord = ds[name]
    values = coord.values
    if np.issubdtype(values.dtype, np.number) and isinstance(value, (int, float)) and not isinstance(value, bool):
        mask = np.isclose(values.astype(float), float(value), rtol=1e-9, atol=0.0)
    else:
        mask = np.array([str(v) == str(value) for v in values])
    if not mask.any():
        shown = ", ".join(_label(v.item() if hasattr(v, "item") else v) for v in values)
        raise CaseError("--sel", f"{name}={raw}", f"no case has {name} = {value!r} (values: {shown})")
    dim = coord.dims[0]
    return da.isel({dim: np.flatnonzero(mask)})


def plot_study(ds, metric_name: str, x: str, path, *, hue: str | None = None, sel=(), speed: float | None = None):
    """Plot ``metric(ds, metric_name)`` against the study axis ``x``, one line per value of ``hue``."""
    from samtb.io.plotting import figure, save_figure

    axes = _axis_names(ds)
    for option, name in (("--x", x), ("--hue", hue)):
        if name is not None and name not in axes:
            raise CaseError(option, name, f"not an axis of this study (axes: {', '.join(axes) or 'none'})")
    if hue is not None and hue == x:
        raise CaseError("--hue", hue, "must differ from --x")
    da = metric(ds, metric_name, speed)
    fixed = {}
    for item in sel:
        if "=" not in item:
            raise CaseError("--sel", item, "must be AXIS=VALUE")
        name, raw = item.split("=", 1)
        name = name.strip()
        if name not in axes:
            raise CaseError("--sel", item, f"not an axis of this study (axes: {', '.join(axes)})")
        if name in (x, hue):
            raise CaseError("--sel", item, f"{name!r} is already --x or --hue")
        da = _select(da, ds, name, raw.strip())
        fixed[name] = raw.strip()
    table = da.to_dataframe(name="__value__").reset_index()
    for name in axes:
        if name in (x, hue) or name not in table:
            continue
        distinct = table[name].unique()
        if len(distinct) > 1:
            shown = ", ".join(_label(v.item() if hasattr(v, "item") else v) for v in distinct[:8])
            raise CaseError("--sel", name, f"axis {name!r} has {len(distinct)} values ({shown}); "
                            f"fix one with --sel {name}=VALUE or draw it with --hue")
    fig = figure(figsize=(6.4, 4.4))
    ax = fig.subplots()
    groups = [(None, table)] if hue is None else list(table.groupby(hue, sort=True))
    for value, group in groups:
        group = group.sort_values(x)
        label = None if hue is None else f"{hue} = {_label(value.item() if hasattr(value, 'item') else value)}"
        ax.plot(group[x].to_numpy(), group["__value__"].to_numpy(), marker="o", lw=1.2, label=label)
    key = ds[x].attrs.get("case_key", x)
    ax.set_xlabel(f"{x} ({key})" if key != x else x)
    units = da.attrs.get("units", "")
    ax.set_ylabel(f"{da.attrs.get('long_name', metric_name)}" + (f" [{units}]" if units else ""))
    ax.grid(alpha=0.3)
    if hue is not None:
        ax.legend(title=ds[hue].attrs.get("case_key", hue), fontsize=8)
    title = f"{ds.attrs.get('study_name', 'study')}: {metric_name}"
    if fixed:
        title += " (" + ", ".join(f"{k} = {v}" for k, v in fixed.items()) + ")"
    ax.set_title(title)
    return save_figure(fig, path)
