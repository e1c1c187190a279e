"""The paper's figure studies (Figs. 3, 5–9): pure computation returning curves, tables and judged claims.

Each ``figN(options, progress)`` returns a :class:`~samtb.reproduce.common.Study`;
:mod:`samtb.reproduce.report` draws and writes it. :data:`FIGURES` maps the
``samtb reproduce`` target names to these functions.
"""

from samtb.reproduce.common import AGREE, CLEAR, CONVERGED, Claim, Curve, Panel, Study, StudyOptions, Table
from samtb.reproduce.fgm import fig5, fig6, fig7, fig8, fig9
from samtb.reproduce.kane import fig3

FIGURES = {"fig3": fig3, "fig5": fig5, "fig6": fig6, "fig7": fig7, "fig8": fig8, "fig9": fig9}

__all__ = ["FIGURES", "fig3", "fig5", "fig6", "fig7", "fig8", "fig9", "AGREE", "CLEAR", "CONVERGED", "Claim", "Curve", "Panel",
           "Study", "StudyOptions", "Table"]
