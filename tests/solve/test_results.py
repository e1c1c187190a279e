"""SimulationResult: the contract arrays, sign conventions, balances between outputs, export.

Independent references used here (VALIDATION.md):
* the prescribed spin-up law of paper eq. 23 and its closed-form integral (hub histories);
* Euler's law for the hub: torque = d(angular momentum)/dt (finite differences of the output);
* the power balance of a prescribed hub: d(kinetic + strain energy)/dt = torque x theta_dot;
* the moment balance of the rigid hub: torque = J theta_ddot - M_root - r0 Q_root.
"""

from __future__ import annotations

import csv
import warnings
from pathlib import Path

import numpy as np
import pytest

import samtb
from samtb.solve.integrate import SimulationError
from samtb.io.plotting import plot_tip
from samtb.common.files import atomic_write
from samtb.solve.results import CSV_COLUMNS, SimulationResult

CONTRACT = ("t", "theta", "theta_dot", "u_tip", "v_tip", "kinetic_energy", "strain_energy")
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def kane_result() -> SimulationResult:
    """The README quick-start case itself: Kane spin-up to 4 rad/s over 15 s, 30 s in all (about 0.5 s)."""
    return samtb.simulate(samtb.load_case(REPO / "examples" / "kane.toml"))


@pytest.fixture(scope="module")
def hub_result() -> SimulationResult:
    """Kane's beam on a hub of radius 0.5 m and inertia 2 kg m^2, 8 s of the spin-up."""
    import tomllib

    with (REPO / "examples" / "kane.toml").open("rb") as fh:
        data = tomllib.load(fh)
    data["hub"] = {"radius": 0.5, "moment_of_inertia": 2.0}
    data["simulation"] = {"duration": 8.0, "output_step": 0.01}
    return samtb.simulate(samtb.case_from_dict(data, name="hub"))


# ---------------------------------------------------------------- arrays and conventions


def test_contract_arrays(kane_result):
    r = kane_result
    n = r.t.size
    assert n == 3001 and r.t[0] == 0.0 and r.t[-1] == pytest.approx(30.0)
    for name in CSV_COLUMNS:
        values = np.asarray(getattr(r, name))
        assert values.shape == (n,), name
        assert np.all(np.isfinite(values)), name
    assert r.q.shape == r.q_dot.shape == (n, r.model.n)
    assert np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.q_dot))
    assert r.finite_length() == n


def test_spin_up_profile_is_paper_eq_23(kane_result):
    r = kane_result
    w, T = 4.0, 15.0
    t = r.t
    ramp = t <= T
    theta_dot = np.where(ramp, w * t / T - w / (2 * np.pi) * np.sin(2 * np.pi * t / T), w)
    theta = np.where(ramp, w * t**2 / (2 * T) + w * T / (4 * np.pi**2) * (np.cos(2 * np.pi * t / T) - 1),
                     w * T / 2 + w * (t - T))
    theta_ddot = np.where(ramp, w / T * (1 - np.cos(2 * np.pi * t / T)), 0.0)
    np.testing.assert_allclose(r.theta_dot, theta_dot, atol=1e-12)
    np.testing.assert_allclose(r.theta, theta, atol=1e-11)
    np.testing.assert_allclose(r.theta_ddot, theta_ddot, atol=1e-12)


def test_sign_convention_tip_lags_during_spin_up(kane_result):
    """theta counter-clockwise and increasing; v_tip > 0 in the direction of rotation, so a lagging tip is < 0."""
    r = kane_result
    assert np.all(np.diff(r.theta[1:]) > 0)
    assert np.all(r.theta_dot >= 0)
    accelerating = (r.t > 0) & (r.t <= 12.0)          # theta_ddot > 0.2 rad/s^2 there
    assert np.all(r.theta_ddot[accelerating] > 0)
    assert np.all(r.v_tip[accelerating] < 0)
    i = int(np.argmin(r.v_tip))
    assert 0 < r.t[i] < 15.0 and r.v_tip[i] < -0.1       # the largest lag happens while accelerating
    # the hub pushes the lagging beam forward: positive driving torque while accelerating
    assert np.all(r.torque[accelerating] > 0)


