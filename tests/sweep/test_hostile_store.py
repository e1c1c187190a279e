"""Store faults of a sweep (issue 13, item 7): a store that cannot be written is one line naming the path.

The hostile trial found ``OSError`` tracebacks (exit 1) for a read-only ``--store``, a store deleted
while the sweep ran, and a directory named ``<hash>.npz`` inside the store. Now each is a
:class:`~samtb.common.errors.CaseError` with the key ``store`` (``--store`` on the command line) naming
the path, exit status 2, and nothing half-written: the entries already stored stay complete, no
temporary file is left, no result file is written.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile

import pytest
from sweep_support import EXAMPLE, invoke

from samtb.common.errors import CaseError
from samtb.sweep import CaseStore, execute, load_study


def one_line(result, *needles, code: int = 2):
    assert result.exit_code == code, (result.exit_code, result.output, result.stderr)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("samtb: error: "), lines
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def test_a_directory_where_an_entry_goes(tmp_path):
    """A directory named <hash>.npz in the store: refused before anything is computed, naming the path."""
    plan = load_study(EXAMPLE).plan()
    store = tmp_path / "s.nc.store"
    blocker = store / f"{plan.runs[3].hash}.npz"
    blocker.mkdir(parents=True)
    result = invoke("sweep", EXAMPLE, "-o", tmp_path / "s.nc", "--workers", "1")
    one_line(result, "--store", str(blocker), "not a file")
    assert sorted(p.name for p in store.iterdir()) == [blocker.name]      # nothing computed, nothing else written
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.nc.store"]


def test_a_store_deleted_during_the_run(tmp_path):
    """The store removed after the first entry: the next entry names its path, nothing is left half-written."""
    plan = load_study(EXAMPLE).plan()
    store = CaseStore(tmp_path / "store")
    seen = []

    def delete_after_first(record, outcome):
        seen.append(record.hash)
        if len(seen) == 1:
            shutil.rmtree(store.directory)

    with pytest.raises(CaseError) as info:
        execute(plan, store, workers=1, on_record=delete_after_first)
    assert info.value.key == "store"
    assert str(store.directory) in str(info.value) and "gone" in str(info.value)
    assert len(seen) == 1 and not store.directory.exists()


def _deny_writes_in(directory, monkeypatch):
    """Make creating files in ``directory`` fail as on a read-only directory (what chmod does for non-root)."""
    real = tempfile.mkstemp

    def mkstemp(*args, dir=None, **kwargs):
        if dir is not None and os.path.abspath(dir) == os.path.abspath(directory):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)


def test_a_read_only_store(tmp_path, monkeypatch):
    """A store directory that refuses new files: exit 2 naming it, before computing, no result written."""
    store = tmp_path / "ro.store"
    store.mkdir()
    _deny_writes_in(store, monkeypatch)
    result = invoke("sweep", EXAMPLE, "-o", tmp_path / "s.nc", "--store", store, "--workers", "1")
    one_line(result, "--store", str(store), "not writable")
    assert list(store.iterdir()) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ro.store"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a mode-0500 directory: chmod proves nothing")
def test_a_read_only_store_by_chmod(tmp_path):
    store = tmp_path / "ro.store"
    store.mkdir()
    store.chmod(0o500)
    try:
        result = invoke("sweep", EXAMPLE, "-o", tmp_path / "s.nc", "--store", store, "--workers", "1")
    finally:
        store.chmod(0o700)
    one_line(result, "--store", str(store), "not writable")


def test_a_store_that_cannot_be_created(tmp_path):
    """The default store OUT.store of a legal 250-byte OUT is a name too long: named, exit 2."""
    out = tmp_path / ("s" * 247 + ".nc")
    result = invoke("sweep", EXAMPLE, "-o", out, "--workers", "1")
    one_line(result, "--store", "cannot be created")
    assert list(tmp_path.iterdir()) == []
