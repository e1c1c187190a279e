"""``samtb simulate CASE.toml``: one time simulation, its histories (CSV or NetCDF) and a plot."""

from __future__ import annotations

from pathlib import Path

import click

from samtb.cli.common import (EXIT_FAILED, Progress, check_output_path, fail, guarded, interrupt_on_terminate,
                              interrupt_status, signal_name)


@click.command()
@click.argument("case_file", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path), default=None,
              help="Result file: .csv or .nc (default: CASE.csv in the working directory).")
@click.option("--plot", "plot_path", type=click.Path(path_type=Path), default=None,
              help="PNG of the tip deformation (default: OUTPUT with .png).")
@click.option("--no-plot", is_flag=True, help="Do not write the PNG.")
@click.option("-q", "--quiet", is_flag=True, help="No summary.")
@guarded
def simulate(case_file: Path, output: Path | None, plot_path: Path | None, no_plot: bool, quiet: bool):
    """Simulate CASE_FILE (TOML) and write the histories (CSV or NetCDF) and a PNG of the tip deformation."""
    interrupt_on_terminate()   # SIGTERM ends the run like Ctrl-C: partial result, exit 143
    from samtb.io.plot_worker import TipPlotter

    # the PNG's process imports matplotlib now, on the other core, while this one imports the solver and
    # simulates (docs/benchmarks.md, "First run and start-up"); ended below however the command ends
    plotter = TipPlotter(None) if no_plot else TipPlotter.start()
    try:
        _simulate(case_file, output, plot_path, no_plot, quiet, plotter)
    finally:
        plotter.close()


