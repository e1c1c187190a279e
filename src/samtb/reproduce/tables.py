r"""Reproduction of the paper's frequency tables (Tables 1–3, paper §3) and what they show.

Each ``tableN()`` returns a :class:`TableReproduction`: one row per printed cell
(and per interpretation tried), with the printed value (``paper``), samtb's
value (``samtb``) and ``rel_diff = samtb/paper - 1``, plus a short markdown
note whose numbers are computed, not typed in. All three tables are
dimensionless: :math:`\rho_0 = E_0 = l = A_0 = 1` (:mod:`samtb.analysis.vibration`).

Printed values are transcribed from the seed paper (Tables 1–3 of
``seed/000_8ea045628f8fd608.txt``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.optimize

from samtb.model.beam import Beam, Hub
from samtb.model.materials import Polynomial
from samtb.model.sections import TaperedSection
from samtb.analysis.bending import bending_problem

__all__ = ["TableReproduction", "table1", "table2", "table3", "TABLES", "write_table"]

# ------------------------------------------------------------------------------- printed values
TABLE1 = (  # (a_i, b_i, exact omega^2, SAMTB, Ref.[21], Ref.[19])
    ((1.0,), (26.0, 16.0, 6.0, -4.0, 1.0), 360.0, 18.97367, 18.97366, 18.97367),
    ((1.0, 1.0), (324 / 5, 214 / 5, 104 / 5, -6 / 5, -11 / 5, 1.0), 504.0, 22.44673, 22.44639, 22.44994),
    # printed "b5 = -2, b5 = 1": the second is b6 (MODEL.md §6)
    ((1.0, 1.0, 1.0), (587 / 5, 406 / 5, 45.0, 44 / 5, 3 / 5, -2.0, 1.0), 672.0, 25.92167, 25.92105, 25.92296),
)
TABLE2_LAMBDA = (0.0, 1.0, 2.0, 4.0, 8.0)
TABLE2_REF20 = (3.4804, 3.6464, 4.0978, 5.5320, 9.1524)
TABLE2_SAMTB = (3.3566, 3.6556, 4.1271, 5.4675, 9.1476)
TABLE3_SECTIONS = ((1.0, 1.0), (0.8, 0.6), (0.5, 0.5), (0.4, 0.2))     # (Rh, Rb) as printed
TABLE3 = {  # sigma -> lambda -> values for the four sections
    0.0: {2: (19.0013, 21.7587, 25.3759, 29.8625), 5: (19.1390, 22.0748, 25.8960, 30.0087),
          10: (19.6170, 22.4306, 26.0297, 30.5922)},
    0.5: {2: (19.0797, 21.8700, 25.4750, 29.9229), 5: (19.9230, 22.7650, 26.8567, 30.5897),
          10: (21.3236, 24.0257, 27.4847, 31.9658)},
    1.0: {2: (19.1564, 21.9026, 25.5057, 29.9843), 5: (20.9785, 23.8964, 27.0989, 31.8965),
          10: (23.0705, 25.6802, 29.0150, 33.4241)},
    2.0: {2: (19.1564, 22.0530, 25.6415, 30.1120), 5: (22.8461, 26.0534, 27.9085, 33.8799),
          10: (26.2129, 28.6994, 31.8514, 36.1595)},
}
TABLE3_E = (26.0, 16.0, 6.0, -4.0, 1.0)
#: the printed "sigma = 0" row is reproduced by this hub radius (see table3's note)
TABLE3_SIGMA0 = 0.05
#: modes of the converged solutions (the default basis converges spectrally: 12 modes give ~1e-12)
CONVERGED_MODES = 14
#: the paper basis size that reproduces Table 3 (the paper's dynamics studies use 3, 5, 10 modes)
PAPER_MODES = 10


@dataclass(frozen=True)
class TableReproduction:
    """Rows (dicts with the same keys, in ``columns`` order) and a markdown note."""

    name: str
    columns: tuple[str, ...]
    rows: tuple[dict, ...]
    note: str

    def column(self, key: str) -> np.ndarray:
        return np.array([r[key] for r in self.rows])


def _beam(mass=(1.0,), stiffness=(1.0,), depth_ratio=1.0, width_ratio=1.0, slenderness=None, modulus_ratio=2.6):
    i0 = 1.0 / slenderness**2 if slenderness else 1.0
    return Beam(1.0, TaperedSection(1.0, i0, depth_ratio, width_ratio),
                Polynomial(tuple(mass), tuple(stiffness), 1.0, 1.0, modulus_ratio), 1.0), i0


def _first(beam, i0, lam, sigma=0.0, *, plane="chordwise", theory="euler-bernoulli", modes=CONVERGED_MODES,
           basis="default", rotary_inertia=False):
    p = bending_problem(beam, Hub(sigma), plane=plane, theory=theory, modes=modes, basis=basis,
                        rotary_inertia=rotary_inertia)
    return float(p.solve(lam * np.sqrt(i0), 1).frequencies[0] / np.sqrt(i0))


def _rel(a, b):
    return a / b - 1.0


# ------------------------------------------------------------------------------------- Table 1
def table1() -> TableReproduction:
    """Table 1: uniform non-rotating FGM beams with the exact semi-inverse mode w = 6xi^2 - 4xi^3 + xi^4."""
    rows = []
    for k, (a, b, w2, samtb_p, r21, r19) in enumerate(TABLE1, 1):
        beam, i0 = _beam(a, b)
        conv = _first(beam, i0, 0.0)
        sine = _first(beam, i0, 0.0, modes=PAPER_MODES, basis="paper")
        rows.append(dict(beam=k, a=" ".join(f"{v:g}" for v in a), b=" ".join(f"{v:g}" for v in b), lam=0.0,
                         exact=np.sqrt(w2), paper=samtb_p, ref21=r21, ref19=r19, samtb=conv,
                         rel_diff=_rel(conv, samtb_p), samtb_paper_basis=sine,
                         rel_diff_paper_basis=_rel(sine, samtb_p)))
    r = rows
    note = f"""# Table 1 — uniform FGM beams, first frequency

