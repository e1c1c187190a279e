"""Accuracy–cost curves: samtb against Exudyn's linear AND quadratic geometrically exact 2D beam elements.

Run:  python benchmarks/bench_exudyn_curve.py            (full grid, ~12-15 min on an idle 2-core machine)
      python benchmarks/bench_exudyn_curve.py --quick    (~2 min: small grids, 1 repeat)
Options: --cases kane4,kane10,wedge  --repeats N  --out DIR (CSV) --plot PATH (PNG)  --replot CSV (plot only)
         --run-cap S (skip Exudyn runs predicted longer than S seconds; default RUN_CAP)
         --make-reference (recompute the reference cache benchmarks/exudyn_curve_reference.csv and stop)

Cases (all 30 s simulated, output every 10 ms, the undeformed beam at rest at t = 0):

* ``kane4`` / ``kane10``: the Kane spin-up (examples/kane.toml: l = 8 m aluminium beam, Timoshenko, no rotary
  inertia, T_s = 15 s) at omega0 = 4 and 10 rad/s.
* ``wedge``: paper Fig. 5, deep root section (2) (src/samtb/reproduce/fgm.py: SECTIONS_FIG5[2], Rh = 0.4,
  Rb = 0.2, gradient case FIG5_CASE, N = 1), Timoshenko WITH rotary inertia, omega0 = 6 rad/s, T_s = 15 s.

Error of a configuration = max |v_tip - v_ref| / max |v_ref| on the common 10 ms output grid (over t <= the
case's ``window``, the whole 30 s unless said), against a converged reference read from the cache
:data:`REFERENCE_FILE` (histories only; they do not depend on the machine's load, so they are computed once
by ``--make-reference``, and the timed run does not spend its time on them):

* Kane: Exudyn's quadratic element at the finest level of a refinement sequence (8 -> 16 -> 32 elements,
  1 -> 0.5 -> 0.25 ms; the last change is printed); samtb at 24 modes, rtol 1e-9 must agree with it (printed;
  the CSV's ``error_vs_samtb_ref`` is each configuration's error against that samtb run).
* wedge: Exudyn's elements carry constant (element-averaged) properties; its sequence 8 -> 16 -> 32 quadratic
  elements (at :data:`WEDGE_STEP`) is still 2.8e-3 off, so a Richardson extrapolation of the three levels with
  their observed order (printed) must approach samtb at 12 modes, rtol 1e-9 — the reference of this case.

Timing (wall, ``time.perf_counter``), the median of ``--repeats`` runs (an Exudyn run over 5 s: one), everything in this one process:

* samtb: ``SimulationResult.stats.wall_time``, the compiled Radau integration alone (the model, its basis and
  quadrature are built before; numba compilation is excluded by a warm-up run; the derived outputs — torque,
  root loads, energies at the 3001 output times — are excluded and reported separately in ``total_wall``,
  which is the whole ``simulate_model`` call).
* Exudyn: ``mbs.SolveDynamic`` alone (``mbs.Assemble`` and the model build excluded; the sensor data and
  their spline onto the output grid excluded). Exudyn 1.13 generalised-alpha (rho_inf = 0.9), modified
  Newton with one Jacobian per step, EigenSparse — the settings of src/samtb/analysis/crosscheck.py. Its
  prescribed hub angle is a Python ``offsetUserFunction`` (called a few times per step, ~µs each).

Exudyn element types (``ObjectBeamGeometricallyExact2D``, Simo–Reissner beam): ``linear`` = 2 nodes per element,
``quadratic`` = 3 nodes per element (``nodeNumbers`` = [left, middle, right], the order that
``exudyn.beams.GenerateBeamElementsAlongLine`` gives a 3-node template). The chain is built here node by node
in that order so that each element carries its own element-averaged properties (for the graded wedge;
``_element_properties`` of crosscheck.py); for uniform beams it is the same chain the generator builds.

Grids: samtb over modes x rtol (:data:`SAMTB_FULL`); Exudyn over (elements, step) pairs along its efficient
frontier (:data:`EXUDYN_FULL`, :data:`EXUDYN_WEDGE`), run in order of work (nodes x steps); a configuration
predicted (from the seconds per node-step of the largest run so far) to cost more than :data:`SKIP_FACTOR` times the cheapest
one of its element that reached 1e-4, or more than :data:`RUN_CAP`, is skipped (printed as skipped).

Outputs: ``<out>/exudyn_curve.csv`` (every configuration), ``<plot>`` (error vs wall time, log-log, Pareto
fronts), and on stdout a table: per case and level, the cheapest samtb, Exudyn quadratic and Exudyn linear
configuration reaching it, their solve times and the ratios.
Deterministic: fixed grids, no random numbers; timings of course vary with the machine's load.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from samtb import Beam, Homogeneous, Hub, ModelOptions, SpinUp, TaperedSection, Tolerances  # noqa: E402
from samtb import build_model, simulate_model  # noqa: E402
from samtb.analysis.crosscheck import _element_properties, dynamic_settings, output_times  # noqa: E402
from samtb.common.files import write_csv  # noqa: E402

DURATION, OUTPUT_STEP = 30.0, 0.01
LEVELS = (1e-3, 1e-4)
WEDGE_STEP = 1e-3  # [s] the step of the wedge's Exudyn reference sequence (its time error << its element error)
LONG_RUN = 5.0     # [s] Exudyn runs longer than this are timed once, not repeated
KANE = Beam(8.0, TaperedSection(7.297e-5, 8.219e-9), Homogeneous(2767.0, 6.895e10, 0.3), 0.8333333333)


@dataclass(frozen=True)
class Case:
    """One benchmark case: beam, hub speed omega [rad/s], ramp time [s], rotary inertia on both sides."""

    key: str
    label: str
    beam: Beam
    omega: float
    ramp_time: float
    rotary: bool
    window: float = DURATION    # [s] errors are measured over t <= window


def cases() -> dict[str, Case]:
    from samtb.reproduce.common import wedge_beam
    from samtb.reproduce.fgm import FIG5_CASE, FIG5_INDEX, IN_PLANE, OMEGA, RAMP_TIME, RB, RH, SECTIONS_FIG5

    a, i = SECTIONS_FIG5[2]
    wedge = wedge_beam(a, i, rh=RH, rb=RB, in_plane=IN_PLANE, case=FIG5_CASE, index=FIG5_INDEX)
    return {
        "kane4": Case("kane4", "Kane spin-up, ω0 = 4 rad/s", KANE, 4.0, 15.0, False),
        "kane10": Case("kane10", "Kane spin-up, ω0 = 10 rad/s", KANE, 10.0, 15.0, False),
        "wedge": Case("wedge", "graded wedge (Fig. 5 sec. 2), ω0 = 6 rad/s", wedge, OMEGA, RAMP_TIME, True),
    }


# ---------------------------------------------------------------------------------------------- Exudyn
def exudyn_run(case: Case, elements: int, step: float, order: str, t_out: np.ndarray):
    """Tip deflection v_tip (floating frame) at ``t_out`` and the wall time of ``SolveDynamic`` alone."""
    import exudyn as exu
    import exudyn.itemInterface as items
    from scipy.interpolate import CubicSpline

    beam, length = case.beam, float(case.beam.length)
    props = _element_properties(beam, elements)
    motion = SpinUp(case.omega, case.ramp_time)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    per = 2 if order == "quadratic" else 1          # node intervals per element
    x_nodes = np.linspace(0.0, length, per * elements + 1)
    nodes = [mbs.AddNode(items.NodeRigidBody2D(referenceCoordinates=[float(x), 0.0, 0.0])) for x in x_nodes]
    h = length / elements
    for e in range(elements):
        nn = [nodes[per * e + k] for k in range(per + 1)]      # [left, (middle,) right]
        mbs.AddObject(items.ObjectBeamGeometricallyExact2D(
            nodeNumbers=nn, length=h, massPerLength=float(props["mass"][e]),
            crossSectionInertia=float(props["rotary"][e]) if case.rotary else 0.0,
            bendingStiffness=float(props["bending"][e]), axialStiffness=float(props["axial"][e]),
            shearStiffness=float(props["shear"][e])))
    root = nodes[0]
    n_ground = mbs.AddNode(items.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    for k in range(3):    # the clamp at the hub axis (r0 = 0): u_X = u_Y = 0, psi = theta(t)
        m_k = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=root, coordinate=k))
        kw = {"offsetUserFunction": lambda mbs_, t, item, offset: float(motion(t)[0])} if k == 2 else {}
        mbs.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[m_ground, m_k], **kw))
    s_tip = mbs.AddSensor(items.SensorNode(nodeNumber=nodes[-1], storeInternal=True,
                                           outputVariableType=exu.OutputVariableType.Position))
    mbs.Assemble()
    ss = dynamic_settings(exu, DURATION, step, bool(case.rotary))
    start = time.perf_counter()
    ok = mbs.SolveDynamic(ss)
    wall = time.perf_counter() - start
    tip = np.asarray(mbs.GetSensorStoredData(s_tip))
    t_rec = tip[:, 0]
    keep = np.concatenate([[True], np.diff(t_rec) > 1e-12 * DURATION])
    tip, t_rec = tip[keep], t_rec[keep]
    if not ok or t_rec[-1] < DURATION - 1e-9 * DURATION:
        return None, wall
    theta = np.array([motion(t)[0] for t in t_rec])
    y_f = -np.sin(theta) * tip[:, 1] + np.cos(theta) * tip[:, 2]
    return CubicSpline(t_rec, y_f)(t_out), wall


# ---------------------------------------------------------------------------------------------- samtb
def samtb_run(case: Case, modes: int, rtol: float):
    model = build_model(case.beam, Hub(), ModelOptions(modes=modes, rotary_inertia=case.rotary))
    start = time.perf_counter()
    r = simulate_model(model, SpinUp(case.omega, case.ramp_time), DURATION, OUTPUT_STEP,
                       tolerances=Tolerances(rtol=rtol), engine="compiled")
    total = time.perf_counter() - start
    return r.v_tip, r.stats.wall_time, total


# ---------------------------------------------------------------------------------------------- grids
#: samtb's modes x rtol grid (full): the whole curve, the defaults (5 modes, rtol 1e-6) included
SAMTB_FULL = [(m, r) for m in (3, 4, 5, 6, 8, 10, 12) for r in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)]
#: Exudyn's (elements, step [s]) pairs of the full run, chosen from the quick and partial full results
#: (benchmarks/exudyn_curve_quick.txt, exudyn_curve_full_partial.txt) along the efficient frontier instead of
#: the whole product: on the Kane beam the quadratic element's error is set by the step at >= 4 elements
#: (4 -> 8 el at 4 ms: no gain) and by the elements at 2 el; the linear element's by the elements down to
#: ~1e-4 (8 -> 32 el: 2.0e-3 -> 1.4e-4, 4 -> 2 ms: no gain) and then by the step (64 el: 4 -> 2 ms gains 3x).
#: At omega0 = 10 the quadratic element's 1e-4 needs > 4 elements (4 el: 1.4e-4 at 2 ms, 1.7e-4 at 1 ms) and a
#: step < 2 ms (8 el: 1.9e-4 at 2 ms). Each list brackets 1e-3 and 1e-4 on both sides at omega0 = 4 and 10.
EXUDYN_FULL = {
    "quadratic": [(1, 4e-3), (2, 8e-3), (2, 4e-3), (2, 2e-3), (3, 4e-3), (3, 2e-3), (4, 8e-3), (4, 4e-3),
                  (4, 3e-3), (4, 2e-3), (4, 1e-3), (6, 4e-3), (6, 2e-3), (6, 1.5e-3), (6, 1e-3), (8, 2e-3),
                  (8, 1.5e-3), (8, 1e-3),
                  (12, 1e-3), (12, 5e-4)],
    "linear": [(4, 4e-3), (8, 4e-3), (16, 4e-3), (16, 2e-3), (24, 4e-3), (32, 4e-3), (32, 2e-3), (48, 4e-3),
               (48, 2e-3), (64, 2e-3), (64, 1e-3), (96, 2e-3), (96, 1e-3), (128, 1e-3)],
}
#: the graded wedge: Exudyn's quadratic element is 4.5e-2 off at 8 elements and converges at second order
#: (benchmarks/exudyn_curve_reference.csv), so 1e-4 needs ~200 elements; at 2 ms its step error is ~7e-5
#: (16 el: 2 -> 0.5 ms), 1.6e-5 at 1 ms. The per-run cap and the 10x rule stop the grid where it gets too dear.
EXUDYN_WEDGE = {
    "quadratic": [(4, 2e-3), (8, 4e-3), (8, 2e-3), (16, 2e-3), (32, 2e-3), (48, 2e-3), (64, 2e-3), (96, 2e-3),
                  (128, 2e-3), (128, 1e-3), (192, 1e-3), (256, 1e-3)],
    "linear": [(8, 2e-3), (16, 2e-3), (32, 2e-3), (64, 2e-3), (128, 2e-3), (256, 2e-3), (256, 1e-3),
               (512, 2e-3)],
}
SKIP_FACTOR = 10.0  # skip an Exudyn configuration predicted to cost > 10x the cheapest one of its element at 1e-4
RUN_CAP = 120.0     # [s] and any predicted to take longer than this (idle; the wedge's finest take ~1 min)


def grids(quick: bool, key: str = "kane4"):
    """The configurations of case ``key``: the full grid, or the quick one (a few points on each side)."""
    if quick and key == "wedge":
        return {"samtb": [(m, r) for m in (3, 5, 8) for r in (1e-4, 1e-6, 1e-7)],
                "linear": [(32, 2e-3), (64, 2e-3)], "quadratic": [(8, 2e-3), (16, 2e-3), (32, 2e-3), (64, 2e-3)]}
    if quick:
        return {"samtb": [(m, r) for m in (3, 5, 8) for r in (1e-3, 1e-4, 1e-6)],
                "linear": [(e, s) for e in (8, 32) for s in (4e-3, 2e-3)],
                "quadratic": [(e, s) for e in (2, 4, 8) for s in (4e-3, 2e-3)] + [(4, 1e-3)]}
    exu = EXUDYN_WEDGE if key == "wedge" else EXUDYN_FULL
    return {"samtb": SAMTB_FULL, **exu}


def work(order: str, elements: int, step: float) -> float:
    """Exudyn's work estimate, nodes x steps: what its wall time scales with (to order the grid, predict)."""
    per = 2 if order == "quadratic" else 1
    return (per * elements + 1) * DURATION / step