def test_centrifugal_stretch_positive_at_speed(kane_result):
    """At 4 rad/s the centrifugal tension stretches the beam: u_tip averages > 0 after the spin-up."""
    r = kane_result
    after = r.t > 15.0
    assert r.u_tip[after].mean() > 0
    assert np.all(r.strain_energy >= 0) and np.all(r.kinetic_energy >= 0)
    # after the spin-up the kinetic energy is essentially that of the rigid beam, 1/2 (rho A l^3 / 3) w^2
    rigid = 0.5 * (2767.0 * 7.297e-5 * 8.0**3 / 3.0) * 4.0**2
    assert r.kinetic_energy[after] == pytest.approx(np.full(after.sum(), rigid), rel=2e-3)


def test_shape_tip_matches_tip_deformation(hub_result):
    r = hub_result
    r0, length = 0.5, 8.0
    for i in (0, 150, 420, r.t.size - 1):
        s, x, y = r.shape(i)
        assert s[0] == 0.0 and s[-1] == pytest.approx(length)
        assert x[0] == pytest.approx(r0) and y[0] == 0.0
        assert x[-1] == pytest.approx(r0 + length + r.u_tip[i], abs=1e-12)
        assert y[-1] == pytest.approx(r.v_tip[i], abs=1e-12)
        assert np.all(np.diff(s) > 0)
        # at requested points (a separate quadrature of the same fields)
        s2, x2, y2 = r.shape(i, xi=[0.0, 0.25, 1.0])
        np.testing.assert_allclose(s2, [0.0, 2.0, 8.0])
        assert x2[0] == pytest.approx(r0) and y2[0] == pytest.approx(0.0, abs=1e-15)
        assert x2[-1] == pytest.approx(r0 + length + r.u_tip[i], abs=1e-9)
        assert y2[-1] == pytest.approx(r.v_tip[i], abs=1e-9)


def test_shape_inertial_is_rotated(hub_result):
    r = hub_result
    i = 500
    _, x, y = r.shape(i)
    _, X, Y = r.shape_inertial(i)
    c, s = np.cos(r.theta[i]), np.sin(r.theta[i])
    np.testing.assert_allclose(X, c * x - s * y)
    np.testing.assert_allclose(Y, s * x + c * y)
    np.testing.assert_allclose(np.hypot(X, Y), np.hypot(x, y))


# ---------------------------------------------------------------- balances between outputs


def test_torque_is_rate_of_angular_momentum(hub_result):
    r = hub_result
    dh = np.gradient(r.angular_momentum, r.t)
    scale = np.abs(r.torque).max()
    assert np.abs(dh - r.torque)[1:-1].max() < 1e-4 * scale


def test_power_balance(hub_result):
    r = hub_result
    de = np.gradient(r.total_energy, r.t)
    power = r.torque * r.theta_dot
    assert np.abs(de - power)[1:-1].max() < 1e-4 * np.abs(power).max()


def test_hub_moment_balance(hub_result):
    """Driving torque = J theta_ddot + moment of the root force and couple on the beam."""
    r = hub_result
    predicted = 2.0 * r.theta_ddot - r.root_bending_moment - 0.5 * r.root_shear_force
    np.testing.assert_allclose(r.torque, predicted, atol=1e-9 * np.abs(r.torque).max())


# ---------------------------------------------------------------- export


def test_csv_header_and_values(kane_result, tmp_path):
    path = kane_result.to_csv(tmp_path / "r.csv")
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header == list(CSV_COLUMNS)
    positions = [header.index(c) for c in CONTRACT]
    assert positions == sorted(positions)               # the contract columns, in this order
    table = np.array(rows[1:], float)
    assert table.shape == (kane_result.t.size, len(CSV_COLUMNS))
    for k, name in enumerate(CSV_COLUMNS):
        np.testing.assert_allclose(table[:, k], getattr(kane_result, name), rtol=1e-9, atol=1e-300)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


def test_netcdf_round_trip(kane_result, tmp_path):
    import xarray as xr

    path = kane_result.save(tmp_path / "r.nc")
    with xr.open_dataset(path) as ds:
        np.testing.assert_array_equal(ds["t"].values, kane_result.t)
        for name in CSV_COLUMNS[1:]:
            np.testing.assert_array_equal(ds[name].values, getattr(kane_result, name))
            assert "units" in ds[name].attrs
        np.testing.assert_array_equal(ds["q"].values, kane_result.q)
        np.testing.assert_array_equal(ds["q_dot"].values, kane_result.q_dot)
        assert ds.attrs["theory"] == "timoshenko" and ds.attrs["modes"] == 5
        assert ds["t"].attrs["units"] == "s" and ds["v_tip"].attrs["units"] == "m"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.nc"]


