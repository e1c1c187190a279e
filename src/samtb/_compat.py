"""The flat module names of samtb 0.1 (``samtb.vibration``, ``samtb.config``, ...), kept as deprecated aliases.

``import samtb.vibration`` still works and gives the module at its new place, with a
:class:`DeprecationWarning` naming it. New code imports from the stage subpackages.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

#: old module name -> new module name
MOVED = {
    "samtb.beam": "samtb.model.beam", "samtb.materials": "samtb.model.materials",
    "samtb.sections": "samtb.model.sections", "samtb.motion": "samtb.model.motion",
    "samtb.bases": "samtb.model.bases", "samtb.quadrature": "samtb.model.quadrature",
    "samtb.integrate": "samtb.solve.integrate", "samtb.radau": "samtb.solve.radau",
    "samtb.kernels": "samtb.solve.kernels", "samtb.statics": "samtb.solve.statics",
    "samtb.results": "samtb.solve.results",
    "samtb.vibration": "samtb.analysis.vibration", "samtb.campbell": "samtb.analysis.campbell",
    "samtb.crosscheck": "samtb.analysis.crosscheck", "samtb.store": "samtb.sweep.store",
    "samtb.config": "samtb.io.case", "samtb.plotting": "samtb.io.plotting", "samtb.animate": "samtb.io.animation",
    "samtb.tables": "samtb.reproduce.tables", "samtb.report": "samtb.reproduce.report",
    "samtb.studies": "samtb.reproduce", "samtb.studies.common": "samtb.reproduce.common",
    "samtb.studies.fgm": "samtb.reproduce.fgm", "samtb.studies.kane": "samtb.reproduce.kane",
    "samtb.cli_vibration": "samtb.cli.vibration", "samtb.cli_sweep": "samtb.cli.sweep",
    "samtb.cli_reproduce": "samtb.cli.reproduce", "samtb.cli_crosscheck": "samtb.cli.crosscheck",
    "samtb.cli_animate": "samtb.cli.animate",
}


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, name, path=None, target=None):
        if name not in MOVED:
            return None
        return importlib.util.spec_from_loader(name, self)

    def create_module(self, spec):
        new = MOVED[spec.name]
        warnings.warn(f"{spec.name} is deprecated: import {new}", DeprecationWarning, stacklevel=2)
        return importlib.import_module(new)

    def exec_module(self, module):
        pass


if not any(isinstance(f, _Alias) for f in sys.meta_path):
    sys.meta_path.append(_Alias())