# ---------------------------------------------------------------------------------------------- references
REFERENCE_FILE = ROOT / "benchmarks" / "exudyn_curve_reference.csv"
#: samtb's reference, modes and rtol. The wedge's: 12 modes (24 modes at rtol 1e-9 took > 7 min there, 16
#: modes > 6 min, under load), converged to ~2e-6 of its peak: 12 -> 16 modes at rtol 1e-8 change 4.6e-7,
#: 12 modes at rtol 1e-8 -> 1e-9 1.5e-6, 16 modes at rtol 1e-8 vs 12 at 1e-9 1.6e-6 (explored once)
REF_SAMTB = {"kane": (24, 1e-9), "wedge": (12, 1e-9)}
REF_EXUDYN = {"kane": [(8, 1e-3), (16, 5e-4), (32, 2.5e-4)],      # elements doubled, step halved
              "wedge": [(8, WEDGE_STEP), (16, WEDGE_STEP), (32, WEDGE_STEP)]}   # h, h/2, h/4 at one step


def family(key: str) -> str:
    return "wedge" if key == "wedge" else "kane"


def ref_levels(key: str):
    return REF_EXUDYN[family(key)]


def column(key: str, what: str) -> str:
    return f"{key} {what}"


def exudyn_column(key: str, elements: int, step: float) -> str:
    return column(key, f"exudyn quadratic {elements} el {step * 1e3:g} ms")


