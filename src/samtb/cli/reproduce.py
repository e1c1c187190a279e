"""``samtb reproduce``: recompute the paper's tables and figures and say which claims hold.

``samtb reproduce table1|table2|table3|tables -o DIR`` writes ``DIR/tableN.csv``
(the case parameters, ``paper``, ``samtb``, ``rel_diff``) and ``DIR/tableN.md``
(which interpretation reproduces the table, which cells are wrong, with the
evidence): :mod:`samtb.reproduce.tables`.

``samtb reproduce fig3|fig5|fig6|fig7|fig8|fig9|figures|all -o DIR`` runs the
figure studies of :mod:`samtb.reproduce` and writes, per figure, ``figN.png``,
``figN.csv`` (every curve), ``figN_summary.csv``, ``figN.md`` and
``figN_claims.json`` (:mod:`samtb.reproduce.report`). ``all`` is the tables and every
figure. After any target, ``DIR/report.md`` is re-assembled from every section
present in ``DIR``, ending with a note that lists each claim and its verdict.
``--quick`` runs a coarse version (for CI): output every 0.2 s, no
mode-convergence scans, sensitivity runs or Exudyn cross-checks.

The targets and their groups come from :data:`samtb.reproduce.TARGETS`; the library's
:class:`~samtb.common.errors.CaseError` for an argument (``target``, ``in_plane``) is
reported here under the name of the command-line argument or option.
"""

from __future__ import annotations

import time
from pathlib import Path

import click

from samtb.cli.common import check_output_directory, guarded
from samtb.common.errors import CaseError
from samtb.reproduce import CHOICES, FIGURES, TABLES, expand

#: the TARGET choices of ``samtb reproduce`` (built from samtb.reproduce.TARGETS)
TARGETS = CHOICES
#: library argument -> the command-line name it is given under
_FLAGS = {"target": "TARGET"}




def register(main: click.Group) -> None:
    @main.command()
    @click.argument("target", type=click.Choice(TARGETS))
    @click.option("-o", "--output", type=click.Path(file_okay=False, path_type=Path), default=Path("."),
                  show_default=True, help="Directory for the results (created if its parent exists).")
    @click.option("--quick", is_flag=True,
                  help="Coarse run for CI: output every 0.2 s, no convergence scans, sensitivity runs or Exudyn.")
    @click.option("--no-crosscheck", is_flag=True, help="Skip the Exudyn cross-checks of Figs. 3, 5 and 9.")
    @click.option("--output-step", type=click.FloatRange(min=1e-4, max=5.0), default=None,
                  help="Sampling of the histories [s] (default 0.05, or 0.2 with --quick).")
    @click.option("-q", "--quiet", is_flag=True, help="No summary and no progress lines.")
    @guarded
    def reproduce(target, output, quick, no_crosscheck, output_step, quiet):
        """Reproduce the paper's tables and figures (TARGET: table1..3, tables, fig3, fig5..fig9, figures, all).

        Writes CSV, PNG and markdown per table/figure into OUTPUT and (re)assembles OUTPUT/report.md,
        whose closing note lists every claim of the paper with our verdict and the measured numbers.
        """
        from samtb.reproduce.report import assemble_report, write_study, write_table_claims
        from samtb.reproduce.tables import write_table

        directory = check_output_directory(output)
        try:
            tables, figures = expand(target)
        except CaseError as exc:
            raise CaseError(_FLAGS.get(exc.key, exc.key), exc.value, exc.reason) from None
        start = time.perf_counter()
        say = (lambda text: None) if quiet else (lambda text: click.echo(f"  {text}", err=True))
        for name in tables:
            t = TABLES[name]()
            csv, md = write_table(t, directory)
            write_table_claims(t, directory)
            if not quiet:
                rel = [abs(r["rel_diff"]) for r in t.rows]
                click.echo(f"{name}  {len(t.rows)} rows, median |rel_diff| {sorted(rel)[len(rel) // 2]:.2e}: "
                           f"wrote {csv}, {md}")
        from samtb.reproduce.common import StudyOptions

        options = StudyOptions(quick=quick, crosscheck=not no_crosscheck, output_step=output_step)
        for name in figures:
            if not quiet:
                click.echo(f"{name}: running{' (quick)' if quick else ''} ...", err=True)
            study = FIGURES[name](options, progress=say)
            paths = write_study(study, directory)
            if not quiet:
                verdicts = ", ".join(c.verdict for c in study.claims)
                click.echo(f"{name}  {len(study.curves)} curves in {study.wall_time:.0f} s; claims: {verdicts}; "
                           f"wrote {paths['png']}, {paths['csv']}, {paths['md']}")
        wall = time.perf_counter() - start
        command = (f"samtb reproduce {target} -o {output}" + (" --quick" if quick else "")
                   + (" --no-crosscheck" if no_crosscheck else "")
                   + (f" --output-step {output_step:g}" if output_step else ""))
        report = assemble_report(directory, command=command, wall_time=wall)
        if not quiet:
            click.echo(f"report  {report} ({wall:.0f} s)")
