"""`samtb animate` and samtb.io.animation: the beam drawn from a NetCDF result alone.

References: the result's own shape methods (SimulationResult.shape / shape_inertial, which integrate the
kinematics independently of the node arrays stored in the file), the definition of the magnification, and
the GIF as decoded by Pillow.
"""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from samtb import Hub, ModelOptions, SpinUp, build_model, simulate_model
from samtb.io.animation import BeamHistory, animate, auto_scale, frame_times, load_history, magnified
from samtb.cli import main
from samtb.reproduce.common import kane_beam


@pytest.fixture(scope="module")
def kane_nc(tmp_path_factory):
    model = build_model(kane_beam(), Hub(radius=0.5), ModelOptions(modes=5))
    result = simulate_model(model, SpinUp(4.0, 15.0), 8.0, 0.1, metadata={"case": "kane"})
    path = tmp_path_factory.mktemp("anim") / "kane.nc"
    result.to_netcdf(path)
    return result, path


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_netcdf_holds_the_deformed_axis(kane_nc):
    """shape_x/shape_y at the nodes equal Model.shape (root, quadrature nodes, tip) to round-off, and the tip
    node equals (r0 + l + u_tip, v_tip)."""
    result, path = kane_nc
    h = load_history(path)
    assert h.x.shape == (result.t.size, h.s.size) and h.length == 8.0 and h.hub_radius == 0.5
    for i in (0, 40, result.t.size - 1):
        s, x, y = result.shape(i)
        np.testing.assert_allclose(h.s, s, rtol=0, atol=1e-12)
        np.testing.assert_allclose(h.x[i], x, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(h.y[i], y, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(h.x[:, -1] - 8.5, result.u_tip, atol=1e-12)
    np.testing.assert_allclose(h.y[:, -1], result.v_tip, atol=1e-14)


def test_magnification_definition(kane_nc):
    """At scale 1 the inertial drawing is shape_inertial (evaluated by its own quadrature at the node arc
    lengths); at scale k the deformation from the rigid axis (r0 + s, 0) is multiplied by k."""
    result, path = kane_nc
    h = load_history(path)
    i = 60
    X, Y = magnified(h, i, 1.0, "inertial")
    _, Xr, Yr = result.shape_inertial(i, h.s / h.length)
    np.testing.assert_allclose(X, Xr, atol=1e-9)
    np.testing.assert_allclose(Y, Yr, atol=1e-9)
    xm, ym = magnified(h, i, 7.0, "floating")
    np.testing.assert_allclose(xm - (0.5 + h.s), 7.0 * (h.x[i] - 0.5 - h.s), atol=1e-12)
    np.testing.assert_allclose(ym, 7.0 * h.y[i], atol=1e-12)


def test_auto_scale_is_round_and_near_a_fifth_of_the_length():
    t = np.zeros(1)
    for peak, expect in ((0.01, 100.0), (0.003, 500.0), (0.5, 2.0), (3.0, 1.0)):
        h = BeamHistory(t, t, np.array([0.0, 8.0]), np.zeros((1, 2)), np.array([[0.0, peak]]), 8.0, 0.0)
        assert auto_scale(h) == expect
    assert list(frame_times(BeamHistory(np.arange(10.0), t, t, t, t, 1.0, 0.0), 4)) == [0, 3, 6, 9]


def test_cli_animate_gif(kane_nc, tmp_path):
    """The GIF has the requested number of frames, the stated scale is printed, the frames differ (the beam
    turns)."""
    from PIL import Image

    _, path = kane_nc
    out = tmp_path / "beam.gif"
    r = invoke("animate", path, "-o", out, "--frames", "12", "--scale", "20")
    assert r.exit_code == 0, r.output
    assert "× 20" in r.output
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 12
        im.seek(0)
        first = np.asarray(im.convert("L")).copy()
        im.seek(11)
        last = np.asarray(im.convert("L"))
    assert np.mean(first != last) > 0.001
    r = invoke("animate", path, "-o", tmp_path / "f.gif", "--frames", "3", "--frame", "floating")
    assert r.exit_code == 0, r.output


def test_cli_animate_errors(kane_nc, tmp_path):
    """Exit 2 with one line: a file without the axis shapes, a missing file, a bad scale, an unknown suffix,
    an mp4 without ffmpeg."""
    import shutil

    result, path = kane_nc
    bare = tmp_path / "bare.nc"
    result.to_dataset().to_netcdf(bare)           # no shapes
    r = invoke("animate", bare, "-o", tmp_path / "x.gif")
    assert r.exit_code == 2 and "shape_x" in r.output
    assert invoke("animate", tmp_path / "missing.nc").exit_code == 2
    r = invoke("animate", path, "--scale=-3", "-o", tmp_path / "x.gif")
    assert r.exit_code == 2 and "--scale" in r.output
    assert invoke("animate", path, "-o", tmp_path / "x.avi").exit_code == 2
    if shutil.which("ffmpeg") is None:
        r = invoke("animate", path, "-o", tmp_path / "x.mp4")
        assert r.exit_code == 2 and "ffmpeg" in r.output
    assert not (tmp_path / "x.gif").exists()