def make_reference(keys, log, path: Path = REFERENCE_FILE):
    """Compute the reference histories and write them to ``path`` (the cache the benchmark reads).

    Per case: samtb at :data:`REF_SAMTB` and Exudyn's quadratic element along :data:`REF_EXUDYN`. The
    histories do not depend on the machine's load, so they are computed once (``--make-reference``, ~10 min
    idle) and the timed run only reads them. Columns of other cases already in ``path`` are kept.
    """
    all_cases = cases()
    t_out = output_times(DURATION, OUTPUT_STEP)
    data = {"t": t_out}
    if path.exists():   # keep the other cases' columns: one case can be recomputed alone
        data.update((k, v) for k, v in load_reference(path).items() if k.split(" ")[0] not in keys)
    samtb_run(all_cases[keys[0]], 5, 1e-6)          # warm-up: load or compile the kernels
    for key in keys:
        case = all_cases[key]
        start = time.perf_counter()
        modes, rtol = REF_SAMTB[family(key)]
        data[column(key, "samtb")] = samtb_run(case, modes, rtol)[0]
        log(f"  reference {key}: samtb {modes} modes, rtol {rtol:g}: {time.perf_counter() - start:.1f} s")
        for ne, dt in ref_levels(key):
            v, wall = exudyn_run(case, ne, dt, "quadratic", t_out)
            data[exudyn_column(key, ne, dt)] = v
            log(f"  reference {key}: Exudyn quadratic {ne} el, {dt * 1e3:g} ms: {wall:.1f} s")
    columns = list(data)
    write_csv(path, columns, np.column_stack([data[c] for c in columns]),
              comments=["reference histories of benchmarks/bench_exudyn_curve.py: v_tip [m] (floating frame) at "
                        "the 10 ms output grid; regenerate: python benchmarks/bench_exudyn_curve.py --make-reference",
                        f"samtb = {REF_SAMTB} (modes, rtol); exudyn quadratic = "
                        "ObjectBeamGeometricallyExact2D 3-node elements, crosscheck.dynamic_settings"])
    log(f"  written {path}")


