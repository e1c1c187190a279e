"""The cumulative integral of the numpy source by blocks (:meth:`samtb.model.equations.Model.cumulate`).

A rule of many elements (the NREL 5-MW blade's property table: 51 elements) takes the block form, a few (the
Kane beam: 4) the dense product ``cumulative @ g``; both must be that product. Reference: the dense product
itself, which is the definition of the operator (:mod:`samtb.model.quadrature`); tolerance 1e-14 of the
result's largest entry (the two sum the same terms in a different order: round-off only, where a wrong block or
a running sum off by one element is an O(1) error).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from samtb.api import model_of
from samtb.io.case import case_from_dict, read_toml
from samtb.model import equations

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _model(example, modes):
    data = read_toml(EXAMPLES / example)
    data["model"]["modes"] = modes
    data["model"].pop("accuracy", None)
    return model_of(case_from_dict(data, name=example, base_dir=EXAMPLES))


@pytest.mark.parametrize("example,blocked", [("nrel5mw_blade.toml", True), ("kane.toml", False)])
@pytest.mark.parametrize("batch", [(), (3,), (2, 5)])
def test_cumulate_is_the_dense_product(example, blocked, batch):
    model = _model(example, 6)
    elements = model.cumulative_blocks[1].shape[0]
    assert (elements >= equations.BLOCKED_ELEMENTS) == blocked
    g = np.random.default_rng(7).standard_normal(batch + (model.cumulative.shape[1], 9))
    ref = model.cumulative @ g
    got = model.cumulate(g)
    assert got.shape == ref.shape
    assert np.max(np.abs(got - ref)) <= 1e-14 * np.max(np.abs(ref))


def test_blocks_rebuild_the_operator():
    """The blocks and element weights hold every nonzero of the operator: rebuilt from them, it is the dense one."""
    model = _model("nrel5mw_blade.toml", 4)
    blocks, weights = model.cumulative_blocks
    e, p = weights.shape
    rebuilt = np.zeros_like(model.cumulative)
    for i in range(e):
        rebuilt[i * p:(i + 1) * p, i * p:(i + 1) * p] = blocks[i]
        rebuilt[(i + 1) * p:, i * p:(i + 1) * p] = weights[i]
    np.testing.assert_array_equal(rebuilt, model.cumulative)


def test_blocked_kinematics_equal_dense(monkeypatch):
    """The kinematics of the blade (positions, Jacobians, convective accelerations) by blocks and densely."""
    model = _model("nrel5mw_blade.toml", 6)
    rng = np.random.default_rng(3)
    q = 1e-2 * rng.standard_normal((4, model.n))
    qd = rng.standard_normal((4, model.n))
    blocked = model.kinematics(q, qd)
    monkeypatch.setattr(equations, "BLOCKED_ELEMENTS", 10**9)
    dense = model.kinematics(q, qd)
    for name in ("x", "y", "jx", "jy", "xd", "yd", "xc", "yc"):
        a, b = getattr(blocked, name), getattr(dense, name)
        assert np.max(np.abs(a - b)) <= 1e-14 * max(np.max(np.abs(b)), 1e-300), name
