r"""Figs. 5–9 of the paper: the spin-up of the axially graded (FGM) wedge.

Common setting (paper §2.1–2.2): l = 4 m, aluminium (ρa = 2027 kg/m³ as printed,
Ea = 70 GPa) and ceramic (ρz = 5700 kg/m³, Ez = 200 GPa), ν = 0.3, κ = 5/6,
the power law of eq. 24, taper Rb = 0.2, Rh = 0.4 (Fig. 4), hub radius 0, and
the spin-up of eq. 25 (ω0 = 6 rad/s, T = 15 s), 0–30 s.

What the paper leaves out, and what we take (each is stated in the report):

* **Which dimension is in the plane of bending** (cubed in I). Fig. 6 is run
  both ways; every other figure takes the paper's Rh (height) as the in-plane
  depth (:data:`IN_PLANE`): the reading of its word "height" and the one under
  which Fig. 6's Rh trend holds (:func:`fig6` shows that no reading supports
  all of Fig. 6's claim).
* **Fig. 5's (and 6's, 7's) gradient law and index.** Eq. 24 is printed in the
  paragraph that defines Fig. 5's beam and puts ceramic at the root (the
  paper's later "case 2"); with no index given we take N = 1, the linear law,
  the middle of Fig. 9's range (:data:`FIG5_CASE`, :data:`FIG5_INDEX`). The
  sensitivity of Fig. 5's claim to case, index, in-plane dimension and speed is
  computed.
* **Fig. 5's motion**: eq. 25 (the only motion the paper gives for the wedge).
* **Fig. 6's ratios**: (a) Rb = 0.2 with Rh ∈ {0.2, 0.4, 0.6, 0.8, 1}; (b) Rh = 0.4
  with Rb ∈ {0.2, …, 1}: from the base wedge to a uniform dimension.
* **Fig. 8's index**: N = 1, as Fig. 5; sensitivity to N and to ρa = 2700 kg/m³ computed.
* **Fig. 9's section**: section (1), the one of Figs. 6 and 7.

The words of the report (claims, evidence, notes, captions) are templates in ``claims/fgm.toml`` and
``claims/fig5.toml`` … ``claims/fig9.toml`` (:mod:`samtb.reproduce.texts`), filled with the numbers
computed here.
"""

from __future__ import annotations

import math

import numpy as np

from samtb.model.beam import Hub
from samtb.model.equations import ModelOptions
from samtb.model.materials import Homogeneous
from samtb.model.motion import SpinUp
from samtb.reproduce.common import (
    AGREE, CLEAR, Claim, Panel, Recorder, RunSpec, Study, StudyOptions, Table, crosscheck_table, exudyn_crosscheck,
    fmt, max_rel_diff, wedge_beam,
)
from samtb.reproduce.texts import texts

__all__ = ["fig5", "fig6", "fig7", "fig8", "fig9", "SECTIONS_FIG5", "SECTIONS_FIG8", "FIG5_CASE", "FIG5_INDEX",
           "IN_PLANE", "MODES", "OMEGA", "RAMP_TIME", "DURATION", "RATIOS", "INDICES"]