def _simulate(case_file, output, plot_path, no_plot, quiet, plotter):
    from samtb.api import simulate as run
    from samtb.common.errors import SimulationInterrupted
    from samtb.io.case import CaseError, load_case
    from samtb.solve.integrate import SimulationError

    case = load_case(case_file)
    output = check_output_path(output or Path(f"{case.name}.csv"), suffixes=(".csv", ".nc"))
    if not no_plot:
        plot_path = check_output_path(plot_path or output.with_suffix(".png"), "--plot", suffixes=(".png",))
    progress = Progress(case.simulation.duration if case.simulation else 1.0)
    from samtb.solve import kernels, warm

    overrides, background = {}, False
    cold = (kernels.HAVE_NUMBA and case.simulation is not None and case.simulation.engine != "scipy"
            and case.motion is not None and kernels.supported(case.motion) and not warm.cache_warm())
    if cold and case.simulation.engine == "auto" and warm.background_allowed():
        # the first run after an installation: the scipy engine now (same numbers to the tolerance of
        # tests/solve/test_integrate.py), the ~40 s of numba compilation in the background for the next run
        overrides.update(engine="scipy", interpreted=True)   # no numba compilation at all in this run
        background = True
    elif cold and not quiet and progress.enabled:
        # on a terminal only, like the progress line: a silent ~40 s first run looks like a hang
        click.echo("samtb: compiling the integrator (first run after installation only, ~40 s)", err=True)
    partial = output.with_name(f"{output.stem}.partial{output.suffix}")
    own = [output] if no_plot else [output, plot_path]   # what this command writes when it succeeds
    try:
        result = run(case, progress=progress, **overrides)
    except SimulationInterrupted as exc:
        progress.close()
        _remove_older(own)
        where = f"interrupted ({signal_name()}) at t = {exc.time:.6g} s"
        if exc.result is not None and exc.result.t.size:
            try:
                exc.result.save(partial)
            except OSError as err:
                fail(f"{where}; its results could not be written to {partial}: {err.strerror or err}",
                     interrupt_status())
            fail(f"{where}; results up to t = {exc.result.t[-1]:.6g} s written to {partial}", interrupt_status())
        fail(where, interrupt_status())
    except SimulationError as exc:
        progress.close()
        _remove_older(own)
        if exc.result is not None and exc.result.t.size:
            try:
                exc.result.save(partial)
            except OSError as err:
                fail(f"{exc} (its results up to t = {exc.result.t[-1]:.6g} s could not be written to "
                     f"{partial}: {err.strerror or err})", EXIT_FAILED)
            click.echo(f"samtb: results up to t = {exc.result.t[-1]:.6g} s written to {partial}", err=True)
        raise
    except CaseError:
        raise
    except (ValueError, ArithmeticError) as exc:
        # the input was validated: a ValueError now (a singular matrix, an overflow) is a numerical failure
        progress.close()
        _remove_older(own)
        reason = str(exc)
        if "infs or nans" in reason.lower():   # scipy's words for an overflow met in the model's matrices
            reason = ("the model's matrices overflow (infinite or NaN numbers) before the first step: "
                      "a magnitude of the case (beam.length, material, hub) is too large")
        fail(f"the simulation failed: {reason}", EXIT_FAILED)
    progress.close()
    log = warm.start_background_compile() if background else None
    if "modes_choice" in result.metadata and not result.metadata["modes_reached"]:
        click.echo(modes_warning(result.metadata), err=True)
    if result.metadata.get("modes_checked_error", 0.0) > result.metadata.get("modes_accuracy", float("inf")):
        click.echo(checked_warning(result.metadata), err=True)
    result.save(output)
    _remove_older([partial], "the partial result of an earlier failed run")
    if not no_plot:
        plotter.plot(result, plot_path)
    if not quiet:
        i = int(abs(result.v_tip).argmax())
        s = result.stats
        o = result.model.options     # with modes = "auto" the chosen modes
        click.echo(f"case            {case.name}  ({o.theory}, {o.modes} modes/field, {o.basis} basis)")
        if "modes_choice" in result.metadata:
            click.echo(f"modes           {modes_summary(result.metadata)}")
        if case.beam.tabulated:
            click.echo(f"properties      {tabulated_summary(case)}")
        if case.damping is not None:
            click.echo(f"damping         {case.damping.describe()}")
        if case.loads is not None and case.loads.active:
            click.echo(f"loads           {loads_summary(case.loads)}")
        shaper = getattr(case.motion, "shaper", None)
        if shaper is not None:
            given = "shaper_frequency" in case.data.get("motion", {})
            click.echo(f"shaper          {shaper.describe()} ("
                       + ("given" if given else "first flexible mode of the model at rest") + ")")
        if case.start is not None or result.metadata.get("start_speed", 0.0) != 0.0:
            # at theta_dot(0) = 0 without a start key both starts are the undeformed beam: nothing to tell
            click.echo(f"start           {start_summary(case, result)}")
        click.echo(f"solver          {s.method}: {s.steps} steps, {s.rhs_evaluations} RHS and "
                   f"{s.jacobian_evaluations} Jacobian evaluations, {s.wall_time:.2f} s")
        if s.compile_time > 0.0:   # compiled in this run (a load from the cache stays in the solver time)
            click.echo(f"compile         {s.compile_time:.2f} s compiling the compiled engine (numba; once per "
                       f"installation, then cached)")
        if background:
            click.echo("engine          scipy: the compiled engine is not compiled for this installation yet; "
                       + (f"compiling it in the background for the next run (log {log})" if log is not None
                          else "it could not be compiled in the background (cache directory not writable?)"))
        click.echo(f"max |v_tip|     {abs(result.v_tip[i]):.6g} m at t = {result.t[i]:.4g} s (v_tip = {result.v_tip[i]:.6g} m)")
        click.echo(f"final           u_tip = {result.u_tip[-1]:.6g} m, v_tip = {result.v_tip[-1]:.6g} m, "
                   f"theta_dot = {result.theta_dot[-1]:.6g} rad/s")
        click.echo(f"max |torque|    {abs(result.torque).max():.6g} N m")
        residual = residual_vibration(case.motion, result)
        if residual is not None:
            click.echo(residual)
        click.echo(f"wrote           {output}" + ("" if no_plot else f", {plot_path}"))


def modes_summary(meta) -> str:
    """One line on the automatic choice of modes (result metadata ``modes_*``; docs/model.md §8.5)."""
    after = (f", of the tip response {meta['modes_response_error']:.2g}" if "modes_response_error" in meta else "")
    if "modes_checked_error" in meta:
        after += f", after the run {meta['modes_checked_error']:.2g} (against {meta['modes_check_size']} modes)"
    return (f"auto: {meta['modes']} per field, estimated discretisation error {meta['modes_estimated_error']:.2g}"
            f"{after} (accuracy {meta['modes_accuracy']:.2g}" + ("" if meta["modes_reached"] else ", NOT reached") + ")")


