"""Writing files: atomically, and CSV in one number format.

:func:`atomic_write` is the only way samtb writes a file: the content goes to a temporary file
beside the target, which is renamed into place, so a reader never sees a half-written file and an
interrupted or failed write leaves none. :func:`write_csv` is the only CSV writer: every number
samtb puts in a CSV file is formatted by :func:`csv_cell`.
"""

from __future__ import annotations

import csv
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

__all__ = ["atomic_write", "file_mode", "write_csv", "csv_cell", "FLOAT_FORMAT", "name_max", "temp_prefix"]

#: Ten significant digits: finer than any tolerance samtb integrates or converges to (rtol >= 1e-10),
#: so a value read back from a CSV file carries the accuracy of the computation.
FLOAT_FORMAT = ".10g"


def file_mode() -> int:
    """The permission bits of a new file under the current umask (``mkstemp`` creates 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def name_max(directory) -> int:
    """The longest file name (in bytes) the file system of ``directory`` takes (255 where it cannot tell)."""
    try:
        return int(os.pathconf(directory, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return 255


def temp_prefix(path: Path, room: int) -> str:
    """``.<name>.`` for the temporary file of ``path``, cut so that ``room`` more bytes still fit in a name.

    A legal name near the file system's limit (255 bytes) must not make its temporary illegal.
    """
    directory = path.parent if str(path.parent) else Path(".")
    prefix = f".{path.name}."
    limit = name_max(directory) - room
    if len(prefix.encode()) > limit:
        prefix = prefix.encode()[:max(limit - 1, 1)].decode(errors="ignore") + "."
    return prefix


def atomic_write(path, writer, *, fsync: bool = False, temp_suffix: str | None = None) -> Path:
    """Call ``writer(tmp_path)`` on a temporary file beside ``path``, then rename it into place.

    A reader never sees a half-written file, and a failure leaves no file behind. The file gets
    the permissions of an ordinary new file; ``fsync=True`` also flushes it to disk before the
    rename (for stores that must survive a crash of the machine, not only of the process).
    The temporary file is ``.<name>.<random><temp_suffix>`` (default: the target's suffix, which
    writers such as matplotlib read the format from).
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    suffix = path.suffix if temp_suffix is None else temp_suffix
    # mkstemp adds 8 random characters between prefix and suffix
    fd, tmp = tempfile.mkstemp(prefix=temp_prefix(path, 8 + len(suffix.encode())), suffix=suffix, dir=directory)
    os.close(fd)
    try:
        writer(tmp)
        os.chmod(tmp, file_mode())
        if fsync:
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def csv_cell(value: Any) -> str:
    """One CSV cell: floats with :data:`FLOAT_FORMAT`, integers exactly, NaN and None as an empty cell.

    An empty cell, not ``nan``: no samtb file holds a NaN (a missing value is missing). A negative
    zero is written ``0`` (``-0`` is the same number and only looks like a sign). Booleans are
    written as ``True``/``False``; lists and tuples as their cells separated by spaces.
    """
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if v == 0.0:
            v = 0.0      # -0.0 -> 0
        return format(v, FLOAT_FORMAT) if math.isfinite(v) else ""
    if isinstance(value, (list, tuple)):
        return " ".join(csv_cell(v) for v in value)
    return str(value)


def write_csv(path, columns: Sequence[str], rows: Iterable[Sequence[Any]], *, fsync: bool = False,
              comments: Sequence[str] = ()) -> Path:
    """Write a header of ``columns`` and one line per row of ``rows`` to ``path``, atomically.

    ``rows`` may be any iterable of sequences (a 2-D array included); each cell goes through
    :func:`csv_cell`, text is quoted as the :mod:`csv` module does. ``comments`` are written
    first, each as a line ``# text`` (attribution, provenance; the property-table reader
    :mod:`samtb.io.properties` skips them); by default there are none.
    """
    columns = list(columns)
    comments = list(comments)
    for c in comments:
        if "\n" in c or "\r" in c:
            raise ValueError(f"a CSV comment must be one line, got {c!r} ({path})")

    def write(tmp):
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            for c in comments:
                fh.write(f"# {c}\n" if c else "#\n")
            out = csv.writer(fh, lineterminator="\n")
            out.writerow(columns)
            for row in rows:
                if len(row) != len(columns):
                    raise ValueError(f"CSV row of {len(row)} cells for {len(columns)} columns ({path})")
                out.writerow([csv_cell(v) for v in row])

    return atomic_write(path, write, fsync=fsync)