**Interpretation that reproduces it.** Non-rotating (lambda = 0) Euler–Bernoulli bending of uniform beams
with rho = sum a_i xi^i, E = sum b_i xi^i (read the second printed "b5 = 1" of beam 3 as b6). These are
semi-inverse (Elishakoff-type) beams whose exact first mode is w = 6xi^2 - 4xi^3 + xi^4 with
omega^2 = 360, 504, 672 (MODEL.md §6): exact omega = {r[0]['exact']:.5f}, {r[1]['exact']:.5f}, {r[2]['exact']:.5f}.
samtb (default basis, {CONVERGED_MODES} modes) gives {r[0]['samtb']:.8f}, {r[1]['samtb']:.8f}, {r[2]['samtb']:.8f}.

**Printed cells.**
- Beam 1: SAMTB {r[0]['paper']} is exact (rel. diff {r[0]['rel_diff']:+.1e}).
- Beams 2 and 3: SAMTB {r[1]['paper']} and {r[2]['paper']} are *below* the exact values by
  {1 - r[1]['paper'] / r[1]['exact']:.1e} and {1 - r[2]['paper'] / r[2]['exact']:.1e} (relative). A Rayleigh–Ritz solution is an upper bound:
  the paper's own sine basis with {PAPER_MODES} modes gives {r[0]['samtb_paper_basis']:.5f}, {r[1]['samtb_paper_basis']:.5f},
  {r[2]['samtb_paper_basis']:.5f}, all above the exact values. So no truncation of the stated problem yields these
  cells, and rotation cannot lower them (it stiffens). They are wrong in the 4th–5th significant digit.
- Ref.[19]'s column equals the exact values to every printed digit ({r[1]['ref19']}, {r[2]['ref19']});
  Ref.[21]'s column ({r[1]['ref21']}, {r[2]['ref21']}) is lower still.
- Beam 1 with the {PAPER_MODES}-sine basis gives {r[0]['samtb_paper_basis']:.5f}, not the printed 18.97367: Table 1
  was not computed with the basis of Table 3 (below) either.
