"""``samtb simulate CASE.toml``: one time simulation, its histories (CSV or NetCDF) and a plot."""

from __future__ import annotations

from pathlib import Path

import click

from samtb.cli.common import EXIT_FAILED, Progress, check_output_path, fail, guarded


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
    from samtb.api import simulate as run
    from samtb.io.case import CaseError, load_case
    from samtb.solve.integrate import SimulationError
    from samtb.io.plotting import plot_tip

    case = load_case(case_file)
    output = check_output_path(output or Path(f"{case.name}.csv"), suffixes=(".csv", ".nc"))
    if not no_plot:
        plot_path = check_output_path(plot_path or output.with_suffix(".png"), "--plot", suffixes=(".png",))
    progress = Progress(case.simulation.duration if case.simulation else 1.0)
    from samtb.solve import kernels

    if (not quiet and progress.enabled and kernels.HAVE_NUMBA and case.simulation and case.simulation.engine != "scipy"
            and kernels.supported(case.motion) and not kernels.compiled_cache_present()):
        # on a terminal only, like the progress line: a silent ~30 s first run looks like a hang
        click.echo("samtb: compiling the integrator (first run after installation only, ~30 s)", err=True)
    try:
        result = run(case, progress=progress)
    except SimulationError as exc:
        progress.close()
        if exc.result is not None and exc.result.t.size:
            partial = output.with_name(f"{output.stem}.partial{output.suffix}")
            exc.result.save(partial)
            click.echo(f"samtb: results up to t = {exc.result.t[-1]:.6g} s written to {partial}", err=True)
        raise
    except CaseError:
        raise
    except (ValueError, ArithmeticError) as exc:
        # the input was validated: a ValueError now (a singular matrix, an overflow) is a numerical failure
        progress.close()
        fail(f"the simulation failed: {exc}", EXIT_FAILED)
    progress.close()
    result.save(output)
    if not no_plot:
        plot_tip(result, plot_path)
    if not quiet:
        i = int(abs(result.v_tip).argmax())
        s = result.stats
        o = case.options
        click.echo(f"case            {case.name}  ({o.theory}, {o.modes} modes/field, {o.basis} basis)")
        if case.beam.tabulated:
            click.echo(f"properties      {tabulated_summary(case)}")
        if case.damping is not None:
            click.echo(f"damping         {case.damping.describe()}")
        shaper = getattr(case.motion, "shaper", None)
        if shaper is not None:
            given = "shaper_frequency" in case.data.get("motion", {})
            click.echo(f"shaper          {shaper.describe()} ("
                       + ("given" if given else "first flexible mode of the model at rest") + ")")
        click.echo(f"solver          {s.method}: {s.steps} steps, {s.rhs_evaluations} RHS and "
                   f"{s.jacobian_evaluations} Jacobian evaluations, {s.wall_time:.2f} s")
        click.echo(f"max |v_tip|     {abs(result.v_tip[i]):.6g} m at t = {result.t[i]:.4g} s (v_tip = {result.v_tip[i]:.6g} m)")
        click.echo(f"final           u_tip = {result.u_tip[-1]:.6g} m, v_tip = {result.v_tip[-1]:.6g} m, "
                   f"theta_dot = {result.theta_dot[-1]:.6g} rad/s")
        click.echo(f"max |torque|    {abs(result.torque).max():.6g} N m")
        residual = residual_vibration(case.motion, result)
        if residual is not None:
            click.echo(residual)
        click.echo(f"wrote           {output}" + ("" if no_plot else f", {plot_path}"))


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

