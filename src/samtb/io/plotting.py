"""Figures (matplotlib, Agg backend) of results and analyses: tip histories, Campbell diagrams."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from samtb.common.files import atomic_write

if TYPE_CHECKING:   # not at run time: the plot worker (samtb.io.plot_worker) draws without the model's imports
    from samtb.solve.results import SimulationResult

__all__ = ["plot_tip", "tip_data", "draw_tip", "plot_campbell", "plot_bode", "plot_refinement", "figure", "save_figure"]


def figure(*args, **kwargs):
    """A new matplotlib figure on the non-interactive Agg canvas (no display needed)."""
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure(*args, **kwargs)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig, path, dpi: int = 120, tight: bool = True) -> Path:
    """Write ``fig`` to ``path`` atomically (format from the suffix); ``tight``: crop to the drawn extent
    (matplotlib then draws the figure twice, once to measure it)."""
    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    box = "tight" if tight else None
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt, bbox_inches=box))


def plot_tip(result: SimulationResult, path, title: str | None = None) -> Path:
    """Tip deflection v_tip and axial deformation u_tip (floating frame) against time, as a PNG."""
    return draw_tip(path=path, **tip_data(result, title))


def tip_data(result: SimulationResult, title: str | None = None) -> dict:
    """What :func:`plot_tip` draws of ``result``: the keyword arguments of :func:`draw_tip` but ``path``
    (plain arrays and a string, so that the plot worker can be sent them)."""
    opts = result.model.options
    return {"t": result.t, "v_tip": result.v_tip, "u_tip": result.u_tip,
            "title": title or f"{result.metadata.get('case', 'samtb')}: {opts.theory}, {opts.modes} modes, {opts.basis} basis"}


def draw_tip(t, v_tip, u_tip, title: str, path) -> Path:
    """The PNG of :func:`plot_tip` from the histories: time [s], tip deformations v_tip, u_tip [m]."""
    fig = figure(figsize=(7.0, 5.0))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(t, v_tip * 1e3, lw=1.2)
    # short labels: the long names ran from one panel into the other at this size (issue 13)
    ax1.set_ylabel("tip transverse $v$ [mm]")
    ax1.grid(alpha=0.3)
    ax2.plot(t, u_tip * 1e3, lw=1.2, color="C1")
    ax2.set_ylabel("tip axial $u$ [mm]")
    fig.align_ylabels((ax1, ax2))
    ax2.set_xlabel("time $t$ [s]")
    ax2.grid(alpha=0.3)
    ax1.set_title(title)
    # fixed margins that hold the labels, instead of a tight bounding box: one drawing instead of two,
    # ~30 % of the PNG's time (docs/benchmarks.md, "First run and start-up")
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.1, top=0.93, hspace=0.12)
    return save_figure(fig, path, tight=False)


def plot_campbell(c, path, title: str | None = None) -> Path:
    """The Campbell diagram ``c`` (:class:`samtb.analysis.campbell.Campbell`) as a PNG: branches, engine-order
    lines, critical speeds, veering zones."""
    import numpy as np

    fig = figure(figsize=(7.5, 5.5))
    ax = fig.subplots()
    s = c.speeds
    top = np.nanmax(c.frequencies) * 1.05     # the branches asked for set the scale
    labelled = []                               # heights (fractions of top) of the order labels placed
    for n, o in enumerate(c.engine_orders):
        ax.plot(s, o * s, color="0.6", lw=0.8, ls="--", zorder=1,
                label="engine orders " + ", ".join(f"{k}×" for k in c.engine_orders) if n == 0 else None)
        sx = min(s[-1], top / o)
        # a label is placed only where it has room: orders that all end low on the right edge (a slow
        # hub under fast modes) would print on top of each other; the legend names them instead
        h = o * sx / top
        if all(abs(h - other) > 0.04 for other in labelled):
            labelled.append(h)
            ax.annotate(f"{o}×", (sx, o * sx), fontsize=8, color="0.4", xytext=(-14, 2) if sx == s[-1] else (2, 2),
                        textcoords="offset points")
    flag = c.in_veering()
    for b in range(c.frequencies.shape[1]):
        line, = ax.plot(s, c.frequencies[:, b], lw=1.4, label=f"mode {b + 1}", zorder=2)
        if flag[:, b].any():
            ax.plot(np.where(flag[:, b], s, np.nan), np.where(flag[:, b], c.frequencies[:, b], np.nan),
                    lw=4.0, alpha=0.3, color=line.get_color(), zorder=2)
    if c.critical_speeds:
        ax.plot([cs.speed for cs in c.critical_speeds], [cs.frequency for cs in c.critical_speeds], "o",
                mfc="none", mec="k", ms=6, zorder=3, label="critical speeds")
    for e in c.veerings:
        ax.annotate("veering", (e.speed, e.frequency), fontsize=7, xytext=(4, -10), textcoords="offset points")
    ax.set_ylim(0.0, top)
    ax.set_xlim(s[0], s[-1])
    if c.dimensionless:
        ax.set_xlabel(r"speed $\lambda$")
        ax.set_ylabel(r"frequency $\omega\sqrt{\rho_0A_0l^4/E_0I_0}$")
    else:
        ax.set_xlabel(r"hub speed $\Omega$ [rad/s]")
        ax.set_ylabel(r"natural frequency $\omega$ [rad/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    shaded = "; shaded: veering" if flag.any() else ""
    ax.set_title(title or f"{c.name}: Campbell diagram ({c.model}, {c.theory}){shaded}")
    return save_figure(fig, path)


def plot_bode(omega, responses: dict, path, title: str | None = None) -> Path:
    """Bode plot (magnitude in dB of its own unit, phase in degrees) of the complex ``responses``
    ``{label: G(i omega)}`` over the angular frequencies ``omega`` [rad/s], as a PNG."""
    import numpy as np

    fig = figure(figsize=(7.5, 6.0))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for label, g in responses.items():
        g = np.asarray(g)
        ax1.semilogx(omega, 20.0 * np.log10(np.abs(g)), lw=1.3, label=label)
        ax2.semilogx(omega, np.degrees(np.unwrap(np.angle(g))), lw=1.3, label=label)
    ax1.set_ylabel("magnitude [dB]")
    ax2.set_ylabel("phase [deg]")
    ax2.set_xlabel(r"angular frequency $\omega$ [rad/s]")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
    ax1.legend(fontsize=8)
    ax1.set_title(title or "frequency response")
    return save_figure(fig, path)


def plot_refinement(studies, path, title: str | None = None) -> Path:
    """A refinement study (:func:`samtb.analysis.refinement.refine`) as a PNG: the error the rate is fitted to
    (history error, or largest frequency error; filled markers) and the peak or per-frequency errors (open,
    thin) against the modes per field, log scale, with each basis's fitted rate (dashed) and the fit floor."""
    import numpy as np

    fig = figure(figsize=(7.0, 5.0))
    ax = fig.subplots()
    floors = []
    for k, s in enumerate(studies):
        color = f"C{k}"
        n = np.asarray(s.sizes, float)
        tiny = 1e-16
        ax.semilogy(n, np.maximum(s.fitted, tiny), "o-", color=color, lw=1.5,
                    label=f"{s.basis}: {s.fitted_name}")
        if s.kind == "simulation":
            ax.semilogy(n, np.maximum(s.errors[:, 0], tiny), "s:", mfc="none", color=color, lw=0.9,
                        label=f"{s.basis}: peak |v_tip| error")
        if s.rate is not None:
            nf = np.linspace(min(s.rate.sizes), max(s.rate.sizes), 50)
            what = f"a = {s.rate.value:.2f}" if s.rate.kind == "spectral" else f"p = {s.rate.value:.2f}"
            ax.semilogy(nf, s.rate(nf), "--", color=color, lw=1.0, alpha=0.8,
                        label=f"{s.basis}: fit, {s.rate.kind}, {what}")
        floors.append(s.floor)
    if floors:
        ax.axhline(max(floors), color="0.5", lw=0.8, ls="-.", label=f"fit floor {max(floors):.1g}")
    s0 = studies[0]
    ax.set_xlabel("modes per field $N$")
    ax.set_ylabel(f"relative error (reference: {s0.reference_basis} basis, {s0.reference_size} modes)")
    ax.grid(alpha=0.3, which="both")
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    # below the axes: inside, the legend would hide the errors it names
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)
    ax.set_title(title or "refinement study", fontsize=10)
    return save_figure(fig, path)
