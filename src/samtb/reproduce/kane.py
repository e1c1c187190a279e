r"""Fig. 3 of the paper: the Kane–Ryan–Banerjee spin-up, SAMTB against the classical models.

The paper (its §2.1, Fig. 3) spins the slender uniform beam of Kane, Ryan &
Banerjee (1987) up with eq. 23 (T = 15 s) to ω0 = 0.6, 2, 4, 8, 20 and 50 rad/s
and compares the tip transverse deformation of SAMTB (3 modes) with the
hybrid-coordinate model of its ref. [9]. Its claims: the maximum tip
deformations agree at every speed, shear is negligible on this slender beam,
and so the model is correct.

:func:`fig3` computes, at every speed,

* SAMTB (``theory = "timoshenko"``, default basis) with the number of modes
  of ``[model] modes = "auto"`` at accuracy 1e-4
  (:func:`~samtb.reproduce.common.converged_modes`, docs/model.md §8.5: 4, 4,
  5, 6, 10, 16 modes; the root boundary layer of width :math:`\sqrt{EI/N}` at
  ω0 = 50 rad/s needs 16 — docs/model.md §8); a full run adds the former
  convergence scan (5, 8, 12, 16, 20, 24 modes until the history changes by
  less than :data:`~samtb.reproduce.common.CONVERGED` of its peak) as evidence;
* the paper's own setting, 3 modes of its sine basis (eq. 8);
* the Euler–Bernoulli slope-angle model (γ ≡ 0; shear effect);
* ref. [9]'s first-order approximate coupling model in hybrid coordinates, in
  two forms: its published *equations*, linear in the elastic coordinates
  (:func:`first_order_history`: the hybrid model linearised about the
  undeformed beam, 8 modes, whose peak is converged), on which the claim is
  judged; and samtb's ``theory = "hybrid"``, the same kinematics
  (1 + ε − α²/2, α) kept inside the full kinetic energy, which is nonlinear
  and fails at large deflection;
* the zero-order linear floating-frame model (``theory = "linear"``), which
  has no dynamic stiffening: with its centrifugal softening the in-plane
  bending stiffness :math:`K - \Omega^2 M` is lost at :math:`\Omega = \omega_1`,
  the first non-rotating bending frequency, so it diverges on every spin-up
  that ends above ω1 (Kane et al.: "for ω0 ≳ 7 rad/s"); two runs at 0.9 ω1 and
  1.1 ω1 bracket the threshold;
* the geometrically exact Exudyn beam (:mod:`samtb.analysis.crosscheck`) at ω0 = 4 and 50 rad/s.

The words of the report (claims, evidence, notes, captions) are templates in ``claims/fig3.toml``
(:mod:`samtb.reproduce.texts`), filled with the numbers computed here.
"""

from __future__ import annotations

import math
import time

import numpy as np

from samtb.model.beam import Hub
from samtb.model.equations import ModelOptions, build_model
from samtb.model.motion import SpinUp
from samtb.reproduce.common import (
    AGREE, CONVERGED, Claim, Curve, Panel, Recorder, RunSpec, Study, StudyOptions, Table, converged_modes,
    crosscheck_table, exudyn_crosscheck, kane_beam, max_rel_diff, run,
)
from samtb.reproduce.texts import texts
from samtb.solve.integrate import output_times, response_scales

__all__ = ["fig3", "first_order_history", "FIRST_ORDER_MODES", "SPEEDS", "RAMP_TIME", "DURATION", "MODE_LADDER", "QUICK_MODES", "CROSSCHECK_SPEEDS"]

