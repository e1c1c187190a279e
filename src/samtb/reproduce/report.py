r"""Write the figure studies (:mod:`samtb.reproduce`) to disk and assemble ``report.md``.

For a study ``figN`` in directory ``DIR``:

* ``DIR/figN.png``: the figure in the paper's layout (one axes per panel, time in s,
  deformation in m, mm or µm, legends);
* ``DIR/figN.csv``: every curve, long format ``curve, source, t, v_tip, u_tip`` (s, m);
  a diverged comparison model simply has fewer rows;
* ``DIR/figN_summary.csv``: one row per curve (its parameters, peak values, status, cost);
* ``DIR/figN.md``: the report section — the paper's claim, the parameters used,
  our choices where the paper is silent, the result (figure, tables, Exudyn
  refinement), and each claim with its verdict and numbers;
* ``DIR/figN_claims.json``: the claims, machine-readable.

:func:`assemble_report` then (re)writes ``DIR/report.md`` from every ``figN.md``
and ``tableN.md`` present in ``DIR`` (so figures reproduced one at a time
accumulate into one report), ending with the closing note: every claim with
its verdict and the measured numbers. Every file is written atomically.
"""

from __future__ import annotations

import csv
import io
import json
import math
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from samtb.common.files import atomic_write
from samtb.reproduce.common import AGREE, CLEAR, CONVERGED, Study, Table

__all__ = ["write_study", "assemble_report", "write_table_claims", "FIGURE_ORDER", "TABLE_ORDER"]

FIGURE_ORDER = ("fig3", "fig5", "fig6", "fig7", "fig8", "fig9")
TABLE_ORDER = ("table1", "table2", "table3")
QUANTITY = {"v_tip": ("tip transverse deformation", "v"), "u_tip": ("tip axial deformation", "u")}


# ------------------------------------------------------------------------------------------ helpers
def _text(path: Path, text: str) -> Path:
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def _cell(v) -> str:
    """A table/CSV cell: numbers to 6 significant digits, NaN/None as an empty cell (no NaN in any file)."""
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return "" if not math.isfinite(float(v)) else f"{float(v):.6g}"
    if isinstance(v, (list, tuple)):
        return " ".join(_cell(x) for x in v)
    return str(v)


def markdown_table(table: Table) -> str:
    lines = [f"*{table.title}*", "", "| " + " | ".join(table.columns) + " |",
             "|" + "|".join("---" for _ in table.columns) + "|"]
    for row in table.rows:
        lines.append("| " + " | ".join(_cell(row.get(c)).replace("|", "/") or "—" for c in table.columns) + " |")
    if table.note:
        lines += ["", table.note]
    return "\n".join(lines)


def _unit(peak: float) -> tuple[float, str]:
    if peak >= 0.1:
        return 1.0, "m"
    if peak >= 1e-4:
        return 1e3, "mm"
    return 1e6, "µm"


# ------------------------------------------------------------------------------------------ figure
def draw(study: Study, path: Path) -> Path:
    """The PNG of ``study``: a grid of panels (``study.layout``), one legend per panel."""
    from samtb.io.plotting import figure, save_figure

    rows, cols = study.layout
    fig = figure(figsize=(5.2 * cols, 3.6 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False, sharey=study.sharey)).ravel()
    for ax, panel in zip(axes, study.panels):
        curves = [study.curves[k] for k in panel.curves if k in study.curves]
        basis = [study.curves[k] for k in (panel.ylim_from or panel.curves) if k in study.curves]
        values = np.concatenate([getattr(c, panel.quantity) for c in basis]) if basis else np.zeros(1)
        peak = float(np.max(np.abs(values))) if values.size else 1.0
        scale, unit = _unit(peak if peak > 0 else 1.0)
        for c in curves:
            style = dict(panel.styles.get(c.key, {}))
            label = style.pop("label", c.label)
            if not c.ok:
                label += f" — diverges, t = {c.t[-1]:.3g} s"
            ax.plot(c.t, getattr(c, panel.quantity) * scale, label=label, **style)
            if not c.ok:
                ax.plot([c.t[-1]], [float(np.clip(getattr(c, panel.quantity)[-1] * scale, -2 * peak * scale,
                                                   2 * peak * scale))], "x", color=style.get("color", "k"), ms=6)
        if panel.ylim_from:
            lo, hi = float(np.min(values)) * scale, float(np.max(values)) * scale
            pad = 0.15 * (hi - lo if hi > lo else 1.0)
            ax.set_ylim(lo - pad, hi + pad)
        name, sym = QUANTITY[panel.quantity]
        ax.set_xlabel("time $t$ [s]")
        ax.set_ylabel(f"{name} ${sym}$ [{unit}]")
        ax.set_title(panel.title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, loc="best", framealpha=0.85)
    for ax in axes[len(study.panels):]:
        ax.set_visible(False)
    fig.suptitle(study.title + (" (quick)" if study.quick else ""), fontsize=10)
    return save_figure(fig, path)


