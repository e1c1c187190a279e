"""The command line: ``samtb simulate``.

Contract (issue): bad input -> exit status 2 and exactly one line on stderr that
names the key and the value, no traceback, no output file; a simulation that
fails -> exit status 3, a message that says when and why, and the results up
to that time in ``<out>.partial<suffix>`` with finite numbers only.
"""

from __future__ import annotations

import csv
import math
import os
import stat
import tempfile

import numpy as np
import pytest

from samtb.solve.results import CSV_COLUMNS


# ---------------------------------------------------------------- case edits


def setp(dotted: str, value):
    def edit(data):
        *tables, key = dotted.split(".")
        node = data
        for t in tables:
            node = node.setdefault(t, {})
        node[key] = value
        return data

    return edit


def delp(dotted: str):
    def edit(data):
        *tables, key = dotted.split(".")
        node = data
        for t in tables:
            node = node[t]
        del node[key]
        return data

    return edit


def rename(dotted: str, new: str):
    def edit(data):
        *tables, key = dotted.split(".")
        node = data
        for t in tables:
            node = node[t]
        node[new] = node.pop(key)
        return data

    return edit


def short(data):
    """The same case over 2 s: enough to exercise the CLI, cheap to run."""
    data["simulation"] = {"duration": 2.0, "output_step": 0.1}
    return data


def only_dimensionless(data):
    return {"dimensionless": {"mass": [1.0], "stiffness": [1.0], "speeds": [0.0, 2.0]}}


def free_pulse(duration):
    def edit(data):
        data["motion"] = {"kind": "free", "torque": {"kind": "pulse", "amplitude": 1.0, "duration": duration}}
        return data

    return edit


def table_motion(time):
    def edit(data):
        data["motion"] = {"kind": "table", "time": time, "angle": [0.0, 0.1, 0.3, 0.6]}
        return data

    return edit


