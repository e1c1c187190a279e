"""``samtb statespace`` and ``samtb bode`` (samtb.cli.statespace): the .npz, the summary, the Bode CSV against the
library's frequency response, and one-line errors naming the flag."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import samtb
from samtb.analysis.statespace import load_npz
from samtb.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SLEW = EXAMPLES / "slew.toml"


def run(*args):
    r = CliRunner().invoke(main, [str(a) for a in args])
    err = r.stderr if hasattr(r, "stderr") else r.output
    return r, [ln for ln in err.splitlines() if ln.strip()]


def test_statespace_writes_the_model(tmp_path):
    out = tmp_path / "m.npz"
    r, err = run("statespace", SLEW, "--speed", "5", "--modes", "2", "--tip-force", "-o", out)
    assert r.exit_code == 0 and err == [], err
    assert "6 states, 2 inputs, 4 outputs" in r.stdout and r.stdout.strip().endswith(f"wrote           {out}")
    ss = load_npz(out)
    ref = samtb.linearise(samtb.load_case(SLEW), speed=5.0, modes=2, tip_force=True)
    assert ss.about == "steady" and ss.speed == 5.0 and ss.modes == 2
    assert ss.input_names == ("torque", "tip_force") and ss.output_units == ("rad", "rad/s", "m", "N m")
    np.testing.assert_array_equal(ss.A, ref.A)
    np.testing.assert_array_equal(ss.B, ref.B)


def test_bode_csv_and_png(tmp_path):
    """The CSV is the library's G(i omega); the range spans the first three free-hub resonances.

    rtol 1e-6: the CSV rounds omega to 10 significant digits, and near a resonance |G| changes by up to
    ~1e3 times the relative change of omega (seen 1.7e-9 .. 6e-9 there)."""
    out = tmp_path / "b.png"
    r, err = run("bode", SLEW, "--points", "50", "-o", out)
    assert r.exit_code == 0 and err == [], err
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = list(csv.DictReader((tmp_path / "b.csv").open()))
    assert len(rows) == 50
    w = np.array([float(x["omega"]) for x in rows])
    ss = samtb.linearise(samtb.load_case(SLEW))
    assert w[0] < ss.natural_frequencies[1] and w[-1] > ss.natural_frequencies[3]
    g = ss.frequency_response(w)
    np.testing.assert_allclose([float(x["theta_magnitude"]) for x in rows], np.abs(g[:, 0, 0]), rtol=1e-6)
    np.testing.assert_allclose([float(x["v_tip_magnitude"]) for x in rows], np.abs(g[:, 2, 0]), rtol=1e-6)
    # below the first resonance the arm turns as a rigid body: phase -180 deg (1/(J s^2))
    assert float(rows[0]["theta_phase_deg"]) == pytest.approx(180.0, abs=1.0) or \
        float(rows[0]["theta_phase_deg"]) == pytest.approx(-180.0, abs=1.0)


@pytest.mark.parametrize("args, flag", [(("--speed", "-1"), "--speed"), (("--modes", "0"), "--modes"),
                                        (("--about", "spin"), "--about"), (("--about", "rest", "--speed", "2"), "--speed")])
@pytest.mark.parametrize("command", ["statespace", "bode"])
def test_bad_values_are_one_line(tmp_path, command, args, flag):
    out = tmp_path / ("m.npz" if command == "statespace" else "b.png")
    r, err = run(command, SLEW, *args, "-o", out)
    assert r.exit_code == 2
    assert len(err) == 1 and err[0].startswith(f"samtb: error: {flag} = "), err
    assert not out.exists()
