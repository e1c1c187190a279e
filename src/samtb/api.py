"""The one-call entry points: build the model of a case and run its simulation."""

from __future__ import annotations

from samtb.io.case import MISSING, Case, CaseError
from samtb.solve.integrate import SimulationError, simulate_model
from samtb.model.equations import Model, build_model
from samtb.solve.results import SimulationResult

__all__ = ["model_of", "simulate"]


def model_of(case: Case) -> Model:
    """The discretised model of ``case`` (its beam, hub and ``[model]`` options)."""
    if case.beam is None:
        raise CaseError("beam", MISSING, "this case has no [beam] table (a dimensionless case cannot be simulated)")
    if case.loads is not None:   # [loads]: gravity and external loads (docs/model.md §3.8)
        return build_model(case.beam, case.hub, case.options, loads=case.loads)
    return build_model(case.beam, case.hub, case.options)


def simulate(case: Case, *, progress=None, **overrides) -> SimulationResult:
    """Simulate ``case`` (its ``[motion]`` and ``[simulation]``) and return the sampled result.

    Keyword ``overrides`` go to :func:`samtb.solve.integrate.simulate_model`
    (e.g. ``tolerances=``, ``t_eval=``, ``initial_q=``).

    A result never holds a non-finite number: a run whose histories turn
    non-finite raises :class:`SimulationError`, whose ``result`` is cut
    before the first non-finite output time.
    """
    model = model_of(case)
    if case.motion is None:
        raise CaseError("motion", MISSING, "a simulation needs a [motion] table")
    if case.simulation is None:
        raise CaseError("simulation", MISSING, "a simulation needs a [simulation] table")
    sim = case.simulation
    kw = dict(tolerances=sim.tolerances, method=sim.method, engine=sim.engine, max_step=sim.max_step, progress=progress,
              metadata={"case": case.name, **(case.damping.metadata() if case.damping else {}),
                        **(_shaper(case.motion).metadata() if _shaper(case.motion) else {})})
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
    return result


def _shaper(motion):
    """The input shaper of a shaped slew, else None."""
    return getattr(motion, "shaper", None)
