"""Figures (matplotlib, Agg backend): the last stage of the data flow; nothing upstream imports this."""

from __future__ import annotations

from pathlib import Path

from samtb.common.files import atomic_write
from samtb.solve.results import SimulationResult

__all__ = ["plot_tip", "figure", "save_figure"]


def figure(*args, **kwargs):
    """A new matplotlib figure on the non-interactive Agg canvas (no display needed)."""
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure(*args, **kwargs)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig, path, dpi: int = 120) -> Path:
    """Write ``fig`` to ``path`` atomically (format from the suffix)."""
    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt, bbox_inches="tight"))


def plot_tip(result: SimulationResult, path, title: str | None = None) -> Path:
    """Tip deflection v_tip and axial deformation u_tip (floating frame) against time, as a PNG."""
    fig = figure(figsize=(7.0, 5.0))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(result.t, result.v_tip * 1e3, lw=1.2)
    ax1.set_ylabel("tip transverse deformation $v$ [mm]")
    ax1.grid(alpha=0.3)
    ax2.plot(result.t, result.u_tip * 1e3, lw=1.2, color="C1")
    ax2.set_ylabel("tip axial deformation $u$ [mm]")
    ax2.set_xlabel("time $t$ [s]")
    ax2.grid(alpha=0.3)
    opts = result.model.options
    ax1.set_title(title or f"{result.metadata.get('case', 'samtb')}: {opts.theory}, {opts.modes} modes, {opts.basis} basis")
    return save_figure(fig, path)
