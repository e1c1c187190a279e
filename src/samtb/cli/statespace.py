"""``samtb statespace`` and ``samtb bode``: the linear model of a case's free hub and beam, and its frequency response.

Bad input is one line on stderr naming the flag and the value, exit status 2 (:func:`samtb.cli.guarded`):
the library's argument names (``speed``, ``about``, ``modes``) are turned into the flags here.
"""

from __future__ import annotations

from pathlib import Path

import click

from samtb.cli.common import check_output_path, guarded
from samtb.cli.vibration import flag_names

FLAGS = {"speed": "--speed", "about": "--about", "modes": "--modes"}


def _linear_model(case_file, speed, about, modes, tip_force):
    from samtb.api import linearise
    from samtb.io.case import load_case

    case = load_case(case_file)
    with flag_names(FLAGS):
        return case, linearise(case, about=about, speed=speed, modes=modes, tip_force=tip_force)


def _common(func):
    func = click.option("--tip-force", is_flag=True, help="Add a tip force normal to the beam [N] as a second input.")(func)
    func = click.option("--modes", "modes", type=int, default=None,
                        help="Keep the rigid-body mode and the K lowest flexible modes (default: every coordinate).")(func)
    func = click.option("--about", "about", type=str, default=None,
                        help="rest (q = 0, at rest) or steady (the steady state at --speed); default: steady with "
                             "--speed, else rest.")(func)
    func = click.option("--speed", "speed", type=float, default=None,
                        help="Hub speed [rad/s] of the steady state to linearise about.")(func)
    return click.argument("case_file", type=click.Path(dir_okay=False, path_type=Path))(func)


def register(main: click.Group) -> None:
    @main.command()
    @_common
    @click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), default=None,
                  help="The model as .npz: A, B, C, D, names and units (default: CASE_statespace.npz).")
    @click.option("-q", "--quiet", is_flag=True, help="No summary.")
    @guarded
    def statespace(case_file, speed, about, modes, tip_force, output, quiet):
        """The linear state-space model of CASE_FILE's beam on a free hub (docs/control.md "Linear models").

        States: hub angle, flexible coordinates (or modal coordinates with --modes) and their rates; inputs:
        hub torque [N m] (and the tip force [N]); outputs: theta [rad], theta_dot [rad/s], v_tip [m],
        root_bending_moment_elastic [N m].
        """
        import numpy as np

        output = check_output_path(output or Path(f"{Path(case_file).stem}_statespace.npz"), suffixes=(".npz",))
        case, ss = _linear_model(case_file, speed, about, modes, tip_force)
        ss.save(output)
        if not quiet:
            where = "rest" if ss.about == "rest" else f"the steady state at {ss.speed:g} rad/s"
            click.echo(f"case            {case.name}  (about {where})")
            click.echo(f"sizes           {ss.n_states} states, {len(ss.input_names)} inputs, "
                       f"{len(ss.output_names)} outputs"
                       + (f" ({ss.modes} flexible modes + the rigid-body mode)" if ss.modes else ""))
            click.echo(f"inputs          {', '.join(f'{n} [{u}]' for n, u in zip(ss.input_names, ss.input_units))}")
            click.echo(f"outputs         {', '.join(f'{n} [{u}]' for n, u in zip(ss.output_names, ss.output_units))}")
            p = ss.poles()
            osc = p[p.imag > 0]
            click.echo(f"poles           {np.sum(np.abs(p) < 1e-9 * max(1.0, np.abs(p).max()))} at 0 (the rigid body)"
                       f", {osc.size} oscillating pairs")
            for k, lam in enumerate(osc[:6]):
                zeta = max(0.0, -lam.real / abs(lam)) if abs(lam.real) > 1e-9 * abs(lam) else 0.0
                click.echo(f"  mode {k + 1:<9d} {lam.real:.6g} +/- {lam.imag:.6g}j  "
                           f"(omega_n = {abs(lam):.6g} rad/s, {abs(lam) / (2 * np.pi):.6g} Hz, zeta = {zeta:.3g})")
            click.echo(f"wrote           {output}")

    @main.command()
    @_common
    @click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), default=None,
                  help="PNG of the Bode plot (default: CASE_bode.png); the CSV goes beside it (.csv).")
    @click.option("--points", type=click.IntRange(min=10), default=600, show_default=True,
                  help="Frequencies on the log-spaced grid.")
    @click.option("-q", "--quiet", is_flag=True, help="No summary.")
    @guarded
    def bode(case_file, speed, about, modes, tip_force, output, points, quiet):
        """Frequency response of CASE_FILE from the hub torque to the hub angle and to the tip deflection.

        Over a tenth of the first flexible frequency to twice the third, as a PNG and a CSV: omega [rad/s],
        frequency [Hz], and magnitude and phase [deg] of theta/torque [rad/(N m)] and v_tip/torque [m/(N m)].
        """
        import numpy as np

        from samtb.analysis.statespace import default_frequencies
        from samtb.common.files import write_csv
        from samtb.io.plotting import plot_bode

        output = check_output_path(output or Path(f"{Path(case_file).stem}_bode.png"), suffixes=(".png",))
        csv_path = check_output_path(output.with_suffix(".csv"))
        case, ss = _linear_model(case_file, speed, about, modes, tip_force)
        w = default_frequencies(ss, points=points)
        g = ss.frequency_response(w)
        tau = ss.input_index("torque")
        th, v = g[:, ss.output_index("theta"), tau], g[:, ss.output_index("v_tip"), tau]
        columns = ("omega", "frequency_hz", "theta_magnitude", "theta_phase_deg", "v_tip_magnitude", "v_tip_phase_deg")
        rows = zip(w, w / (2 * np.pi), np.abs(th), np.degrees(np.unwrap(np.angle(th))), np.abs(v),
                   np.degrees(np.unwrap(np.angle(v))))
        write_csv(csv_path, columns, rows)
        plot_bode(w, {"hub angle / hub torque [rad/(N m)]": th, "tip deflection / hub torque [m/(N m)]": v}, output,
                  title=f"{case.name}: hub torque to hub angle and tip deflection (about {ss.about})")
        if not quiet:
            click.echo(f"case            {case.name}  ({ss.n_states} states, about {ss.about})")
            click.echo(f"frequencies     {w[0]:.6g} .. {w[-1]:.6g} rad/s, {w.size} points")
            f = ss.natural_frequencies[1:4]
            click.echo(f"resonances      {', '.join(f'{x:.6g}' for x in f)} rad/s (undamped, free hub)")
            click.echo(f"wrote           {output}, {csv_path}")
