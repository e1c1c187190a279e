"""samtb's time histories against an independent truth model: Exudyn's geometrically exact 2D beam.

The reference is ``ObjectBeamGeometricallyExact2D`` (Simo–Reissner, shear
deformable, inertial-frame finite elements; :mod:`samtb.analysis.crosscheck`). It
shares no code and no discretisation idea with samtb (no floating frame, no
assumed modes, a different integrator), so agreement checks the SAMTB
kinematics, energies, equations and integration at once.
"""

from __future__ import annotations

import csv
import sys

import numpy as np
import pytest
from click.testing import CliRunner

import samtb
from samtb.analysis.crosscheck import (
    EXUDYN_MISSING, compare, converged_history, exudyn_available, exudyn_history, output_times,
)

needs_exudyn = pytest.mark.skipif(not exudyn_available(), reason="exudyn is not installed (pip install samtb[crosscheck])")

# Kane, Ryan & Banerjee (1987) spin-up beam: docs/model.md §5, Fig. 3
KANE = samtb.Beam(8.0, samtb.TaperedSection(7.297e-5, 8.219e-9),
                  samtb.Homogeneous(2767.0, 6.895e10, 0.3), shear_factor=5.0 / 6.0)
# docs/model.md §5, Fig. 5 root section (2): deep axially graded wedge, case 1 (aluminium root, ceramic tip), N = 1
WEDGE = samtb.Beam(4.0, samtb.TaperedSection(3.255e-3, 2.768e-5, depth_ratio=0.4, width_ratio=0.2),
                   samtb.PowerLaw(samtb.Homogeneous(2027.0, 70e9, 0.3), samtb.Homogeneous(5700.0, 200e9, 0.3), 1.0))
RIGID_HUB = samtb.Hub(0.0, 0.0)


def _samtb(beam, hub, motion, duration, modes, theory="timoshenko", rotary_inertia=False):
    model = samtb.build_model(beam, hub, samtb.ModelOptions(theory=theory, modes=modes, rotary_inertia=rotary_inertia))
    return samtb.simulate_model(model, motion, duration, 0.01)


# ---------------------------------------------------------------- helpers (no exudyn needed)

def test_compare_interpolates_onto_the_reference_times():
    t_a = np.linspace(0.0, 2.0, 201)
    v_a = np.sin(t_a)
    t_b = np.linspace(0.0, 2.0, 2001)
    v_b = np.sin(t_b) + 1e-3 * t_b          # a linear drift: exact under linear interpolation
    c = compare(t_a, v_a, t_b, v_b)
    assert c["max_abs"] == pytest.approx(2e-3, rel=1e-9)
    assert c["rms"] == pytest.approx(1e-3 * np.sqrt(np.mean(t_a**2)), rel=1e-9)
    assert c["max_ref"] == pytest.approx(1.0, rel=1e-6)
    assert c["rel_max"] == pytest.approx(c["max_abs"] / c["max_ref"])
    with pytest.raises(ValueError):
        compare(t_a, v_a, t_b + 10.0, v_b)


def test_output_times_match_samtb_grid():
    r = _samtb(KANE, RIGID_HUB, samtb.SpinUp(0.5, 1.0), 0.255, 3)
    np.testing.assert_array_equal(output_times(0.255, 0.01), r.t)


# ---------------------------------------------------------------- the truth model itself

@needs_exudyn
def test_input_validation():
    with pytest.raises(ValueError, match="elements"):
        exudyn_history(KANE, RIGID_HUB, samtb.SpinUp(1.0, 1.0), 0.1, 0.01, elements=0)
    with pytest.raises(ValueError, match="step"):
        exudyn_history(KANE, RIGID_HUB, samtb.SpinUp(1.0, 1.0), 0.1, 0.01, step=-1.0)


