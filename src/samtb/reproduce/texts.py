"""The words of the reproduction: claim statements, evidence, notes and captions, kept as data.

Each figure and table has a TOML file in ``samtb/reproduce/claims/`` (shipped with the package,
read through :mod:`importlib.resources`). A text is a :meth:`str.format` template whose fields
are filled from the numbers a study computes, so the Python modules hold the computation and the
verdict logic, and the data files hold the prose. Besides the standard format specifications a
field may use two report formats:

* ``{x:pct}``, ``{x:pct3}``: :func:`pct`, a fraction as a percentage with
  2 (or the given number of) significant digits;
* ``{x:sig}``, ``{x:sig2}``: :func:`fmt`, 4 (or the given number of)
  significant digits, "—" for a missing value.

Literal braces are doubled, as in any format string (``Rh ∈ {{{ratios}}}``). A field without a
value raises :class:`KeyError`: no text leaves the package with a placeholder in it.
"""

from __future__ import annotations

import functools
import math
import string
import tomllib
from importlib import resources
from typing import Any

__all__ = ["Texts", "texts", "fill", "fmt", "pct", "TEXT_FILES"]

#: the data files in ``samtb/reproduce/claims/`` (without ``.toml``)
TEXT_FILES = ("common", "report", "fgm", "fig3", "fig5", "fig6", "fig7", "fig8", "fig9", "table1", "table2",
              "table3")


def fmt(x: float, digits: int = 4) -> str:
    """A number for the report: ``digits`` significant digits ("—" for a missing value)."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{digits}g}"


def pct(x: float, digits: int = 2) -> str:
    """A fraction as a percentage for the report: ``digits`` significant digits ("—" for a missing value)."""
    if x is None or not math.isfinite(x):
        return "—"
    return f"{100 * x:.{digits}g} %"


class _Formatter(string.Formatter):
    """:meth:`str.format` plus the report formats ``pct[N]`` and ``sig[N]``."""

    REPORT_FORMATS = {"pct": pct, "sig": fmt}

    def format_field(self, value: Any, format_spec: str) -> str:
        kind = format_spec.rstrip("0123456789")
        if kind in self.REPORT_FORMATS:
            digits = format_spec[len(kind):]
            function = self.REPORT_FORMATS[kind]
            return function(value, int(digits)) if digits else function(value)
        return super().format_field(value, format_spec)


_FORMATTER = _Formatter()


def fill(template: str, /, **values: Any) -> str:
    """``template`` with its fields replaced by ``values`` (extra values are ignored)."""
    return _FORMATTER.vformat(template, (), values)


class Texts:
    """The templates of one data file; ``key`` is a dotted path into its tables (``"claims.deep.evidence"``)."""

    def __init__(self, name: str, data: dict):
        self.name, self.data = name, data

    def template(self, key: str) -> Any:
        node: Any = self.data
        for part in key.split("."):
            try:
                node = node[part]
            except (KeyError, TypeError):
                raise KeyError(f"claims/{self.name}.toml has no text {key!r}") from None
        return node

    def fill(self, key: str, /, **values: Any) -> str:
        """The text ``key`` with its fields filled from ``values``."""
        return fill(self.template(key), **values)

    def fill_all(self, key: str, /, **values: Any) -> list[str]:
        """The list of texts ``key``, each filled from ``values``."""
        return [fill(t, **values) for t in self.template(key)]

    def header(self, prefix: list[str] = (), /, **values: Any) -> dict:
        """``title``, ``paper``, ``parameters`` (after ``prefix``) and ``choices``: the head of a :class:`Study`."""
        return {"title": self.fill("title", **values), "paper": self.fill("paper", **values),
                "parameters": list(prefix) + self.fill_all("parameters", **values),
                "choices": self.fill_all("choices", **values)}


@functools.cache
def texts(name: str) -> Texts:
    """The data file ``samtb/reproduce/claims/<name>.toml``, parsed once."""
    source = resources.files("samtb.reproduce").joinpath("claims").joinpath(f"{name}.toml")
    with source.open("rb") as fh:
        return Texts(name, tomllib.load(fh))