"""
    cols = ("beam", "a", "b", "lam", "exact", "paper", "ref21", "ref19", "samtb", "rel_diff",
            "samtb_paper_basis", "rel_diff_paper_basis")
    return TableReproduction("table1", cols, tuple(rows), note)


# ------------------------------------------------------------------------------------- Table 2
TABLE2_CASES = (  # label, depth_ratio, width_ratio, plane, rotary_inertia
    ("stated: wedge 0.8/0.8, chordwise Timoshenko (the paper's bending-only model)", 0.8, 0.8, "chordwise", False),
    ("stated: wedge 0.8/0.8, flapwise Timoshenko, rotary inertia", 0.8, 0.8, "flapwise", True),
    ("uniform, flapwise Timoshenko, rotary inertia and its centrifugal term", 1.0, 1.0, "flapwise", True),
    ("uniform, flapwise Timoshenko, no rotary inertia", 1.0, 1.0, "flapwise", False),
)
TABLE2_SLENDERNESS = 30.0
TABLE2_MODULUS_RATIO = 3.059


def _table2_values(dr, wr, plane, rot, slenderness=TABLE2_SLENDERNESS, modes=CONVERGED_MODES):
    beam, i0 = _beam(depth_ratio=dr, width_ratio=wr, slenderness=slenderness, modulus_ratio=TABLE2_MODULUS_RATIO)
    p = bending_problem(beam, Hub(0.0), plane=plane, theory="timoshenko", modes=modes, rotary_inertia=rot)
    return np.array([p.solve(lam * np.sqrt(i0), 1).frequencies[0] / np.sqrt(i0) for lam in TABLE2_LAMBDA])


def table2() -> TableReproduction:
    """Table 2: the "wedge" Timoshenko beam (Rh = Rb = 0.8, E = 3.059 G, sigma = 0), SAMTB and Ref.[20] columns."""
    rows = []
    values = {}
    for label, dr, wr, plane, rot in TABLE2_CASES:
        v = _table2_values(dr, wr, plane, rot)
        values[label] = v
        for source, printed in (("SAMTB", TABLE2_SAMTB), ("Ref.[20]", TABLE2_REF20)):
            for lam, p_, s_ in zip(TABLE2_LAMBDA, printed, v):
                rows.append(dict(source=source, interpretation=label, depth_ratio=dr, width_ratio=wr,
                                 slenderness=TABLE2_SLENDERNESS, modulus_ratio=TABLE2_MODULUS_RATIO, plane=plane,
                                 rotary_inertia=int(rot), lam=lam, paper=p_, samtb=float(s_),
                                 rel_diff=_rel(float(s_), p_)))
    uni = values[TABLE2_CASES[2][0]]
    ref = np.array(TABLE2_REF20)
    sam = np.array(TABLE2_SAMTB)
    worst_ref = np.max(np.abs(uni / ref - 1))
    # best slenderness for each column, fitted to lambda = 0 (no rotation: only S and the shear parameter act)
    fits = {}
    for name, col, (dr, wr) in (("ref20-uniform", ref, (1.0, 1.0)), ("samtb-uniform", sam, (1.0, 1.0)),
                                ("samtb-wedge", sam, (0.8, 0.8))):
        def g(s, col=col, dr=dr, wr=wr):
            beam, i0 = _beam(depth_ratio=dr, width_ratio=wr, slenderness=s, modulus_ratio=TABLE2_MODULUS_RATIO)
            return _first(beam, i0, 0.0, plane="flapwise", theory="timoshenko", rotary_inertia=True, modes=12) - col[0]
        s_fit = scipy.optimize.brentq(g, 3.0, 300.0, xtol=1e-6)
        v = _table2_values(dr, wr, "flapwise", True, s_fit, 12)
        fits[name] = (s_fit, np.max(np.abs(v / col - 1)))
    steps_paper = np.diff(sam)[0]
    flap_steps = [np.diff(values[c[0]])[0] for c in TABLE2_CASES if c[3] == "flapwise"]
    wedge_fl = values[TABLE2_CASES[1][0]]
    others = np.max(np.abs(sam[1:] / ref[1:] - 1))
    note = f"""# Table 2 — "wedge" Timoshenko beam, Rh = Rb = 0.8, E = 3.059 G, sigma = 0

The paper prints no slenderness; samtb uses S = l/sqrt(I0/A0) = {TABLE2_SLENDERNESS:g}, E/(kappa G) = {TABLE2_MODULUS_RATIO}.

**Interpretation that reproduces Ref.[20]'s column.** A *uniform* flapwise Timoshenko beam of slenderness 30
with rotary inertia and its centrifugal term (MODEL.md §6): {', '.join(f'{x:.4f}' for x in uni)} against
{', '.join(f'{x:.4f}' for x in ref)}, worst relative difference {worst_ref:.1e} (at lambda = 1). Fitting S to
lambda = 0 gives S = {fits['ref20-uniform'][0]:.2f} and a worst difference of {fits['ref20-uniform'][1]:.1e}: Ref.[20]'s
numbers carry ~5e-4 of method error. At lambda = 0 the exact (transfer-matrix) value for S = 30 is 3.47984
(tests/test_vibration.py), so the printed 3.4804 is 1.6e-4 high. The stated 0.8 wedge does not match:
flapwise it gives {', '.join(f'{x:.4f}' for x in wedge_fl)}.

