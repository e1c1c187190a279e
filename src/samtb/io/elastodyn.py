r"""OpenFAST ElastoDyn blade files: the distributed blade properties as a samtb property table.

An ElastoDyn blade input file (OpenFAST, ``ElastoDyn`` module; Jonkman & Buhl, *FAST User's Guide*,
NREL/EL-500-38230, 2005, and the OpenFAST documentation of the ElastoDyn blade file) holds the scalar
adjustment factors ``AdjBlMs`` (mass density), ``AdjFlSt`` (flapwise stiffness), ``AdjEdSt``
(edgewise stiffness), the number of stations ``NBlInpSt`` and, after the line
``---- DISTRIBUTED BLADE PROPERTIES ----``, a table with a row of column names, a row of units and
``NBlInpSt`` rows of numbers. The columns are found by name: ``BlFract`` (fraction of the blade
length from the root, -), ``StrcTwst`` (structural twist, deg), ``BMassDen`` (kg/m), ``FlpStff``
and ``EdgStff`` (N m^2); newer files add ``PitchAxis`` (-) and older ones more columns, all of which
are read and not used.

:func:`blade_table` makes the samtb table (docs/model.md §4.1, docs/blades.md) of a blade of length
``L`` (ElastoDyn: ``TipRad - HubRad`` of the main ElastoDyn file; 61.5 m for the NREL 5-MW blade):

* ``span = BlFract * L``;
* ``mass_per_length = BMassDen * AdjBlMs``;
* ``bending_stiffness = EdgStff * AdjEdSt``: the plane of motion of samtb is the rotor plane, where
  the blade bends edgewise when the pitch and the structural twist are zero;
* ``flapwise_bending_stiffness = FlpStff * AdjFlSt`` (``--model flapwise``);
* ``axial_stiffness = R * EdgStff * AdjEdSt / L^2`` with ``R = axial_stiffness_ratio``: ElastoDyn's
  blade has no axial degree of freedom (it is inextensible) and no EA; this is the definition of the
  tabulated default (:data:`~samtb.model.sections.DEFAULT_AXIAL_STIFFNESS_RATIO` = 1e4), written out
  so that the table is complete;
* no ``shear_stiffness``: ElastoDyn's blade is an Euler–Bernoulli beam (no kappa G A), and so is
  the samtb case built from the table;
* no ``rotary_inertia``: ElastoDyn has none.

The structural twist ``StrcTwst`` is ignored: samtb bends in one plane at a time with the principal
stiffness of that plane, as if the principal axes were aligned with the rotor plane all along the
span. ElastoDyn (and pyBModes) couple flap and edge through the twist (13.3 deg at the root of the
NREL 5-MW blade, 0 at the tip); ignoring it drops that coupling, which moves the first flap and edge
frequencies by a few tenths of a percent on the 5-MW blade (docs/blades.md).

Every defect of the file is one :class:`~samtb.common.errors.CaseError` naming the file and its line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from samtb.common.errors import CaseError
from samtb.model.sections import DEFAULT_AXIAL_STIFFNESS_RATIO, StationError, TabulatedSection

__all__ = ["ElastoDynBlade", "read_elastodyn_blade", "blade_table", "write_blade_csv", "TABLE_TITLE",
           "ADJUSTMENTS", "REQUIRED_COLUMNS"]

#: The line that opens the table of distributed properties (matched without the dashes, any case).
TABLE_TITLE = "DISTRIBUTED BLADE PROPERTIES"
#: The scalar adjustment factors that scale the table, and the station count.
ADJUSTMENTS = ("AdjBlMs", "AdjFlSt", "AdjEdSt")
#: Columns the conversion needs (others, e.g. PitchAxis, are read and ignored).
REQUIRED_COLUMNS = ("BlFract", "StrcTwst", "BMassDen", "FlpStff", "EdgStff")
#: The samtb columns written by :func:`write_blade_csv`, in order.
CSV_COLUMNS = ("span", "mass_per_length", "bending_stiffness", "flapwise_bending_stiffness", "axial_stiffness")


@dataclass(frozen=True, eq=False)
class ElastoDynBlade:
    """The distributed properties of an ElastoDyn blade file, as written in it (no factor applied).

    ``columns`` maps every column name of the table to its values (arrays of ``NBlInpSt`` numbers,
    in the file's units); ``adjustments`` maps ``AdjBlMs``, ``AdjFlSt``, ``AdjEdSt`` to their values.
    """

    path: Path
    columns: dict
    adjustments: dict

    def column(self, name: str) -> np.ndarray:
        return self.columns[name]


def _scalar(line: str, name: str):
    """The value of ``name`` if ``line`` is an ElastoDyn scalar line ``VALUE  NAME  - description``."""
    tokens = line.split()
    if len(tokens) >= 2 and tokens[1] == name:
        return tokens[0]
    return None


def read_elastodyn_blade(path, key: str = "BLADE") -> ElastoDynBlade:
    """Read an ElastoDyn blade file; errors are one line naming ``key`` = the file, and the line."""
    path = Path(path)
    name = str(path)

    def fail(reason, line=None):
        raise CaseError(key, name, reason if line is None else f"line {line}: {reason}")

    try:
        text = path.read_text(encoding="utf-8-sig", errors="strict")
    except FileNotFoundError:
        fail("blade file not found")
    except IsADirectoryError:
        fail("blade file is a directory")
    except UnicodeDecodeError:
        try:
            text = path.read_text(encoding="latin-1")       # old FAST decks carry latin-1 comments
        except OSError as exc:
            fail(f"blade file cannot be read ({exc.strerror or exc})")
    except OSError as exc:
        fail(f"blade file cannot be read ({exc.strerror or exc})")
    lines = text.splitlines()

    scalars = {}
    for i, line in enumerate(lines, start=1):
        for s in ("NBlInpSt",) + ADJUSTMENTS:
            v = _scalar(line, s)
            if v is not None and s not in scalars:
                try:
                    value = float(v)
                except ValueError:
                    fail(f"{s}: not a number: {v!r}", i)
                if not math.isfinite(value) or value <= 0:
                    fail(f"{s} must be a finite number > 0, got {v!r}", i)
                scalars[s] = (value, i)
    for s in ADJUSTMENTS:
        if s not in scalars:
            fail(f"no {s} line (the blade adjustment factors): not an ElastoDyn blade file?")

    start = next((i for i, line in enumerate(lines) if TABLE_TITLE in line.upper()), None)
    if start is None:
        fail(f"no '{TABLE_TITLE}' table: not an ElastoDyn blade file?")
    if start + 1 >= len(lines):
        fail("the distributed blade properties table has no header", start + 1)
    header_line = start + 2                                  # 1-based line of the column names
    header = lines[start + 1].split()
    for c in REQUIRED_COLUMNS:
        if c not in header:
            fail(f"column {c!r} is missing from the table header {header}", header_line)
    if len(set(header)) != len(header):
        fail(f"a column is named twice in the table header {header}", header_line)
    count = scalars.get("NBlInpSt")
    first = start + 3                                        # 0-based index of the first data row (after units)
    rows = []
    i = first
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if not stripped or stripped.startswith("-") or stripped.startswith("=") or stripped[0].isalpha():
            # a section separator, blank line or text ends the table
            break
        cells = stripped.split()
        if len(cells) != len(header):
            fail(f"{len(cells)} numbers for the {len(header)} columns {header}", i + 1)
        values = []
        for c, cell in zip(header, cells):
            try:
                v = float(cell)
            except ValueError:
                fail(f"column {c}: not a number: {cell!r}", i + 1)
            if not math.isfinite(v):
                fail(f"column {c}: must be a finite number, got {cell!r}", i + 1)
            values.append(v)
        rows.append((i + 1, values))
        i += 1
        if count is not None and len(rows) == int(count[0]):
            break
    if count is not None:
        n = count[0]
        if n != int(n) or n < 2:
            fail(f"NBlInpSt must be an integer >= 2, got {n!r}", count[1])
        if len(rows) != int(n):
            fail(f"the table has {len(rows)} stations but NBlInpSt = {int(n)} (line {count[1]})",
                 rows[-1][0] + 1 if rows else first + 1)
    if len(rows) < 2:
        fail(f"the distributed blade properties table needs at least 2 stations, got {len(rows)}", first + 1)
    table = np.array([v for _, v in rows], dtype=float)
    columns = {c: table[:, j].copy() for j, c in enumerate(header)}
    for c in columns.values():
        c.setflags(write=False)
    frac = columns["BlFract"]
    lines_of = [ln for ln, _ in rows]
    if frac[0] != 0.0:
        fail(f"column BlFract: the first station must be at the root (0), got {frac[0]!r}", lines_of[0])
    if frac[-1] != 1.0:
        fail(f"column BlFract: the last station must be at the tip (1), got {frac[-1]!r}", lines_of[-1])
    for c in ("BMassDen", "FlpStff", "EdgStff"):
        bad = np.flatnonzero(columns[c] <= 0)
        if bad.size:
            fail(f"column {c}: must be > 0, got {columns[c][bad[0]]!r}", lines_of[bad[0]])
    bad = np.flatnonzero(np.diff(frac) <= 0)
    if bad.size:
        j = int(bad[0]) + 1
        fail(f"column BlFract: must increase, {frac[j]!r} after {frac[j - 1]!r}", lines_of[j])
    return ElastoDynBlade(path, columns, {s: scalars[s][0] for s in ADJUSTMENTS})


def blade_table(blade: ElastoDynBlade, length: float,
                axial_stiffness_ratio: float = DEFAULT_AXIAL_STIFFNESS_RATIO) -> TabulatedSection:
    r"""The samtb property table of ``blade`` of length ``length`` [m] (module docstring for every choice).

    :math:`s = \mathrm{BlFract}\,L`, :math:`\rho A = \mathrm{BMassDen}\,\mathrm{AdjBlMs}`,
    :math:`EI = \mathrm{EdgStff}\,\mathrm{AdjEdSt}` (in-plane = edgewise),
    :math:`EI_\mathrm{flap} = \mathrm{FlpStff}\,\mathrm{AdjFlSt}`, :math:`EA = R\,EI/L^2`.
    """
    if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
        raise CaseError("length", length, "must be a finite number > 0 (m; ElastoDyn: TipRad - HubRad)")
    if not (math.isfinite(axial_stiffness_ratio) and axial_stiffness_ratio > 0):
        raise CaseError("axial_stiffness_ratio", axial_stiffness_ratio, "must be a finite number > 0")
    adj = blade.adjustments
    edge = blade.column("EdgStff") * adj["AdjEdSt"]
    try:
        return TabulatedSection(
            span=blade.column("BlFract") * float(length),
            mass_per_length=blade.column("BMassDen") * adj["AdjBlMs"],
            bending_stiffness=edge,
            axial_stiffness=axial_stiffness_ratio * edge / float(length) ** 2,
            flapwise_bending_stiffness=blade.column("FlpStff") * adj["AdjFlSt"],
            axial_stiffness_ratio=axial_stiffness_ratio,
        )
    except StationError as exc:      # checked by the reader already; a safeguard that still names the file
        raise CaseError("BLADE", str(blade.path), f"station {exc.station + 1}, {exc.column}: {exc.reason}") from None


def provenance(blade: ElastoDynBlade, length: float, axial_stiffness_ratio: float) -> list[str]:
    """The comment lines of the converted CSV: the source and every choice made (module docstring)."""
    a = blade.adjustments
    return [
        f"samtb property table converted from the OpenFAST ElastoDyn blade file {blade.path.name}",
        f"span = BlFract * L with L = {length:g} m (ElastoDyn: TipRad - HubRad)",
        f"mass_per_length = BMassDen * AdjBlMs (AdjBlMs = {a['AdjBlMs']:g})",
        f"bending_stiffness = EdgStff * AdjEdSt (AdjEdSt = {a['AdjEdSt']:g}): in-plane = edgewise at zero pitch",
        f"flapwise_bending_stiffness = FlpStff * AdjFlSt (AdjFlSt = {a['AdjFlSt']:g})",
        f"axial_stiffness = R * bending_stiffness / L^2 with R = {axial_stiffness_ratio:g}: ElastoDyn has no EA "
        "(inextensible blade)",
        "no shear_stiffness: ElastoDyn's blade is Euler-Bernoulli (no kappa G A); no rotary_inertia (none in ElastoDyn)",
        "structural twist StrcTwst ignored: flap and edge bending are uncoupled",
        "units: span m, mass_per_length kg/m, bending stiffnesses N m^2, axial_stiffness N",
    ]


def write_blade_csv(blade: ElastoDynBlade, length: float, path, *,
                    axial_stiffness_ratio: float = DEFAULT_AXIAL_STIFFNESS_RATIO,
                    comments=()) -> TabulatedSection:
    """Write the table of :func:`blade_table` to ``path`` (:func:`samtb.common.files.write_csv`).

    The file starts with ``comments`` (e.g. an attribution) and the :func:`provenance` lines, each
    ``# ...``, which :func:`samtb.io.properties.read_properties` skips. Returns the table.
    """
    from samtb.common.files import write_csv

    table = blade_table(blade, length, axial_stiffness_ratio)
    rows = np.column_stack([table.span, table.mass_per_length, table.bending_stiffness,
                            table.flapwise_bending_stiffness, table.axial_stiffness])
    write_csv(path, CSV_COLUMNS, rows, comments=list(comments) + provenance(blade, length, axial_stiffness_ratio))
    return table
