"""Load tables: the CSV files of ``[loads] *_table`` read into the (t, factor) pairs of
:class:`~samtb.model.loads.Loads` (docs/case-files.md, "[loads]").

Comma-separated text with a header row naming the columns ``t`` (s) and ``factor`` (-), in either order,
one row per time, ``t`` strictly increasing; ``#`` lines and blank lines are skipped. The factor scales
the load linearly between rows and is held beyond the first and last rows. Every defect becomes one
:class:`~samtb.common.errors.CaseError` naming the case key, the file, the row (the file's line number)
and the column, in the style of :mod:`samtb.io.properties`.
"""

from __future__ import annotations

from samtb.io.properties import read_csv_table

__all__ = ["read_load_table", "LOAD_TABLE_COLUMNS"]

#: The columns of a load table.
LOAD_TABLE_COLUMNS = ("t", "factor")


def read_load_table(path, key: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Read the load table at ``path`` as ((t...), (factor...)); errors name ``key`` = the file, row, column."""
    data, values, fail = read_csv_table(path, key, what="load table", columns=LOAD_TABLE_COLUMNS,
                                        required=LOAD_TABLE_COLUMNS, expected=f"{LOAD_TABLE_COLUMNS}",
                                        empty="a header row (t, factor) and at least 1 row are needed", min_rows=1)
    t = values["t"]
    for k in range(1, len(t)):
        if t[k] <= t[k - 1]:
            fail(f"row {data[k][0]}, column t: must increase strictly ({t[k]!r} after {t[k - 1]!r})")
    return tuple(t), tuple(values["factor"])
