"""The reproduction stage: the paper's figures (Figs. 3, 5–9) and tables (Tables 1–3), with judged claims.

A figure study ``figN(options, progress)`` returns a :class:`~samtb.reproduce.common.Study`
(:mod:`samtb.reproduce.kane`, :mod:`samtb.reproduce.fgm`); a table ``tableN()`` returns a
:class:`~samtb.reproduce.tables.TableReproduction` (:mod:`samtb.reproduce.tables`). Both are pure
computation; :mod:`samtb.reproduce.report` draws and writes them. Their words (claims, evidence,
notes) are data files, ``samtb/reproduce/claims/*.toml`` (:mod:`samtb.reproduce.texts`).

:data:`TARGETS` is the one list of what can be reproduced, in the order of the report (the paper's
order: its figures, then its tables). Everything else is built from it: :data:`FIGURES`,
:data:`TABLES`, the group names of :data:`GROUPS` (``figures``, ``tables``, ``all``), the command
line's choices (:data:`CHOICES`) and :func:`expand`.

May import from every stage before it (common, model, solve, analysis, io, sweep); only
:mod:`samtb.cli` imports it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

from samtb.common.errors import CaseError

__all__ = ["TARGETS", "Target", "FIGURES", "TABLES", "GROUPS", "CHOICES", "expand", "fig3", "fig5", "fig6", "fig7",
           "fig8", "fig9", "table1", "table2", "table3", "AGREE", "CLEAR", "CONVERGED", "Claim", "Curve", "Panel",
           "Study", "StudyOptions", "Table"]


@dataclass(frozen=True)
class Target:
    """One thing ``samtb reproduce`` can recompute.

    ``kind`` is ``"figure"`` (``compute(options, progress)`` returns a
    :class:`~samtb.reproduce.common.Study`) or ``"table"`` (``compute()`` returns a
    :class:`~samtb.reproduce.tables.TableReproduction`); ``label`` names it in the report.
    """

    name: str
    kind: str
    label: str
    function: str   #: ``module:function`` of the study, imported when it is first called

    @property
    def compute(self) -> Callable:
        module, _, name = self.function.partition(":")
        return getattr(importlib.import_module(module), name)


class _Deferred:
    """A target's function, imported on first call: listing the targets (the command line's choices)
    must not import every study and its dependencies."""

    def __init__(self, target: Target):
        self.target = target

    def __call__(self, *args, **kwargs):
        return self.target.compute(*args, **kwargs)

    def __repr__(self) -> str:
        return f"<{self.target.function}>"


#: every target, in the order of the report
TARGETS: dict[str, Target] = {t.name: t for t in (
    Target("fig3", "figure", "Fig. 3", "samtb.reproduce.kane:fig3"),
    Target("fig5", "figure", "Fig. 5", "samtb.reproduce.fgm:fig5"),
    Target("fig6", "figure", "Fig. 6", "samtb.reproduce.fgm:fig6"),
    Target("fig7", "figure", "Fig. 7", "samtb.reproduce.fgm:fig7"),
    Target("fig8", "figure", "Fig. 8", "samtb.reproduce.fgm:fig8"),
    Target("fig9", "figure", "Fig. 9", "samtb.reproduce.fgm:fig9"),
    Target("table1", "table", "Table 1", "samtb.reproduce.tables:table1"),
    Target("table2", "table", "Table 2", "samtb.reproduce.tables:table2"),
    Target("table3", "table", "Table 3", "samtb.reproduce.tables:table3"),
)}

#: figure name -> study function (``FIGURES["fig6"](StudyOptions(quick=True))``)
FIGURES: dict[str, Callable] = {n: _Deferred(t) for n, t in TARGETS.items() if t.kind == "figure"}
#: table name -> reproduction function
TABLES: dict[str, Callable] = {n: _Deferred(t) for n, t in TARGETS.items() if t.kind == "table"}
#: the names that stand for several targets
GROUPS: dict[str, tuple[str, ...]] = {"tables": tuple(TABLES), "figures": tuple(FIGURES),
                                      "all": tuple(TABLES) + tuple(FIGURES)}
#: what ``samtb reproduce TARGET`` accepts: each table, ``tables``, each figure, ``figures``, ``all``
CHOICES: tuple[str, ...] = tuple(TABLES) + ("tables",) + tuple(FIGURES) + ("figures", "all")


def expand(target: str) -> tuple[list[str], list[str]]:
    """The (tables, figures) that ``target`` (a name of :data:`TARGETS` or :data:`GROUPS`) stands for."""
    if target not in TARGETS and target not in GROUPS:
        raise CaseError("target", target, f"must be one of {CHOICES}")
    names = GROUPS.get(target, (target,))
    return [n for n in names if n in TABLES], [n for n in names if n in FIGURES]


_COMMON = ("AGREE", "CLEAR", "CONVERGED", "Claim", "Curve", "Panel", "Study", "StudyOptions", "Table")


def __getattr__(name: str):
    """The study functions and the records of :mod:`samtb.reproduce.common`, imported when first used."""
    if name in TARGETS:
        return TARGETS[name].compute
    if name in _COMMON:
        return getattr(importlib.import_module("samtb.reproduce.common"), name)
    raise AttributeError(f"module 'samtb.reproduce' has no attribute {name!r}")
