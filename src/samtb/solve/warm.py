"""Is the compiled engine's numba cache warm for this install, and filling it in the background.

The compiled engine (:mod:`samtb.solve.radau` over :mod:`samtb.solve.kernels`) costs ~40 s of numba
compilation the first time it runs after an installation; numba then keeps the machine code in its
on-disk cache (``__pycache__`` beside those modules, or ``NUMBA_CACHE_DIR``) and a later process loads
it in a fraction of a second. ``samtb simulate`` therefore asks :func:`cache_warm` first (a file
look-up, no compilation): when the cache is cold it runs the scipy engine (the same Radau IIA, equal to
the compiled engine to the tolerance of tests/solve/test_integrate.py) and starts
``python -m samtb.solve.warm`` (:func:`start_background_compile`), a detached low-priority process that
compiles the kernels and then writes the marker, for the next run.

The marker is a file ``samtb-compiled-<key>.ok`` in the cache directory; ``key`` hashes the samtb and
numba versions and the source of every module whose functions numba compiles, so an upgrade or an edit
makes the cache count as cold again. numba's own cache is keyed by the source files' time stamps: a file
touched without being changed still makes the next compiled run recompile (in the foreground), as before.

``SAMTB_NO_BACKGROUND_COMPILE=1`` turns the background process off; ``samtb simulate`` then compiles in
the foreground as it did before (else the fallback would never end: nothing would fill the cache).
"""

from __future__ import annotations

import hashlib
import os
import sys
import time
from pathlib import Path

__all__ = ["cache_directory", "cache_key", "marker_path", "cache_warm", "mark_warm", "background_allowed",
           "start_background_compile", "log_path", "main"]

#: The environment variable that turns the background compilation off (any value but "", "0").
NO_BACKGROUND_ENV = "SAMTB_NO_BACKGROUND_COMPILE"
#: A lock older than this [s] is taken to be left by a compilation that died.
STALE_LOCK = 900.0

_HERE = Path(__file__).resolve().parent
#: The modules whose source numba compiles into the engine (kernels imports the hub laws and load tables).
_SOURCES = (_HERE / "radau.py", _HERE / "kernels.py", _HERE.parent / "model" / "motion.py",
            _HERE.parent / "model" / "loads.py", _HERE.parent / "model" / "shaping.py")


def cache_directory() -> Path:
    """Where numba keeps the engine's cache: ``NUMBA_CACHE_DIR`` when set, else ``__pycache__`` here."""
    env = os.environ.get("NUMBA_CACHE_DIR")
    return Path(env) if env else _HERE / "__pycache__"


def cache_key() -> str:
    """16 hex digits of SHA-256 over the samtb and numba versions and the compiled modules' source."""
    from importlib.metadata import PackageNotFoundError, version

    from samtb import __version__

    try:
        numba_version = version("numba")
    except PackageNotFoundError:
        numba_version = "none"
    digest = hashlib.sha256(f"samtb {__version__} numba {numba_version} python {sys.version_info[:2]}".encode())
    for path in _SOURCES:
        digest.update(path.read_bytes() if path.is_file() else b"")
    return digest.hexdigest()[:16]


def marker_path() -> Path:
    return cache_directory() / f"samtb-compiled-{cache_key()}.ok"


def log_path() -> Path:
    """The log of the background compilation."""
    return cache_directory() / "samtb-background-compile.log"


def _lock_path() -> Path:
    return cache_directory() / "samtb-background-compile.lock"


def cache_warm() -> bool:
    """Whether the compiled engine's cache is filled for this install (marker and numba index present)."""
    try:
        if not marker_path().is_file():
            return False
        cache = cache_directory()
        return any(cache.glob("radau._radau_core-*.nbi")) and any(cache.glob("kernels.rhs-*.nbi"))
    except OSError:
        return False


def mark_warm() -> None:
    """Write the marker (after a successful compilation); a cache directory that cannot be written is no error."""
    try:
        path = marker_path()
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(f"compiled {time.strftime('%Y-%m-%d %H:%M:%S')} by process {os.getpid()}\n")
    except OSError:
        pass


def background_allowed() -> bool:
    """False when ``SAMTB_NO_BACKGROUND_COMPILE`` is set (to anything but "" or "0")."""
    return os.environ.get(NO_BACKGROUND_ENV, "") in ("", "0")