SPEEDS = (0.6, 2.0, 4.0, 8.0, 20.0, 50.0)
RAMP_TIME = 15.0
#: 0–30 s: the ramp and as long again at constant speed (Kane et al.'s and ref. [9]'s time axis).
DURATION = 30.0
MODE_LADDER = (5, 8, 12, 16, 20, 24)
#: the sizes the former convergence scan picked (change of the history to the next size < CONVERGED = 1e-3);
#: the figure now runs on the automatic choice at accuracy 1e-4 (:func:`~samtb.reproduce.common.converged_modes`:
#: 4, 4, 5, 6, 10, 16 modes at these speeds), kept for reference
QUICK_MODES = {0.6: 5, 2.0: 5, 4.0: 5, 8.0: 8, 20.0: 12, 50.0: 20}
CROSSCHECK_SPEEDS = (4.0, 50.0)
#: modes of the first-order (linearised) model of ref. [9]: its peak is converged (8 vs 12: < 1e-8 at 50 rad/s)
FIRST_ORDER_MODES = 8
#: the linear model is run at these multiples of its first bending frequency to bracket its divergence
THRESHOLD_FACTORS = (0.9, 1.1)


def first_order_history(model, motion, duration: float, output_step: float, rtol: float = 1e-7):
    r"""Liu & Hong's first-order approximate coupling equations: ``model`` linearised in q about the undeformed beam.

    The first-order model of ref. [9] keeps, in the equations of motion of a prescribed hub motion, every term
    *linear* in the elastic coordinates, with the hub speed and acceleration kept exactly:

    .. math::

        M_0\ddot q + \dot\theta\,G\,\dot q + (K + \dot\theta^2 S + \ddot\theta\,C)\,q
        = -\ddot\theta\,m_0 - \dot\theta^2 f_0,

    where :math:`M_0` is the mass matrix at q = 0, :math:`K` the elastic stiffness, :math:`S` the centrifugal
    (geometric stiffening minus the in-plane softening) stiffness that the foreshortening term carries,
    :math:`G` the Coriolis matrix, :math:`C` the acceleration-dependent stiffness, :math:`m_0` the coupling to
    the hub acceleration and :math:`f_0` the centrifugal axial load. All of them are taken from
    :meth:`samtb.model.equations.Model.mass_and_bias` by central differences at q = 0 (the bias is polynomial in q, so
    the differences are exact to round-off). Unlike samtb's nonlinear ``theory = "hybrid"`` (the same
    kinematics inside the full kinetic energy), this system is linear and stays bounded at any speed.
    Integrated by scipy's Radau with the exact Jacobian. Returns ``(t, v_tip, u_tip)``; the tip displacement
    is evaluated with the model's kinematics (for the hybrid kinematics v is linear in q and u carries the
    foreshortening).
    """
    from scipy.integrate import solve_ivp

    n = model.n
    z = np.zeros(n)
    h = 1e-6

    def bias(q, qd, w):
        return model.mass_and_bias(q, qd, w)[1][1:]

    def coupling(q):
        return model.mass_and_bias(q, z, 0.0)[0][1:, 0]

    def jac(f):
        out = np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = h
            out[:, j] = (f(e) - f(-e)) / (2 * h)
        return out

    m0full = model.mass_and_bias(z, z, 0.0)[0]
    mass, m0 = m0full[1:, 1:], m0full[1:, 0]
    k = jac(lambda e: bias(e, z, 0.0))
    s = jac(lambda e: bias(e, z, 1.0)) - k
    g = jac(lambda e: bias(z, e, 1.0))
    c = jac(coupling)
    f0 = bias(z, z, 1.0) - bias(z, z, 0.0)
    inv = np.linalg.inv(mass)
    ik, is_, ig, ic, im0, if0 = inv @ k, inv @ s, inv @ g, inv @ c, inv @ m0, inv @ f0

    def hub(t):
        _, w, a = motion(t)
        return w, a

    def rhs(t, y):
        w, a = hub(t)
        q, qd = y[:n], y[n:]
        return np.concatenate([qd, -(ik + w * w * is_ + a * ic) @ q - w * (ig @ qd) - a * im0 - w * w * if0])

    def jacobian(t, y):
        w, a = hub(t)
        return np.block([[np.zeros((n, n)), np.eye(n)], [-(ik + w * w * is_ + a * ic), -w * ig]])

    # absolute tolerances per field: slopes ~1e-2..1 rad, strains ~1e-6..1e-3; velocities by the first frequency
    w1 = float(np.sqrt(max(np.min(np.linalg.eigvals(ik[model.slices["alpha"], model.slices["alpha"]]).real), 1e-12)))
    a_q = np.empty(n)
    a_q[model.slices["alpha"]] = 1e-9
    a_q[model.slices["epsilon"]] = 1e-13
    if "condensed" in model.slices:
        a_q[model.slices["condensed"]] = 1e-9
    atol = np.concatenate([a_q, a_q * max(w1, 1.0)])
    t_eval = output_times(duration, output_step)
    sol = solve_ivp(rhs, (0.0, duration), np.zeros(2 * n), method="Radau", t_eval=t_eval, jac=jacobian,
                    rtol=rtol, atol=atol)
    if sol.status != 0:
        raise RuntimeError(f"first-order model: {sol.message}")
    q = sol.y[:n].T
    kin = model.kinematics(q, np.zeros_like(q))
    return sol.t, kin.y[:, -1], kin.x[:, -1] - model.hub.radius - model.beam.length