def test_to_dataset_matches_arrays(kane_result):
    ds = kane_result.to_dataset()
    assert ds.sizes == {"t": kane_result.t.size, "coordinate": kane_result.model.n}
    np.testing.assert_array_equal(ds["u_tip"].values, kane_result.u_tip)


def test_png_is_valid(kane_result, tmp_path):
    from PIL import Image

    path = plot_tip(kane_result, tmp_path / "tip.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(path) as im:
        im.verify()
    with Image.open(path) as im:
        assert im.format == "PNG" and im.size[0] > 300 and im.size[1] > 200
        assert np.unique(np.asarray(im.convert("L"))).size > 10   # something is drawn
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tip.png"]


def test_atomic_write_success_leaves_no_temp(tmp_path):
    target = tmp_path / "a.csv"
    atomic_write(target, lambda tmp: Path(tmp).write_text("ok\n"))
    assert target.read_text() == "ok\n"
    assert [p.name for p in tmp_path.iterdir()] == ["a.csv"]


def test_atomic_write_failure_leaves_nothing(tmp_path):
    target = tmp_path / "a.csv"

    def broken(tmp):
        Path(tmp).write_text("half a fi")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write(target, broken)
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_failure_keeps_old_file(tmp_path):
    target = tmp_path / "a.csv"
    target.write_text("previous\n")
    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, lambda tmp: (_ for _ in ()).throw(KeyboardInterrupt()))
    assert target.read_text() == "previous\n"
    assert [p.name for p in tmp_path.iterdir()] == ["a.csv"]


def test_failed_export_leaves_no_temp(kane_result, tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise OSError("no space left on device")

    monkeypatch.setattr("samtb.common.files.csv_cell", refuse)   # fails midway through the file
    with pytest.raises(OSError):
        kane_result.to_csv(tmp_path / "r.csv")
    assert list(tmp_path.iterdir()) == []


def test_head_and_finite_length(kane_result):
    part = kane_result.head(10)
    assert part.t.size == 10 and part.q.shape == (10, kane_result.model.n)
    np.testing.assert_array_equal(part.v_tip, kane_result.v_tip[:10])
    assert part.finite_length() == 10
    assert part.stats is kane_result.stats and part.model is kane_result.model


# ---------------------------------------------------------------- failures through the Python API


def _kane_data():
    import tomllib

    with (REPO / "examples" / "kane.toml").open("rb") as fh:
        return tomllib.load(fh)


def test_diverging_run_raises_with_finite_partial_result():
    data = _kane_data()
    data["model"]["theory"] = "linear"
    data["motion"]["omega"] = 10.0
    with pytest.raises(SimulationError) as info:
        samtb.simulate(samtb.case_from_dict(data))
    exc = info.value
    assert 1.0 < exc.time < 30.0
    assert f"t = {exc.time:.6g} s" in str(exc) and "diverged" in str(exc)
    part = exc.result
    assert part.t.size > 10 and part.t[-1] <= exc.time
    assert part.finite_length() == part.t.size


def test_overflowing_run_never_returns_nan():
    """A beam 1e300 m long: its mass matrix overflows before the first step, and simulate raises ValueError.

    The overflow is met while the absolute tolerances are scaled (the first
    bending frequency from K and M, :func:`samtb.solve.integrate.response_scales`),
    so no time step is taken and there is no partial result: the failure is the
    ValueError of the non-finite matrix, not a SimulationError, and
    ``samtb simulate`` reports it as a failed run (exit 3, tests/test_cli.py).
    """
    data = _kane_data()
    data["beam"]["length"] = 1e300
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match="infs or NaNs") as info:
            samtb.simulate(samtb.case_from_dict(data))
    assert type(info.value) is ValueError
    assert not hasattr(info.value, "result")


def test_result_is_frozen(kane_result):
    with pytest.raises(AttributeError):
        kane_result.t = np.zeros(3)
