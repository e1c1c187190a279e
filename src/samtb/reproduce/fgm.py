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
"""

from __future__ import annotations

import math

import numpy as np

from samtb.model.materials import Homogeneous
from samtb.model.equations import ModelOptions
from samtb.model.motion import SpinUp
from samtb.reproduce.common import (
    AGREE, CLEAR, CONVERGED, Claim, Panel, Recorder, RunSpec, Study, StudyOptions, Table, crosscheck_table,
    exudyn_crosscheck, fmt, max_rel_diff, pct, wedge_beam,
)
from samtb.model.beam import Hub

__all__ = ["fig5", "fig6", "fig7", "fig8", "fig9", "SECTIONS_FIG5", "SECTIONS_FIG8", "FIG5_CASE", "FIG5_INDEX",
           "IN_PLANE", "MODES", "OMEGA", "RAMP_TIME", "DURATION", "RATIOS", "INDICES"]

OMEGA = 6.0
RAMP_TIME = 15.0
DURATION = 30.0
#: modes per field (default basis); converged to < 1e-4 of the peak on these wedges (checked in fig5)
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
CASE_TEXT = {1: "case 1 (aluminium root, ceramic tip)", 2: "case 2 (ceramic root, aluminium tip)"}


def _motion():
    return SpinUp(OMEGA, RAMP_TIME)


def _common_parameters(options: StudyOptions) -> list[str]:
    return [
        "l = 4 m, hub radius 0, κ = 5/6, ν = 0.3; aluminium ρa = 2027 kg/m³ (as printed), Ea = 70 GPa; ceramic "
        "ρz = 5700 kg/m³, Ez = 200 GPa; power law P(ξ) = (P_tip − P_root) ξ^N + P_root (eq. 24)",
        f"taper (Fig. 4): b = b1(1 − ξ + ξRb), h = h1(1 − ξ + ξRh); motion eq. 25: ω0 = {OMEGA:g} rad/s, "
        f"T = {RAMP_TIME:g} s; 0–{DURATION:g} s, output every {options.step:g} s",
        f"SAMTB: default (polynomial) basis, {MODES} modes per field unless stated",
    ]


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
    study = Study(
        name="fig5", title="Fig. 5 — shear effect: SAMTB vs the Euler–Bernoulli slope-angle model (ref. [21])",
        paper=("The FGM wedge (l = 4 m, Rb = 0.2, Rh = 0.4, law 24) with root sections (1) A0 = 4.601e-4 m², "
               "I0 = 2.031e-7 m⁴ and (2) A0 = 3.255e-3 m², I0 = 2.768e-5 m⁴; SAMTB against ref. [21]'s "
               "Euler–Bernoulli slope-angle model. Claims: basically the same for the small section (1); clearly "
               "different for section (2), whose area is an order of magnitude larger: shear matters when the "
               "section is large relative to the length."),
        parameters=_common_parameters(options) + [
            f"{CASE_TEXT[FIG5_CASE]}, N = {FIG5_INDEX:g}; in-plane (cubed) dimension: the paper's {IN_PLANE} "
            f"(depth_ratio = {RH if IN_PLANE == 'Rh' else RB:g})",
            "sections (1) A0 = 4.601e-4 m², I0 = 2.031e-7 m⁴ (l/r = 190); (2) A0 = 3.255e-3 m², I0 = 2.768e-5 m⁴ "
            "(l/r = 43)",
        ],
        choices=[
            f"Gradient law: eq. 24 as printed in this paragraph, ceramic at the root ({CASE_TEXT[FIG5_CASE]}), "
            f"N = {FIG5_INDEX:g} (the linear law; no index is printed). The sensitivity table shows the claim does "
            "not depend on it.",
            "Motion: eq. 25 (ω0 = 6 rad/s, T = 15 s), the only motion the paper gives for the wedge.",
            f"In-plane dimension: the paper's {IN_PLANE} (its 'height'; the reading under which Fig. 6's Rh trend "
            "holds, see Fig. 6); the sensitivity table includes the other reading.",
            "Ref. [21]'s model is samtb's `theory = \"euler-bernoulli\"` (γ ≡ 0), same basis and modes.",
        ],
        layout=(1, 2),
    )
    rec = Recorder(study, options, progress)
    for s, (a, i) in SECTIONS_FIG5.items():
        rec.run(_spec(f"samtb_s{s}", f"SAMTB, section ({s})", a, i, section=s))
        rec.run(_spec(f"eb_s{s}", f"Euler–Bernoulli (ref. [21]), section ({s})", a, i, theory="euler-bernoulli",
                      section=s))
        study.panels.append(Panel(
            f"({'ab'[s - 1]}) root section ({s}): A0 = {a:.4g} m², I0 = {i:.4g} m⁴", (f"samtb_s{s}", f"eb_s{s}"),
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
    study.tables.append(Table("Shear effect per section (max_t|v_SAMTB − v_EB| / max_t|v_SAMTB|)",
                              tuple(rows[0]), tuple(rows),
                              "modes_8_vs_12: max_t|v_8 − v_12| / max|v_12| (mode convergence)."))
    if sens_rows:
        study.tables.append(Table("Sensitivity of the shear effect to the unstated parameters", tuple(sens_rows[0]),
                                  tuple(sens_rows), "First row: the choice used in the figure."))
    if any(c is not None for c in checks):
        study.tables.append(crosscheck_table(checks))

    study.claims.append(Claim(
        "fig5", "For the small root section (1), SAMTB and the Euler–Bernoulli model of ref. [21] give basically "
        "the same tip deformation.", "holds" if effect[1] <= AGREE else "does not hold",
        f"Shear effect of section (1): {pct(effect[1])} of the peak {fmt(study.curves['samtb_s1'].peak_v * 1e3)} mm "
        f"(threshold of a visible difference {pct(AGREE, 2)})"
        + (f"; over the law/index/in-plane/speed variants {pct(min(r['shear_effect_s1'] for r in sens_rows))}–"
           f"{pct(max(r['shear_effect_s1'] for r in sens_rows))}" if sens_rows else "") + ".",
        {"shear_effect_s1": effect[1]}))
    e2 = effect[2]
    verdict2 = "holds" if e2 >= CLEAR else ("partly holds" if e2 > AGREE else "does not hold")
    ev = (f"Shear effect of section (2): {pct(e2)} of the peak {fmt(study.curves['samtb_s2'].peak_v * 1e3)} mm, "
          f"{e2 / effect[1]:.0f} times that of section (1); "
          + ("at least" if e2 >= CLEAR else "below") + f" the {pct(CLEAR, 2)} we take for 'clearly different'"
          + ("" if e2 > AGREE else f" and even below the {pct(AGREE, 2)} of a visible difference: the two curves "
             "would overlap on the paper's plot"))
    if sens_rows:
        ev += (f"; over the variants it stays within {pct(min(r['shear_effect_s2'] for r in sens_rows))}–"
               f"{pct(max(r['shear_effect_s2'] for r in sens_rows))}")
    ev += (". For scale: the shear-to-bending flexibility of a uniform cantilever under a tip load, "
           "3EI/(κGAl²) with the root section (2), is "
           f"{pct(3 * 2.6 / (5 / 6) * SECTIONS_FIG5[2][1] / SECTIONS_FIG5[2][0] / 16.0)}: an effect of several per "
           "cent needs a markedly stockier beam (l/r ≲ 15) than section (2) (l/r = 43).")
    study.claims.append(Claim(
        "fig5", "For the deep root section (2) the tip deformations of SAMTB and ref. [21] differ clearly: shear "
        "matters when the section is large relative to the length.", verdict2, ev, {"shear_effect_s2": e2}))
    valid = [c for c in checks if c is not None]
    if valid:
        c = valid[0]
        study.claims.append(Claim(
            "fig5", "(Validation) SAMTB's shear effect on section (2) is real: an independent shear-deformable "
            "model reproduces SAMTB, not the Euler–Bernoulli model.",
            "holds" if c.rel_max < 0.2 * eb_vs_exudyn else "does not hold",
            f"Exudyn vs SAMTB (both with rotary inertia): max|Δv| = {pct(c.rel_max, 2)} of the peak "
            f"(RMS {fmt(c.rms, 3)} m); Exudyn vs Euler–Bernoulli: {pct(eb_vs_exudyn, 2)}.",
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
    study = Study(
        name="fig6", title="Fig. 6 — taper ratios: Rh varied at constant Rb, Rb varied at constant Rh",
        paper=("Wedges with (a) constant Rb and varied Rh, (b) constant Rh and varied Rb (values not printed), "
               "spin-up eq. 25. Claim: with Rb fixed the tip deformation falls steadily as Rh grows; with Rh "
               "fixed it also falls as Rb grows, but very little: Rh is the effective design parameter."),
        parameters=_common_parameters(options) + [
            f"root section (1): A0 = {a0:g} m², I0 = {i0:g} m⁴; {CASE_TEXT[FIG5_CASE]}, N = {FIG5_INDEX:g}",
            f"(a) Rb = {RB:g}, Rh ∈ {{{', '.join(f'{r:g}' for r in RATIOS)}}}; (b) Rh = {RH:g}, "
            f"Rb ∈ {{{', '.join(f'{r:g}' for r in RATIOS)}}}",
        ],
        choices=[
            "Ratios (not printed): from the base wedge of Fig. 5 (Rh = 0.4, Rb = 0.2) over 0.2–1, the uniform "
            "dimension included.",
            "The in-plane (cubed) dimension is not stated: both readings are run. 'Rh in-plane': I = I0 h³b "
            "(depth_ratio = Rh); 'Rb in-plane': I = I0 b³h (depth_ratio = Rb), the reading of the paper's eq. 33 "
            "and of Table 3.",
            "Gradient law as Fig. 5.",
        ],
        layout=(2, 2),
    )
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
                f"({'ab'[part]}) {fixed} = {RB if fixed == 'Rb' else RH:g}, {varied} varied — "
                f"{reading} in the plane of bending", tuple(keys), styles=styles))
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
    study.tables.append(Table(
        "Peak |v_tip| [m] against the varied ratio, for each reading of the depth", tuple(rows[0]), tuple(rows),
        f"static_v_*: independent estimate, the static tip deflection of the non-rotating Euler–Bernoulli "
        f"cantilever under the peak Euler load ρA·θ̈·s, θ̈ = 2ω0/T = {acc:g} rad/s² (double integration of M/EI): "
        "it shows the same trends, so they come from the taper's mass and stiffness distribution, not from "
        "the dynamics."))
    names = ("(i) falls steadily as Rh grows", "(ii) falls only slightly (≤ 5 %) as Rb grows",
             "(iii) Rh has the larger influence")

    def describe(reading):
        sub, ra, rb_, pa, pb = verdicts[reading]
        return (f"**{reading} in the plane of bending**: peak |v| over Rh = 0.2…1 (Rb = {RB:g}) "
                f"{', '.join(fmt(p * 1e3, 4) for p in pa)} mm (range {pct(ra)}); over Rb = 0.2…1 (Rh = {RH:g}) "
                f"{', '.join(fmt(p * 1e3, 4) for p in pb)} mm (range {pct(rb_)}); sub-claims "
                + ", ".join(f"{n}: {'yes' if ok else 'no'}" for n, ok in zip(names, sub)))

    full = [r for r in ("Rh", "Rb") if all(verdicts[r][0])]
    some = [r for r in ("Rh", "Rb") if any(verdicts[r][0])]
    study.claims.append(Claim(
        "fig6", "With Rb fixed the tip deformation falls steadily as Rh grows; with Rh fixed it falls only very "
        "little as Rb grows: Rh is the more effective design parameter.",
        "holds" if full else ("partly holds" if some else "does not hold"),
        f"{describe('Rh')}. {describe('Rb')}. "
        + (f"The whole claim holds with {' and '.join(full)} in the plane of bending." if full else
           "No reading supports the whole claim. ")
        + ("" if full else
           "The cubed (in-plane) dimension changes the stiffness more than the mass, so widening it at the tip "
           "lowers the lag a little; the other dimension adds tip mass and stiffness in proportion, and the added "
           "outboard mass loads the unchanged root: widening it raises the lag markedly."),
        {**numbers, "full_readings": full}))
    if IN_PLANE not in some:
        study.notes.append(f"The other figures take {IN_PLANE} in the plane of bending, a reading under which no "
                           "part of this claim holds.")
    study.notes.append("Table 3 of the paper is reproduced only with Rb cubed (see table3.md): the paper's "
                       "vibration section and its Fig. 6 use different in-plane dimensions.")
    return rec.finish()


# ============================================================================================ Fig. 7
def fig7(options: StudyOptions = StudyOptions(), progress=None) -> Study:
    """Fig. 7: 3, 5 and 10 modes (the paper's sine basis, eq. 8, and samtb's default basis) on section (1).

    Claim: the results are basically the same; judged by max_t|v_m − v_10| / max|v_10| ≤ AGREE for m = 3, 5.
    """
    a0, i0 = SECTIONS_FIG5[1]
    study = Study(
        name="fig7", title="Fig. 7 — number of assumed modes: 3, 5, 10",
        paper=("Section (1) wedge (l = 4 m, Rb = 0.2, Rh = 0.4) under eq. 25 with 3, 5 and 10 modes. Claim: the "
               "three results basically agree; 10 modes cost more, so 3 modes suffice."),
        parameters=_common_parameters(options) + [
            f"root section (1): A0 = {a0:g} m², I0 = {i0:g} m⁴; {CASE_TEXT[FIG5_CASE]}, N = {FIG5_INDEX:g}"],
        choices=["The paper's basis (eq. 8: sin((i − ½)πξ)/√2 for α, ε and γ) is what the claim is about; samtb's "
                 "default basis is run beside it for reference.", "Gradient law as Fig. 5."],
        layout=(1, 2),
    )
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
    study.tables.append(Table("Mode convergence (max_t differences relative to the peak)", tuple(rows[0]),
                              tuple(rows), "wall_time [s]: the cost of one run (compiled Radau engine)."))
    d3 = max_rel_diff(c["paper_3"], c["paper_10"])
    d5 = max_rel_diff(c["paper_5"], c["paper_10"])
    dref = max_rel_diff(c["paper_10"], c["default_10"])
    du = max_rel_diff(c["paper_10"], c["default_10"], "u_tip")
    study.claims.append(Claim(
        "fig7", "3, 5 and 10 modes give basically the same tip deformation; 3 modes suffice.",
        _verdict(sum(d <= AGREE for d in (d3, d5)), 2),
        f"Paper's basis: max_t|v_3 − v_10| = {pct(d3)}, |v_5 − v_10| = {pct(d5)} of the peak "
        f"{fmt(c['paper_10'].peak_v * 1e3)} mm; 10 sine modes vs the converged default basis: {pct(dref)}. "
        f"The axial tip deformation is where the sine basis is poor: 10 sine modes miss u_tip by {pct(du)} "
        "(the basis forces ε(0) = 0 where the centrifugal stretch is largest, MODEL.md §8).",
        {"d3": d3, "d5": d5, "paper10_vs_default10": dref, "u_paper10_vs_default10": du}))
    return rec.finish()


# ============================================================================================ Fig. 8
def fig8(options: StudyOptions = StudyOptions(), progress=None) -> Study:
    """Fig. 8: case 1 and case 2 FGM wedges with root sections (1)–(4).

    Claims: (i) section size has a similar, roughly uniform effect in both cases (same ordering of the peaks,
    nearly constant case-2/case-1 ratio); (ii) at equal geometry case 2 has the larger peak.
    """
    index = FIG5_INDEX
    study = Study(
        name="fig8", title="Fig. 8 — root section size, case 1 (Al root) vs case 2 (ceramic root)",
        paper=("Case 1 (aluminium root, ceramic tip) and case 2 (ceramic root, aluminium tip) with root sections "
               "(1) 4.601e-4/2.031e-7, (2) 3.225e-4/1.873e-7, (3) 2.103e-4/1.030e-7, (4) 1.313e-4/8.376e-8 (A0 m², "
               "I0 m⁴). Claims: changing the section within one order of magnitude has a similar effect in both "
               "cases, the tip deformation changing roughly uniformly; at the same geometry case 2 has the larger "
               "peak."),
        parameters=_common_parameters(options) + [f"N = {index:g}; in-plane dimension {IN_PLANE}"],
        choices=[f"Gradient index (not printed): N = {index:g}, as Fig. 5; the sensitivity to N and to "
                 "ρa = 2700 kg/m³ (the usual aluminium) is computed."],
        layout=(1, 2), sharey=True,
    )
    rec = Recorder(study, options, progress)
    for case in (1, 2):
        keys, styles = [], {}
        for s, (a, i) in SECTIONS_FIG8.items():
            key = f"case{case}_s{s}"
            rec.run(_spec(key, f"case {case}, section ({s})", a, i, case=case, index=index, section=s))
            keys.append(key)
            styles[key] = dict(color=f"C{s - 1}", lw=1.3, label=f"({s}) A0 = {a:.4g} m², I0 = {i:.4g} m⁴")
        study.panels.append(Panel(f"({'ab'[case - 1]}) {CASE_TEXT[case]}", tuple(keys), styles=styles))
    c = study.curves
    rows = []
    for s, (a, i) in SECTIONS_FIG8.items():
        p1, p2 = c[f"case1_s{s}"].peak_v, c[f"case2_s{s}"].peak_v
        rows.append({"section": s, "A0": a, "I0": i, "A0_over_I0": a / i, "peak_v_case1": p1, "peak_v_case2": p2,
                     "ratio_case2_case1": p2 / p1})
    study.tables.append(Table("Peak |v_tip| [m] per section and case", tuple(rows[0]), tuple(rows)))
    sens = []
    if options.sensitivity:
        a, i = SECTIONS_FIG8[1]
        for n in (0.5, 2.0, 5.0):
            p = [rec.run(_spec(f"sens_N{n:g}_case{k}", f"case {k}, N = {n:g}, section (1)", a, i, case=k,
                               index=n)) for k in (1, 2)]
            sens.append({"variant": f"N = {n:g}", "peak_v_case1": p[0].peak_v, "peak_v_case2": p[1].peak_v,
                         "ratio_case2_case1": p[1].peak_v / p[0].peak_v})
            for x in p:
                del study.curves[x.key]
        al = Homogeneous(2700.0, 70e9, 0.3)
        p = [rec.run(_spec(f"sens_rho2700_case{k}", f"case {k}, ρa = 2700, section (1)", a, i, case=k, index=index,
                           aluminium=al)) for k in (1, 2)]
        sens.append({"variant": f"ρa = 2700 kg/m³, N = {index:g}", "peak_v_case1": p[0].peak_v,
                     "peak_v_case2": p[1].peak_v, "ratio_case2_case1": p[1].peak_v / p[0].peak_v})
        for x in p:
            del study.curves[x.key]
        sens.insert(0, {"variant": f"as in the figure (N = {index:g}, ρa = 2027)", **{k: rows[0][k] for k in (
            "peak_v_case1", "peak_v_case2", "ratio_case2_case1")}})
        study.tables.append(Table("Sensitivity of the case-2/case-1 ratio (section (1))", tuple(sens[0]), tuple(sens)))
    ratios = [r["ratio_case2_case1"] for r in rows]
    larger = sum(r > 1 for r in ratios)
    ev = (f"Peak ratio case 2 / case 1 per section (1)–(4): {', '.join(f'{x:.3f}' for x in ratios)}: case 2 is "
          f"larger in {larger} of 4 sections")
    if sens:
        ev += "; with section (1) and " + ", ".join(f"{r['variant']}: {r['ratio_case2_case1']:.3f}" for r in sens[1:])
    acc = 2.0 * OMEGA / RAMP_TIME
    a1, i1 = SECTIONS_FIG8[1]
    st = [static_lag(wedge_beam(a1, i1, rh=RH, rb=RB, in_plane=IN_PLANE, case=k, index=index), acc) for k in (1, 2)]
    ev += (f". The static Euler-load estimate (section (1), θ̈ = {acc:g} rad/s²) gives the same ratio, "
           f"{st[1] / st[0]:.3f}: with ceramic at the root (case 2) the stiff material carries the root bending "
           "moment and the light aluminium sits where the inertial load has the longest lever; case 1 puts the heavy "
           "ceramic at the tip on a soft aluminium root"
           + (". The claim holds with the two cases exchanged." if larger == 0 else "."))
    study.claims.append(Claim("fig8", "At the same geometry case 2 (ceramic root) has the larger peak tip deformation.",
                              _verdict(larger, 4), ev, {"ratios": ratios, "static_ratio_s1": st[1] / st[0]}))
    o1 = np.argsort([r["peak_v_case1"] for r in rows])
    o2 = np.argsort([r["peak_v_case2"] for r in rows])
    order_aoi = np.argsort([r["A0_over_I0"] for r in rows])
    same = bool(np.array_equal(o1, o2))
    spread = (max(ratios) - min(ratios)) / np.mean(ratios)
    ordered = lambda o: " < ".join(f"({rows[k]['section']})" for k in o)  # noqa: E731
    study.claims.append(Claim(
        "fig8", "Changing the root section (within one order of magnitude) has a similar effect in both cases: the "
        "tip deformation changes roughly uniformly with the size.",
        "holds" if same and spread < CLEAR else ("partly holds" if same or spread < CLEAR else "does not hold"),
        f"Peaks ordered {ordered(o1)} in case 1 and {ordered(o2)} in case 2 "
        f"({'the same' if same else 'different'} order); the case-2/case-1 ratio varies by {pct(spread)} across "
        f"the sections. The peak follows A0/I0 (ordered {ordered(order_aoi)}), i.e. inertial load over stiffness, "
        "not the section number: "
        + ", ".join(f"({r['section']}) {fmt(r['peak_v_case1'] * 1e3)} / {fmt(r['peak_v_case2'] * 1e3)} mm"
                    for r in rows) + " (case 1 / case 2).",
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
    study = Study(
        name="fig9", title="Fig. 9 — gradient index N (case 1): tip transverse and axial deformation",
        paper=("Case 1 (aluminium root, ceramic tip) with N = 0, 0.5, 1, 2, 3, 4, 5, 6; tip transverse (a) and axial "
               "(b) deformation under eq. 25. Claims: both first increase and then decrease with N; the FGM "
               "response differs clearly from that of the pure-material beam (N = 0)."),
        parameters=_common_parameters(options) + [
            f"root section (1): A0 = {a0:g} m², I0 = {i0:g} m⁴; case 1; N = 0 is pure ceramic (the tip material), "
            "large N tends to pure aluminium"],
        choices=["Section (not printed): section (1), as Figs. 6–7.",
                 f"Exudyn cross-check at N = {FIG9_CROSSCHECK_INDEX:g}."],
        layout=(1, 2),
    )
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
    study.tables.append(Table("Peaks against the gradient index", tuple(rows[0]), tuple(rows)))
    if any(x is not None for x in checks):
        study.tables.append(crosscheck_table(checks))
    for name, vals, unit, scale, unit_text in (("transverse", pv, "v", 1e3, "mm"), ("axial", pu, "u", 1e6, "µm")):
        interior, rises_falls, k = _unimodal(vals)
        study.claims.append(Claim(
            "fig9", f"The tip {name} deformation first increases and then decreases with the gradient index N.",
            "holds" if rises_falls else ("partly holds" if interior else "does not hold"),
            f"Peak |{unit}_tip| for N = {', '.join(f'{n:g}' for n in INDICES)}: "
            f"{', '.join(fmt(x * scale, 4) for x in vals)} {unit_text}; maximum at N = {INDICES[k]:g}"
            + (" (rises, then falls)" if rises_falls else (" but not unimodal" if interior else
                                                          " (an end of the range: monotone trend)")) + ".",
            {f"peak_{unit}": vals}))
    clear = [n for n, x in zip(INDICES[1:], dv[1:]) if x >= CLEAR]
    study.claims.append(Claim(
        "fig9", "The response of the FGM beams differs clearly from that of the pure-material beam (N = 0).",
        _verdict(len(clear), len(INDICES) - 1),
        f"max_t|v_N − v_0| / max|v_0| = {', '.join(f'{pct(x)} (N = {n:g})' for n, x in zip(INDICES[1:], dv[1:]))}; "
        f"at least {pct(CLEAR, 2)} for N = {', '.join(f'{n:g}' for n in clear) or 'none'}.",
        {"rel_diff_v_vs_N0": dv[1:]}))
    valid = [x for x in checks if x is not None]
    if valid:
        x = valid[0]
        study.notes.append(f"Exudyn cross-check (N = {FIG9_CROSSCHECK_INDEX:g}): max|Δv| = {fmt(x.max_abs, 3)} m "
                           f"({pct(x.rel_max, 2)} of the peak), RMS {fmt(x.rms, 3)} m; max|Δu| = "
                           f"{fmt(x.u_max_abs, 3)} m ({pct(x.u_rel_max, 2)}).")
    return rec.finish()