def _key(prefix: str, w: float) -> str:
    return f"{prefix}_{w:g}"


def fig3(options: StudyOptions = StudyOptions(), progress=None, speeds=SPEEDS) -> Study:
    """Compute Fig. 3 (paper eq. 23, T = 15 s, ω0 ∈ ``speeds``, default :data:`SPEEDS`) and judge its claims.

    See the module docstring; ``speeds`` other than the paper's serve tests (modes from :data:`QUICK_MODES`
    when quick, else 5 modes for a speed not listed there).
    """
    beam = kane_beam()
    props = beam.properties(np.zeros(1))
    slender = beam.length / math.sqrt(beam.section.second_moment / beam.section.area)
    text = texts("fig3")
    study = Study(name="fig3", **text.header(
        beam=beam, slenderness=slender, ramp_time=RAMP_TIME, duration=DURATION, step=options.step,
        speeds=", ".join(f"{w:g}" for w in speeds), bending_stiffness=props.bending_stiffness[0], mass=props.mass[0],
        ladder=", ".join(map(str, MODE_LADDER)), converged=CONVERGED, first_order_modes=FIRST_ORDER_MODES),
        layout=(3, 2))
    rec = Recorder(study, options, progress)

    def spec(prefix, label, w, theory="timoshenko", modes=5, basis="default", rotary=False):
        return RunSpec(_key(prefix, w), label, beam, ModelOptions(theory=theory, modes=modes, basis=basis,
                                                                  rotary_inertia=rotary),
                       SpinUp(w, RAMP_TIME), DURATION, params={"omega0": w})

    # ------------------------------------------- SAMTB, modes by the automatic choice (docs/model.md §8.5)
    # The paper's own choice (3 sine modes) is shown beside it (paper3); every other model runs on the size
    # `[model] modes = "auto"` gives SAMTB at that speed (estimated error of the tip response <= 1e-4), so every
    # reproduced number is converged (issue 14 item 4). A full run keeps the convergence scan as evidence.
    conv_rows, chosen = [], {}
    for w in speeds:
        choice = converged_modes(beam, Hub(), ModelOptions(theory="timoshenko", modes=5), SpinUp(w, RAMP_TIME),
                                 DURATION, options.step)
        chosen[w] = choice.modes
        auto = rec.run(spec("samtb", f"SAMTB ω0 = {w:g}, {choice.modes} modes", w, modes=choice.modes))
        if options.quick:
            continue
        # the refinement study: the ladder until the history changes by < CONVERGED; the figure does not use its
        # sizes, the table compares the automatic choice with its last (finest) run
        previous = None
        for m in MODE_LADDER:
            c = run(spec("scan", f"SAMTB ω0 = {w:g}, {m} modes", w, modes=m), options.step)
            change = max_rel_diff(c, previous) if previous is not None else math.nan
            conv_rows.append({"omega0": w, "modes": m, "peak_v": c.peak_v, "change_vs_previous": change,
                              "wall_time": c.wall_time, "auto_modes": choice.modes,
                              "auto_vs_this": max_rel_diff(auto, c)})
            rec.say(f"SAMTB ω0 = {w:g}, {m} modes: {c.wall_time:.1f} s, "
                    + (f"change {change:.2g}" if previous is not None else "first of the mode ladder"))
            previous = c
            if change <= CONVERGED:
                break
    for w in speeds:
        m = chosen[w]
        rec.run(spec("paper3", f"SAMTB, paper basis, 3 modes (ω0 = {w:g})", w, modes=3, basis="paper"))
        rec.run(spec("eb", f"Euler–Bernoulli slope-angle, {m} modes (ω0 = {w:g})", w, theory="euler-bernoulli", modes=m))
        rec.run(spec("hybrid", f"hybrid coordinates, ref. [9], {m} modes (ω0 = {w:g})", w, theory="hybrid", modes=m))
        rec.run(spec("linear", f"linear (zero-order), {m} modes (ω0 = {w:g})", w, theory="linear", modes=m))
        start = time.perf_counter()
        fo_model = build_model(beam, Hub(), ModelOptions(theory="hybrid", modes=FIRST_ORDER_MODES))
        t_fo, v_fo, u_fo = first_order_history(fo_model, SpinUp(w, RAMP_TIME), DURATION, options.step)
        study.add(Curve(_key("firstorder", w), f"first-order coupling equations, ref. [9] (ω0 = {w:g})", t_fo, v_fo,
                        u_fo, {"omega0": w, "theory": "first-order (linearised hybrid)", "modes": FIRST_ORDER_MODES},
                        wall_time=time.perf_counter() - start))
        rec.say(f"first-order model (ref. [9]) ω0 = {w:g}: {time.perf_counter() - start:.1f} s")

    # -------------------------------------------------- divergence threshold of the linear model
    lin_model = build_model(beam, options=ModelOptions(theory="linear", modes=8))
    omega1 = response_scales(lin_model, SpinUp(1.0, RAMP_TIME), DURATION)[2]
    closed = 3.51602 * math.sqrt(props.bending_stiffness[0] / (props.mass[0] * beam.length**4))
    bracket = {}
    if options.sensitivity:
        for f in THRESHOLD_FACTORS:
            w = round(f * omega1, 4)
            c = rec.run(RunSpec(f"linear_threshold_{f:g}", f"linear, ω0 = {f:g} ω1 = {w:.3f} rad/s", beam,
                                ModelOptions(theory="linear", modes=8), SpinUp(w, RAMP_TIME), DURATION,
                                params={"omega0": w, "omega0_over_omega1": f}))
            bracket[f] = c

    # ---------------------------------------------------------------------- Exudyn cross-check
    checks = []
    if options.exudyn:
        for w in (w for w in CROSSCHECK_SPEEDS if w in chosen):
            ref = rec.run(spec("samtb_ri", f"SAMTB + rotary inertia, {chosen[w]} modes (ω0 = {w:g})", w,
                               modes=chosen[w], rotary=True))
            checks.append(exudyn_crosscheck(rec, ref, _key("exudyn", w), f"Fig. 3, ω0 = {w:g} rad/s", beam,
                                            Hub(), SpinUp(w, RAMP_TIME), DURATION, tolerance=1e-3))

    # ---------------------------------------------------------------------------- panels
    for w in speeds:
        keys = [_key(p, w) for p in ("samtb", "paper3", "eb", "firstorder", "hybrid", "linear")]
        if _key("exudyn", w) in study.curves:
            keys.append(_key("exudyn", w))
        study.panels.append(Panel(
            text.fill("panels.speed", omega=w), tuple(keys),
            styles={_key("samtb", w): dict(color="C0", lw=1.6, zorder=4, label=f"SAMTB ({chosen[w]} modes)"),
                    _key("paper3", w): dict(color="C0", lw=1.0, ls="--", label="SAMTB, 3 sine modes (paper)"),
                    _key("eb", w): dict(color="C2", lw=1.0, ls=":", label="Euler–Bernoulli (no shear)"),
                    _key("firstorder", w): dict(color="C1", lw=1.4, label="first-order coupling, ref. [9]"),
                    _key("hybrid", w): dict(color="C4", lw=1.0, ls="--", label="samtb 'hybrid' (nonlinear)"),
                    _key("linear", w): dict(color="C3", lw=1.0, ls="-.", label="linear (zero-order)"),
                    _key("exudyn", w): dict(color="k", lw=0, marker="o", ms=2.5, markevery=0.03,
                                            label="Exudyn GE beam")},
            ylim_from=(_key("samtb", w),)))

    # ---------------------------------------------------------------------------- tables
    rows = []
    for w in speeds:
        s, h, e, lin, p3, fo = (study.curves[_key(p, w)] for p in ("samtb", "hybrid", "eb", "linear", "paper3",
                                                                     "firstorder"))
        rows.append({
            "omega0": w, "modes": chosen[w], "samtb_peak_v": s.peak_v, "samtb_t_peak": s.t_peak,
            "first_order_peak_v": fo.peak_v, "first_order_rel_peak_diff": (fo.peak_v - s.peak_v) / s.peak_v,
            "first_order_rel_max_diff": max_rel_diff(fo, s),
            "hybrid_status": h.status, "hybrid_peak_v": h.peak_v if h.ok else math.nan,
            "hybrid_rel_peak_diff": (h.peak_v - s.peak_v) / s.peak_v if h.ok else math.nan,
            "hybrid_rel_max_diff": max_rel_diff(h, s) if h.ok else math.nan,
            "hybrid_end": h.t[-1], "eb_rel_max_diff": max_rel_diff(e, s),
            "hybrid_diff_over_slope2": ((h.peak_v - s.peak_v) / s.peak_v) / (s.peak_v / beam.length) ** 2
            if h.ok else math.nan,
            "paper3_rel_max_diff": max_rel_diff(p3, s), "linear_status": lin.status,
            "linear_end": lin.t[-1], "linear_peak_v": lin.peak_v,
        })
    study.tables.append(Table(text.fill("tables.peaks.title"), tuple(rows[0]), tuple(rows),
                              text.fill("tables.peaks.note")))
    if conv_rows:
        study.tables.append(Table(text.fill("tables.convergence.title"), tuple(conv_rows[0]), tuple(conv_rows),
                                  text.fill("tables.convergence.note")))
    if checks:
        study.tables.append(crosscheck_table(checks))

    # ---------------------------------------------------------------------------- claims
    by_w = {r["omega0"]: r for r in rows}
    agree = [w for w in speeds if abs(by_w[w]["first_order_rel_peak_diff"]) <= AGREE]
    diverged = [w for w in speeds if by_w[w]["hybrid_status"] != "ok"]
    claim = "claims.ref9"
    peaks = "; ".join(text.fill(f"{claim}.peak", omega=w, samtb=by_w[w]["samtb_peak_v"],
                                first_order=by_w[w]["first_order_peak_v"],
                                difference=by_w[w]["first_order_rel_peak_diff"]) for w in speeds)
    hybrid = ", ".join(
        text.fill(f"{claim}.hybrid_ok", difference=by_w[w]["hybrid_rel_peak_diff"], omega=w)
        if by_w[w]["hybrid_status"] == "ok" else
        text.fill(f"{claim}.hybrid_diverged", end=by_w[w]["hybrid_end"], omega=w)
        for w in speeds)
    verdict = "holds" if len(agree) == len(speeds) else ("partly holds" if agree else "does not hold")
    departures = []
    for w in diverged:
        s_c, h_c = study.curves[_key("samtb", w)], study.curves[_key("hybrid", w)]
        n = h_c.t.size
        off = np.flatnonzero(np.abs(h_c.v_tip - s_c.v_tip[:n]) > AGREE * s_c.peak_v)
        if off.size:
            i = int(off[0])
            departures.append(text.fill(f"{claim}.departure", omega=w, agree=AGREE, time=h_c.t[i],
                                        deflection=abs(s_c.v_tip[i]),
                                        deflection_over_length=abs(s_c.v_tip[i]) / beam.length, end=h_c.t[-1]))
    study.claims.append(Claim(
        "fig3", text.fill(f"{claim}.statement"), verdict,
        text.fill(f"{claim}.evidence", peaks=peaks, agree=AGREE, hybrid=hybrid,
                  agreeing=", ".join(f"{w:g}" for w in agree) or text.fill(f"{claim}.none"),
                  failure=text.fill(f"{claim}.failure", departures="; ".join(departures)) if diverged else ""),
        {**{f"rel_peak_diff_{w:g}": by_w[w]["first_order_rel_peak_diff"] for w in speeds},
         **{f"hybrid_rel_peak_diff_{w:g}": by_w[w]["hybrid_rel_peak_diff"] for w in speeds}}))

    eb = {w: by_w[w]["eb_rel_max_diff"] for w in speeds}
    worst = max(eb.values())
    claim = "claims.shear"
    study.claims.append(Claim(
        "fig3", text.fill(f"{claim}.statement"), "holds" if worst <= AGREE else "does not hold",
        text.fill(f"{claim}.evidence", worst=worst, agree=AGREE,
                  effects=", ".join(text.fill(f"{claim}.effect", effect=v, omega=w) for w, v in eb.items())),
        {f"shear_effect_{w:g}": v for w, v in eb.items()}))

    lin = {w: study.curves[_key("linear", w)] for w in speeds}
    above7 = [w for w in speeds if w >= 7]
    div_all = all(not lin[w].ok for w in above7)
    below = [w for w in speeds if w < omega1]
    bounded_below = bool(below) and all(lin[w].ok for w in below)
    claim = "claims.linear"
    runs = ", ".join(text.fill(f"{claim}.bracket_bounded", factor=f) if c.ok else
                     text.fill(f"{claim}.bracket_diverged", factor=f, end=c.t[-1]) for f, c in bracket.items())
    ok_bracket = (not bracket) or (bracket[THRESHOLD_FACTORS[0]].ok and not bracket[THRESHOLD_FACTORS[1]].ok)
    # the claim's threshold (7 rad/s) is its own: divergence below it (from omega1) leaves only its point
    early = [w for w in speeds if w < 7 and not lin[w].ok]
    study.claims.append(Claim(
        "fig3", text.fill(f"{claim}.statement"),
        ("partly holds" if early else "holds") if div_all and ok_bracket and bounded_below else "does not hold",
        text.fill(f"{claim}.evidence", omega1=omega1, closed=closed,
                  diverging=", ".join(text.fill(f"{claim}.diverges", omega=w, end=lin[w].t[-1])
                                      for w in speeds if not lin[w].ok),
                  bounded=", ".join(f"{w:g}" for w in speeds if lin[w].ok) or text.fill(f"{claim}.none"),
                  bracket=text.fill(f"{claim}.bracket", runs=runs) if bracket else ""),
        {"omega1": omega1, "omega1_closed_form": closed,
         **{f"linear_end_{w:g}": float(lin[w].t[-1]) for w in speeds}}))

    valid = [c for c in checks if c is not None]
    claim = "claims.correct"
    if valid:
        worst = max(c.rel_max for c in valid)
        study.claims.append(Claim(
            "fig3", text.fill(f"{claim}.statement"), "holds" if worst <= AGREE else "does not hold",
            text.fill(f"{claim}.evidence", checks="; ".join(text.fill(f"{claim}.check", check=c) for c in valid)),
            {f"exudyn_rel_max_{i}": c.rel_max for i, c in enumerate(valid)}))
    else:
        study.claims.append(Claim("fig3", text.fill(f"{claim}.statement"), "not checked",
                                  text.fill(f"{claim}.not_checked")))
    study.notes.append(text.fill("notes.paper_basis", differences=", ".join(
        text.fill("notes.paper_basis_speed", difference=by_w[w]["paper3_rel_max_diff"], omega=w) for w in speeds)))
    return rec.finish()