# (id, base example, edit, key named in the message, value as shown in the message)
BAD_CASES = [
    # unknown keys (typos)
    ("typo-key", "kane", rename("beam.length", "lenght"), "beam.lenght", "8.0"),
    ("typo-nested-key", "fgm", lambda d: (d["material"]["tip"].update(densty=d["material"]["tip"].pop("density")), d)[1],
     "material.tip.densty", "5700.0"),
    ("typo-table", "kane", rename("hub", "hubs"), "hubs", "{'radius': 0.0"),
    ("typo-model-key", "kane", setp("model.mode", 5), "model.mode", "5"),
    # missing keys and tables
    ("missing-area", "kane", delp("beam.area"), "beam.area", "(missing)"),
    ("missing-length", "kane", delp("beam.length"), "beam.length", "(missing)"),
    ("missing-index", "fgm", delp("material.index"), "material.index", "(missing)"),
    ("missing-motion-kind", "kane", delp("motion.kind"), "motion.kind", "(missing)"),
    ("missing-material", "kane", delp("material"), "material", "(missing)"),
    ("missing-duration", "kane", delp("simulation.duration"), "simulation.duration", "(missing)"),
    ("missing-motion", "kane", delp("motion"), "motion", "(missing)"),
    ("dimensionless-only", "kane", only_dimensionless, "beam", "(missing)"),
    # wrong types: no silent string-to-number, float-to-int or bool-to-number conversion
    ("length-string", "kane", setp("beam.length", "8"), "beam.length", "'8'"),
    ("length-bool", "kane", setp("beam.length", True), "beam.length", "True"),
    ("length-array", "kane", setp("beam.length", [8.0]), "beam.length", "[8.0]"),
    ("modes-fraction", "kane", setp("model.modes", 2.5), "model.modes", "2.5"),
    ("modes-float", "kane", setp("model.modes", 5.0), "model.modes", "5.0"),
    ("modes-string", "kane", setp("model.modes", "5"), "model.modes", "'5'"),
    ("rotary-inertia-string", "kane", setp("model.rotary_inertia", "yes"), "model.rotary_inertia", "'yes'"),
    ("table-not-table", "kane", setp("beam", "steel"), "beam", "'steel'"),
    ("torque-string", "kane", lambda d: (d.update(motion={"kind": "free", "torque": "1.0"}), d)[1],
     "motion.torque", "'1.0'"),
    # non-finite numbers (TOML nan, inf)
    ("length-nan", "kane", setp("beam.length", math.nan), "beam.length", "nan"),
    ("length-inf", "kane", setp("beam.length", math.inf), "beam.length", "inf"),
    ("length-minus-inf", "kane", setp("beam.length", -math.inf), "beam.length", "-inf"),
    ("second-moment-nan", "kane", setp("beam.second_moment", math.nan), "beam.second_moment", "nan"),
    ("omega-nan", "kane", setp("motion.omega", math.nan), "motion.omega", "nan"),
    ("index-inf", "fgm", setp("material.index", math.inf), "material.index", "inf"),
    ("table-time-nan", "kane", table_motion([0.0, math.nan, 2.0, 3.0]), "motion.time[1]", "nan"),
    # non-positive lengths, areas, moduli, densities
    ("length-negative", "kane", setp("beam.length", -1.0), "beam.length", "-1.0"),
    ("length-zero", "kane", setp("beam.length", 0.0), "beam.length", "0.0"),
    ("area-zero", "kane", setp("beam.area", 0.0), "beam.area", "0.0"),
    ("second-moment-negative", "kane", setp("beam.second_moment", -8.2e-9), "beam.second_moment", "-8.2e-09"),
    ("density-zero", "kane", setp("material.density", 0.0), "material.density", "0.0"),
    ("density-zero-integer", "kane", setp("material.density", 0), "material.density", "0"),
    ("modulus-negative", "kane", setp("material.youngs_modulus", -70e9), "material.youngs_modulus", "-70000000000.0"),
    ("shear-modulus-zero", "kane", setp("material.shear_modulus", 0.0), "material.shear_modulus", "0.0"),
    ("tip-density-zero", "fgm", lambda d: (d["material"]["tip"].update(density=0.0), d)[1],
     "material.tip.density", "0.0"),
    ("shear-factor-zero", "kane", setp("beam.shear_factor", 0.0), "beam.shear_factor", "0.0"),
    ("hub-radius-negative", "kane", setp("hub.radius", -0.5), "hub.radius", "-0.5"),
    ("duration-zero", "kane", setp("simulation.duration", 0.0), "simulation.duration", "0.0"),
    ("pulse-duration-negative", "kane", free_pulse(-1.0), "motion.torque.duration", "-1.0"),
    # taper ratios <= 0
    ("depth-ratio-zero", "kane", setp("beam.depth_ratio", 0), "beam.depth_ratio", "0"),
    ("depth-ratio-negative", "fgm", setp("beam.depth_ratio", -0.4), "beam.depth_ratio", "-0.4"),
    ("width-ratio-zero", "fgm", setp("beam.width_ratio", 0.0), "beam.width_ratio", "0.0"),
    # negative gradient index
    ("index-negative", "fgm", setp("material.index", -1.0), "material.index", "-1.0"),
    # modes < 1 and other out-of-range settings
    ("modes-zero", "kane", setp("model.modes", 0), "model.modes", "0"),
    ("modes-negative", "kane", setp("model.modes", -3), "model.modes", "-3"),
    ("poisson-ratio", "kane", setp("material.poisson_ratio", 0.5), "material.poisson_ratio", "0.5"),
    ("output-step-too-long", "kane", setp("simulation.output_step", 31.0), "simulation.output_step", "31.0"),
    ("rtol-too-large", "kane", setp("simulation.rtol", 1.5), "simulation.rtol", "1.5"),
    # unknown names of a kind / choice
    ("motion-kind", "kane", setp("motion.kind", "spinup"), "motion.kind", "'spinup'"),
    ("material-kind", "fgm", setp("material.kind", "powerlaw"), "material.kind", "'powerlaw'"),
    ("theory", "kane", setp("model.theory", "timo"), "model.theory", "'timo'"),
    ("basis", "kane", setp("model.basis", "sine"), "model.basis", "'sine'"),
    ("pulse-kind", "kane", lambda d: (d.update(motion={"kind": "free", "torque": {"kind": "plse", "amplitude": 1.0,
                                                                                  "duration": 1.0}}), d)[1],
     "motion.torque.kind", "'plse'"),
]


