"""``samtb crosscheck``: a case's samtb histories against the geometrically exact Exudyn beam.

The command runs the case with samtb (:func:`samtb.simulate`) and with the
finite-element truth model of :mod:`samtb.analysis.crosscheck` on the same beam, hub,
motion and output times, refining the finite-element model until its tip
deflection has converged (unless ``--no-refine``), and writes

* ``DIR/crosscheck.csv``: columns ``t, v_tip_samtb, v_tip_exudyn, u_tip_samtb, u_tip_exudyn`` (s, m);
* ``DIR/crosscheck.png``: both histories overlaid and their difference.

It prints the largest and the RMS difference relative to max |v_tip| (and
to max |u_tip| for the axial deformation) of the Exudyn history.
"""

from __future__ import annotations

from pathlib import Path

import click

from samtb.cli.common import check_output_directory, check_output_path, fail, guarded

__all__ = ["register", "CSV_COLUMNS"]

CSV_COLUMNS = ("t", "v_tip_samtb", "v_tip_exudyn", "u_tip_samtb", "u_tip_exudyn")


def _plot(path: Path, t, samtb_v, exu_v, samtb_u, exu_u, title: str) -> Path:
    from samtb.io.plotting import figure, save_figure

    fig = figure(figsize=(10.0, 6.0))
    axes = fig.subplots(2, 2, sharex=True)
    for col, (name, a, b) in enumerate((("v", samtb_v, exu_v), ("u", samtb_u, exu_u))):
        label = "transverse" if name == "v" else "axial"
        top, bottom = axes[0, col], axes[1, col]
        top.plot(t, b * 1e3, lw=2.2, color="0.65", label="Exudyn (geometrically exact FE)")
        top.plot(t, a * 1e3, lw=1.0, color="C0", ls="--", label="samtb")
        top.set_ylabel(f"tip {label} ${name}$ [mm]")   # short: a longer label ran into the panel below
        top.grid(alpha=0.3)
        top.legend(loc="best", fontsize=8)
        bottom.plot(t, (a - b) * 1e6, lw=1.0, color="C3")
        bottom.set_ylabel(f"${name}_\\mathrm{{samtb}} - {name}_\\mathrm{{Exudyn}}$ [µm]")
        bottom.set_xlabel("time $t$ [s]")
        bottom.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)


def _write_csv(path: Path, table: np.ndarray) -> Path:
    from samtb.common.files import write_csv

    return write_csv(path, CSV_COLUMNS, table)




