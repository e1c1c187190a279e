"""``samtb plot`` (samtb.sweep.plot): a metric against an axis; bad arguments are one line naming the flag."""

from __future__ import annotations

import pytest
from sweep_support import invoke

from samtb.common.errors import CaseError
from samtb.sweep import plot_study

def test_plot_command(reference, tmp_path):
    ds, out, _ = reference
    fig = tmp_path / "fig.png"
    res = invoke("plot", out, "--metric", "max_v_tip", "--x", "index", "--hue", "omega", "-o", fig)
    assert res.exit_code == 0, res.stderr
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    res = invoke("plot", out, "--metric", "final_u_tip", "--x", "omega", "--sel", "index=2.0", "-o", tmp_path / "u.png")
    assert res.exit_code == 0, res.stderr
    for args, key in ((["--metric", "max_v_tip", "--x", "speed"], "--x"),
                      (["--metric", "peak", "--x", "index"], "--metric"),
                      (["--metric", "max_v_tip", "--x", "index"], "--sel"),          # omega left open
                      (["--metric", "max_v_tip", "--x", "index", "--sel", "omega=5"], "--sel")):
        res = invoke("plot", out, *args, "-o", tmp_path / "bad.png")
        assert res.exit_code == 2 and res.stderr.count("\n") == 1 and key in res.stderr, res.stderr
    res = invoke("plot", tmp_path / "nothing.nc", "--x", "index", "-o", tmp_path / "n.png")
    assert res.exit_code == 2 and "not found" in res.stderr


def test_plot_study_names_its_arguments(reference, tmp_path):
    """The library names the argument (x, hue, sel); the flags above are the command line's translation."""
    ds, _, _ = reference
    for kwargs, key in ((dict(x="speed"), "x"), (dict(x="index", hue="index"), "hue"),
                        (dict(x="index"), "sel"), (dict(x="index", sel=("omega",)), "sel"),
                        (dict(x="index", sel=("omega=5",)), "sel")):
        with pytest.raises(CaseError) as err:
            plot_study(ds, "max_v_tip", path=tmp_path / "bad.png", **kwargs)
        assert err.value.key == key and "--" not in str(err.value), str(err.value)
    assert not (tmp_path / "bad.png").exists()
