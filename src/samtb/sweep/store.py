"""The per-case result store of a parameter study: one small file per finished run.

A store is a directory (by default ``<output>.store/`` beside the study's
result file). Every finished run -- a time simulation or a frequency analysis of
one case -- is one ``.npz`` file named by the SHA-256 of the run's canonical
configuration (:func:`samtb.sweep.plan.config_hash`), holding its arrays and a JSON
header. Failed runs are stored too, with their one-line error message and the
traceback, so that a re-run neither loses nor repeats them.

Every entry is written to a temporary file in the same directory, flushed to
disk and renamed into place (:func:`os.replace` is atomic on POSIX and Windows),
so a killed process leaves either the complete entry or none -- never a torn
one. Stray temporary files of a killed writer are ignored (and removed after a
day). Entries are immutable: an existing entry is never rewritten unless the
caller asks for it (``samtb sweep --retry-failed`` replaces failed entries).

Because entries are keyed by content, several studies may share one store and
reuse each other's runs; a changed case, analysis option or samtb version gives
a new key.
"""

from __future__ import annotations

import io
import json
import os
import re
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from samtb.common.errors import CaseError
from samtb.common.files import atomic_write, file_mode  # noqa: F401  (file_mode re-exported)

__all__ = ["Record", "CaseStore", "STATUS_OK", "STATUS_FAILED", "file_mode"]

STATUS_OK = "ok"
STATUS_FAILED = "failed"
_HASH = re.compile(r"^[0-9a-f]{64}$")
_META = "__meta__"
_STALE_SECONDS = 24 * 3600.0


@dataclass
class Record:
    """One finished run: ``status`` is ``"ok"`` or ``"failed"`` (then ``error`` says why, on one line).

    ``arrays`` holds the numeric results (simulation histories, or speeds and
    frequencies); ``info`` is JSON-serialisable metadata (solver statistics,
    wall time, host, samtb version, the configuration itself).
    """

    hash: str
    analysis: str
    status: str
    arrays: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    error: str = ""
    traceback: str = ""

    @property
    def ok(self) -> bool:
        return self.status == STATUS_OK


class CaseStore:
    """A directory of :class:`Record` files keyed by configuration hash."""

    suffix = ".npz"

    def __init__(self, directory, create: bool = True):
        self.directory = Path(directory)
        if create:
            try:
                self.directory.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise CaseError("store", str(self.directory), f"cannot be created ({_reason(exc)})") from None
            self._remove_stale_temporaries()

    def check_writable(self):
        """Raise :class:`CaseError` (key ``store``, naming the path) unless a new entry can be written here.

        A probe file is created and removed (``os.access`` says "writable" to root even on a read-only
        file system).
        """
        try:
            fd, probe = tempfile.mkstemp(prefix=".probe.", suffix=".tmp", dir=self.directory)
        except OSError as exc:
            raise CaseError("store", str(self.directory), f"is not writable ({_reason(exc)})") from None
        os.close(fd)
        os.unlink(probe)

    def check_entry(self, key: str):
        """Raise :class:`CaseError` naming the path when the entry ``key`` exists but is not a file."""
        path = self.path(key)
        if path.exists() and not path.is_file():
            raise CaseError("store", str(path), "is not a file, so the entry cannot be written there (remove it)")

    def __repr__(self) -> str:
        return f"CaseStore({str(self.directory)!r})"

    def path(self, key: str) -> Path:
        if not _HASH.match(key):
            raise ValueError(f"not a configuration hash: {key!r}")
        return self.directory / f"{key}{self.suffix}"

    def __contains__(self, key: str) -> bool:
        return self.path(key).is_file()

    def keys(self) -> set[str]:
        """The hashes of all entries present."""
        if not self.directory.is_dir():
            return set()
        return {p.stem for p in self.directory.glob(f"*{self.suffix}") if _HASH.match(p.stem)}

    def get(self, key: str) -> Record | None:
        """The entry ``key``, or None if absent or unreadable (an unreadable entry counts as missing)."""
        path = self.path(key)
        try:
            with np.load(path, allow_pickle=False) as npz:
                meta = json.loads(str(npz[_META][()]))
                arrays = {name: np.array(npz[name]) for name in npz.files if name != _META}
        except FileNotFoundError:
            return None
        except Exception:  # noqa: BLE001 - a damaged entry is recomputed, not fatal
            return None
        if meta.get("hash") != key:
            return None
        return Record(hash=key, analysis=meta.get("analysis", ""), status=meta.get("status", STATUS_FAILED),
                      arrays=arrays, info=meta.get("info", {}), error=meta.get("error", ""),
                      traceback=meta.get("traceback", ""))

    def put(self, record: Record, overwrite: bool = False) -> Path:
        """Store ``record`` atomically; an existing entry is kept unless ``overwrite``."""
        path = self.path(record.hash)
        if path.exists() and not overwrite:
            return path
        meta = {"hash": record.hash, "analysis": record.analysis, "status": record.status,
                "error": record.error, "traceback": record.traceback, "info": record.info,
                "written": time.time()}
        buffer = io.BytesIO()
        payload = {name: np.asarray(value) for name, value in record.arrays.items()}
        if _META in payload:
            raise ValueError(f"array name {_META!r} is reserved")
        payload[_META] = np.array(json.dumps(meta, sort_keys=True, default=str))
        np.savez(buffer, **payload)
        # ".tmp": temporaries are never mistaken for entries and stale ones are swept (_remove_stale_temporaries)
        try:
            atomic_write(path, lambda tmp: Path(tmp).write_bytes(buffer.getvalue()), fsync=True, temp_suffix=".tmp")
        except OSError as exc:   # atomic_write left nothing behind: the entry is absent, as if never computed
            reason = "the store directory is gone" if not self.directory.is_dir() else _reason(exc)
            raise CaseError("store", str(path), f"cannot write this entry ({reason})") from None
        return path

    def _remove_stale_temporaries(self):
        now = time.time()
        for p in self.directory.glob(".*.tmp"):
            try:
                if now - p.stat().st_mtime > _STALE_SECONDS:
                    p.unlink()
            except OSError:
                pass


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__