def assert_one_line_error(stderr: str, *fragments: str):
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got:\n{stderr}"
    assert lines[0].startswith("samtb: error: ")
    for fragment in fragments:
        assert fragment in lines[0], f"{fragment!r} not in {lines[0]!r}"
    assert "Traceback" not in stderr


def only_files(directory, *names):
    present = sorted(p.name for p in directory.iterdir())
    assert present == sorted(names), f"unexpected files: {present}"


@pytest.mark.parametrize("base, edit, key, shown", [c[1:] for c in BAD_CASES], ids=[c[0] for c in BAD_CASES])
def test_bad_case_exits_2_with_one_line(base, edit, key, shown, kane_data, fgm_data, write_case, invoke, tmp_path):
    data = edit(kane_data if base == "kane" else fgm_data)
    case = write_case(data)
    result = invoke("simulate", case, "-o", tmp_path / "out.csv")
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit)       # not an uncaught exception
    assert result.stdout == ""
    assert_one_line_error(result.stderr, f"{key} = {shown}")
    only_files(tmp_path, "case.toml")                     # neither the CSV nor the PNG


@pytest.mark.parametrize("text, fragment", [
    ("[beam]\nlength = = 8.0\n", "not valid TOML"),
    ("[beam\nlength = 8.0\n", "not valid TOML"),
    ("[beam]\nlength = 8.0\nlength = 4.0\n", "not valid TOML"),
    ("", "beam.length = (missing)"),
], ids=["double-equals", "unclosed-table", "duplicate-key", "empty-file"])
def test_invalid_toml(text, fragment, write_case, invoke, tmp_path):
    case = write_case(text)
    result = invoke("simulate", case, "-o", tmp_path / "out.csv")
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, fragment)
    only_files(tmp_path, "case.toml")


def test_case_file_not_utf8(write_case, invoke, tmp_path):
    case = tmp_path / "case.toml"
    case.write_bytes(b"\xff\xfe[beam]\n")
    result = invoke("simulate", case, "-o", tmp_path / "out.csv")
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, "case.toml", "not valid TOML")


def test_missing_case_file(invoke, tmp_path):
    result = invoke("simulate", tmp_path / "nothere.toml", "-o", tmp_path / "out.csv")
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, "case file not found", "nothere.toml")
    only_files(tmp_path)


def test_case_file_is_a_directory(invoke, tmp_path):
    (tmp_path / "dir.toml").mkdir()
    result = invoke("simulate", tmp_path / "dir.toml", "-o", tmp_path / "out.csv")
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, "dir.toml", "directory")


# ---------------------------------------------------------------- output paths


@pytest.mark.parametrize("option, target, fragment", [
    ("-o", "/nonexistent/dir/x.csv", "does not exist"),
    ("-o", "{tmp}/afile/x.csv", "is not a directory"),
    ("-o", "{tmp}/out.txt", "must end in one of"),
    ("-o", "{tmp}/adir.csv", "is a directory"),
    ("--plot", "/nonexistent/dir/x.png", "does not exist"),
    ("--plot", "{tmp}/afile/x.png", "is not a directory"),
    ("--plot", "{tmp}/plot.jpg", "must end in one of"),
], ids=["o-missing-dir", "o-parent-is-file", "o-suffix", "o-is-dir", "plot-missing-dir", "plot-parent-is-file",
        "plot-suffix"])
def test_unwritable_output(option, target, fragment, kane_data, write_case, invoke, tmp_path):
    case = write_case(short(kane_data))
    (tmp_path / "afile").write_text("a regular file\n")
    (tmp_path / "adir.csv").mkdir()
    target = target.format(tmp=tmp_path)
    args = ["simulate", case, option, target] + (["-o", tmp_path / "out.csv"] if option == "--plot" else [])
    result = invoke(*args)
    assert result.exit_code == 2
    key = "-o/--output" if option == "-o" else "--plot"
    assert_one_line_error(result.stderr, f"{key} = {target!r}", fragment)
    only_files(tmp_path, "case.toml", "afile", "adir.csv")


