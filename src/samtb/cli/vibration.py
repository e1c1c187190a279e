"""``samtb frequencies`` and ``samtb campbell``: natural frequencies and Campbell diagrams of a case.

Bad input (a case key, a speed list, an output path) is one line on stderr that
names the key and the value, exit status 2 (:func:`samtb.cli.guarded`).
"""

from __future__ import annotations

import re
from pathlib import Path

import click

from samtb.cli.common import check_output_path, guarded

MODEL_CHOICE = click.Choice(["bending", "coupled", "flapwise"])
ABOUT_CHOICE = click.Choice(["steady", "undeformed"])


def parse_speeds(text: str | None, option: str = "--speeds"):
    """``"0,2,5"`` or ``"0 2 5"`` -> [0, 2, 5]; ``"0:10:51"`` -> 51 equally spaced speeds from 0 to 10."""
    import numpy as np

    from samtb.io.case import CaseError

    if text is None:
        return None
    t = text.strip()
    try:
        if ":" in t:
            parts = t.split(":")
            if len(parts) != 3:
                raise ValueError
            a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
            if n < 2 or not b > a:
                raise CaseError(option, text, "a range START:STOP:COUNT needs STOP > START and COUNT >= 2")
            values = np.linspace(a, b, n)
        else:
            values = np.array([float(v) for v in re.split(r"[,\s]+", t) if v])
    except ValueError:
        raise CaseError(option, text, "must be numbers separated by commas, or START:STOP:COUNT") from None
    if values.size == 0 or not np.all(np.isfinite(values)) or np.any(values < 0):
        raise CaseError(option, text, "must be one or more finite numbers >= 0")
    return values


def parse_orders(text: str):
    from samtb.io.case import CaseError

    try:
        orders = tuple(int(v) for v in re.split(r"[,\s]+", text.strip()) if v)
    except ValueError:
        raise CaseError("--engine-orders", text, "must be integers >= 1 separated by commas") from None
    if any(o < 1 for o in orders):
        raise CaseError("--engine-orders", text, "must be integers >= 1 separated by commas")
    return orders


def _write_table_csv(table, path: Path) -> Path:
    from samtb.common.files import atomic_write

    def write(tmp):
        with open(tmp, "w") as fh:
            fh.write(",".join(table.columns) + "\n")
            for row in table.rows():
                fh.write(",".join(str(v) if isinstance(v, int) else f"{v:.10g}" for v in row) + "\n")

    return atomic_write(path, write)