OMEGA = 6.0
RAMP_TIME = 15.0
DURATION = 30.0
#: modes per field (default basis); converged to < 1e-4 of the peak on these wedges (checked in fig5): at least
#: the automatic choice (docs/model.md §8.5, accuracy 1e-4) of every wedge, motion and model the FGM figures run
#: (4 to 8 modes; tests/reproduce/test_reproduce_converged.py), so one size serves every figure (issue 14 item 4)
MODES = 8
SECTIONS_FIG5 = {1: (4.601e-4, 2.031e-7), 2: (3.255e-3, 2.768e-5)}
SECTIONS_FIG8 = {1: (4.601e-4, 2.031e-7), 2: (3.225e-4, 1.873e-7), 3: (2.103e-4, 1.030e-7), 4: (1.313e-4, 8.376e-8)}
RH, RB = 0.4, 0.2
FIG5_CASE = 2
FIG5_INDEX = 1.0
IN_PLANE = "Rh"
RATIOS = (0.2, 0.4, 0.6, 0.8, 1.0)
INDICES = (0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
FIG9_CROSSCHECK_INDEX = 2.0


def _case_text(case: int) -> str:
    """The name of gradient case 1 or 2 of eq. 24."""
    return texts("fgm").template("case")[str(case)]


def _motion():
    return SpinUp(OMEGA, RAMP_TIME)


def _common_parameters(options: StudyOptions) -> list[str]:
    """The parameter bullets every FGM figure shares: materials, law, taper, motion, basis."""
    return texts("fgm").fill_all("common.parameters", omega=OMEGA, ramp_time=RAMP_TIME, duration=DURATION,
                                 step=options.step, modes=MODES)


def _spec(key, label, area, inertia, *, theory="timoshenko", modes=MODES, basis="default", rotary=False,
          rh=RH, rb=RB, in_plane=IN_PLANE, case=FIG5_CASE, index=FIG5_INDEX, omega=OMEGA, aluminium=None,
          **params) -> RunSpec:
    kw = {} if aluminium is None else {"aluminium": aluminium}
    beam = wedge_beam(area, inertia, rh=rh, rb=rb, in_plane=in_plane, case=case, index=index, **kw)
    p = {"A0": area, "I0": inertia, "Rh": rh, "Rb": rb, "in_plane": in_plane, "case": case, "N": index,
         "omega0": omega}
    p.update(params)
    return RunSpec(key, label, beam, ModelOptions(theory=theory, modes=modes, basis=basis, rotary_inertia=rotary),
                   SpinUp(omega, RAMP_TIME), DURATION, params=p)


def _verdict(ok_count: int, total: int) -> str:
    return "holds" if ok_count == total else ("partly holds" if ok_count else "does not hold")


# ============================================================================================ Fig. 5
def fig5(options: StudyOptions = StudyOptions(), progress=None) -> Study:
    r"""Fig. 5: shear effect, SAMTB vs the Euler–Bernoulli slope-angle model of ref. [21], root sections (1), (2).

    The shear effect is :math:`\max_t|v_\mathrm{SAMTB} - v_\mathrm{EB}| / \max_t|v_\mathrm{SAMTB}|`.
    Claims: "basically equal" for section (1) (≤ :data:`AGREE`), "clearly different" for the deep
    section (2) (≥ :data:`CLEAR`). Cross-check of section (2) with rotary inertia against Exudyn.
    """
    text = texts("fig5")
    study = Study(name="fig5", **text.header(
        _common_parameters(options), case_text=_case_text(FIG5_CASE), index=FIG5_INDEX, in_plane=IN_PLANE,
        depth_ratio=RH if IN_PLANE == "Rh" else RB), layout=(1, 2))
    rec = Recorder(study, options, progress)
    for s, (a, i) in SECTIONS_FIG5.items():
        rec.run(_spec(f"samtb_s{s}", f"SAMTB, section ({s})", a, i, section=s))
        rec.run(_spec(f"eb_s{s}", f"Euler–Bernoulli (ref. [21]), section ({s})", a, i, theory="euler-bernoulli",
                      section=s))
        study.panels.append(Panel(
            text.fill("panels.section", letter="ab"[s - 1], section=s, area=a, inertia=i), (f"samtb_s{s}", f"eb_s{s}"),
            styles={f"samtb_s{s}": dict(color="C0", lw=1.6, label="SAMTB (with shear)"),
                    f"eb_s{s}": dict(color="C1", lw=1.2, ls="--", label="Euler–Bernoulli slope angle, ref. [21]")}))
    effect = {s: max_rel_diff(study.curves[f"eb_s{s}"], study.curves[f"samtb_s{s}"]) for s in SECTIONS_FIG5}
    conv = {}
    if options.sensitivity:
        for s, (a, i) in SECTIONS_FIG5.items():
            c = rec.run(_spec(f"samtb_s{s}_12", f"SAMTB, section ({s}), 12 modes", a, i, modes=12, section=s))
            conv[s] = max_rel_diff(study.curves[f"samtb_s{s}"], c)
            del study.curves[c.key]

    # ------------------------------------------------------------- sensitivity of the shear effect
    sens_rows = []
    if options.sensitivity:
        variants = [dict(case=1, index=0.5), dict(case=1, index=1.0), dict(case=1, index=2.0),
                    dict(case=2, index=0.5), dict(case=2, index=2.0), dict(in_plane="Rb"), dict(omega=12.0)]
        for v in variants:
            row = {"case": v.get("case", FIG5_CASE), "N": v.get("index", FIG5_INDEX),
                   "in_plane": v.get("in_plane", IN_PLANE), "omega0": v.get("omega", OMEGA)}
            for s, (a, i) in SECTIONS_FIG5.items():
                tag = "_".join(f"{k}{val:g}" if not isinstance(val, str) else f"{k}{val}" for k, val in v.items())
                t = rec.run(_spec(f"sens_t_{tag}_s{s}", f"SAMTB {tag} section ({s})", a, i, section=s, **v))
                e = rec.run(_spec(f"sens_eb_{tag}_s{s}", f"EB {tag} section ({s})", a, i, theory="euler-bernoulli",
                                  section=s, **v))
                row[f"peak_v_s{s}"] = t.peak_v
                row[f"shear_effect_s{s}"] = max_rel_diff(e, t)
                del study.curves[t.key], study.curves[e.key]
            sens_rows.append(row)
        base = {"case": FIG5_CASE, "N": FIG5_INDEX, "in_plane": IN_PLANE, "omega0": OMEGA}
        for s in SECTIONS_FIG5:
            base[f"peak_v_s{s}"] = study.curves[f"samtb_s{s}"].peak_v
            base[f"shear_effect_s{s}"] = effect[s]
        sens_rows.insert(0, base)

    # ----------------------------------------------------------------------- Exudyn, section (2)
    checks, eb_vs_exudyn = [], math.nan
    if options.exudyn:
        a, i = SECTIONS_FIG5[2]
        ref = rec.run(_spec("samtb_ri_s2", "SAMTB + rotary inertia, section (2)", a, i, rotary=True, section=2))
        ebr = rec.run(_spec("eb_ri_s2", "Euler–Bernoulli + rotary inertia, section (2)", a, i, rotary=True,
                            theory="euler-bernoulli", section=2))
        chk = exudyn_crosscheck(rec, ref, "exudyn_s2", "Fig. 5, section (2)", wedge_beam(a, i, rh=RH, rb=RB,
                                in_plane=IN_PLANE, case=FIG5_CASE, index=FIG5_INDEX), Hub(), _motion(), DURATION,
                                tolerance=1e-3)
        checks.append(chk)
        if chk is not None:
            ex = study.curves["exudyn_s2"]
            from samtb.analysis.crosscheck import compare

            eb_vs_exudyn = compare(ebr.t, ebr.v_tip, ex.t, ex.v_tip)["rel_max"]
            p = study.panels[1]
            study.panels[1] = Panel(p.title, p.curves + ("exudyn_s2",), styles={**p.styles, "exudyn_s2": dict(
                color="k", lw=0, marker="o", ms=2.5, markevery=0.03, label="Exudyn GE beam (rotary inertia)")})

    rows = [{"section": s, "A0": SECTIONS_FIG5[s][0], "I0": SECTIONS_FIG5[s][1],
             "slenderness": 4.0 / math.sqrt(SECTIONS_FIG5[s][1] / SECTIONS_FIG5[s][0]),
             "samtb_peak_v": study.curves[f"samtb_s{s}"].peak_v, "eb_peak_v": study.curves[f"eb_s{s}"].peak_v,
             "shear_effect": effect[s], "modes_8_vs_12": conv.get(s, math.nan)} for s in SECTIONS_FIG5]
    study.tables.append(Table(text.fill("tables.shear.title"), tuple(rows[0]), tuple(rows),
                              text.fill("tables.shear.note")))
    if sens_rows:
        study.tables.append(Table(text.fill("tables.sensitivity.title"), tuple(sens_rows[0]), tuple(sens_rows),
                                  text.fill("tables.sensitivity.note")))
    if any(c is not None for c in checks):
        study.tables.append(crosscheck_table(checks))

    def sensitivity(key, column):
        """The range of the shear effect over the sensitivity variants (empty without them)."""
        if not sens_rows:
            return ""
        values = [r[column] for r in sens_rows]
        return text.fill(key, low=min(values), high=max(values))

    claim = "claims.small_section"
    study.claims.append(Claim(
        "fig5", text.fill(f"{claim}.statement"), "holds" if effect[1] <= AGREE else "does not hold",
        text.fill(f"{claim}.evidence", effect=effect[1], peak_mm=study.curves["samtb_s1"].peak_v * 1e3, agree=AGREE,
                  sensitivity=sensitivity(f"{claim}.sensitivity", "shear_effect_s1")),
        {"shear_effect_s1": effect[1]}))
    e2 = effect[2]
    verdict2 = "holds" if e2 >= CLEAR else ("partly holds" if e2 > AGREE else "does not hold")
    # 3EI/(kappa G A l^2) of the root section (2), E/G = 2.6, kappa = 5/6, l = 4 m
    flexibility = 3 * 2.6 / (5 / 6) * SECTIONS_FIG5[2][1] / SECTIONS_FIG5[2][0] / 16.0
    claim = "claims.deep_section"
    study.claims.append(Claim(
        "fig5", text.fill(f"{claim}.statement"), verdict2,
        text.fill(f"{claim}.evidence", effect=e2, peak_mm=study.curves["samtb_s2"].peak_v * 1e3,
                  times=e2 / effect[1], clear=CLEAR, flexibility=flexibility,
                  relation=text.fill(f"{claim}.at_least" if e2 >= CLEAR else f"{claim}.below"),
                  invisible="" if e2 > AGREE else text.fill(f"{claim}.invisible", agree=AGREE),
                  sensitivity=sensitivity(f"{claim}.sensitivity", "shear_effect_s2")),
        {"shear_effect_s2": e2}))
    valid = [c for c in checks if c is not None]
    if valid:
        c = valid[0]
        study.claims.append(Claim(
            "fig5", text.fill("claims.validation.statement"),
            "holds" if c.rel_max < 0.2 * eb_vs_exudyn else "does not hold",
            text.fill("claims.validation.evidence", check=c, eb_vs_exudyn=eb_vs_exudyn),
            {"exudyn_vs_samtb": c.rel_max, "exudyn_vs_eb": eb_vs_exudyn}))
    return rec.finish()


# ============================================================================================ Fig. 6
def _monotone(values, strict=True) -> bool:
    d = np.diff(np.asarray(values, float))
    return bool(np.all(d < 0)) if strict else bool(np.all(d <= 0))


def static_lag(beam, acceleration: float, points: int = 4001) -> float:
    r"""Static tip deflection [m] of the non-rotating Euler–Bernoulli cantilever under the Euler load ρA·a·s.

    :math:`v = \int_0^l (l - s) M(s)/EI(s)\,ds`, :math:`M(s) = a\int_s^l \rho A(\tau)\,\tau(\tau - s)\,d\tau`
    (hub radius 0), by the trapezoidal rule on ``points`` nodes: an independent, quasi-static estimate of the
    lag during a spin-up, used to explain the trends of Fig. 6.
    """
    from scipy.integrate import cumulative_trapezoid

    xi = np.linspace(0.0, 1.0, points)
    s = xi * beam.length
    p = beam.properties(xi)
    rev = lambda f: cumulative_trapezoid(f[::-1], -s[::-1], initial=0.0)[::-1]  # noqa: E731  int_s^l
    moment = acceleration * (rev(p.mass * s * s) - s * rev(p.mass * s))
    return float(np.trapezoid((beam.length - s) * moment / p.bending_stiffness, s))


def fig6(options: StudyOptions = StudyOptions(), progress=None) -> Study:
    r"""Fig. 6: (a) Rb = 0.2 fixed, Rh varied; (b) Rh = 0.4 fixed, Rb varied; run with each reading of the depth.

    Claim, split in three and judged per reading: (i) the peak tip deformation falls strictly as Rh grows;
    (ii) it does not rise as Rb grows and its relative range :math:`(\max - \min)/\max` is at most
    :data:`CLEAR`; (iii) the range over Rh exceeds the range over Rb.
    """
    a0, i0 = SECTIONS_FIG5[1]
    text = texts("fig6")
    study = Study(name="fig6", **text.header(
        _common_parameters(options), area=a0, inertia=i0, case_text=_case_text(FIG5_CASE), index=FIG5_INDEX,
        rh=RH, rb=RB, ratios=", ".join(f"{r:g}" for r in RATIOS)), layout=(2, 2))
    rec = Recorder(study, options, progress)
    peaks = {}
    for row, reading in enumerate(("Rh", "Rb")):
        for part, (fixed, varied) in enumerate((("Rb", "Rh"), ("Rh", "Rb"))):
            keys, styles = [], {}
            for j, r in enumerate(RATIOS):
                rh, rb = (r, RB) if varied == "Rh" else (RH, r)
                key = f"{reading}inplane_{part and 'b' or 'a'}_{varied}{r:g}"
                c = rec.run(_spec(key, f"{reading} in plane: Rh = {rh:g}, Rb = {rb:g}", a0, i0, rh=rh, rb=rb,
                                  in_plane=reading, panel="ab"[part]))
                peaks[(reading, part, r)] = c.peak_v
                keys.append(key)
                styles[key] = dict(color=f"C{j}", lw=1.3, label=f"{varied} = {r:g}")
            study.panels.append(Panel(
                text.fill("panels.ratio", letter="ab"[part], fixed=fixed, value=RB if fixed == "Rb" else RH,
                          varied=varied, reading=reading), tuple(keys), styles=styles))
    rows, verdicts, numbers = [], {}, {}
    acc = 2.0 * OMEGA / RAMP_TIME            # peak angular acceleration of eq. 25, at t = T/2
    for reading in ("Rh", "Rb"):
        pa = [peaks[(reading, 0, r)] for r in RATIOS]
        pb = [peaks[(reading, 1, r)] for r in RATIOS]
        range_a = (max(pa) - min(pa)) / max(pa)
        range_b = (max(pb) - min(pb)) / max(pb)
        sub = (_monotone(pa), _monotone(pb, strict=False) and range_b <= CLEAR, range_a > range_b)
        verdicts[reading] = (sub, range_a, range_b, pa, pb)
        numbers.update({f"{reading}_range_a": range_a, f"{reading}_range_b": range_b,
                        f"{reading}_subclaims": [int(x) for x in sub]})
        for r, x, y in zip(RATIOS, pa, pb):
            sa = static_lag(wedge_beam(a0, i0, rh=r, rb=RB, in_plane=reading), acc)
            sb = static_lag(wedge_beam(a0, i0, rh=RH, rb=r, in_plane=reading), acc)
            rows.append({"in_plane": reading, "ratio": r, "peak_v_a_Rh_varied": x, "peak_v_b_Rb_varied": y,
                         "static_v_a": sa, "static_v_b": sb})
    study.tables.append(Table(text.fill("tables.peaks.title"), tuple(rows[0]), tuple(rows),
                              text.fill("tables.peaks.note", acceleration=acc)))
    claim = "claims.taper"
    names = text.template(f"{claim}.subclaims")

    def describe(reading):
        sub, ra, rb_, pa, pb = verdicts[reading]
        return text.fill(f"{claim}.reading", reading=reading, rb=RB, rh=RH, range_a=ra, range_b=rb_,
                         peaks_a=", ".join(fmt(p * 1e3, 4) for p in pa), peaks_b=", ".join(fmt(p * 1e3, 4) for p in pb),
                         subclaims=", ".join(f"{n}: {'yes' if ok else 'no'}" for n, ok in zip(names, sub)))

    full = [r for r in ("Rh", "Rb") if all(verdicts[r][0])]
    some = [r for r in ("Rh", "Rb") if any(verdicts[r][0])]
    conclusion = (text.fill(f"{claim}.holds_with", readings=" and ".join(full)) if full else
                  text.fill(f"{claim}.no_reading"))
    study.claims.append(Claim(
        "fig6", text.fill(f"{claim}.statement"), "holds" if full else ("partly holds" if some else "does not hold"),
        text.fill(f"{claim}.evidence", reading_rh=describe("Rh"), reading_rb=describe("Rb"), conclusion=conclusion),
        {**numbers, "full_readings": full}))
    if IN_PLANE not in some:
        study.notes.append(text.fill("notes.other_reading", in_plane=IN_PLANE))
    study.notes.append(text.fill("notes.table3"))
    return rec.finish()


# ============================================================================================ Fig. 7
def fig7(options: StudyOptions = StudyOptions(), progress=None) -> Study:
    """Fig. 7: 3, 5 and 10 modes (the paper's sine basis, eq. 8, and samtb's default basis) on section (1).

    Claim: the results are basically the same; judged by max_t|v_m − v_10| / max|v_10| ≤ AGREE for m = 3, 5.
    """
    a0, i0 = SECTIONS_FIG5[1]
    text = texts("fig7")
    study = Study(name="fig7", **text.header(
        _common_parameters(options), area=a0, inertia=i0, case_text=_case_text(FIG5_CASE), index=FIG5_INDEX),
        layout=(1, 2))
    rec = Recorder(study, options, progress)
    for basis in ("paper", "default"):
        for m in (3, 5, 10):
            rec.run(_spec(f"{basis}_{m}", f"{basis} basis, {m} modes", a0, i0, modes=m, basis=basis))
    styles = {}
    for j, m in enumerate((3, 5, 10)):
        styles[f"paper_{m}"] = dict(color=f"C{j}", lw=1.5 - 0.3 * j, label=f"{m} modes (paper's sine basis)")
        styles[f"default_{m}"] = dict(color=f"C{j}", lw=0.9, ls="--", label=f"{m} modes (samtb default basis)")
    keys = tuple(f"{b}_{m}" for b in ("paper", "default") for m in (3, 5, 10))
    study.panels.append(Panel("(a) tip transverse deformation", keys, "v_tip", styles))
    study.panels.append(Panel("(b) tip axial deformation", keys, "u_tip", styles))
    c = study.curves
    rows = []
    for basis in ("paper", "default"):
        for m in (3, 5, 10):
            rows.append({"basis": basis, "modes": m, "peak_v": c[f"{basis}_{m}"].peak_v,
                         "rel_diff_v_vs_10": max_rel_diff(c[f"{basis}_{m}"], c[f"{basis}_10"]),
                         "rel_diff_v_vs_default_10": max_rel_diff(c[f"{basis}_{m}"], c["default_10"]),
                         "peak_u": c[f"{basis}_{m}"].peak_u,
                         "rel_diff_u_vs_default_10": max_rel_diff(c[f"{basis}_{m}"], c["default_10"], "u_tip"),
                         "wall_time": c[f"{basis}_{m}"].wall_time})
    study.tables.append(Table(text.fill("tables.convergence.title"), tuple(rows[0]), tuple(rows),
                              text.fill("tables.convergence.note")))
    d3 = max_rel_diff(c["paper_3"], c["paper_10"])
    d5 = max_rel_diff(c["paper_5"], c["paper_10"])
    dref = max_rel_diff(c["paper_10"], c["default_10"])
    du = max_rel_diff(c["paper_10"], c["default_10"], "u_tip")
    numbers = {"d3": d3, "d5": d5, "paper10_vs_default10": dref, "u_paper10_vs_default10": du}
    study.claims.append(Claim(
        "fig7", text.fill("claims.modes.statement"), _verdict(sum(d <= AGREE for d in (d3, d5)), 2),
        text.fill("claims.modes.evidence", peak_mm=c["paper_10"].peak_v * 1e3, **numbers), numbers))
    return rec.finish()


# ============================================================================================ Fig. 8
def fig8(options: StudyOptions = StudyOptions(), progress=None) -> Study:
    """Fig. 8: case 1 and case 2 FGM wedges with root sections (1)–(4).

    Claims: (i) section size has a similar, roughly uniform effect in both cases (same ordering of the peaks,
    nearly constant case-2/case-1 ratio); (ii) at equal geometry case 2 has the larger peak.
    """
    index = FIG5_INDEX
    text = texts("fig8")
    study = Study(name="fig8", **text.header(_common_parameters(options), index=index, in_plane=IN_PLANE),
                  layout=(1, 2), sharey=True)
    rec = Recorder(study, options, progress)
    for case in (1, 2):
        keys, styles = [], {}
        for s, (a, i) in SECTIONS_FIG8.items():
            key = f"case{case}_s{s}"
            rec.run(_spec(key, f"case {case}, section ({s})", a, i, case=case, index=index, section=s))
            keys.append(key)
            styles[key] = dict(color=f"C{s - 1}", lw=1.3,
                               label=text.fill("panels.section", section=s, area=a, inertia=i))
        study.panels.append(Panel(f"({'ab'[case - 1]}) {_case_text(case)}", tuple(keys), styles=styles))
    c = study.curves
    rows = []
    for s, (a, i) in SECTIONS_FIG8.items():
        p1, p2 = c[f"case1_s{s}"].peak_v, c[f"case2_s{s}"].peak_v
        rows.append({"section": s, "A0": a, "I0": i, "A0_over_I0": a / i, "peak_v_case1": p1, "peak_v_case2": p2,
                     "ratio_case2_case1": p2 / p1})
    study.tables.append(Table(text.fill("tables.peaks.title"), tuple(rows[0]), tuple(rows)))
    sens = []
    if options.sensitivity:
        a, i = SECTIONS_FIG8[1]
        for n in (0.5, 2.0, 5.0):
            p = [rec.run(_spec(f"sens_N{n:g}_case{k}", f"case {k}, N = {n:g}, section (1)", a, i, case=k,
                               index=n)) for k in (1, 2)]
            sens.append({"variant": text.fill("tables.sensitivity.index", index=n), "peak_v_case1": p[0].peak_v,
                         "peak_v_case2": p[1].peak_v, "ratio_case2_case1": p[1].peak_v / p[0].peak_v})
            for x in p:
                del study.curves[x.key]
        al = Homogeneous(2700.0, 70e9, 0.3)
        p = [rec.run(_spec(f"sens_rho2700_case{k}", f"case {k}, ρa = 2700, section (1)", a, i, case=k, index=index,
                           aluminium=al)) for k in (1, 2)]
        sens.append({"variant": text.fill("tables.sensitivity.density", index=index), "peak_v_case1": p[0].peak_v,
                     "peak_v_case2": p[1].peak_v, "ratio_case2_case1": p[1].peak_v / p[0].peak_v})
        for x in p:
            del study.curves[x.key]
        sens.insert(0, {"variant": text.fill("tables.sensitivity.figure", index=index), **{k: rows[0][k] for k in (
            "peak_v_case1", "peak_v_case2", "ratio_case2_case1")}})
        study.tables.append(Table(text.fill("tables.sensitivity.title"), tuple(sens[0]), tuple(sens)))
    ratios = [r["ratio_case2_case1"] for r in rows]
    larger = sum(r > 1 for r in ratios)
    acc = 2.0 * OMEGA / RAMP_TIME
    a1, i1 = SECTIONS_FIG8[1]
    st = [static_lag(wedge_beam(a1, i1, rh=RH, rb=RB, in_plane=IN_PLANE, case=k, index=index), acc) for k in (1, 2)]
    claim = "claims.case2_larger"
    variants = ", ".join(f"{r['variant']}: {r['ratio_case2_case1']:.3f}" for r in sens[1:])
    study.claims.append(Claim(
        "fig8", text.fill(f"{claim}.statement"), _verdict(larger, 4),
        text.fill(f"{claim}.evidence", ratios=", ".join(f"{x:.3f}" for x in ratios), larger=larger,
                  sensitivity=text.fill(f"{claim}.sensitivity", variants=variants) if sens else "",
                  acceleration=acc, static_ratio=st[1] / st[0],
                  exchanged=text.fill(f"{claim}.exchanged") if larger == 0 else ""),
        {"ratios": ratios, "static_ratio_s1": st[1] / st[0]}))
    o1 = np.argsort([r["peak_v_case1"] for r in rows])
    o2 = np.argsort([r["peak_v_case2"] for r in rows])
    order_aoi = np.argsort([r["A0_over_I0"] for r in rows])
    same = bool(np.array_equal(o1, o2))
    spread = (max(ratios) - min(ratios)) / np.mean(ratios)
    ordered = lambda o: " < ".join(f"({rows[k]['section']})" for k in o)  # noqa: E731
    claim = "claims.uniform_effect"
    study.claims.append(Claim(
        "fig8", text.fill(f"{claim}.statement"),
        "holds" if same and spread < CLEAR else ("partly holds" if same or spread < CLEAR else "does not hold"),
        text.fill(f"{claim}.evidence", order_1=ordered(o1), order_2=ordered(o2), order_aoi=ordered(order_aoi),
                  same=text.fill(f"{claim}.same_order" if same else f"{claim}.different_order"), spread=spread,
                  peaks=", ".join(text.fill(f"{claim}.peaks", section=r["section"], case_1=r["peak_v_case1"] * 1e3,
                                            case_2=r["peak_v_case2"] * 1e3) for r in rows)),
        {"same_order": int(same), "ratio_spread": spread}))
    return rec.finish()


# ============================================================================================ Fig. 9
def _unimodal(values) -> tuple[bool, bool, int]:
    """(interior maximum, rises then falls, index of the maximum)."""
    v = np.asarray(values, float)
    k = int(np.argmax(v))
    interior = 0 < k < v.size - 1
    return interior, interior and bool(np.all(np.diff(v[: k + 1]) > 0) and np.all(np.diff(v[k:]) < 0)), k


def fig9(options: StudyOptions = StudyOptions(), progress=None) -> Study:
    """Fig. 9: case 1, gradient index N ∈ {0, 0.5, 1, 2, 3, 4, 5, 6}: tip transverse and axial deformation.

    Claims: both peaks first increase then decrease with N; the FGM beams differ clearly from the pure
    beam N = 0 (max_t|v_N − v_0| ≥ CLEAR · max|v_0|). Exudyn cross-check at N = 2.
    """
    a0, i0 = SECTIONS_FIG5[1]
    text = texts("fig9")
    study = Study(name="fig9", **text.header(_common_parameters(options), area=a0, inertia=i0,
                                             crosscheck_index=FIG9_CROSSCHECK_INDEX), layout=(1, 2))
    rec = Recorder(study, options, progress)
    keys, styles = [], {}
    for j, n in enumerate(INDICES):
        key = f"N{n:g}"
        rec.run(_spec(key, f"case 1, N = {n:g}", a0, i0, case=1, index=n))
        keys.append(key)
        styles[key] = dict(color=f"C{j}", lw=1.3, label=f"N = {n:g}")
    checks = []
    if options.exudyn:
        n = FIG9_CROSSCHECK_INDEX
        ref = rec.run(_spec(f"samtb_ri_N{n:g}", f"SAMTB + rotary inertia, N = {n:g}", a0, i0, case=1, index=n,
                            rotary=True))
        chk = exudyn_crosscheck(rec, ref, f"exudyn_N{n:g}", f"Fig. 9, case 1, N = {n:g}",
                                wedge_beam(a0, i0, rh=RH, rb=RB, in_plane=IN_PLANE, case=1, index=n), Hub(),
                                _motion(), DURATION, tolerance=1e-3)
        checks.append(chk)
        if chk is not None:
            keys.append(f"exudyn_N{n:g}")
            styles[f"exudyn_N{n:g}"] = dict(color="k", lw=0, marker="o", ms=2.0, markevery=0.03,
                                            label=f"Exudyn GE beam, N = {n:g}")
    study.panels.append(Panel("(a) tip transverse deformation", tuple(keys), "v_tip", styles))
    study.panels.append(Panel("(b) tip axial deformation", tuple(keys), "u_tip", styles))
    c = study.curves
    pv = [c[f"N{n:g}"].peak_v for n in INDICES]
    pu = [c[f"N{n:g}"].peak_u for n in INDICES]
    dv = [max_rel_diff(c[f"N{n:g}"], c["N0"]) for n in INDICES]
    du = [max_rel_diff(c[f"N{n:g}"], c["N0"], "u_tip") for n in INDICES]
    rows = [{"N": n, "peak_v": a, "peak_u": b, "u_end": float(c[f"N{n:g}"].u_tip[-1]), "rel_diff_v_vs_N0": x,
             "rel_diff_u_vs_N0": y} for n, a, b, x, y in zip(INDICES, pv, pu, dv, du)]
    study.tables.append(Table(text.fill("tables.peaks.title"), tuple(rows[0]), tuple(rows)))
    if any(x is not None for x in checks):
        study.tables.append(crosscheck_table(checks))
    claim = "claims.trend"
    for name, vals, unit, scale, unit_text in (("transverse", pv, "v", 1e3, "mm"), ("axial", pu, "u", 1e6, "µm")):
        interior, rises_falls, k = _unimodal(vals)
        shape = "rises_falls" if rises_falls else ("not_unimodal" if interior else "monotone")
        study.claims.append(Claim(
            "fig9", text.fill(f"{claim}.statement", name=name),
            "holds" if rises_falls else ("partly holds" if interior else "does not hold"),
            text.fill(f"{claim}.evidence", unit=unit, unit_text=unit_text, index_max=INDICES[k],
                      indices=", ".join(f"{n:g}" for n in INDICES), peaks=", ".join(fmt(x * scale, 4) for x in vals),
                      shape=text.fill(f"{claim}.{shape}")),
            {f"peak_{unit}": vals}))
    clear = [n for n, x in zip(INDICES[1:], dv[1:]) if x >= CLEAR]
    claim = "claims.differs"
    study.claims.append(Claim(
        "fig9", text.fill(f"{claim}.statement"), _verdict(len(clear), len(INDICES) - 1),
        text.fill(f"{claim}.evidence", clear=CLEAR,
                  differences=", ".join(text.fill(f"{claim}.difference", difference=x, index=n)
                                        for n, x in zip(INDICES[1:], dv[1:])),
                  clear_indices=", ".join(f"{n:g}" for n in clear) or text.fill(f"{claim}.none")),
        {"rel_diff_v_vs_N0": dv[1:]}))
    valid = [x for x in checks if x is not None]
    if valid:
        study.notes.append(text.fill("notes.crosscheck", index=FIG9_CROSSCHECK_INDEX, check=valid[0]))
    return rec.finish()
