"""``samtb animate RESULT.nc -o beam.gif``: the deformed beam on the rotating hub, deformation magnified.

The NetCDF result of ``samtb simulate CASE.toml -o RESULT.nc`` holds the hub angle and the deformed
axis at every output time (:mod:`samtb.io.animation`); the animation shows, in the inertial frame (or,
with ``--frame floating``, in the frame turning with the hub), the hub, the undeformed axis and the
deformed axis with its deformation multiplied by ``--scale`` (stated on every frame; default: a round
factor that makes the largest transverse deflection about a fifth of the length).
"""

from __future__ import annotations

from pathlib import Path

import click

from samtb.cli.common import check_output_path, guarded

__all__ = ["register"]


def _scale(value: str):
    """None for 'auto', else the factor; a bad value is a CaseError (one line, exit 2)."""
    from samtb.io.case import CaseError

    if value == "auto":
        return None
    try:
        k = float(value)
    except ValueError:
        k = float("nan")
    if not (0 < k < float("inf")):
        raise CaseError("--scale", value, "must be 'auto' or a finite number > 0")
    return k


def register(main: click.Group) -> None:
    @main.command()
    @click.argument("result_file", type=click.Path(path_type=Path))
    @click.option("-o", "--output", type=click.Path(path_type=Path), default=None,
                  help="Animation file, .gif (or .mp4 with ffmpeg); default RESULT.gif.")
    @click.option("--scale", default="auto", show_default=True,
                  help="Deformation magnification factor, or 'auto' (max deflection ≈ l/5).")
    @click.option("--frames", type=click.IntRange(1, 2000), default=150, show_default=True,
                  help="Number of frames, spread evenly over the history.")
    @click.option("--fps", type=click.FloatRange(min=0.5, max=60.0), default=20.0, show_default=True,
                  help="Frames per second.")
    @click.option("--frame", "frame", type=click.Choice(["inertial", "floating"]), default="inertial",
                  show_default=True, help="Draw in the inertial frame or in the frame turning with the hub.")
    @click.option("-q", "--quiet", is_flag=True, help="No summary.")
    @guarded
    def animate(result_file, output, scale, frames, fps, frame, quiet):
        """Animate RESULT_FILE (a NetCDF result of `samtb simulate -o RUN.nc`) as a GIF of the deformed beam."""
        from samtb.io.animation import animate as run, load_history
        from samtb.io.case import CaseError

        if not result_file.is_file():
            raise CaseError("RESULT_FILE", str(result_file), "no such file")
        k = _scale(scale)
        output = check_output_path(output or result_file.with_suffix(".gif"), suffixes=(".gif", ".mp4"))
        history = load_history(result_file)
        path, used = run(history, output, scale=k, frames=frames, fps=fps, frame=frame)
        if not quiet:
            click.echo(f"wrote {path}: {min(frames, history.t.size)} frames, t = {history.t[0]:g}–{history.t[-1]:g} s, "
                       f"deformation magnified × {used:g} ({frame} frame)")
