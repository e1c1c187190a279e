"""What the tests of samtb.sweep share: the example study, a study-file writer, the comparison of two studies.

The study is ``examples/study_small.toml`` (3 speeds x 3 gradient indices, 1 s simulated, ~0.3 s a case).
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np

from samtb.sweep import HISTORIES

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "study_small.toml"
RTOL = 1e-12          # executors must agree to this, relative to the scale of each history


def example_data() -> dict:
    with EXAMPLE.open("rb") as fh:
        return tomllib.load(fh)


def _literal(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_literal(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {_literal(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


def dump_study(data: dict) -> str:
    """TOML text of a study (tables as headers, quoted keys so that dotted axis keys stay keys)."""
    lines = []

    def table(node: dict, path: list[str]):
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict)}
        if path and (scalars or not node):
            lines.append("[" + ".".join(json.dumps(p) for p in path) + "]")
        for k, v in scalars.items():
            lines.append(f"{json.dumps(k)} = {_literal(v)}")
        for k, v in node.items():
            if isinstance(v, dict):
                table(v, path + [k])

    table(data, [])
    return "\n".join(lines) + "\n"


def write_study(path: Path, data: dict) -> Path:
    path.write_text(dump_study(data))
    assert tomllib.loads(path.read_text()) == data
    return path


def invoke(*args):
    from click.testing import CliRunner

    from samtb.cli import main

    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=True)


def assert_same_numbers(a, b):
    """Same cases, same status, every history equal to RTOL relative to its scale (NaN where NaN)."""
    assert a["status"].values.tolist() == b["status"].values.tolist()
    np.testing.assert_array_equal(a["t"].values, b["t"].values)
    for name in HISTORIES:
        x, y = a[name].values, b[name].values
        assert x.shape == y.shape
        np.testing.assert_array_equal(np.isnan(x), np.isnan(y))
        scale = np.nanmax(np.abs(x)) if np.isfinite(x).any() else 0.0
        np.testing.assert_allclose(x, y, rtol=RTOL, atol=RTOL * scale, equal_nan=True, err_msg=name)


def entry_stats(store_dir: Path) -> dict:
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in Path(store_dir).glob("*.npz")}
