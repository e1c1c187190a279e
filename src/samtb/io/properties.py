"""Property tables: the CSV file of ``[beam] properties`` read into a :class:`~samtb.model.sections.TabulatedSection`.

The file (docs/case-files.md, "[beam] properties") is comma-separated text with a header row naming
the columns (:data:`~samtb.model.sections.TABLE_COLUMNS`: ``span``, ``mass_per_length``,
``bending_stiffness`` required; ``axial_stiffness``, ``shear_stiffness``, ``rotary_inertia``,
``flapwise_bending_stiffness`` optional), in any order, one station per row, SI units. Lines that
start with ``#`` and blank lines are skipped (attribution, units). Every defect becomes one
:class:`~samtb.common.errors.CaseError` naming the case key, the file, the row (the file's line
number, the header being row 1 unless comments precede it) and the column.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from samtb.common.errors import CaseError
from samtb.model.sections import (DEFAULT_AXIAL_STIFFNESS_RATIO, REQUIRED_COLUMNS, TABLE_COLUMNS, StationError,
                                  TabulatedSection)

__all__ = ["read_properties", "read_csv_table"]


def read_csv_table(path, key: str, *, what: str, columns, required, expected: str, empty: str, min_rows: int = 0):
    """The one reader of samtb's numeric CSV tables (property tables here, load tables in
    :mod:`samtb.io.load_tables`): ``#`` lines and blank lines skipped, a header naming ``columns``
    (``required`` among them), every cell a finite number. Returns ``(data, values, fail)``: the data rows as
    (file line, cells), the values by column, and the function that raises the one-line
    :class:`~samtb.common.errors.CaseError` naming ``key`` and the file. ``what`` names the table in the
    messages, ``expected`` the allowed columns, ``empty`` what an empty file lacks; ``min_rows`` > 0 is checked
    before the cells are read."""
    path = Path(path)
    name = str(path)

    def fail(reason):
        raise CaseError(key, name, reason)

    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        fail(f"{what} not found")
    except IsADirectoryError:
        fail(f"{what} is a directory")
    except UnicodeDecodeError as exc:
        fail(f"not UTF-8 text (byte {exc.start})")
    except OSError as exc:
        fail(f"{what} cannot be read ({exc.strerror or exc})")
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines()))
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not rows:
        fail(f"empty file: {empty}")
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    for j, h in enumerate(header):
        if h not in columns:
            fail(f"row {header_line}, column {j + 1}: unknown column {h!r} (expected {expected})")
        if header.index(h) != j:
            fail(f"row {header_line}, column {h}: given twice")
    for h in required:
        if h not in header:
            fail(f"row {header_line}: required column {h!r} is missing (header {header})")
    data = rows[1:]
    if min_rows and len(data) < min_rows:
        fail(f"needs at least {min_rows} row{'s' if min_rows > 1 else ''} after the header")
    values = {h: [] for h in header}
    for line, r in data:
        if len(r) != len(header):
            fail(f"row {line}: {len(r)} cells for {len(header)} columns")
        for h, cell in zip(header, r):
            try:
                v = float(cell)
            except ValueError:
                fail(f"row {line}, column {h}: not a number: {cell.strip()!r}")
            if not math.isfinite(v):
                fail(f"row {line}, column {h}: must be a finite number, got {cell.strip()!r}")
            values[h].append(v)
    return data, values, fail


def read_properties(path, key: str = "beam.properties",
                    axial_stiffness_ratio: float = DEFAULT_AXIAL_STIFFNESS_RATIO) -> TabulatedSection:
    """Read the property table at ``path``; errors name ``key`` = the file, the row and the column."""
    data, values, fail = read_csv_table(path, key, what="property table", columns=TABLE_COLUMNS,
                                        required=REQUIRED_COLUMNS, expected=f"some of {tuple(TABLE_COLUMNS)}",
                                        empty="a header row and at least 2 stations are needed")
    if len(data) < 2:
        fail(f"needs at least 2 stations, got {len(data)}")
    try:
        return TabulatedSection(**{h: tuple(v) for h, v in values.items()}, axial_stiffness_ratio=axial_stiffness_ratio)
    except StationError as exc:
        fail(f"row {data[exc.station][0]}, column {exc.column}: {exc.reason}")