def test_read_only_directory_simulated(kane_data, write_case, invoke, tmp_path, monkeypatch):
    """A directory in which no file can be created (what root sees on a read-only mount)."""
    case = write_case(short(kane_data))
    out_dir = tmp_path / "ro"
    out_dir.mkdir()
    real_mkstemp = tempfile.mkstemp

    def refusing_mkstemp(*args, dir=None, **kwargs):
        if dir is not None and os.path.samefile(dir, out_dir):
            raise PermissionError(13, "Permission denied", str(dir))
        return real_mkstemp(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", refusing_mkstemp)
    result = invoke("simulate", case, "-o", out_dir / "x.csv")
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, "-o/--output", "x.csv", "not writable")
    assert list(out_dir.iterdir()) == []


def test_read_only_directory(kane_data, write_case, invoke, tmp_path):
    case = write_case(short(kane_data))
    out_dir = tmp_path / "ro"
    out_dir.mkdir()
    out_dir.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        try:                                   # root (and some file systems) ignore the mode bits
            (out_dir / "probe").touch()
        except OSError:
            pass
        else:
            pytest.skip("this user can write into a mode-0500 directory (root?)")
        result = invoke("simulate", case, "-o", out_dir / "x.csv")
        assert result.exit_code == 2
        assert_one_line_error(result.stderr, "-o/--output", "x.csv", "not writable")
        assert list(out_dir.iterdir()) == []
    finally:
        out_dir.chmod(stat.S_IRWXU)


def test_read_only_file_system_as_root(kane_data, write_case, invoke):
    """/sys refuses new files even to root, although os.access says it is writable."""
    target = "/sys/samtb-test.csv"
    try:
        fd, probe = tempfile.mkstemp(dir="/sys")
    except OSError:
        pass
    else:
        os.close(fd)
        os.unlink(probe)
        pytest.skip("/sys is writable here")
    if not os.path.isdir("/sys"):
        pytest.skip("no /sys")
    result = invoke("simulate", write_case(short(kane_data)), "-o", target)
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, f"-o/--output = {target!r}", "not writable")


# ---------------------------------------------------------------- real processes


@pytest.mark.parametrize("edit, fragment", [
    (setp("beam.length", math.nan), "beam.length = nan"),
    (rename("beam.length", "lenght"), "beam.lenght = 8.0"),
    (setp("material.density", 0.0), "material.density = 0.0"),
], ids=["nan", "typo", "zero-density"])
def test_bad_case_process(edit, fragment, kane_data, write_case, run_samtb, tmp_path):
    """The same contract seen from a shell: status, stderr and no traceback."""
    proc = run_samtb("simulate", write_case(edit(kane_data)), "-o", tmp_path / "out.csv")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert_one_line_error(proc.stderr, fragment)
    only_files(tmp_path, "case.toml")


def test_unwritable_output_process(kane_data, write_case, run_samtb, tmp_path):
    proc = run_samtb("simulate", write_case(kane_data), "-o", "/nonexistent/dir/x.csv")
    assert proc.returncode == 2
    assert_one_line_error(proc.stderr, "-o/--output = '/nonexistent/dir/x.csv'")


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], float)


def diverging(data):
    """The linear (zero-order) model on the Kane beam at 10 rad/s: it cannot stiffen, it diverges."""
    data["model"]["theory"] = "linear"
    data["motion"]["omega"] = 10.0
    return data


def test_failed_simulation_process(kane_data, write_case, run_samtb, tmp_path):
    proc = run_samtb("simulate", write_case(diverging(kane_data)), "-o", tmp_path / "out.csv")
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert lines[-1].startswith("samtb: error: simulation stopped at t = ")
    assert "diverged" in lines[-1]
    stop_time = float(lines[-1].split("t = ")[1].split(" s")[0])
    assert 1.0 < stop_time < 30.0
    partial = tmp_path / "out.partial.csv"
    assert str(partial) in proc.stderr
    assert not (tmp_path / "out.csv").exists() and not (tmp_path / "out.png").exists()
    header, table = read_csv(partial)
    assert header == list(CSV_COLUMNS)
    assert table.shape[0] > 10
    assert np.all(np.isfinite(table))
    assert table[-1, 0] <= stop_time
    only_files(tmp_path, "case.toml", "out.partial.csv")