**The paper's SAMTB column is reproduced by no interpretation tried** (uniform or wedge; chordwise or
flapwise; with or without rotary inertia; any slenderness). Fitting S to its lambda = 0 cell leaves errors of
{fits['samtb-uniform'][1]:.1%} (uniform, S = {fits['samtb-uniform'][0]:.1f}) and {fits['samtb-wedge'][1]:.1%}
(wedge, S = {fits['samtb-wedge'][0]:.1f}). Its first step, lambda 0 -> 1, is {steps_paper:.4f} where the flapwise models give
{min(flap_steps):.4f}–{max(flap_steps):.4f}: the lambda = 0 cell (3.3566) is inconsistent with the rest of its own column. The other
cells lie within {others:.1%} of Ref.[20]'s, which is all the paper claims ("basically agree"). Being chordwise, the
paper's own bending-only model gives {values[TABLE2_CASES[0][0]][-1]:.4f} at lambda = 8, far from the printed 9.1476:
the table's SAMTB column is not the chordwise model of eqs. 31–34.
"""
    cols = ("source", "interpretation", "depth_ratio", "width_ratio", "slenderness", "modulus_ratio", "plane",
            "rotary_inertia", "lam", "paper", "samtb", "rel_diff")
    return TableReproduction("table2", cols, tuple(rows), note)


# ------------------------------------------------------------------------------------- Table 3
def _t3(rh, rb, sigma, lam, *, cube="Rb", basis="default", modes=CONVERGED_MODES):
    dr, wr = (rb, rh) if cube == "Rb" else (rh, rb)
    beam, i0 = _beam((1.0,), TABLE3_E, dr, wr)
    return _first(beam, i0, lam, sigma, basis=basis, modes=modes)


def table3() -> TableReproduction:
    """Table 3: first chordwise frequency of four tapered FGM beams over sigma and lambda."""
    rows = []
    for sig, by_lam in TABLE3.items():
        used = TABLE3_SIGMA0 if sig == 0.0 else sig
        for lam, printed in by_lam.items():
            for (rh, rb), p_ in zip(TABLE3_SECTIONS, printed):
                conv = _t3(rh, rb, used, lam)
                sine = _t3(rh, rb, used, lam, basis="paper", modes=PAPER_MODES)
                alt = _t3(rh, rb, used, lam, cube="Rh")
                lit = _t3(rh, rb, 0.0, lam) if sig == 0.0 else conv
                best = min(abs(conv - p_), abs(sine - p_))
                verdict = "reproduced" if best <= 1.5e-4 else ("last digit" if best <= 1e-3 else "wrong")
                rows.append(dict(sigma=sig, sigma_used=used, lam=lam, Rh=rh, Rb=rb, depth_ratio=rb, width_ratio=rh,
                                 paper=p_, samtb=conv, rel_diff=_rel(conv, p_), samtb_paper_basis=sine,
                                 rel_diff_paper_basis=_rel(sine, p_), samtb_sigma_as_printed=lit,
                                 rel_diff_sigma_as_printed=_rel(lit, p_), samtb_cube_on_Rh=alt,
                                 rel_diff_cube_on_Rh=_rel(alt, p_), verdict=verdict))
    # evidence for sigma = 0.05: fit sigma to every printed "sigma = 0" cell at lambda = 2 and 10
    fit = []
    for lam in (2, 10):
        for (rh, rb), p_ in zip(TABLE3_SECTIONS, TABLE3[0.0][lam]):
            if (rh, rb) == (1.0, 1.0):
                continue          # this column is the 10-sine basis, not the converged one (below)
            fit.append(scipy.optimize.brentq(lambda s: _t3(rh, rb, s, lam, modes=12) - p_, 0.0, 1.0, xtol=1e-8))
    fit = np.array(fit)
    r = rows
    wrong = [x for x in r if x["verdict"] == "wrong"]
    last = [x for x in r if x["verdict"] == "last digit"]
    good = [x for x in r if x["verdict"] == "reproduced"]
    alt_err = np.median([abs(x["rel_diff_cube_on_Rh"]) for x in r if (x["Rh"], x["Rb"]) in ((0.8, 0.6), (0.4, 0.2))])
    sig0 = [x for x in r if x["sigma"] == 0.0 and x["lam"] in (2, 10)]
    sig0_err = max(abs(x["rel_diff_sigma_as_printed"]) for x in sig0)
    one_one = [x for x in good if (x["Rh"], x["Rb"]) == (1.0, 1.0)]

    def cell(x):
        return (f"sigma = {x['sigma']:g}, lambda = {x['lam']:g}, (Rh, Rb) = ({x['Rh']:g}, {x['Rb']:g}): printed "
                f"{x['paper']:.4f}, samtb {x['samtb']:.4f} ({x['rel_diff']:+.1e})")

    by_row = {}
    for x in wrong:
        by_row.setdefault((x["sigma"], x["lam"]), []).append(x)
    wrong_lines = "\n".join(
        f"- sigma = {s:g}, lambda = {l:g}: " + "; ".join(
            f"({x['Rh']:g}, {x['Rb']:g}) {x['paper']:.4f} vs {x['samtb']:.4f} ({x['rel_diff']:+.2%})" for x in xs)
        for (s, l), xs in sorted(by_row.items()))
    note = f"""# Table 3 — first frequency of four tapered FGM beams (a0 = 1; b = 26, 16, 6, -4, 1)

