"""The plan of a study (samtb.sweep.plan): cases in C order, validated, and runs named by the hash of their configuration."""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re

from sweep_support import example_data

from samtb import __version__
from samtb.sweep import config_hash, study_from_dict

def test_example_study_expands_to_nine_validated_runs():
    study = study_from_dict(example_data(), "study_small")
    assert study.dims == ("omega", "index") and study.shape == (3, 3)
    assert [a.key for a in study.axes] == ["motion.omega", "material.index"]
    plan = study.plan()
    assert len(plan.cases) == 9 and len(plan.runs) == 9 and not plan.invalid
    assert len({r.hash for r in plan.runs}) == 9
    c = plan.cases[5]      # C order: omega = 6, index = 2
    assert c.index == (1, 2) and c.data["motion"]["omega"] == 6.0 and c.data["material"]["index"] == 2.0
    assert c.data["beam"]["length"] == 4.0     # the base is kept


def test_config_hash_is_canonical_and_complete():
    """64 lowercase hex digits: the SHA-256 of the documented canonical document; any value changes it, key order not."""
    case = example_data()["base"]
    h = config_hash(case, "simulate")
    assert re.fullmatch(r"[0-9a-f]{64}", h), h
    doc = {"samtb_version": __version__, "analysis": "simulate", "options": {}, "case": case}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    assert h == hashlib.sha256(text.encode("ascii")).hexdigest()        # the key of docs/sweeps.md
    reordered = {k: dict(reversed(list(case[k].items()))) for k in reversed(list(case))}
    assert list(reordered) != list(case) and list(reordered["beam"]) != list(case["beam"])
    assert config_hash(reordered, "simulate") == h                       # key order does not matter, at any depth
    assert config_hash(copy.deepcopy(case), "simulate") == h
    changed = copy.deepcopy(case)
    changed["simulation"]["rtol"] = 1e-5
    assert config_hash(changed, "simulate") != h                          # any value does
    changed = copy.deepcopy(case)
    changed["beam"]["length"] = math.nextafter(case["beam"]["length"], math.inf)
    assert config_hash(changed, "simulate") != h                          # to the last bit
    assert config_hash(case, "frequencies", {"count": 3}) != h          # so do the analysis and its options
    assert config_hash(case, "frequencies", {"count": 3}) != config_hash(case, "frequencies", {"count": 4})


def test_cases_that_share_a_configuration_share_one_run():
    """A zipped study may repeat a case (a product may not): equal configurations are one run."""
    data = example_data()
    data["axes"] = {"motion.omega": [4.0, 4.0, 6.0], "material.index": [0.5, 0.5, 0.5]}
    data["sweep"]["combine"] = "zip"
    plan = study_from_dict(data).plan()
    hashes = [c.runs["simulate"].hash for c in plan.cases]
    assert len(plan.cases) == 3 and len(plan.runs) == 2
    assert hashes[0] == hashes[1] != hashes[2] and [r.hash for r in plan.runs] == [hashes[0], hashes[2]]