def load_reference(path: Path = REFERENCE_FILE) -> dict[str, np.ndarray]:
    """The columns of the reference cache written by :func:`make_reference`."""
    import csv

    with open(path, newline="") as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    reader = csv.reader(lines)
    header = next(reader)
    values = np.array([[float(x) for x in row] for row in reader])
    return {name: values[:, k] for k, name in enumerate(header)}


def error(v, ref, window: float = DURATION) -> float:
    """max |v - ref| / max |ref| over the output times t <= ``window``."""
    keep = output_times(DURATION, OUTPUT_STEP) <= window + 1e-9
    return float(np.max(np.abs(v - ref)[keep]) / np.max(np.abs(ref)[keep]))


def richardson(h_values, window: float):
    """Observed order and extrapolation of a sequence at h, h/2, h/4 (the last three of ``h_values``).

    p = log2(||v_h - v_h/2|| / ||v_h/2 - v_h/4||) (max norms over the window); the extrapolated history is
    v* = v_h/4 + (v_h/4 - v_h/2) / (2^p - 1), i.e. the error model v_h = v* + C h^p.
    """
    v1, v2, v4 = h_values[-3:]
    keep = output_times(DURATION, OUTPUT_STEP) <= window + 1e-9
    d12, d24 = np.max(np.abs(v1 - v2)[keep]), np.max(np.abs(v2 - v4)[keep])
    p = math.log2(d12 / d24)
    return p, v4 + (v4 - v2) / (2.0 ** p - 1.0)


