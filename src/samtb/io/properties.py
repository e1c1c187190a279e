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

__all__ = ["read_properties"]


def read_properties(path, key: str = "beam.properties",
                    axial_stiffness_ratio: float = DEFAULT_AXIAL_STIFFNESS_RATIO) -> TabulatedSection:
    """Read the property table at ``path``; errors name ``key`` = the file, the row and the column."""
    path = Path(path)
    name = str(path)

    def fail(reason):
        raise CaseError(key, name, reason)

    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        fail("property table not found")
    except IsADirectoryError:
        fail("property table is a directory")
    except UnicodeDecodeError as exc:
        fail(f"not UTF-8 text (byte {exc.start})")
    except OSError as exc:
        fail(f"property table cannot be read ({exc.strerror or exc})")
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines()))
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not rows:
        fail("empty file: a header row and at least 2 stations are needed")
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    for j, h in enumerate(header):
        if h not in TABLE_COLUMNS:
            fail(f"row {header_line}, column {j + 1}: unknown column {h!r} (expected some of {tuple(TABLE_COLUMNS)})")
        if header.index(h) != j:
            fail(f"row {header_line}, column {h}: given twice")
    for h in REQUIRED_COLUMNS:
        if h not in header:
            fail(f"row {header_line}: required column {h!r} is missing (header {header})")
    data = rows[1:]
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
    if len(data) < 2:
        fail(f"needs at least 2 stations, got {len(data)}")
    try:
        return TabulatedSection(**{h: tuple(v) for h, v in values.items()}, axial_stiffness_ratio=axial_stiffness_ratio)
    except StationError as exc:
        fail(f"row {data[exc.station][0]}, column {exc.column}: {exc.reason}")