@needs_exudyn
def test_free_hub_with_radius_against_samtb():
    """Free hub (J = 10 kg m^2, r0 = 0.5 m) driven by a sin^2 torque pulse of 40 N m over 5 s, 8 s simulated.

    Exercises the free-hub coupling (massless rigid body with the hub's inertia
    on the root node, pinned at the axis) and the clamp at r0 > 0. At 32
    elements / 2 ms the Exudyn model's own O(h^2) error is 2e-4 (5.0e-5 at 64
    elements / 1 ms, i.e. converging to samtb). Measured here, of each peak:
    v_tip 2.0e-4, u_tip 4.3e-4, hub angle 4.4e-6. Gates at about three times
    that (v 6e-4, u 1.3e-3; the angle keeps its earlier 1e-5, 2.3x). This
    case checks the hub coupling, not the centrifugal load: the hub turns
    slowly, and a deliberate 0.5 % error in the centrifugal term moved v_tip
    only to 2.5e-4 and u_tip to 4.4e-4 (it passed); the Kane and wedge tests
    below are the ones that catch such an error.
    """
    hub = samtb.Hub(0.5, 10.0)
    motion = samtb.FreeHub.pulse(40.0, 5.0)
    ref = _samtb(KANE, hub, motion, 8.0, 6, rotary_inertia=True)
    fe = exudyn_history(KANE, hub, motion, 8.0, 0.01, elements=32, step=2e-3)
    cv = compare(fe.t, fe.v_tip, ref.t, ref.v_tip)
    cu = compare(fe.t, fe.u_tip, ref.t, ref.u_tip)
    ct = compare(fe.t, fe.theta, ref.t, ref.theta)
    assert cv["max_ref"] > 0.5                      # a large overall motion, not a trivial case
    assert cv["rel_max"] <= 6e-4, cv                # measured 2.0e-4
    assert cu["rel_max"] <= 1.3e-3, cu              # measured 4.3e-4
    assert ct["rel_max"] <= 1e-5, ct                # measured 4.4e-6


@needs_exudyn
def test_refinement_record_doubles_and_converges():
    motion = samtb.SpinUp(4.0, 15.0)
    hist, record = converged_history(KANE, RIGID_HUB, motion, 2.0, 0.01, elements=8, step=5e-3,
                                     tolerance=1e-3, max_levels=4)
    levels = record.levels
    assert [lv.elements for lv in levels] == [8 * 2**k for k in range(len(levels))]
    assert all(b.step == pytest.approx(a.step / 2) for a, b in zip(levels, levels[1:]))
    assert record.converged and levels[-1].relative_change <= 1e-3
    assert hist.elements == levels[-1].elements
    # O(h^2) in space and time: each level cuts the change about fourfold
    ratios = [a.change / b.change for a, b in zip(levels[1:], levels[2:])]
    assert all(3.0 < r < 5.0 for r in ratios), ratios


# ---------------------------------------------------------------- the Kane spin-up (paper Fig. 3)

@needs_exudyn
@pytest.mark.slow
@pytest.mark.parametrize("omega, modes, v_gate, u_gate", [(4.0, 5, 1.2e-4, 1.6e-4), (10.0, 8, 6.5e-4, 6e-4)])
def test_kane_spinup_against_exudyn(omega, modes, v_gate, u_gate):
    """Kane spin-up (l = 8 m, T = 15 s, 30 s simulated, r0 = 0): samtb vs converged Exudyn.

    Gates, of max |v_tip| and max |u_tip|: about three times the measured
    agreement against the 64-element / 2 ms reference this test converges to
    (4 rad/s: v 4.1e-5, u 5.3e-5 -> gates 1.2e-4, 1.6e-4; 10 rad/s: v 2.2e-4,
    u 2.0e-4 -> gates 6.5e-4, 6e-4). The paper's own validation (Fig. 3) is
    graphical, and a 1 % gate would let a modelling error of a fraction of a
    per cent through (a 0.5 % error in the centrifugal term passed it); at
    three times the measured agreement both discretisation errors stay inside
    the gate while such an error fails it: with the centrifugal term 0.5 % too
    large (numpy and numba) the differences became v 6.5e-4, u 1.1e-3 at
    4 rad/s and v 1.5e-3, u 2.5e-3 at 10 rad/s.

    Convergence of the reference. Here :func:`converged_history` refines from
    32 elements / 4 ms (doubling elements, halving the step) until the change
    of v_tip is <= 1e-3 of max |v_tip|: it stops at 64 elements / 2 ms
    (changes 1.1e-4 at 4 rad/s, 6.4e-4 at 10 rad/s); the remaining O(h^2)
    error is about a third of the last change, <= 2.2e-4, i.e. 45x below the
    tolerance. Verified offline with the default criterion 1e-4 of max |v_tip|
    (0.5337 m at 4 rad/s, 1.0833 m at 10 rad/s): at 4 rad/s 32/4 ms -> 64/2 ms
    -> 128/1 ms changed v_tip by 1.1e-4, 2.8e-5; at 10 rad/s 32/4 ms ->
    64/2 ms -> 128/1 ms -> 256/0.5 ms by 6.4e-4, 1.6e-4, 4.0e-5 (clean O(h^2);
    separate runs at 256 elements / 1 ms and 64 elements / 0.5 ms show space and
    time errors each O(h^2)). samtb agrees with those finest histories to 1.3e-5
    (4 rad/s, 5 modes) and 1.8e-5 (10 rad/s, 8 modes) of max |v_tip|, the
    reference's own accuracy; in this test, against 64 elements / 2 ms, the
    measured differences are 4.1e-5 and 2.2e-4 (the latter the reference's error).

    Modes: the centrifugal root boundary layer (width sqrt(EI/N), docs/model.md §8)
    is 2.3 m at 4 rad/s and 0.9 m at 10 rad/s; 5 modes are converged at 4 rad/s,
    8 at 10 rad/s (5 modes there leave 1.0e-3 in the residual vibration).
    Exudyn includes the section's rotary inertia; on this slender beam
    (rho I / (rho A l^2) = 2e-6) it is immaterial, and samtb runs without it.
    """
    motion = samtb.SpinUp(omega, 15.0)
    ref, record = converged_history(KANE, RIGID_HUB, motion, 30.0, 0.01, elements=32, step=4e-3,
                                    tolerance=1e-3, max_levels=4)
    assert record.converged, record.table()
    result = _samtb(KANE, RIGID_HUB, motion, 30.0, modes)
    cv = compare(ref.t, ref.v_tip, result.t, result.v_tip)
    assert cv["max_ref"] > 0.5                                     # peak |v_tip|: 0.534 m at 4 rad/s, 1.083 m at 10
    assert cv["rel_max"] <= v_gate, (cv, record.table())
    cu = compare(ref.t, ref.u_tip, result.t, result.u_tip)
    assert cu["rel_max"] <= u_gate, cu