def checked_warning(meta) -> str:
    """The one-line warning when the a-posteriori estimate (docs/model.md §8.5 "After the run") exceeds
    ``[model] accuracy``: the size to try next."""
    return (f"samtb: warning: after the run, the estimated discretisation error of {meta['modes']} modes is "
            f"{meta['modes_checked_error']:.3g} > [model] accuracy = {meta['modes_accuracy']:.3g} "
            f"(checked against {meta['modes_check_size']} modes: try [model] modes = {meta['modes_check_size']})")


def modes_warning(meta) -> str:
    """The one-line warning when ``[model] accuracy`` was not reached within ``max_modes``."""
    return (f"samtb: warning: [model] accuracy = {meta['modes_accuracy']:.3g} not reached within max_modes = "
            f"{meta['modes']} (estimated discretisation error {meta['modes_estimated_error']:.3g})")


def start_summary(case, result) -> str:
    """One line on the initial state the run took (result metadata ``start``, ``start_speed``; docs/case-files.md)."""
    start, speed = result.metadata.get("start"), result.metadata.get("start_speed", 0.0)
    text = {"steady": f"steady: the equilibrium at theta_dot(0) = {speed:.6g} rad/s, q_dot = 0",
            "rest": f"rest: the undeformed beam, q = q_dot = 0, at theta_dot(0) = {speed:.6g} rad/s"}.get(start, str(start))
    return text + (" (motion.start)" if case.start is not None else " (default)")


def loads_summary(loads) -> str:
    """One line on the [loads] of a case: every nonzero load, its unit, and its table if it has one."""
    parts = []
    for name, unit, nonzero in (("gravity", "m/s^2", any(loads.gravity)), ("tip_force", "N", any(loads.tip_force)),
                                ("tip_moment", "N m", loads.tip_moment != 0.0),
                                ("distributed_force", "N/m", any(loads.distributed_force))):
        if not nonzero:
            continue
        value = getattr(loads, name)
        text = f"{name} = {list(value) if isinstance(value, tuple) else value} {unit}"
        if name == "tip_force":
            text += f" ({loads.tip_force_frame})"
        if getattr(loads, name + "_table") is not None:
            text += " x table"
        parts.append(text)
    return "; ".join(parts)


def _remove_older(paths, what: str = "the result of an earlier run: this run failed") -> None:
    """Remove the files in ``paths`` left by an earlier run, saying so on stderr (one line).

    A failed run must not leave an older complete ``OUT.csv`` beside its ``OUT.partial.csv`` looking
    current, nor a successful one an older ``OUT.partial.csv``. Files that cannot be removed are named.
    """
    removed, kept = [], []
    for path in paths:
        try:
            if path is None or not path.is_file():
                continue
        except OSError:   # e.g. OUT.partial.csv of a legal OUT.csv is a name too long: there is no such file
            continue
        try:
            path.unlink()
            removed.append(str(path))
        except OSError:
            kept.append(str(path))
    if removed:
        click.echo(f"samtb: removed {', '.join(removed)} ({what})", err=True)
    if kept:
        click.echo(f"samtb: {', '.join(kept)} could not be removed: it is {what}, not of this run", err=True)


def residual_vibration(motion, result) -> str | None:
    """For a pd hub, the residual tip vibration: max |v_tip - its mean| once the reference has stopped."""
    from samtb.model.motion import PDHub

    if not isinstance(motion, PDHub):
        return None
    end = motion.reference_duration
    after = result.t >= end
    if not after.any():
        return f"residual        (the run ends before the reference stops at t = {end:.4g} s)"
    v = result.v_tip[after]
    return (f"residual        max |v_tip - mean| = {abs(v - v.mean()).max():.6g} m after the reference "
            f"stops (t >= {end:.4g} s)")


def tabulated_summary(case) -> str:
    """One line on a property table: its file, its stations, and the defaults it made the case take."""
    import numpy as np

    sec = case.beam.section
    notes = []
    if sec.axial_stiffness is None:
        notes.append(f"no axial_stiffness: EA = {sec.axial_stiffness_ratio:g} EI/l^2 (beam.axial_stiffness_ratio)")
    if sec.shear_stiffness is None:
        notes.append("no shear_stiffness: Euler-Bernoulli bending")
    return (f"{case.data['beam']['properties']} ({np.unique(sec.span).size} stations"
            + "".join(f"; {n}" for n in notes) + ")")

