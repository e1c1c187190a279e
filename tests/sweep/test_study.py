"""The study file (samtb.sweep.study): schema, axes, dimension names, and one-line errors naming study keys.

An invalid study file is one line on stderr naming the key (``axes."motion.omega"``, ``sweep.combine``),
exit status 2, and nothing written.
"""

from __future__ import annotations

import pytest
from sweep_support import example_data, invoke, write_study

from samtb.common.errors import CaseError
from samtb.sweep import default_store, study_from_dict

def test_dimension_names_last_component_else_full_key():
    data = example_data()
    data["axes"] = {"material.root.density": [2027.0, 2700.0], "material.tip.density": [5700.0],
                    "beam.depth_ratio": [0.4, 0.6]}
    study = study_from_dict(data)
    assert study.dims == ("material_root_density", "material_tip_density", "depth_ratio")
    data["axes"] = {"motion.omega": [4.0, 6.0], "material.index": [0.5, 1.0]}
    data["sweep"]["combine"] = "zip"
    study = study_from_dict(data)
    assert study.dims == ("case",) and study.shape == (2,)
    assert [c.data["material"]["index"] for c in study.plan().cases] == [0.5, 1.0]


def _edit(path: str, value):
    def edit(data):
        *tables, key = path.split("/")
        node = data
        for t in tables:
            node = node.setdefault(t, {})
        if value is KeyError:
            del node[key]
        else:
            node[key] = value
        return data

    return edit


INVALID_STUDIES = [
    ("unknown top-level table", _edit("extra/x", 1), "extra"),
    ("unknown base table", _edit("base/hubb", {"radius": 0.0}), "base.hubb"),
    ("bad combine", _edit("sweep/combine", "cartesian"), "sweep.combine"),
    ("bad analysis", _edit("sweep/analysis", "transient"), "sweep.analysis"),
    ("unknown sweep key", _edit("sweep/workers", 2), "sweep.workers"),
    ("zip of unequal axes", lambda d: _edit("sweep/combine", "zip")(_edit("axes/material.index", [0.5, 1.0])(d)),
     'axes."material.index"'),
    ("axis key not in the schema", _edit("axes/material.indx", [0.5]), 'axes."material.indx"'),
    ("axis key of another material kind", _edit("axes/material.density", [2000.0]), 'axes."material.density"'),
    ("axis key of an unknown table", _edit("axes/materials.index", [0.5]), 'axes."materials.index"'),
    ("axis value not an array", _edit("axes/motion.omega", 4.0), 'axes."motion.omega"'),
    ("empty axis", _edit("axes/motion.omega", []), 'axes."motion.omega"'),
    ("duplicate axis value", _edit("axes/motion.omega", [4.0, 4.0]), 'axes."motion.omega"'),
    ("invalid base value", _edit("base/beam/length", -4.0), "base.beam.length"),
    ("missing base table", _edit("base/motion", KeyError), "base.motion"),
    ("every case invalid", _edit("axes/material.index", [-1.0, -2.0]), "material.index"),
]


@pytest.mark.parametrize("label, edit, key", INVALID_STUDIES, ids=[s[0] for s in INVALID_STUDIES])
def test_invalid_study_file_is_one_line_naming_the_key(tmp_path, label, edit, key):
    data = edit(example_data())
    with pytest.raises(CaseError) as err:
        study_from_dict(data).plan()
    assert str(err.value).startswith(key) and "\n" not in str(err.value)
    path = write_study(tmp_path / "bad.toml", data)
    res = invoke("sweep", path, "-o", tmp_path / "bad.nc", "--workers", "1")
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"samtb: error: {key}"), res.stderr
    assert not (tmp_path / "bad.nc").exists() and not default_store(tmp_path / "bad.nc").exists()


def test_case_schema_lookup_of_io_case():
    """The public schema lookup the study validation is built on (samtb.io.case)."""
    from samtb.io.case import CASE_TABLES, DEFAULT_KINDS, TABLE_KINDS, case_table_keys, is_case_key, table_models

    assert "material" in CASE_TABLES and "motion" in CASE_TABLES
    assert DEFAULT_KINDS["material"] in TABLE_KINDS["material"] and DEFAULT_KINDS["motion"] is None
    assert is_case_key("motion.omega") and is_case_key("beam.length") and is_case_key("material")
    assert is_case_key("material.index", {"power-law"}) and not is_case_key("material.index", {"homogeneous"})
    assert is_case_key("material.root.density", {"power-law"}) and not is_case_key("material.root.dens", {"power-law"})
    assert is_case_key("motion.torque.amplitude", {"free"})          # a pulse, validated after the union
    assert not is_case_key("motion.torque.amplitud", {"free"})
    assert not is_case_key("beam.length.x")                          # a number has no keys
    assert case_table_keys("material.indx", {"power-law"}) == ("kind", "index", "root", "tip")
    assert case_table_keys("beam.length.x") == ()
    assert len(table_models("material")) == len(TABLE_KINDS["material"])
    with pytest.raises(CaseError) as err:
        table_models("materials")
    assert err.value.key == "materials"