# --------------------------------------------------------------------------------------------- CSV
def write_curves_csv(study: Study, path: Path) -> Path:
    """All curves of ``study`` in long format: curve, source, t [s], v_tip [m], u_tip [m]."""
    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            fh.write("curve,source,t,v_tip,u_tip\n")
            for c in study.curves.values():
                for t, v, u in zip(c.t, c.v_tip, c.u_tip):
                    fh.write(f"{c.key},{c.source},{t:.10g},{v:.10g},{u:.10g}\n")
    return atomic_write(path, write)


def write_summary_csv(study: Study, path: Path) -> Path:
    """One row per curve: key, label, source, status, parameters, peaks, cost (NaN as empty cells)."""
    rows = [c.summary() for c in study.curves.values()]
    cols: list[str] = []
    for r in rows:
        cols.extend(k for k in r if k not in cols)

    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols)
            for r in rows:
                w.writerow([_cell(r.get(c)) for c in cols])
    return atomic_write(path, write)


# -------------------------------------------------------------------------------------------- text
def section(study: Study) -> str:
    """The markdown section of ``study`` (its heading is level 2)."""
    out = [f"## {study.title}", ""]
    if study.quick:
        out += ["*Quick run: coarse output step, no convergence scans, sensitivity runs or Exudyn cross-check.*", ""]
    out += [f"**What the paper shows and claims.** {study.paper}", "", "**Parameters used.**", ""]
    out += [f"- {p}" for p in study.parameters]
    out += ["", "**Where the paper is silent: our choices.**", ""]
    out += [f"- {c}" for c in study.choices]
    out += ["", "**Our result.**", "", f"![{study.name}]({study.name}.png)", "",
            f"Curves: `{study.name}.csv` (long format), per-curve summary: `{study.name}_summary.csv`.", ""]
    for t in study.tables:
        out += [markdown_table(t), ""]
    for chk in study.crosschecks:
        out += [f"Exudyn refinement for {chk.label}"
                + ("" if chk.converged else " (stopped at the finest level before meeting the tolerance)") + ":",
                "", "```text", chk.refinement, "```", ""]
    out += ["**Claims and verdicts.**", ""]
    for c in study.claims:
        out += [f"- *{c.statement}* — **{c.verdict}**. {c.evidence}"]
    if study.notes:
        out += ["", "**Notes.**", ""] + [f"- {n}" for n in study.notes]
    out += ["", f"Computed in {study.wall_time:.0f} s.", ""]
    return "\n".join(out)


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(float(x)) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    return x


def write_study(study: Study, directory) -> dict[str, Path]:
    """Write the PNG, the two CSVs, the markdown section and the claims JSON of ``study`` into ``directory``."""
    d = Path(directory)
    paths = {
        "png": draw(study, d / f"{study.name}.png"),
        "csv": write_curves_csv(study, d / f"{study.name}.csv"),
        "summary": write_summary_csv(study, d / f"{study.name}_summary.csv"),
        "md": _text(d / f"{study.name}.md", section(study)),
    }
    claims = {"name": study.name, "title": study.title, "quick": study.quick, "wall_time": study.wall_time,
              "claims": [{"figure": c.figure, "statement": c.statement, "verdict": c.verdict, "evidence": c.evidence,
                          "numbers": _jsonable(c.numbers)} for c in study.claims]}
    paths["claims"] = _text(d / f"{study.name}_claims.json", json.dumps(claims, indent=1, ensure_ascii=False))
    return paths


