"""The words of the reproduction as data (samtb/reproduce/claims/*.toml, samtb.reproduce.texts).

What is checked: the data files are found through importlib.resources and are the ones pyproject.toml ships;
every template is a valid format string whose specifications accept a number; every study and table, run on
fake simulations so that both branches of most verdicts are taken, fills every text it uses (no KeyError)
and leaves no placeholder in any text it writes; every template is used by some branch.
"""

from __future__ import annotations

import json
import math
import re
import string
import tomllib
import zlib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import samtb.reproduce.common as common
import samtb.reproduce.fgm as fgm
import samtb.reproduce.kane as kane
import samtb.reproduce.report as report
import samtb.reproduce.texts as texts_module
from samtb.reproduce import FIGURES, TABLES
from samtb.reproduce.common import Crosscheck, Curve, StudyOptions
from samtb.reproduce.texts import TEXT_FILES, fill, texts

REPO = Path(__file__).resolve().parents[2]
#: a field left in a text: "{" followed by a name ("ω0 ∈ {0.6, 2}" is a set, not a field)
PLACEHOLDER = re.compile(r"\{[A-Za-z_][^{}]*\}")
#: texts only a branch that the fake runs below do not take reaches (real runs do, see the golden report)
REAL_RUNS_ONLY = {("fig3", "claims.linear.none"), ("fig6", "claims.taper.holds_with"),
                  ("fig8", "claims.case2_larger.exchanged"), ("fig8", "claims.uniform_effect.different_order"),
                  ("fig9", "claims.trend.monotone"), ("fig9", "claims.trend.rises_falls")}


