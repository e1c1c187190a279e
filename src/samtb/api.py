"""The one-call entry points: build the model of a case and run its simulation."""

from __future__ import annotations

import hashlib
import math
import pickle
from collections import OrderedDict
from dataclasses import dataclass, replace

from samtb.analysis.convergence import ModeChoice, choose_run_modes, hub_samples, motion_time_scale, smooth_model
from samtb.io.case import MISSING, Case, CaseError
from samtb.model.motion import ConstantSpeed
from samtb.solve.integrate import SimulationError, initial_hub_speed, simulate_model
from samtb.model.equations import Model, build_model
from samtb.solve.results import SimulationResult

__all__ = ["model_of", "simulate", "linearise", "case_modes", "CaseModes"]


def model_of(case: Case) -> Model:
    """The discretised model of ``case`` (its beam, hub and ``[model]`` options).

    With ``[model] modes = "auto"`` the modes per field are chosen first (:func:`choose_case_modes`)."""
    if case.auto_modes is not None:
        return _build(case, case_modes(case).options)
    return _build(case, case.options)


def _build(case: Case, options) -> Model:
    """The case's model for ``options``; cached per process on its inputs (:data:`_MODELS`): the automatic
    choice builds the run's size and the size its after-run check compares with, and the run and the check
    take those very models (a model is immutable: its arrays are read-only)."""
    if case.beam is None:
        raise CaseError("beam", MISSING, "this case has no [beam] table (a dimensionless case cannot be simulated)")
    return _remembered(_MODELS, _digest((case.beam, case.hub, options, tuple(case.point_masses), case.loads)),
                       lambda: _build_model(case, options), _MODEL_CACHE_SIZE)


def _build_model(case: Case, options) -> Model:
    if case.loads is not None:   # [loads]: gravity and external loads (docs/model.md §3.9)
        return build_model(case.beam, case.hub, options, point_masses=case.point_masses, loads=case.loads)
    return build_model(case.beam, case.hub, options, point_masses=case.point_masses)


def _remembered(store: OrderedDict, key: str | None, make, size: int):
    """``store[key]``, made by ``make()`` when absent and kept, the least recently used dropped beyond ``size``
    entries; ``make()`` alone when ``key`` is None (inputs that cannot be digested are not cached)."""
    if key is None:
        return make()
    if key in store:
        store.move_to_end(key)
        return store[key]
    value = store[key] = make()
    while len(store) > size:
        store.popitem(last=False)
    return value


#: the models built in this process, keyed on the digest of their inputs (:func:`_build`)
_MODELS: "OrderedDict[str, Model]" = OrderedDict()
_MODEL_CACHE_SIZE = 16


def _digest(inputs) -> str | None:
    """A digest of picklable ``inputs``; None when they cannot be pickled (then nothing is cached)."""
    try:
        return hashlib.sha256(pickle.dumps(inputs, protocol=4)).hexdigest()
    except Exception:  # noqa: BLE001 - an unpicklable input is only an uncached build
        return None


@dataclass(frozen=True)
class CaseModes:
    """The ``[model]`` options of a case with the modes chosen, and the :class:`ModeChoice` (None: an integer)."""

    options: object
    choice: ModeChoice | None


def case_modes(case: Case) -> CaseModes:
    """The modes of ``case``: its integer ``[model] modes``, or the automatic choice (docs/model.md §8.5).

    The choice for a time simulation: eigen-analyses at the motion's largest hub speed, cutoff set by its
    time scale (:func:`samtb.analysis.convergence.choose_modes`); a case without ``[motion]`` at rest with
    the cutoff of its output step (or 1 s)."""
    if case.auto_modes is None:
        return CaseModes(case.options, None)
    if case.beam is None:
        raise CaseError("beam", MISSING, "this case has no [beam] table (a dimensionless case cannot be simulated)")
    step = case.simulation.output_step if case.simulation is not None else 1.0
    duration = case.simulation.duration if case.simulation is not None else 1.0
    motion = case.motion if case.motion is not None else ConstantSpeed(0.0, 0.0)
    weighted = _starts_in_equilibrium(case, motion)
    samples = _hub_samples(motion, duration)
    key = _choice_key(case, samples, motion_time_scale(motion, step), duration, weighted)
    choice = _remembered(_CHOICES, key, lambda: choose_run_modes(
        lambda o: _build(case, o), case.options, motion, duration, step, case.auto_modes,
        smooth=smooth_model(case.beam, case.point_masses), weighted=weighted, samples=samples), _CHOICE_CACHE_SIZE)
    return CaseModes(replace(case.options, modes=choice.modes), choice)


def _hub_samples(motion, duration: float):
    """:func:`samtb.analysis.convergence.hub_samples`, once per process per (motion, duration): every ``simulate``
    of an ``"auto"`` case needs them for its choice's cache key."""
    return _remembered(_SAMPLES, _digest((motion, float(duration))), lambda: hub_samples(motion, duration),
                       _MODEL_CACHE_SIZE)


#: :func:`_hub_samples` of this process
_SAMPLES: "OrderedDict[str, tuple]" = OrderedDict()


def _starts_in_equilibrium(case: Case, motion) -> bool:
    """Whether the run starts in equilibrium and nothing but the hub's motion and constant loads excites it: no
    load with a time table, and not ``start = "rest"`` at a nonzero initial speed or under loads (the default
    start with loads is their equilibrium); the a-priori phase bound weights the vibrating modes then
    (:func:`samtb.analysis.convergence.choose_run_modes`)."""
    loads = case.loads
    if loads is not None and loads.active and (loads.varies_in_time or case.start == "rest"):
        return False
    if isinstance(motion, ConstantSpeed) and not motion.steady_start and motion.omega != 0.0:
        return False
    return not (case.start == "rest" and initial_hub_speed(motion) != 0.0)