def test_failed_simulation_netcdf_partial(kane_data, write_case, invoke, tmp_path):
    import xarray as xr

    result = invoke("simulate", write_case(diverging(kane_data)), "-o", tmp_path / "out.nc")
    assert result.exit_code == 3
    assert "simulation stopped at t = " in result.stderr
    with xr.open_dataset(tmp_path / "out.partial.nc") as ds:
        assert ds.sizes["t"] > 10
        for name in CSV_COLUMNS[1:] + ("q", "q_dot"):
            assert np.all(np.isfinite(ds[name].values)), name
    only_files(tmp_path, "case.toml", "out.partial.nc")


def test_no_nan_ever_written(kane_data, write_case, invoke, tmp_path):
    """A case whose numbers overflow: the run fails (exit 3) and nothing non-finite reaches a file."""
    kane_data["beam"]["length"] = 1e300
    result = invoke("simulate", write_case(kane_data), "-o", tmp_path / "out.csv")
    assert result.exit_code == 3, result.output
    assert isinstance(result.exception, SystemExit)
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith(("samtb: error: simulation stopped at t = ", "samtb: error: the simulation failed: "))
    assert "Warning" not in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) <= 2
    assert not (tmp_path / "out.csv").exists()
    partial = tmp_path / "out.partial.csv"
    if partial.exists():
        assert np.all(np.isfinite(read_csv(partial)[1]))


# ---------------------------------------------------------------- successful runs


def test_simulate_writes_csv_png_and_summary(kane_data, write_case, invoke, tmp_path):
    result = invoke("simulate", write_case(short(kane_data)), "-o", tmp_path / "out.csv")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    out = result.stdout
    for fragment in ("case            case", "solver", "max |v_tip|", "final", "max |torque|", "wrote"):
        assert fragment in out
    assert len(out.strip().splitlines()) == 6
    header, table = read_csv(tmp_path / "out.csv")
    assert header == list(CSV_COLUMNS)
    assert table.shape == (21, len(CSV_COLUMNS))
    assert (tmp_path / "out.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    only_files(tmp_path, "case.toml", "out.csv", "out.png")


def test_quiet_no_plot(kane_data, write_case, invoke, tmp_path):
    result = invoke("simulate", write_case(short(kane_data)), "-o", tmp_path / "out.csv", "-q", "--no-plot")
    assert result.exit_code == 0
    assert result.stdout == "" and result.stderr == ""
    only_files(tmp_path, "case.toml", "out.csv")


def test_netcdf_output_and_plot_path(kane_data, write_case, invoke, tmp_path):
    import xarray as xr

    result = invoke("simulate", write_case(short(kane_data)), "-o", tmp_path / "out.nc",
                    "--plot", tmp_path / "tip.png", "-q")
    assert result.exit_code == 0, result.output
    with xr.open_dataset(tmp_path / "out.nc") as ds:
        assert ds.sizes["t"] == 21
        assert set(CSV_COLUMNS[1:]) <= set(ds.data_vars)
    only_files(tmp_path, "case.toml", "out.nc", "tip.png")


def test_default_output_name(kane_data, write_case, invoke, tmp_path, monkeypatch):
    case = write_case(short(kane_data), name="spin.toml")
    monkeypatch.chdir(tmp_path)
    result = invoke("simulate", case.name, "-q")
    assert result.exit_code == 0, result.output
    only_files(tmp_path, "spin.toml", "spin.csv", "spin.png")


def test_overwrites_existing_output_atomically(kane_data, write_case, invoke, tmp_path):
    out = tmp_path / "out.csv"
    out.write_text("old\n")
    result = invoke("simulate", write_case(short(kane_data)), "-o", out, "-q", "--no-plot")
    assert result.exit_code == 0
    assert out.read_text().startswith("t,theta,")
    only_files(tmp_path, "case.toml", "out.csv")


def test_help_and_version(invoke):
    from samtb import __version__

    result = invoke("--help")
    assert result.exit_code == 0 and "simulate" in result.stdout
    result = invoke("--version")
    assert result.exit_code == 0 and __version__ in result.stdout