def reference_report(case: Case, ref_data, log):
    """The reference of ``case`` (the history errors are measured against) and its checks, printed."""
    key, win = case.key, case.window
    m_ref = REF_SAMTB[family(key)][0]
    v_samtb = ref_data[column(key, "samtb")]
    seq = [(ne, dt, ref_data[exudyn_column(key, ne, dt)]) for ne, dt in ref_levels(key)]
    peak = float(np.abs(v_samtb[output_times(DURATION, OUTPUT_STEP) <= win + 1e-9]).max())
    info = {"window": win, "peak": peak}
    prev = None
    for ne, dt, v in seq:
        change = error(v, prev, win) if prev is not None else math.nan
        log(f"  reference Exudyn quadratic {ne:3d} el, {dt * 1e3:g} ms: change from previous level {change:.2e}, "
            f"off samtb {m_ref} modes {error(v, v_samtb, win):.2e}")
        prev = v
        info["last_change"] = change
    if key == "wedge":
        p, extrap = richardson([v for _, _, v in seq], win)
        info.update(order=p, extrapolated=error(extrap, v_samtb, win), finest=error(seq[-1][2], v_samtb, win))
        log(f"  Richardson on Exudyn {seq[-3][0]}/{seq[-2][0]}/{seq[-1][0]} el: observed order {p:.2f}; "
            f"extrapolated Exudyn off samtb {info['extrapolated']:.2e} (finest {info['finest']:.2e})")
        ref, info["ref_name"] = v_samtb, f"samtb {m_ref} modes, rtol {REF_SAMTB[family(key)][1]:g}"
    else:
        ref, info["ref_name"] = seq[-1][2], f"Exudyn quadratic {seq[-1][0]} el, {seq[-1][1] * 1e3:g} ms"
    info["agree"] = error(v_samtb, seq[-1][2], win)
    info["ref_modes"] = m_ref
    log(f"  reference: {info['ref_name']}; samtb {m_ref} modes vs Exudyn finest {info['agree']:.2e} of "
        f"max|v_tip| = {peak:.6g} m (t <= {win:g} s)")
    return ref, v_samtb, info