def leaves(node, prefix=""):
    """(dotted key, template) of every text of a parsed data file; a list of texts is one leaf."""
    for key, value in node.items():
        if isinstance(value, dict):
            yield from leaves(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


def templates():
    for name in TEXT_FILES:
        for key, value in leaves(texts(name).data):
            for template in (value if isinstance(value, list) else [value]):
                yield name, key, template


# ------------------------------------------------------------------------------------ the data files
def test_data_files_are_installed_and_shipped():
    """Every file of TEXT_FILES is found as a package resource, no other .toml lies beside them, and the
    package-data globs of pyproject.toml match each one (so a non-editable install carries them)."""
    folder = resources.files("samtb.reproduce").joinpath("claims")
    for name in TEXT_FILES:
        assert folder.joinpath(f"{name}.toml").is_file(), name
    assert {p.name for p in folder.iterdir() if p.name.endswith(".toml")} == {f"{n}.toml" for n in TEXT_FILES}
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    globs = pyproject["tool"]["setuptools"]["package-data"]["samtb"]
    package = REPO / "src" / "samtb"
    shipped = {p.relative_to(package) for g in globs for p in package.glob(g)}
    for name in TEXT_FILES:
        assert Path("reproduce", "claims", f"{name}.toml") in shipped, name


class _Number:
    """A stand-in for any value: a number under any format specification, itself under attribute and index."""

    def __float__(self):
        return 1.0

    def __rmul__(self, other):
        return float(other)

    def __getattr__(self, name):
        return self

    def __getitem__(self, key):
        return self

    def __format__(self, spec):
        return format(1.0, spec)


class _Anything(dict):
    def __missing__(self, key):
        return _Number()


def test_every_template_formats():
    """Each template parses as a format string and formats with a number for every field (report formats
    pct/sig included); the only non-numeric field is the report's date."""
    for name, key, template in templates():
        assert isinstance(template, str), (name, key)
        list(string.Formatter().parse(template))
        values = _Anything()
        if (name, key) == ("report", "written"):
            import datetime

            values["date"] = datetime.datetime(2024, 1, 1)
        text = texts_module._FORMATTER.vformat(template, (), values)
        assert not PLACEHOLDER.search(text), (name, key, text)


def test_report_formats():
    assert fill("{x:pct} {x:pct3} {x:sig} {x:sig2} {x:.3f}", x=0.0123456) == "1.2 % 1.23 % 0.01235 0.012 0.012"
    assert fill("{x:pct} {x:sig}", x=math.nan) == "— —"
    with pytest.raises(KeyError):
        fill("{missing}")


# ------------------------------------------------------------------------------ fake simulations
def _fake_curve(scale):
    def run(spec, step):
        h = scale * zlib.crc32(spec.key.encode()) / 2**32
        t = np.arange(int(round(spec.duration / step)) + 1) * step
        v = 1e-3 * (1 + 0.3 * h) * np.sin(t / 3 + h) * (1 + 0.01 * np.cos(7 * h * t))
        u = -1e-6 * (1 + h) * t / 30
        params = dict(spec.params, theory=spec.options.theory, modes=spec.options.modes, basis=spec.options.basis,
                      rotary_inertia=int(spec.options.rotary_inertia))
        if (spec.key.startswith("linear") and spec.params.get("omega0", 0) > 2.9) or spec.key == "hybrid_50":
            n = max(3, int(len(t) * (0.3 + 0.5 * h)))
            return Curve(spec.key, spec.label, t[:n], v[:n] * (1 + np.linspace(0, 0.5, n)), u[:n], params,
                         "diverged", "fake divergence")
        return Curve(spec.key, spec.label, t, v, u, params)
    return run


def _fake_first_order(model, motion, duration, step, rtol=1e-7):
    t = np.arange(int(round(duration / step)) + 1) * step
    return t, 1.004e-3 * np.sin(t / 3), -1e-6 * t / 30


def _fake_crosscheck(rec, reference, key, label, beam, hub, motion, duration, **kw):
    rec.study.add(Curve(key, "Exudyn (fake)", reference.t, reference.v_tip * 1.001, reference.u_tip * 0.999,
                        {"elements": 32}, source="exudyn"))
    check = Crosscheck(reference.key, key, label, 1.2e-6, 3.4e-7, 1.1e-3, 2.2e-9, 2.5e-3, True, 32, 1e-3, 4e-7,
                       "level table", 0.0)
    rec.study.crosschecks.append(check)
    return check


def _texts_of(study):
    yield from (study.title, study.paper, *study.parameters, *study.choices, *study.notes)
    for panel in study.panels:
        yield panel.title
        yield from (s["label"] for s in panel.styles.values() if "label" in s)
    for table in study.tables:
        yield from (table.title, table.note)
    for claim in study.claims:
        yield from (claim.statement, claim.evidence)


def test_every_text_is_filled(monkeypatch, tmp_path):
    """Every figure (full and quick, on two kinds of fake simulations: curves that differ by several per cent
    and curves that nearly coincide, so both branches of most verdicts are taken) and every table: no KeyError,
    no placeholder left in any text, nor in the report and claims files assembled from them; together the
    runs use every template but the few of REAL_RUNS_ONLY."""
    used = set()
    template = texts_module.Texts.template

    def recording(self, key):
        used.add((self.name, key))
        return template(self, key)

    monkeypatch.setattr(texts_module.Texts, "template", recording)
    monkeypatch.setattr(kane, "first_order_history", _fake_first_order)
    monkeypatch.setattr(fgm, "exudyn_crosscheck", _fake_crosscheck)
    monkeypatch.setattr(kane, "exudyn_crosscheck", _fake_crosscheck)
    monkeypatch.setattr(report, "draw", lambda study, path: Path(path))
    for scale in (1.0, 1e-3):
        monkeypatch.setattr(common, "run", _fake_curve(scale))
        monkeypatch.setattr(kane, "run", _fake_curve(scale))
        for options in (StudyOptions(quick=False, output_step=0.2), StudyOptions(quick=True, crosscheck=False)):
            for name, study_function in FIGURES.items():
                study = study_function(options)
                for text in _texts_of(study):
                    assert not PLACEHOLDER.search(text), (name, text)
                report.write_study(study, tmp_path)
    for name, table_function in TABLES.items():
        table = table_function()
        assert not PLACEHOLDER.search(table.note), name
        report.write_table_claims(table, tmp_path)
        (tmp_path / f"{name}.md").write_text(table.note, encoding="utf-8")
    text = report.assemble_report(tmp_path, wall_time=1.0).read_text(encoding="utf-8")
    assert not PLACEHOLDER.search(text)
    assert "not checked" in text           # fig3 without the cross-check: the "unchecked" count is written
    (tmp_path / "empty").mkdir()
    assert "No study" in report.assemble_report(tmp_path / "empty").read_text(encoding="utf-8")
    for path in tmp_path.glob("*_claims.json"):
        for claim in json.loads(path.read_text(encoding="utf-8"))["claims"]:
            assert not PLACEHOLDER.search(claim["statement"] + claim["evidence"]), path.name
    missing = {(n, k) for n in TEXT_FILES for k, _ in leaves(texts(n).data)
               if not any(n == a and (k == b or k.startswith(b + ".")) for a, b in used)}
    assert missing <= REAL_RUNS_ONLY, sorted(missing - REAL_RUNS_ONLY)