def register(main: click.Group) -> None:
    @main.command()
    @click.argument("case_file", type=click.Path(dir_okay=False, path_type=Path))
    @click.option("--model", "model", type=MODEL_CHOICE, default="bending", show_default=True,
                  help="bending: chordwise bending only (paper §3); flapwise; coupled: the planar model "
                       "linearised about its steady state (bending, stretch, Coriolis).")
    @click.option("--modes", "count", type=click.IntRange(min=1), default=3, show_default=True,
                  help="How many natural frequencies to report (the basis size is the case's [model] modes).")
    @click.option("--speeds", type=str, default=None,
                  help="Speeds: '0,2,5' or START:STOP:COUNT (lambda for a dimensionless case, rad/s otherwise); "
                       "default: [dimensionless] speeds or [vibration] speeds.")
    @click.option("--about", "reference", type=ABOUT_CHOICE, default="steady", show_default=True,
                  help="Coupled model: linearise about the steady stretched state or the undeformed one "
                       "(the Yoo-Shin / Hamza-Cherif convention).")
    @click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), default=None,
                  help="CSV file (default: CASE_frequencies.csv).")
    @click.option("-q", "--quiet", is_flag=True, help="No table on stdout.")
    @guarded
    def frequencies(case_file, model, count, speeds, reference, output, quiet):
        """Natural frequencies of CASE_FILE at one or more speeds, as CSV: speed, mode, frequency.

        Dimensionless for a [dimensionless] case; rad/s (and a frequency_hz column) for a dimensional one.
        """
        from samtb.io.case import load_case
        from samtb.analysis.vibration import case_frequencies

        case = load_case(case_file)
        output = check_output_path(output or Path(f"{case.name}_frequencies.csv"), suffixes=(".csv",))
        table = case_frequencies(case, model=model, count=count, speeds=parse_speeds(speeds), reference=reference)
        _write_table_csv(table, output)
        if not quiet:
            unit = "" if table.dimensionless else " [rad/s]"
            click.echo(f"case   {case.name}  ({model}, {table.theory}, basis size {table.basis_size}"
                       + (f", about the {reference} state" if model == "coupled" else "") + ")")
            click.echo(("lambda" if table.dimensionless else "Omega [rad/s]").ljust(14)
                       + "".join(f"mode {k + 1}{unit}".rjust(18) for k in range(table.count)))
            for s, f in zip(table.speeds, table.frequencies):
                click.echo(f"{s:<14.6g}" + "".join(f"{v:18.8g}" for v in f))
            click.echo(f"wrote  {output}")

    @main.command()
    @click.argument("case_file", type=click.Path(dir_okay=False, path_type=Path))
    @click.option("--model", "model", type=MODEL_CHOICE, default="coupled", show_default=True,
                  help="Which eigenproblem (see `samtb frequencies --help`).")
    @click.option("--modes", "count", type=click.IntRange(min=1), default=6, show_default=True,
                  help="How many branches to track (the lowest at the first speed).")
    @click.option("--speeds", type=str, default=None,
                  help="'0,1,2,...' or START:STOP:COUNT (default: 51 speeds from 0 to the case's largest).")
    @click.option("--engine-orders", "orders", type=str, default="1,2,3", show_default=True,
                  help="Engine orders k of the lines frequency = k * speed.")
    @click.option("--about", "reference", type=ABOUT_CHOICE, default="steady", show_default=True,
                  help="Coupled model: the state it is linearised about.")
    @click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), default=None,
                  help="PNG of the diagram (default: CASE_campbell.png).")
    @click.option("--csv", "csv_path", type=click.Path(dir_okay=False, path_type=Path), default=None,
                  help="CSV of the branches (default: OUTPUT with .csv); events go to <stem>_events.csv.")
    @click.option("-q", "--quiet", is_flag=True, help="No summary.")
    @guarded
    def campbell(case_file, model, count, speeds, orders, reference, output, csv_path, quiet):
        """Campbell diagram of CASE_FILE: modes tracked by shape (MAC), veering flagged, critical speeds."""
        from samtb.analysis.campbell import campbell as run
        from samtb.analysis.campbell import plot_campbell, write_campbell_csv, write_events_csv
        from samtb.io.case import load_case

        case = load_case(case_file)
        output = check_output_path(output or Path(f"{case.name}_campbell.png"), suffixes=(".png",))
        csv_path = check_output_path(csv_path or output.with_suffix(".csv"), "--csv", suffixes=(".csv",))
        events_path = check_output_path(csv_path.with_name(f"{csv_path.stem}_events.csv"), "--csv")
        c = run(case, model=model, count=count, speeds=parse_speeds(speeds), engine_orders=parse_orders(orders),
                reference=reference)
        write_campbell_csv(c, csv_path)
        write_events_csv(c, events_path)
        plot_campbell(c, output)
        if not quiet:
            click.echo(f"case            {case.name}  ({model}, {c.theory}; {len(c.speeds)} speeds, {count} branches)")
            click.echo(f"tracking        worst shape continuity (MAC) {c.continuity.min():.3f}")
            for e in c.veerings:
                click.echo(f"veering         modes {e.i + 1} and {e.j + 1} near speed {e.speed:.6g} "
                           f"(frequency {e.frequency:.6g}, gap {e.gap:.4g})")
            for e in c.crossings:
                click.echo(f"crossing        modes {e.i + 1} and {e.j + 1} at speed {e.speed:.6g}")
            for cs in c.critical_speeds:
                click.echo(f"critical speed  {cs.order}x meets mode {cs.mode + 1} at speed {cs.speed:.8g} "
                           f"(frequency {cs.frequency:.8g})")
            click.echo(f"wrote           {output}, {csv_path}, {events_path}")
