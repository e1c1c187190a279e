"""Input shaping of the slew: residual vibration vs the shaper's frequency error (docs/control.md, the figure
docs/control/shaping.png and the numbers quoted there).

Run: python docs/scripts/shaping_figure.py   (11 simulations, a few minutes on a shared 2-core machine)

The arm and the method are those of tests/solve/test_shaping.py: the 1 m aluminium arm of examples/slew.toml
(3 modes per field), a 0.2 rad cycloidal slew of 1.5 first clamped periods (a large unshaped residual), and the
first clamped mode's residual amplitude sqrt(eta^2 + (eta_dot / w1)^2) over two periods after the manoeuvre.
The shapers are designed at w_s = w1 / r for r = w1 / w_s in R; the measured ratio shaped / unshaped is plotted
over the undamped sensitivity curves of linear theory, ZV |cos(pi r / 2)| and ZVD cos^2(pi r / 2)
(Singer & Seering 1990). Prints a table (r, ZV measured, ZV theory, ZVD measured, ZVD theory).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "solve"))

from test_shaping import arm, first_mode, residuals  # noqa: E402  (the tests' arm and residual measure)

from samtb.io.plotting import figure, save_figure  # noqa: E402
from samtb.model.motion import Slew  # noqa: E402
from samtb.model.shaping import percentage_vibration, zv, zvd  # noqa: E402

R = (0.8, 0.9, 1.0, 1.1, 1.2)


def measure():
    model = arm()
    w1, phi, mqq = first_mode(model)
    ts = 1.5 * 2 * np.pi / w1
    base = residuals(model, Slew(0.2, ts, 0.0), w1, phi, mqq)[0]
    rows = []
    for r in R:
        zv_m = residuals(model, Slew(0.2, ts, 0.0, shaper=zv(w1 / r)), w1, phi, mqq)[0] / base
        zvd_m = residuals(model, Slew(0.2, ts, 0.0, shaper=zvd(w1 / r)), w1, phi, mqq)[0] / base
        rows.append((r, zv_m, abs(np.cos(np.pi * r / 2)), zvd_m, np.cos(np.pi * r / 2) ** 2))
        print(f"r = {r:.2f}: ZV {zv_m:.5f} (theory {rows[-1][2]:.5f}), ZVD {zvd_m:.5f} (theory {rows[-1][4]:.5f})",
              flush=True)
    return w1, np.array(rows)


def plot(w1, rows, path=REPO / "docs" / "control" / "shaping.png"):
    r = np.linspace(0.5, 1.5, 201)
    fig = figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    ax.axhline(1.0, color="0.5", lw=1, label="unshaped")
    ax.plot(r, percentage_vibration(zv(1.0), r), "C0-", label="ZV, theory |cos(πr/2)|")
    ax.plot(r, percentage_vibration(zvd(1.0), r), "C1-", label="ZVD, theory cos²(πr/2)")
    ax.plot(rows[:, 0], rows[:, 1], "C0o", label="ZV, samtb")
    ax.plot(rows[:, 0], rows[:, 3], "C1s", label="ZVD, samtb")
    ax.set_xlabel("r = ω₁ / ω_shaper (frequency ratio)")
    ax.set_ylabel("residual vibration, shaped / unshaped")
    ax.set_title(f"0.2 rad cycloidal slew of the 1 m arm (ω₁ = {w1:.2f} rad/s)")
    ax.set_ylim(0, 1.05)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, path)


if __name__ == "__main__":
    w1, rows = measure()
    print("wrote", plot(w1, rows))
