"""The per-case result store (samtb.sweep.store): round trips, failures, immutability, damage, stale temporaries."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from samtb.sweep.store import STATUS_FAILED, STATUS_OK, CaseStore, Record


def test_store_entries_are_atomic_and_damage_means_missing(tmp_path):
    store = CaseStore(tmp_path / "s")
    key = "ab" * 32
    store.put(Record(key, "simulate", "ok", {"t": np.arange(3.0)}, {"wall_time": 1.0}))
    rec = store.get(key)
    assert rec.ok and rec.info["wall_time"] == 1.0 and rec.arrays["t"].tolist() == [0.0, 1.0, 2.0]
    (tmp_path / "s" / f".{key[:16]}.x.tmp").write_bytes(b"half")      # a killed writer's leftover
    assert store.keys() == {key}
    path = store.path(key)
    path.write_bytes(path.read_bytes()[:40])                          # damaged (e.g. a copy cut short)
    assert store.get(key) is None
    assert not list((tmp_path / "s").glob("*.npz.*"))
    with pytest.raises(ValueError):
        store.path("not-a-hash")




KEY = "ab" * 32
OTHER = "cd" * 32


def test_record_round_trip_keeps_arrays_info_and_messages(tmp_path):
    store = CaseStore(tmp_path / "s")
    arrays = {"t": np.linspace(0.0, 1.0, 5), "frequency": np.arange(6.0).reshape(2, 3) / 7.0,
              "count": np.array([1, 2, 3], dtype=np.int32)}
    info = {"wall_time": 0.25, "host": "h", "config": {"beam": {"length": 4.0}}, "options": {"count": 3}}
    store.put(Record(KEY, "frequencies", STATUS_OK, arrays, info, error="", traceback=""))
    assert store.keys() == {KEY} and KEY in store and OTHER not in store
    rec = CaseStore(tmp_path / "s").get(KEY)                     # a fresh store object: read from disk
    assert rec.ok and rec.hash == KEY and rec.analysis == "frequencies"
    assert set(rec.arrays) == set(arrays)
    for name, value in arrays.items():
        assert rec.arrays[name].dtype == value.dtype
        np.testing.assert_array_equal(rec.arrays[name], value)     # bit for bit
    assert rec.info == info
    assert store.get(OTHER) is None                               # absent: None, not an error


def test_failure_record_keeps_its_message_and_traceback(tmp_path):
    store = CaseStore(tmp_path / "s")
    store.put(Record(KEY, "simulate", STATUS_FAILED, {}, {"failed_at": 0.25},
                     error="simulation failed at t = 0.25 s: step size too small", traceback="Traceback ...\n"))
    rec = store.get(KEY)
    assert not rec.ok and rec.status == STATUS_FAILED and rec.arrays == {}
    assert rec.error == "simulation failed at t = 0.25 s: step size too small"
    assert rec.traceback == "Traceback ...\n" and rec.info["failed_at"] == 0.25


def test_entries_are_immutable_unless_overwritten(tmp_path):
    store = CaseStore(tmp_path / "s")
    store.put(Record(KEY, "simulate", STATUS_FAILED, error="first"))
    store.put(Record(KEY, "simulate", STATUS_OK, {"t": np.zeros(2)}))
    assert store.get(KEY).error == "first"                        # kept
    store.put(Record(KEY, "simulate", STATUS_OK, {"t": np.zeros(2)}), overwrite=True)
    assert store.get(KEY).ok                                      # replaced (--retry-failed)
    with pytest.raises(ValueError):
        store.put(Record(OTHER, "simulate", STATUS_OK, {"__meta__": np.zeros(1)}))
    assert OTHER not in store


def test_corrupted_entries_are_detected_as_missing(tmp_path):
    store = CaseStore(tmp_path / "s")
    store.put(Record(KEY, "simulate", STATUS_OK, {"t": np.arange(3.0)}))
    good = store.path(KEY).read_bytes()
    store.path(OTHER).write_bytes(good)                           # an entry under another key's name
    assert store.get(OTHER) is None
    store.path(KEY).write_bytes(b"\0" * len(good))                # overwritten with garbage
    assert store.get(KEY) is None
    store.path(KEY).write_bytes(good[:-10])                        # cut short
    assert store.get(KEY) is None
    store.path(KEY).write_bytes(good)
    assert store.get(KEY).ok                                       # the same bytes again: readable


def test_stale_temporaries_are_swept_and_fresh_ones_kept(tmp_path):
    directory = tmp_path / "s"
    CaseStore(directory)
    stale = directory / f".{KEY}.npz.old.tmp"
    fresh = directory / f".{OTHER}.npz.new.tmp"
    stale.write_bytes(b"half")
    fresh.write_bytes(b"half")
    day_ago = time.time() - 2 * 24 * 3600.0
    os.utime(stale, (day_ago, day_ago))
    store = CaseStore(directory)                                   # opening a store sweeps them
    assert not stale.exists() and fresh.exists()                   # a writer may still own a fresh one
    assert store.keys() == set()


def test_keys_ignore_other_files_and_a_store_is_not_created_to_be_read(tmp_path):
    assert CaseStore(tmp_path / "none", create=False).keys() == set()
    assert not (tmp_path / "none").exists()
    store = CaseStore(tmp_path / "s")
    store.put(Record(KEY, "simulate", STATUS_OK))
    (tmp_path / "s" / "notes.npz").write_bytes(b"x")
    (tmp_path / "s" / f"{OTHER}.txt").write_bytes(b"x")
    assert store.keys() == {KEY}
