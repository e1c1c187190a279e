r"""Reproduction of the paper's frequency tables (Tables 1–3, paper §3) and what they show.

Each ``tableN()`` returns a :class:`TableReproduction`: one row per printed cell
(and per interpretation tried), with the printed value (``paper``), samtb's
value (``samtb``) and ``rel_diff = samtb/paper - 1``, plus a short markdown
note whose numbers are computed, not typed in. All three tables are
dimensionless: :math:`\rho_0 = E_0 = l = A_0 = 1` (:mod:`samtb.analysis.vibration`).

Printed values are transcribed from Tables 1–3 of the paper, *Dynamic modeling and simulation of
rotating FGM tapered beams with shear effect* (docs/model.md §6).

The words of the report (claims, evidence, notes, captions) are templates in ``claims/table1.toml``
… ``claims/table3.toml`` (:mod:`samtb.reproduce.texts`), filled with the numbers computed here.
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
from samtb.common.files import atomic_write, write_csv
from samtb.reproduce.texts import texts

__all__ = ["TableReproduction", "table1", "table2", "table3", "TABLES", "write_table"]

# ------------------------------------------------------------------------------- printed values
TABLE1 = (  # (a_i, b_i, exact omega^2, SAMTB, Ref.[21], Ref.[19])
    ((1.0,), (26.0, 16.0, 6.0, -4.0, 1.0), 360.0, 18.97367, 18.97366, 18.97367),
    ((1.0, 1.0), (324 / 5, 214 / 5, 104 / 5, -6 / 5, -11 / 5, 1.0), 504.0, 22.44673, 22.44639, 22.44994),
    # printed "b5 = -2, b5 = 1": the second is b6 (docs/model.md §6)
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
    note = texts("table1").fill("note", rows=rows, converged_modes=CONVERGED_MODES, paper_modes=PAPER_MODES,
                                below_2=1 - rows[1]["paper"] / rows[1]["exact"],
                                below_3=1 - rows[2]["paper"] / rows[2]["exact"])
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
    note = texts("table2").fill(
        "note", slenderness=TABLE2_SLENDERNESS, modulus_ratio=TABLE2_MODULUS_RATIO, worst_reference=worst_ref,
        uniform=", ".join(f"{x:.4f}" for x in uni), reference=", ".join(f"{x:.4f}" for x in ref),
        wedge_flapwise=", ".join(f"{x:.4f}" for x in wedge_fl),
        fit_reference=fits["ref20-uniform"][0], fit_reference_error=fits["ref20-uniform"][1],
        fit_uniform=fits["samtb-uniform"][0], fit_uniform_error=fits["samtb-uniform"][1],
        fit_wedge=fits["samtb-wedge"][0], fit_wedge_error=fits["samtb-wedge"][1], first_step=steps_paper,
        flapwise_step_min=min(flap_steps), flapwise_step_max=max(flap_steps), others=others,
        chordwise_at_8=values[TABLE2_CASES[0][0]][-1])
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

    text = texts("table3")
    by_row = {}
    for x in wrong:
        by_row.setdefault((x["sigma"], x["lam"]), []).append(x)
    wrong_lines = "\n".join(
        text.fill("wrong_row", sigma=sigma, lam=lam, cells="; ".join(text.fill("wrong_cell", **x) for x in xs))
        for (sigma, lam), xs in sorted(by_row.items()))
    last_digit_cells = (text.fill("last_digit_cells", cells="; ".join(text.fill("cell", **x) for x in last))
                        if last else "")
    note = text.fill(
        "note", reproduced=len(good), cells=len(r), last_digit=len(last), sigma0=TABLE3_SIGMA0, fit_mean=fit.mean(),
        fit_std=fit.std(), fit_cells=fit.size, sigma0_error=sig0_err, paper_modes=PAPER_MODES,
        uniform_converged=[x for x in r if x["sigma"] == 0 and x["lam"] == 2][0]["samtb"],
        uniform_reproduced=len(one_one), cube_on_rh_error=alt_err, wrong=len(wrong), wrong_lines=wrong_lines,
        copy_error_converged=[x for x in r if x["sigma"] == 2 and x["lam"] == 2][0]["samtb"],
        last_digit_cells=last_digit_cells)
    cols = ("sigma", "sigma_used", "lam", "Rh", "Rb", "depth_ratio", "width_ratio", "paper", "samtb", "rel_diff",
            "samtb_paper_basis", "rel_diff_paper_basis", "samtb_sigma_as_printed", "rel_diff_sigma_as_printed",
            "samtb_cube_on_Rh", "rel_diff_cube_on_Rh", "verdict")
    return TableReproduction("table3", cols, tuple(rows), note)


TABLES = {"table1": table1, "table2": table2, "table3": table3}


def write_table(t: TableReproduction, directory) -> tuple[Path, Path]:
    """Write ``DIR/<name>.csv`` (:func:`samtb.common.files.write_csv`) and ``DIR/<name>.md``, atomically."""
    directory = Path(directory)
    csv = write_csv(directory / f"{t.name}.csv", t.columns, ([row[c] for c in t.columns] for row in t.rows))
    md = atomic_write(directory / f"{t.name}.md", lambda tmp: Path(tmp).write_text(t.note, encoding="utf-8"))
    return csv, md