# -------------------------------------------------------------------------------------------- tables
def table_claims(t) -> dict:
    """Verdicts on a reproduced table (:class:`samtb.reproduce.tables.TableReproduction`), computed from its rows."""
    rows = t.rows
    if t.name == "table1":
        # a printed 5-decimal value is right when it is within half a unit of its last digit of the exact one
        err = [r["paper"] - r["exact"] for r in rows]
        ok = sum(abs(e) <= 5e-6 for e in err)
        claims = [{"figure": "table1", "statement": "Table 1: the SAMTB first frequencies 18.97367, 22.44673, 25.92167 "
                   "of three uniform FGM beams (polynomial ρ, E).",
                   "verdict": "holds" if ok == len(err) else ("partly holds" if ok else "does not hold"),
                   "evidence": "Printed minus exact (semi-inverse solutions, ω² = 360, 504, 672; samtb reproduces "
                               "them to 1e-9): " + ", ".join(f"{e:+.2g}" for e in err)
                               + f"; {ok} of {len(err)} correct to the printed digits. See the Table 1 section.",
                   "numbers": {"printed_minus_exact": err}}]
    elif t.name == "table2":
        claims = []
        for source in ("Ref.[20]", "SAMTB"):
            errors = {}
            for r in rows:
                if r["source"] == source:
                    errors[r["interpretation"]] = max(errors.get(r["interpretation"], 0.0), abs(r["rel_diff"]))
            stated = min((e, i) for i, e in errors.items() if i.startswith("stated"))
            best = min((e, i) for i, e in errors.items())
            col = "paper's SAMTB column" if source == "SAMTB" else "reference column (ref. [20])"
            # the claim is about the stated beam: it holds if the stated beam reproduces the column to 1e-3
            verdict = ("holds" if stated[0] <= 1e-3 else
                       "partly holds" if best[0] <= 1e-3 or stated[0] <= 0.05 else "does not hold")
            claims.append({"figure": "table2", "statement": f"Table 2: the {col} for the Rh = Rb = 0.8 wedge "
                           "Timoshenko beam, λ = 0–8.", "verdict": verdict,
                           "evidence": f"The stated wedge (best reading: {stated[1][len('stated: '):]}) misses the "
                                       f"column by up to {stated[0]:.2g}; the best interpretation tried ({best[1]}) by "
                                       f"{best[0]:.2g}. See the Table 2 section.",
                           "numbers": {"stated_worst_rel_diff": stated[0], "best_worst_rel_diff": best[0]}})
    else:
        verdicts = [r.get("verdict", "") for r in rows]
        good = sum(v == "reproduced" for v in verdicts)
        claims = [{"figure": "table3", "statement": "Table 3: first frequencies of four tapered FGM beams, σ = 0–2, "
                   "λ = 2, 5, 10 (48 cells).",
                   "verdict": "holds" if good == len(rows) else ("partly holds" if good else "does not hold"),
                   "evidence": f"{good} of {len(rows)} cells reproduced (chordwise EB, Rb cubed, 'σ = 0' read as "
                               "0.05); the others are listed in the Table 3 section.",
                   "numbers": {"reproduced": good, "cells": len(rows)}}]
    return {"name": t.name, "claims": claims}


def write_table_claims(t, directory) -> Path:
    return _text(Path(directory) / f"{t.name}_claims.json", json.dumps(table_claims(t), indent=1, ensure_ascii=False))


# -------------------------------------------------------------------------------------------- report
def assemble_report(directory, *, command: str = "samtb reproduce", wall_time: float | None = None) -> Path:
    """(Re)write ``DIR/report.md`` from the figure and table sections present in ``DIR``."""
    from samtb import __version__

    d = Path(directory)
    figs = [n for n in FIGURE_ORDER if (d / f"{n}.md").exists()]
    tabs = [n for n in TABLE_ORDER if (d / f"{n}.md").exists()]
    claims = []
    for n in figs + tabs:
        p = d / f"{n}_claims.json"
        if p.exists():
            claims.extend(json.loads(p.read_text(encoding="utf-8"))["claims"])
    counts = {v: sum(c["verdict"] == v for c in claims) for v in ("holds", "partly holds", "does not hold",
                                                                    "not checked")}
    out = ["# Reproduction of *Dynamic modeling and simulation of rotating FGM tapered beams with shear effect*", "",
           f"Written by `{command}` (samtb {__version__}), {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC"
           + (f", in {wall_time:.0f} s" if wall_time is not None else "") + ".", "",
           "Each section states the paper's claim, the parameters used, what we chose where the paper is silent, "
           "our result, and a verdict computed from the numbers shown. Words of the paper are judged with fixed "
           f"thresholds: curves *agree* when they differ by at most {100 * AGREE:g} % of the peak (a line width on "
           f"the paper's plots), are *clearly different* from {100 * CLEAR:g} %; a modal solution is *converged* "
           f"when more modes change it by less than {CONVERGED:g} of the peak. Deformations are the tip's, in the "
           "frame turning with the hub (v transverse, positive in the direction of rotation; u axial).", "",
           f"Verdicts: {counts['holds']} hold, {counts['partly holds']} partly hold, {counts['does not hold']} do not "
           f"hold" + (f", {counts['not checked']} not checked" if counts["not checked"] else "") + ".", "",
           "Contents: " + ", ".join(f"[{n}](#{n})" for n in figs + tabs) + ", [closing note](#closing-note).", ""]
    for n in figs:
        out += [f'<a id="{n}"></a>', "", (d / f"{n}.md").read_text(encoding="utf-8"), ""]
    for n in tabs:
        text = (d / f"{n}.md").read_text(encoding="utf-8")
        text = "\n".join(("#" + line if line.startswith("#") else line) for line in text.splitlines())
        out += [f'<a id="{n}"></a>', "", text, "", f"Data: `{n}.csv`.", ""]
    out += ['<a id="closing-note"></a>', "", "## Closing note: every claim and our verdict", ""]
    if not claims:
        out += ["No study in this directory."]
    current = None
    for c in claims:
        if c["figure"] != current:
            current = c["figure"]
            out += ["", f"**{current.replace('fig', 'Fig. ').replace('table', 'Table ')}**", ""]
        out += [f"- *{c['statement']}* — **{c['verdict']}**. {c['evidence']}"]
    out += [""]
    return _text(d / "report.md", "\n".join(out))
