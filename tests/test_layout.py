"""The package's data flow is one way (README, "Architecture"): a module imports only from its own stage
and the stages before it. Checked on the source, every import statement (including those inside
functions), so a reach back up fails here rather than in review."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "samtb"

#: stage order; ``api`` is the one-call facade over case files and the solver (after io, before sweep)
STAGES = ("common", "model", "solve", "analysis", "io", "api", "sweep", "reproduce", "cli")


def _stage(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "samtb" or len(parts) < 2:
        return None
    return parts[1] if parts[1] in STAGES else None


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.lineno, node.module
            if node.module == "samtb":
                for alias in node.names:
                    yield node.lineno, f"samtb.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name


MODULES = sorted(p for p in SRC.rglob("*.py") if _stage("samtb." + ".".join(p.relative_to(SRC).with_suffix("").parts)))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(SRC)))
def test_imports_flow_one_way(path):
    here = _stage("samtb." + ".".join(path.relative_to(SRC).with_suffix("").parts))
    upward = [f"line {line}: {module}" for line, module in _imports(path)
              if (there := _stage(module)) is not None and STAGES.index(there) > STAGES.index(here)]
    assert not upward, f"{path.relative_to(SRC)} ({here}) imports from a later stage: {upward}"


def test_no_relative_imports():
    """Absolute imports only: the stage of every import is visible where it stands."""
    relative = [f"{p.relative_to(SRC)}:{n.lineno}" for p in SRC.rglob("*.py")
                for n in ast.walk(ast.parse(p.read_text(encoding="utf-8")))
                if isinstance(n, ast.ImportFrom) and n.level > 0]
    assert not relative, relative


def test_every_subpackage_says_its_role():
    for package in STAGES:
        init = SRC / package / "__init__.py"
        if package == "api":
            continue
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8")))
        assert doc and len(doc.split()) >= 10, f"samtb.{package} has no docstring stating its role"


ROOT = SRC.parents[1]
SOURCES = sorted([*SRC.rglob("*.py"), *(ROOT / "benchmarks").glob("*.py"), *(ROOT / "examples").glob("*.py"),
                  *(ROOT / "tests").rglob("*.py")])


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_sources_compile_without_warnings(path):
    """No invalid escape sequence (a docstring's LaTeX ``\\mathcal`` outside a raw string: a DeprecationWarning
    now, a SyntaxError later) nor any other compile warning, and no docstring with a control character but the
    newline: LaTeX outside a raw string turns ``\\theta`` into a tab and "heta", ``\\big``, ``\\beta`` into a
    backspace, ``\\frac`` a form feed, ``\\rho`` a carriage return, ``\\varepsilon`` a vertical tab,
    ``\\alpha`` a bell."""
    import warnings

    text = path.read_text(encoding="utf-8")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tree = compile(text, str(path), "exec", ast.PyCF_ONLY_AST)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            doc = ast.get_docstring(node, clean=False)
            bad = sorted({hex(ord(c)) for c in doc or "" if ord(c) < 32 and c != "\n"})
            assert not bad, (path, getattr(node, "name", "module"), bad)