def _compiling_now() -> bool:
    """Whether a background compilation holds the lock (a live process, a recent lock)."""
    lock = _lock_path()
    try:
        age = time.time() - lock.stat().st_mtime
        pid = int(lock.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return False
    if age > STALE_LOCK:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def start_background_compile() -> Path | None:
    """Start ``python -m samtb.solve.warm`` detached (own session, output to :func:`log_path`), unless one
    runs already or the cache directory is not writable; returns the log's path, or None if none started.
    The process does not outlive its work and never changes the exit status of the command that started it."""
    import subprocess

    if _compiling_now():
        return log_path()
    log = log_path()
    try:
        log.parent.mkdir(parents=True, exist_ok=True)
        out = open(log, "w")
    except OSError:
        return None
    try:
        subprocess.Popen([sys.executable, "-m", "samtb.solve.warm"], stdin=subprocess.DEVNULL, stdout=out,
                         stderr=subprocess.STDOUT, start_new_session=True, close_fds=True, cwd=str(log.parent))
    except OSError:
        return None
    finally:
        out.close()
    return log


def _warm_runs() -> None:
    """Two short compiled runs that compile (or load) every kernel a run calls: a clamped spin-up, and a damped,
    loaded free hub (the dissipated-energy and external-work states, :func:`kernels.load_histories`); then the
    after-run check's kernels (:func:`kernels.embedded_residuals`, :func:`kernels.newmark`) on two samples."""
    from samtb.model.beam import Beam, Hub
    from samtb.model.equations import ModelOptions, build_model
    from samtb.model.loads import Loads
    from samtb.model.materials import Homogeneous
    from samtb.model.motion import FreeHub, SpinUp
    from samtb.model.sections import TaperedSection
    from samtb.solve.integrate import simulate_model

    beam = Beam(length=8.0, section=TaperedSection(area=7.297e-5, second_moment=8.219e-9),
                material=Homogeneous(density=2767.0, youngs_modulus=6.895e10, poisson_ratio=0.3))
    model = build_model(beam, Hub(), ModelOptions(modes=2))
    simulate_model(model, SpinUp(omega=1.0, ramp_time=0.5), 0.2, 0.1, engine="compiled")
    loaded = build_model(beam, Hub(radius=0.1, moment_of_inertia=1.0), ModelOptions(modes=2, retardation_time=1e-3),
                         loads=Loads(gravity=(0.0, -9.81)))
    simulate_model(loaded, FreeHub.constant(0.1), 0.2, 0.1, engine="compiled")
    import numpy as np

    from samtb.solve import kernels

    small, big = (kernels.pack(build_model(beam, Hub(), ModelOptions(modes=m)), None, strict=False) for m in (2, 4))
    t, zeros = np.array([0.0, 0.1]), np.zeros(2)
    q = np.zeros((2, small.n))
    _, mass = kernels.embedded_residuals(small, big, np.arange(small.n, dtype=np.int64), t, zeros, q, q, zeros, zeros)
    eye = np.eye(big.n)
    kernels.newmark(np.ascontiguousarray(mass), np.zeros((big.n, big.n)), np.stack([eye, eye]), np.zeros((2, big.n)),
                    np.zeros((2, big.n)), t, np.zeros(big.n), 0.5, 0.25, 1)


def main() -> int:
    """``python -m samtb.solve.warm``: compile the engine at low priority, then write the marker."""
    lock = _lock_path()
    try:
        os.nice(10)
    except (OSError, AttributeError):
        pass
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        lock.write_text(f"{os.getpid()}\n")
    except OSError:
        pass
    start = time.perf_counter()
    try:
        print(f"samtb: compiling the compiled engine into {cache_directory()}", flush=True)
        _warm_runs()
        mark_warm()
        print(f"samtb: done in {time.perf_counter() - start:.1f} s; marker {marker_path().name}", flush=True)
        return 0
    except Exception as exc:   # a log line, never a traceback on the user's terminal (there is none)
        print(f"samtb: the background compilation failed: {type(exc).__name__}: {exc}", flush=True)
        return 1
    finally:
        try:
            lock.unlink()
        except OSError:
            pass


if __name__ == "__main__":
    sys.exit(main())