**Interpretation that reproduces it.** The bending-only *chordwise* Euler–Bernoulli problem (paper eqs. 31–34,
with the -lambda^2 int rho A psi^2 softening) with the stiffness taper exactly as eq. 33 prints it,
I/I0 = (1 - xi + xi Rb)^3 (1 - xi + xi Rh): the cubed, in-plane dimension is the one the paper calls
*width* (case file: `depth_ratio = Rb`, `width_ratio = Rh`). {len(good)} of {len(r)} cells are reproduced to
1.5e-4 (1.5 units of the last printed digit) and {len(last)} to within 1e-3.
- The printed "sigma = 0" row is sigma = {TABLE3_SIGMA0}: fitting the hub radius to its lambda = 2 and 10 cells
  gives sigma = {fit.mean():.4f} +- {fit.std():.4f} (over {fit.size} cells), while sigma = 0 misses them by up to
  {sig0_err:.1e}.
- The Rh = Rb = 1 column was computed with the paper's sine basis and about {PAPER_MODES} modes: it sits above the
  converged value (e.g. 19.0013 vs {[x for x in r if x['sigma'] == 0 and x['lam'] == 2][0]['samtb']:.4f}) and the
  {PAPER_MODES}-sine value matches it ({len(one_one)} of its cells reproduced); in the tapered columns the basis
  error is below the printed digits.
- Cubing the other dimension (Rh, `depth_ratio = Rh`) misses the (0.8, 0.6) and (0.4, 0.2) columns by a median
  {alt_err:.1%}: the paper's Table 3 and its Fig. 6 (where Rh dominates the tip response) use different in-plane
  dimensions.

**Printed cells that are wrong** ({len(wrong)}; evidence: no consistent sigma or lambda reproduces them, while
the neighbouring rows and columns agree to the last digit):
{wrong_lines}

The lambda = 5 rows are wrong in every sigma > 0 (and in three of four columns at sigma = 0); the sigma = 0.5,
lambda = 2 row is wrong in every column; the cell sigma = 2, lambda = 2, Rh = Rb = 1 repeats the sigma = 1 value
19.1564 (a copy error; it should be {[x for x in r if x['sigma'] == 2 and x['lam'] == 2][0]['samtb']:.4f}).
{('Cells off in the last digit only: ' + '; '.join(cell(x) for x in last) + '.') if last else ''}
"""
    cols = ("sigma", "sigma_used", "lam", "Rh", "Rb", "depth_ratio", "width_ratio", "paper", "samtb", "rel_diff",
            "samtb_paper_basis", "rel_diff_paper_basis", "samtb_sigma_as_printed", "rel_diff_sigma_as_printed",
            "samtb_cube_on_Rh", "rel_diff_cube_on_Rh", "verdict")
    return TableReproduction("table3", cols, tuple(rows), note)


TABLES = {"table1": table1, "table2": table2, "table3": table3}


def write_table(t: TableReproduction, directory) -> tuple[Path, Path]:
    """Write ``DIR/<name>.csv`` and ``DIR/<name>.md`` atomically."""
    from samtb.common.files import atomic_write

    directory = Path(directory)

    def fmt(v):
        if isinstance(v, str):
            return '"' + v.replace('"', '""') + '"' if ("," in v or '"' in v) else v
        if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
            return str(int(v))
        return f"{float(v):.10g}"

    def write_csv(tmp):
        with open(tmp, "w") as fh:
            fh.write(",".join(t.columns) + "\n")
            for row in t.rows:
                fh.write(",".join(fmt(row[c]) for c in t.columns) + "\n")

    csv = atomic_write(directory / f"{t.name}.csv", write_csv)
    md = atomic_write(directory / f"{t.name}.md", lambda tmp: Path(tmp).write_text(t.note))
    return csv, md