# ---------------------------------------------------------------- a deep graded wedge, where shear matters

@needs_exudyn
@pytest.mark.slow
def test_deep_graded_wedge_shear_and_rotary_inertia():
    """Paper Fig. 5 section (2) (docs/model.md §5): l = 4 m, A0 = 3.255e-3 m^2, I0 = 2.768e-5 m^4, depth ratio 0.4, width
    ratio 0.2, aluminium root (2027 kg/m^3, 70 GPa) to ceramic tip (5700 kg/m^3, 200 GPa), N = 1; spin-up
    to 6 rad/s in 15 s, 16 s simulated (the peak, |v_tip| = 1.733e-4 m, is at t = 7.5 s).

    The response is quasi-static (the bending frequencies are far above the
    ramp's 2 pi / T): v_tip follows the hub acceleration. Shear softens the beam by 0.54 % of the
    peak (samtb Timoshenko vs Euler–Bernoulli) and the section's rotary
    inertia adds 0.12 %. Tolerance: 5e-4 of max |v_tip|, the sum of
    * the Exudyn model's error at 128 elements / 2 ms, ~1e-4: the refinement
      32/2 ms -> 64/1 ms -> 128/0.5 ms -> 256/0.25 ms changes v_tip by at most
      1.8e-7, 4.7e-8, 1.2e-8 m (1.1e-3, 2.7e-4, 6.8e-5 of the peak; clean
      O(h^2)), and halving the step at 64 elements changes it by 3e-5;
    * samtb's error, ~1.2e-4: its modal error at 8 modes is 3e-6, but at the
      default Radau tolerances its time-integration error on this stiff
      quasi-static response is 1.2e-4 (6.8e-6 at rtol = 1e-7);
    * a factor of two of margin;
    and small enough that the check resolves both effects: samtb without
    rotary inertia (1.36e-3 off) and Euler–Bernoulli (6.7e-3 off) fail it.
    Measured here: samtb Timoshenko with rotary inertia is 2.3e-4 (RMS 8.4e-5)
    of max |v_tip| from Exudyn at 128 elements; with rtol = 1e-8 in samtb and
    256 elements / 0.25 ms in Exudyn the two agree to 2.4e-5. (The v gate is
    2.1x the measured value; it is not widened to 3x because at 7e-4 the
    missing rotary inertia would no longer fail it twice over.) The stretch
    u_tip agrees to 1.6e-4 of its peak; its gate is 5e-4, about 3x. The
    quasi-static v_tip follows the hub acceleration, not the centrifugal load,
    so a 0.5 % centrifugal error leaves it at 2.3e-4, but it moves u_tip to
    4.9e-3 of its peak: the u gate catches it.
    """
    motion = samtb.SpinUp(6.0, 15.0)
    ref = exudyn_history(WEDGE, RIGID_HUB, motion, 16.0, 0.01, elements=128, step=2e-3, rotary_inertia=True)
    tol = 5e-4
    results = {
        "timoshenko+rotary": _samtb(WEDGE, RIGID_HUB, motion, 16.0, 8, rotary_inertia=True),
        "timoshenko": _samtb(WEDGE, RIGID_HUB, motion, 16.0, 8, rotary_inertia=False),
        "euler-bernoulli": _samtb(WEDGE, RIGID_HUB, motion, 16.0, 8, theory="euler-bernoulli"),
    }
    rel = {k: compare(ref.t, ref.v_tip, r.t, r.v_tip)["rel_max"] for k, r in results.items()}
    peak = np.max(np.abs(ref.v_tip))
    assert 1.6e-4 < peak < 1.9e-4
    assert rel["timoshenko+rotary"] <= tol, rel
    cu = compare(ref.t, ref.u_tip, results["timoshenko+rotary"].t, results["timoshenko+rotary"].u_tip)
    assert cu["rel_max"] <= 5e-4, cu                                # measured 1.6e-4
    # the comparison is sharp enough to see the rotary inertia (twice over) and the shear (ten times over)
    assert rel["timoshenko"] > 2 * tol, rel
    assert rel["euler-bernoulli"] > 10 * tol, rel