def register(main):
    """Add ``samtb crosscheck`` to the ``main`` click group."""

    @main.command()
    @click.argument("case_file", type=click.Path(dir_okay=False, path_type=Path))
    @click.option("-o", "--output", "directory", type=click.Path(file_okay=False, path_type=Path), default=None,
                  help="Output directory (created if missing; default: CASE-crosscheck).")
    @click.option("--elements", type=click.IntRange(1, 4096), default=16, show_default=True,
                  help="Finite elements (first level when refining).")
    @click.option("--step", type=click.FloatRange(min=0, min_open=True), default=4e-3, show_default=True,
                  help="Time step [s] of the Exudyn integrator (first level when refining).")
    @click.option("--no-refine", is_flag=True,
                  help="One Exudyn run at --elements/--step instead of refining to convergence.")
    @click.option("--tolerance", type=click.FloatRange(0, 1, min_open=True, max_open=True), default=1e-4,
                  show_default=True, help="Refinement stops when max |change of v_tip| <= tolerance * max |v_tip|.")
    @click.option("--max-levels", type=click.IntRange(2, 8), default=5, show_default=True,
                  help="Most refinement levels (each doubles the elements and halves the step).")
    @guarded
    def crosscheck(case_file: Path, directory: Path | None, elements: int, step: float, no_refine: bool,
                   tolerance: float, max_levels: int):
        """Compare CASE_FILE's samtb tip histories with a geometrically exact Exudyn beam model.

        Writes DIR/crosscheck.csv and DIR/crosscheck.png and prints the
        differences relative to max |v_tip|. The Exudyn model includes the
        section's rotary inertia exactly when the case's [model] does.
        """
        from samtb.api import simulate as run
        from samtb.io.case import CaseError, load_case
        from samtb.analysis.crosscheck import EXUDYN_MISSING, compare, converged_history, exudyn_available, exudyn_history

        if not exudyn_available():
            fail(EXUDYN_MISSING)
        case = load_case(case_file)
        if case.beam is None:
            raise CaseError("beam", None, "a cross-check needs a [beam] table")
        if case.motion is None or case.simulation is None:
            raise CaseError("motion" if case.motion is None else "simulation", None,
                            "a cross-check needs [motion] and [simulation] tables")
        _refuse_unmodelled(case)
        out_dir = check_output_directory(directory or Path(f"{case.name}-crosscheck"))
        csv_path = check_output_path(out_dir / "crosscheck.csv")
        png_path = check_output_path(out_dir / "crosscheck.png")
        sim = case.simulation
        rotary = bool(case.options.rotary_inertia)

        result = run(case)
        # the start samtb took (the loaded equilibrium by default under gravity): Exudyn starts the same way
        extra = dict(point_masses=case.point_masses, loads=case.loads, root=case.options.root,
                     retardation_time=float(case.options.retardation_time),
                     start="steady" if result.metadata.get("start") == "steady" else "rest")
        if no_refine:
            hist = exudyn_history(case.beam, case.hub, case.motion, sim.duration, sim.output_step,
                                  elements=elements, step=step, rotary_inertia=rotary, t_eval=result.t, **extra)
            record = None
        else:
            hist, record = converged_history(case.beam, case.hub, case.motion, sim.duration, sim.output_step,
                                             elements=elements, step=step, tolerance=tolerance,
                                             max_levels=max_levels, rotary_inertia=rotary, **extra)
        import numpy as np

        t = result.t
        # both runs sample the same grid (samtb.solve.integrate.output_times); interpolate in case they differ
        v_exu = np.interp(t, hist.t, hist.v_tip)
        u_exu = np.interp(t, hist.t, hist.u_tip)
        table = np.column_stack([t, result.v_tip, v_exu, result.u_tip, u_exu])
        _write_csv(csv_path, table)
        o = case.options
        title = (f"{case.name}: samtb {o.theory}, {o.modes} modes, {o.basis} basis vs Exudyn "
                 f"{hist.elements} elements, step {hist.step:g} s")
        _plot(png_path, t, result.v_tip, v_exu, result.u_tip, u_exu, title)

        cv = compare(t, v_exu, t, result.v_tip)
        cu = compare(t, u_exu, t, result.u_tip)
        click.echo(f"case            {case.name}  (samtb: {o.theory}, {o.modes} modes/field, {o.basis} basis, "
                   f"rotary inertia {'on' if rotary else 'off'})")
        if record is not None:
            click.echo("exudyn refinement (change of v_tip from the previous level):")
            for line in record.table().splitlines():
                click.echo(f"  {line}")
            if not record.converged:
                click.echo(f"samtb: warning: the Exudyn model did not converge to {tolerance:g} in "
                           f"{max_levels} levels; the finest level is used", err=True)
        click.echo(f"exudyn          {hist.elements} elements, step {hist.step:g} s, {hist.steps} steps, "
                   f"{hist.wall_time:.2f} s")
        click.echo(f"samtb           {result.stats.steps} steps, {result.stats.wall_time:.2f} s")
        click.echo(f"max |v_tip|     {cv['max_ref']:.6g} m (Exudyn)")
        click.echo(f"v_tip diff      max {cv['max_abs']:.3e} m = {cv['rel_max']:.3e} of max |v_tip|, "
                   f"RMS {cv['rms']:.3e} m = {cv['rms'] / cv['max_ref']:.3e} of max |v_tip|"
                   if cv["max_ref"] > 0 else f"v_tip diff      max {cv['max_abs']:.3e} m, RMS {cv['rms']:.3e} m")
        if cu["max_ref"] > 0:
            click.echo(f"u_tip diff      max {cu['max_abs']:.3e} m = {cu['rel_max']:.3e} of max |u_tip| "
                       f"({cu['max_ref']:.4g} m), RMS {cu['rms']:.3e} m")
        click.echo(f"wrote           {csv_path}, {png_path}")

    return crosscheck


def _refuse_unmodelled(case) -> None:
    """Refuse what Exudyn's model of the case (samtb.analysis.crosscheck) leaves out, naming the key: a comparison
    in which one side silently lacks a load, a hinge or damping, or starts from another state, is no check.

    Modelled (docs/case-files.md, crosscheck): constant gravity, an inertial tip force (floating under a
    prescribed motion), a tip moment, a hinged root with spring and damper under a prescribed motion, the
    PID law with strain feedback, Kelvin–Voigt structural damping ([damping]), and the loaded equilibrium as
    the start from rest."""
    from samtb.analysis.crosscheck import _check_loads, _check_root
    from samtb.io.case import CaseError
    from samtb.model.motion import FreeHub
    from samtb.solve.integrate import initial_hub_speed

    why = "the Exudyn cross-check does not model it: the two runs would differ by it"
    free = isinstance(case.motion, FreeHub)
    if case.loads is not None and case.loads.active:
        _check_loads(case.loads, free)
    _check_root(case.options.root, free)
    if case.start != "rest" and initial_hub_speed(case.motion) != 0.0:
        raise CaseError("motion.start", case.start or "steady (the default at this initial speed)",
                        "Exudyn's beam starts undeformed: give motion.start = \"rest\" to compare like with like")