def run_case(case: Case, grid, repeats: int, ref_data, log, run_cap: float = RUN_CAP):
    t_out = output_times(DURATION, OUTPUT_STEP)
    log(f"\n== {case.label}")
    ref, v_samtb_ref, info = reference_report(case, ref_data, log)
    win = case.window
    samtb_run(case, 5, 1e-6)                    # warm-up: load or compile the kernels
    rows = []
    for modes, rtol in grid["samtb"]:
        samtb_run(case, modes, rtol)            # warm-up of this model size
        res = [samtb_run(case, modes, rtol) for _ in range(repeats)]
        v = res[-1][0]
        row = {"case": case.key, "code": "samtb", "element": "modal", "size": modes, "size_unit": "modes",
               "setting": rtol, "setting_unit": "rtol", "wall": statistics.median(r[1] for r in res),
               "total_wall": statistics.median(r[2] for r in res), "error": error(v, ref, win),
               "error_vs_samtb_ref": error(v, v_samtb_ref, win)}
        rows.append(row)
        log(f"  samtb  {modes:3d} modes rtol {rtol:7.0e}: solve {row['wall']:8.4f} s (total {row['total_wall']:.4f})"
            f"  error {row['error']:.2e}")
    for order in ("linear", "quadratic"):
        best = math.inf         # the cheapest wall of this element reaching the finest level
        rate = 0.0              # [s per node-step] of the largest run so far, to predict a configuration's wall
        for ne, dt in sorted(grid[order], key=lambda c: work(order, *c)):
            predicted = rate * work(order, ne, dt)
            if predicted > min(run_cap, SKIP_FACTOR * best):
                log(f"  exudyn {order:9s} {ne:3d} el {dt * 1e3:5.2g} ms: skipped (predicted {predicted:.1f} s > "
                    f"{'the cap' if predicted > run_cap else f'{SKIP_FACTOR:g}x the cheapest at {LEVELS[-1]:g}'})")
                continue
            res = [exudyn_run(case, ne, dt, order, t_out)]
            if res[0][1] < LONG_RUN:    # a run longer than LONG_RUN is timed once (its noise is small)
                res += [exudyn_run(case, ne, dt, order, t_out) for _ in range(repeats - 1)]
            v = res[-1][0]
            wall = statistics.median(r[1] for r in res)
            rate = wall / work(order, ne, dt)   # runs go by work: the last is the largest, the least overhead-biased
            err = error(v, ref, win) if v is not None else math.inf
            if err <= LEVELS[-1]:
                best = min(best, wall)
            row = {"case": case.key, "code": "exudyn", "element": order, "size": ne, "size_unit": "elements",
                   "setting": dt, "setting_unit": "step_s", "wall": wall, "total_wall": wall, "error": err,
                   "error_vs_samtb_ref": error(v, v_samtb_ref, win) if v is not None else math.inf}
            rows.append(row)
            log(f"  exudyn {order:9s} {ne:3d} el {dt * 1e3:5.2g} ms: solve {wall:8.3f} s  error {err:.2e}")
    return rows, info


