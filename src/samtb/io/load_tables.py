"""Load tables: the CSV files of ``[loads] *_table`` read into the (t, factor) pairs of
:class:`~samtb.model.loads.Loads` (docs/case-files.md, "[loads]").

Comma-separated text with a header row naming the columns ``t`` (s) and ``factor`` (-), in either order,
one row per time, ``t`` strictly increasing; ``#`` lines and blank lines are skipped. The factor scales
the load linearly between rows and is held beyond the first and last rows. Every defect becomes one
:class:`~samtb.common.errors.CaseError` naming the case key, the file, the row (the file's line number)
and the column, in the style of :mod:`samtb.io.properties`.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from samtb.common.errors import CaseError

__all__ = ["read_load_table", "LOAD_TABLE_COLUMNS"]

#: The columns of a load table.
LOAD_TABLE_COLUMNS = ("t", "factor")


def read_load_table(path, key: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Read the load table at ``path`` as ((t...), (factor...)); errors name ``key`` = the file, row, column."""
    path = Path(path)
    name = str(path)

    def fail(reason):
        raise CaseError(key, name, reason)

    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        fail("load table not found")
    except IsADirectoryError:
        fail("load table is a directory")
    except UnicodeDecodeError as exc:
        fail(f"not UTF-8 text (byte {exc.start})")
    except OSError as exc:
        fail(f"load table cannot be read ({exc.strerror or exc})")
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines()))
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not rows:
        fail("empty file: a header row (t, factor) and at least 1 row are needed")
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    for j, h in enumerate(header):
        if h not in LOAD_TABLE_COLUMNS:
            fail(f"row {header_line}, column {j + 1}: unknown column {h!r} (expected {LOAD_TABLE_COLUMNS})")
        if header.index(h) != j:
            fail(f"row {header_line}, column {h}: given twice")
    for h in LOAD_TABLE_COLUMNS:
        if h not in header:
            fail(f"row {header_line}: required column {h!r} is missing (header {header})")
    values = {h: [] for h in header}
    data = rows[1:]
    if not data:
        fail("needs at least 1 row after the header")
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
    t = values["t"]
    for k in range(1, len(t)):
        if t[k] <= t[k - 1]:
            fail(f"row {data[k][0]}, column t: must increase strictly ({t[k]!r} after {t[k - 1]!r})")
    return tuple(t), tuple(values["factor"])
