"""``samtb convert``: other codes' input files as samtb input.

``samtb convert elastodyn BLADE.dat --length L [--axial-stiffness-ratio R] -o blade.csv`` writes the
property table (docs/case-files.md, ``[beam] properties``) of an OpenFAST ElastoDyn blade file
(:mod:`samtb.io.elastodyn`, docs/blades.md): every choice the conversion makes is written as
``#`` comment lines at the top of the file and printed. A missing file, a file without the
distributed-properties table or a malformed row is one line naming the file and its line, exit 2.
"""

from __future__ import annotations

from pathlib import Path

import click

from samtb.cli.common import check_output_path, guarded

__all__ = ["register"]


def register(main):
    """Add ``samtb convert`` (group) and ``samtb convert elastodyn`` to the ``main`` click group."""

    @main.group()
    def convert():
        """Convert other codes' input files into samtb input (property tables)."""

    @convert.command()
    @click.argument("blade_file", metavar="BLADE", type=click.Path(dir_okay=True, path_type=Path))
    @click.option("--length", type=float, required=True,
                  help="Blade length L [m] (ElastoDyn: TipRad - HubRad of the main file; NREL 5 MW: 61.5).")
    @click.option("--axial-stiffness-ratio", type=float, default=None,
                  help="R of EA = R * EI_edge / L^2 (ElastoDyn has no EA)  [default: 1e4, the tabulated default].")
    @click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True,
                  help="The property table to write (.csv).")
    @guarded
    def elastodyn(blade_file: Path, length: float, axial_stiffness_ratio: float | None, output: Path):
        """Write the samtb property table of the ElastoDyn blade file BLADE.

        span = BlFract*L, mass_per_length = BMassDen*AdjBlMs, bending_stiffness (in-plane) =
        EdgStff*AdjEdSt, flapwise_bending_stiffness = FlpStff*AdjFlSt, axial_stiffness =
        R*EI/L^2; no shear stiffness (Euler-Bernoulli) and no rotary inertia, as ElastoDyn;
        the structural twist is ignored.
        """
        from samtb.io.elastodyn import blade_table, provenance, read_elastodyn_blade, write_blade_csv
        from samtb.model.sections import DEFAULT_AXIAL_STIFFNESS_RATIO

        ratio = DEFAULT_AXIAL_STIFFNESS_RATIO if axial_stiffness_ratio is None else axial_stiffness_ratio
        check_output_path(output, suffixes=(".csv",))
        blade = read_elastodyn_blade(blade_file)
        try:
            blade_table(blade, length, ratio)
        except Exception as exc:  # noqa: BLE001  (CaseError of the arguments: name the flags)
            from samtb.common.errors import CaseError

            if isinstance(exc, CaseError) and exc.key in ("length", "axial_stiffness_ratio"):
                raise CaseError(f"--{exc.key.replace('_', '-')}", exc.value, exc.reason) from None
            raise
        table = write_blade_csv(blade, length, output, axial_stiffness_ratio=ratio)
        for line in provenance(blade, length, ratio):
            click.echo(line)
        click.echo(f"stations {table.span.size}, length {table.length:g} m, mass {table.mass:.6g} kg")
        click.echo(f"wrote {output}")

    return convert