#: the automatic choices made in this process, keyed on exactly what :func:`choose_run_modes` reads (the beam,
#: hub, [model] options, point masses, loads, the motion's peak speed, time scale and hub acceleration, the
#: simulated duration, the request): a study whose cases share a model (a sweep of the simulation settings,
#: of the damping or of a controller gain at the same reference) does the eigen-analyses once per process
#: (docs/model.md §8.5)
_CHOICES: "OrderedDict[str, ModeChoice]" = OrderedDict()
_CHOICE_CACHE_SIZE = 256


def _choice_key(case: Case, samples, tau: float, duration: float, weighted: bool) -> str | None:
    """A digest of the inputs of the choice; None when one cannot be pickled (then no caching)."""
    speed, excitation = samples
    accel = None if excitation is None or not weighted else (excitation.accel.tobytes(), excitation.angle.tobytes())
    return _digest((case.beam, case.hub, case.options, tuple(case.point_masses), case.loads,
                    float(speed), float(tau), accel, float(duration), case.auto_modes))


def simulate(case: Case, *, progress=None, **overrides) -> SimulationResult:
    """Simulate ``case`` (its ``[motion]`` and ``[simulation]``) and return the sampled result.

    Keyword ``overrides`` go to :func:`samtb.solve.integrate.simulate_model`
    (e.g. ``tolerances=``, ``t_eval=``, ``initial_q=``).

    With ``[model] modes = "auto"`` (and ``check``, the default) the run is checked after it against the next
    ladder size (:func:`samtb.analysis.aposteriori.residual_check`; metadata ``modes_checked_error``,
    ``modes_check_size``; docs/model.md §8.5 "After the run"); an integer ``modes`` runs no check.

    A result never holds a non-finite number: a run whose histories turn
    non-finite raises :class:`SimulationError`, whose ``result`` is cut
    before the first non-finite output time.
    """
    chosen = case_modes(case)
    model = _build(case, chosen.options)
    if case.motion is None:
        raise CaseError("motion", MISSING, "a simulation needs a [motion] table")
    if case.simulation is None:
        raise CaseError("simulation", MISSING, "a simulation needs a [simulation] table")
    sim = case.simulation
    kw = dict(tolerances=sim.tolerances, method=sim.method, engine=sim.engine, max_step=sim.max_step, progress=progress,
              start=case.start,
              metadata={"case": case.name, **({"case_json": _case_json(case)} if case.data else {}),
                        **(case.damping.metadata() if case.damping else {}),
                        **(_shaper(case.motion).metadata() if _shaper(case.motion) else {}),
                        **(chosen.choice.metadata() if chosen.choice is not None else {})})
    kw.update(overrides)
    try:
        result = simulate_model(model, case.motion, sim.duration, sim.output_step, **kw)
    except SimulationError as exc:
        if exc.result is None or exc.result.finite_length() == exc.result.t.size:
            raise
        raise SimulationError(str(exc), exc.time, exc.result.head(exc.result.finite_length())) from None
    good = result.finite_length()
    if good < result.t.size:
        t_bad = float(result.t[good])
        raise SimulationError(f"simulation stopped at t = {t_bad:.6g} s: the results became non-finite",
                              t_bad, result.head(good))
    if chosen.choice is not None and case.auto_modes.check:
        result = _checked(case, chosen, result)
    return result


def _checked(case: Case, chosen: CaseModes, result: SimulationResult) -> SimulationResult:
    """``result`` with the a-posteriori estimate of its discretisation error in its metadata
    (``modes_checked_error``, ``modes_check_size``; :func:`samtb.analysis.aposteriori.residual_check`,
    docs/model.md §8.5 "After the run"); unchanged when there is no next size."""
    from dataclasses import replace as _replace

    from samtb.analysis.aposteriori import residual_check

    vibration = chosen.choice.vibration_frequency
    check = residual_check(result, lambda o: _build(case, o), chosen.options,
                           smooth=smooth_model(case.beam, case.point_masses),
                           vibration=vibration if math.isfinite(vibration) else None)
    if check is None:
        return result
    return _replace(result, metadata={**result.metadata, **check.metadata()})


def _case_json(case: Case) -> str:
    """The validated case's tables as JSON (sorted keys): a result file records how it was made."""
    import json

    return json.dumps(case.data, sort_keys=True, default=str)


def _shaper(motion):
    """The input shaper of a shaped slew, else None."""
    return getattr(motion, "shaper", None)


def linearise(case: Case, *, about: str | None = None, speed: float | None = None, modes: int | None = None,
              tip_force: bool = False):
    """The linear state-space model of ``case``'s beam on a FREE hub (``hub.moment_of_inertia``), for control design.

    ``about`` "rest" (q = 0, theta_dot = 0) or "steady" (the steady stretched state at ``speed`` [rad/s]);
    default: "steady" when a ``speed`` is given, else "rest". ``modes``: keep the rigid-body mode and
    the K lowest flexible modes (None: every coordinate). ``tip_force`` adds a tip force normal to the
    beam [N] as a second input. Returns a :class:`samtb.analysis.statespace.StateSpaceModel`
    (states, inputs, outputs and the derivation: that module's docstring; docs/control.md "Linear models").
    Errors name the argument (``about``, ``speed``, ``modes``).
    """
    from samtb.analysis.statespace import state_space

    if about is None:
        about = "steady" if speed is not None else "rest"
    return state_space(model_of(case), about=about, speed=speed, modes=modes, tip_force=tip_force, name=case.name)