def cheapest(rows, code, level):
    ok = [r for r in rows if r["code"] == code and r["error"] <= level]
    return min(ok, key=lambda r: r["wall"]) if ok else None


def pareto(rows):
    """The configurations no other beats in both wall time and error."""
    front, best = [], math.inf
    for r in sorted(rows, key=lambda r: (r["wall"], r["error"])):
        if r["error"] < best:
            front.append(r)
            best = r["error"]
    return front


def plot(all_rows, keys, labels, path: Path):
    from samtb.io.plotting import figure, save_figure

    fig = figure(figsize=(4.2 * len(keys), 4.6))
    axes = np.atleast_1d(fig.subplots(1, len(keys)))
    styles = {("samtb", "modal"): ("C0", "o", "samtb (modes × rtol)"),
              ("exudyn", "quadratic"): ("C3", "s", "Exudyn quadratic (el. × step)"),
              ("exudyn", "linear"): ("C2", "^", "Exudyn linear (el. × step)")}
    for ax, key in zip(axes, keys):
        rows = [r for r in all_rows if r["case"] == key and np.isfinite(r["error"])]
        for (code, element), (color, marker, label) in styles.items():
            pts = [r for r in rows if r["code"] == code and r["element"] == element]
            if not pts:
                continue
            ax.loglog([r["wall"] for r in pts], [r["error"] for r in pts], marker, color=color, ms=4, alpha=0.45,
                      mec="none")
            front = pareto(pts)
            ax.loglog([r["wall"] for r in front], [r["error"] for r in front], "-", marker=marker, color=color,
                      ms=5, label=label)
        for level in LEVELS:
            ax.axhline(level, color="0.6", lw=0.8, ls=":")
        ax.set_xlabel("wall time of the solve [s]")
        ax.set_title(labels[key], fontsize=10)
        ax.grid(alpha=0.3, which="major")
    axes[0].set_ylabel("max |Δv_tip| / max |v_tip|")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=3, fontsize=9,
               title="lines: Pareto fronts; faint points: the rest of each grid; dotted: 1e-3, 1e-4",
               title_fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path)


def read_rows(path: Path) -> list[dict]:
    """The rows of a CSV written by :func:`main` (numbers back to floats, sizes to ints)."""
    import csv

    with open(path, newline="") as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    rows = []
    for r in csv.DictReader(lines):
        for k in ("setting", "wall", "total_wall", "error", "error_vs_samtb_ref"):
            r[k] = float(r[k])
        r["size"] = int(r["size"])
        rows.append(r)
    return rows


def ratio(num, den) -> str:
    return f"{num['wall'] / den['wall']:.1f}x" if num and den else "n/a"


def short(r) -> str:
    """A configuration and its solve time, compactly (the summary table)."""
    if r is None:
        return "none on the grid"
    if r["code"] == "samtb":
        return f"{r['size']} m, {r['setting']:.0e}: {r['wall']:.3f} s"
    return f"{r['size']} el, {r['setting'] * 1e3:g} ms: {r['wall']:.2f} s"