# ---------------------------------------------------------------- the command

def _short_case(tmp_path, duration=3.0):
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "examples" / "kane.toml").read_text()
    text = text.replace("duration = 30.0", f"duration = {duration}")
    assert f"duration = {duration}" in text
    path = tmp_path / "short.toml"
    path.write_text(text)
    return path


@needs_exudyn
def test_cli_crosscheck_writes_csv_and_png(tmp_path):
    from samtb.cli import main

    case = _short_case(tmp_path)
    out = tmp_path / "xc"
    res = CliRunner().invoke(main, ["crosscheck", str(case), "-o", str(out), "--elements", "8",
                                    "--step", "5e-3", "--no-refine"])
    assert res.exit_code == 0, res.output
    assert "of max |v_tip|" in res.output and "RMS" in res.output
    with open(out / "crosscheck.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "v_tip_samtb", "v_tip_exudyn", "u_tip_samtb", "u_tip_exudyn"]
    data = np.array(rows[1:], float)
    assert data.shape == (301, 5) and np.all(np.isfinite(data))
    np.testing.assert_allclose(data[:, 0], output_times(3.0, 0.01), atol=1e-12)
    v_s, v_e = data[:, 1], data[:, 2]
    assert np.max(np.abs(v_e)) > 0.1
    # 8 elements / 5 ms, unrefined: the Exudyn discretisation error dominates. Measured 2.5e-3 (v) and
    # 5.6e-3 (u) of the peaks; gates about 3x that.
    assert np.max(np.abs(v_s - v_e)) <= 7.5e-3 * np.max(np.abs(v_e))
    u_s, u_e = data[:, 3], data[:, 4]
    assert np.max(np.abs(u_s - u_e)) <= 1.7e-2 * np.max(np.abs(u_e))
    png = (out / "crosscheck.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    pil = pytest.importorskip("PIL.Image")
    with pil.open(out / "crosscheck.png") as im:
        im.verify()
        assert im.size[0] > 600 and im.size[1] > 400


@needs_exudyn
def test_cli_crosscheck_refines(tmp_path):
    from samtb.cli import main

    case = _short_case(tmp_path, duration=1.5)
    res = CliRunner().invoke(main, ["crosscheck", str(case), "-o", str(tmp_path / "r"), "--elements", "4",
                                    "--step", "1e-2", "--tolerance", "1e-2", "--max-levels", "3"])
    assert res.exit_code == 0, res.output
    assert "refinement" in res.output
    assert (tmp_path / "r" / "crosscheck.csv").is_file()


def test_cli_crosscheck_without_exudyn(tmp_path, monkeypatch):
    from samtb.cli import main

    monkeypatch.setitem(sys.modules, "exudyn", None)      # import exudyn now raises ImportError
    case = _short_case(tmp_path)
    res = CliRunner().invoke(main, ["crosscheck", str(case), "-o", str(tmp_path / "xc")])
    assert res.exit_code == 2
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert lines == [f"samtb: error: {EXUDYN_MISSING}"]
    assert "pip install samtb[crosscheck]" in lines[0]
    assert not (tmp_path / "xc").exists()


def test_cli_crosscheck_bad_output_dir(tmp_path):
    from samtb.cli import main

    if not exudyn_available():
        pytest.skip("exudyn is not installed")
    case = _short_case(tmp_path)
    res = CliRunner().invoke(main, ["crosscheck", str(case), "-o", str(tmp_path / "missing" / "deeper")])
    assert res.exit_code == 2
    assert "does not exist" in res.output
