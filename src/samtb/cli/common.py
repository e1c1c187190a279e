"""What every command shares: exit codes, one-line errors, output-path checks, a progress line.

Every command turns bad input into one line on stderr naming the key and the
value, and exit status 2; a simulation that fails midway exits with 3 after
writing what it computed to ``<output>.partial<suffix>``.
"""

from __future__ import annotations

import functools
import os
import sys
import tempfile
import warnings
from pathlib import Path

import click


EXIT_INPUT = 2
EXIT_FAILED = 3


def fail(message: str, code: int = EXIT_INPUT):
    """Print ``samtb: error: MESSAGE`` as one line (control characters escaped) and exit with ``code``."""
    from samtb.common.errors import printable

    click.echo(f"samtb: error: {printable(message)}", err=True)
    sys.exit(code)


def guarded(func):
    """Report CaseError / ValueError / OSError as one line (exit 2), SimulationError as exit 3: never a traceback.

    Numerical warnings (overflow, ill-conditioned matrices) are silenced: a run
    that goes wrong ends in a SimulationError that says when and why.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        import numpy as np

        from samtb.common.errors import CaseError, SimulationError

        try:
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore", RuntimeWarning)   # includes scipy's LinAlgWarning
                return func(*args, **kwargs)
        except CaseError as exc:
            fail(str(exc))
        except SimulationError as exc:
            fail(str(exc), EXIT_FAILED)
        except ValueError as exc:
            fail(str(exc))
        except OSError as exc:   # a file that cannot be written or read: its path, on one line
            where = f"{exc.filename}: " if exc.filename else ""
            fail(f"{where}{exc.strerror or exc}")
        except KeyboardInterrupt:
            fail("interrupted", 130)
        except RecursionError:   # a structure nested deeper than any reader expects
            fail("the input is nested too deeply")
        except MemoryError:
            fail("out of memory (an output grid or a study too large for this machine?)")

    return wrapper


def check_output_path(path: Path, option: str = "-o/--output", suffixes=None) -> Path:
    """Fail (exit 2) before any work when ``path`` cannot be written (a name too long included)."""
    from samtb.common.errors import CaseError
    from samtb.common.files import name_max

    path = Path(path)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise CaseError(option, str(path), f"must end in one of {tuple(suffixes)}")
    parent = path.parent if str(path.parent) else Path(".")
    try:
        if parent.exists() and not parent.is_dir():
            raise CaseError(option, str(path), f"{str(parent)!r} is not a directory")
        if not parent.is_dir():
            raise CaseError(option, str(path), f"directory {str(parent)!r} does not exist")
    except OSError as exc:   # a parent path too long to look at
        raise CaseError(option, str(path), f"cannot be used ({exc.strerror or exc})") from None
    limit = name_max(parent)
    if len(path.name.encode()) > limit:
        raise CaseError(option, _short_path(path), f"the name is {len(path.name.encode())} bytes long, "
                                                  f"more than the {limit} of the file system")
    if path.is_dir():
        raise CaseError(option, str(path), "is a directory")
    if path.exists() and not os.access(path, os.W_OK):
        raise CaseError(option, str(path), "is not writable")
    # os.access answers "writable" to root even on a read-only directory or file system: try it
    try:
        fd, probe = tempfile.mkstemp(prefix=".samtb.", suffix=".probe", dir=parent)
    except OSError as exc:
        raise CaseError(option, str(path), f"directory {str(parent)!r} is not writable ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)
    return path


def _short_path(path: Path, keep: int = 60) -> str:
    """``path`` with a long name cut in the middle, so that the error stays one readable line."""
    text = str(path)
    return text if len(text) <= 2 * keep else f"{text[:keep]}...{text[-keep:]}"


class Progress:
    """A one-line progress indicator on stderr (only when stderr is a terminal)."""

    def __init__(self, total: float, label: str = "t"):
        self.total, self.label = total, label
        self.enabled = sys.stderr.isatty()
        self.last = -1

    def __call__(self, t: float):
        if not self.enabled:
            return
        pct = int(100 * t / self.total)
        if pct != self.last:
            self.last = pct
            click.echo(f"\r  {self.label} = {t:8.3f} / {self.total:g} s  [{pct:3d}%]", err=True, nl=False)

    def close(self):
        if self.enabled and self.last >= 0:
            click.echo("", err=True)


def check_output_directory(path: Path, option: str = "-o/--output") -> Path:
    """Create the output directory ``path`` if needed (its parent must exist); fail (exit 2) before any
    work when it is a file, cannot be created or is not writable."""
    from samtb.common.errors import CaseError

    path = Path(path)
    if path.exists() and not path.is_dir():
        raise CaseError(option, str(path), "exists and is not a directory")
    parent = path.parent if str(path.parent) else Path(".")
    if not path.exists():
        if not parent.is_dir():
            raise CaseError(option, str(path), f"directory {str(parent)!r} does not exist")
        try:
            path.mkdir()
        except OSError as exc:
            raise CaseError(option, str(path), f"cannot be created ({exc.strerror})") from None
    if not os.access(path, os.W_OK):
        raise CaseError(option, str(path), "is not writable")
    return path