def summary(all_rows, keys, info, log):
    """The cheapest configuration of each code and element at each level, and the ratios to samtb's."""
    log(f"\n{'case':7s} {'level':>6s}  {'samtb (modes, rtol)':24s} {'Exudyn quadratic':24s} {'Exudyn linear':24s} "
        f"{'quad/samtb':>10s} {'lin/samtb':>10s}")
    for key in keys:
        rows = [r for r in all_rows if r["case"] == key]
        quad = [r for r in rows if r["element"] == "quadratic"]
        lin = [r for r in rows if r["element"] == "linear"]
        for level in LEVELS:
            s, q, li = cheapest(rows, "samtb", level), cheapest(quad, "exudyn", level), cheapest(lin, "exudyn", level)
            log(f"{key:7s} {level:6.0e}  {short(s):24s} {short(q):24s} {short(li):24s} {ratio(q, s):>10s} "
                f"{ratio(li, s):>10s}")
        i = info[key]
        extra = (f"; Exudyn sequence's observed order {i['order']:.2f}, its Richardson extrapolation "
                 f"{i['extrapolated']:.1e} off samtb" if "order" in i else "")
        log(f"{'':7s} reference {i['ref_name']} (t <= {i['window']:g} s); samtb {i['ref_modes']} modes vs Exudyn "
            f"finest {i['agree']:.1e}; last Exudyn refinement change {i['last_change']:.1e}{extra}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small grids, one repeat")
    parser.add_argument("--cases", default="kane4,kane10,wedge")
    parser.add_argument("--repeats", type=int, default=None, help="timing repeats (median); default 3, quick 1")
    parser.add_argument("--out", default=str(ROOT / "benchmarks"), help="directory of exudyn_curve.csv")
    parser.add_argument("--plot", default=str(ROOT / "docs" / "benchmarks" / "accuracy_cost.png"))
    parser.add_argument("--replot", metavar="CSV", help="only redraw the plot from a CSV this script wrote")
    parser.add_argument("--reference", default=str(REFERENCE_FILE), help="the reference histories (cache)")
    parser.add_argument("--run-cap", type=float, default=RUN_CAP,
                        help=f"[s] skip an Exudyn run predicted to take longer (default {RUN_CAP:g})")
    parser.add_argument("--make-reference", action="store_true",
                        help="(re)compute the reference histories of --cases into --reference and stop")
    args = parser.parse_args()
    repeats = args.repeats or (1 if args.quick else 3)
    all_cases = cases()
    keys = [k for k in args.cases.split(",") if k]
    if args.replot:
        rows = read_rows(Path(args.replot))
        keys = list(dict.fromkeys(r["case"] for r in rows))
        plot(rows, keys, {k: all_cases[k].label for k in keys}, Path(args.plot))
        return
    import exudyn

    log = lambda s: print(s, flush=True)  # noqa: E731
    log(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; numpy {np.__version__}, "
        f"exudyn {exudyn.__version__}; repeats {repeats}{' (quick)' if args.quick else ''}")
    ref_path = Path(args.reference)
    if args.make_reference:
        make_reference(keys, log, ref_path)
        return
    if not ref_path.exists():
        log(f"no reference cache {ref_path}: computing it first (load-independent, ~10 min idle)")
        make_reference(list(all_cases), log, ref_path)
    ref_data = load_reference(ref_path)
    all_rows, info = [], {}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for key in keys:
        rows, info[key] = run_case(all_cases[key], grids(args.quick, key), repeats, ref_data, log, args.run_cap)
        all_rows += rows
        columns = list(all_rows[0])     # written after every case: a stopped run keeps the finished cases
        write_csv(out / "exudyn_curve.csv", columns, [[r[k] for k in columns] for r in all_rows],
                  comments=[f"python benchmarks/bench_exudyn_curve.py{' --quick' if args.quick else ''}; wall = solve "
                            "only (samtb: compiled integration; exudyn: SolveDynamic); total_wall = samtb's whole "
                            f"simulate_model; median of {repeats}; load average {os.getloadavg()[0]:.2f}"])
    plot(all_rows, keys, {k: all_cases[k].label for k in keys}, Path(args.plot))
    log(f"\nwritten {out / 'exudyn_curve.csv'} and {args.plot}")
    summary(all_rows, keys, info, log)


if __name__ == "__main__":
    main()
