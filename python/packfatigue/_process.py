"""How the ``packfatigue`` command's process is set up before its work:
OpenBLAS on one thread, glibc's malloc keeping freed memory, a locale that
decodes any file name. Each is a setting of the process, not of the
library: `packfatigue.cli` applies them, a user's script never gets them.
"""

from __future__ import annotations

import os
import sys

__all__ = ["one_blas_thread", "keep_freed_memory", "MALLOC_ENV", "any_locale"]


def one_blas_thread(environ: dict[str, str] | None = None) -> bool:
    """Have OpenBLAS (numpy's, scipy's) compute on one thread, unless the
    user chose (``OPENBLAS_NUM_THREADS`` set) or numpy is loaded already
    (then it is too late). packfatigue spreads its work over the cores
    itself (the roads on threads, the Rust kernels on the cores, sweep
    workers in processes); OpenBLAS threads beside those wait by spinning
    on the same cores and slowed the vehicle stage by 1.5-2x on two cores.
    The numbers do not change (docs/benchmarks.md). True if set here.

    >>> from packfatigue._process import one_blas_thread
    >>> env = {}
    >>> one_blas_thread(env), env
    (True, {'OPENBLAS_NUM_THREADS': '1'})
    >>> one_blas_thread({"OPENBLAS_NUM_THREADS": "2"})
    False
    """
    env = os.environ if environ is None else environ
    if "OPENBLAS_NUM_THREADS" in env or (environ is None and "numpy" in sys.modules):
        return False
    env["OPENBLAS_NUM_THREADS"] = "1"
    return True


#: glibc's malloc tunables `keep_freed_memory` sets (the environment
#: variables, for the plot worker) or leaves to the user when any is set.
MALLOC_ENV = {"MALLOC_MMAP_THRESHOLD_": str(32 << 20), "MALLOC_TRIM_THRESHOLD_": str(1 << 30)}


def keep_freed_memory(environ: dict[str, str] | None = None) -> bool:
    """Have glibc's malloc keep the memory a run frees for its next arrays
    (blocks up to 32 MB from the heap, not mapped and unmapped each time;
    the heap not trimmed below 1 GB): a run allocates and frees its
    arrays (the roads' outputs, some 30 MB each) over and over, and every
    fresh mapping is paid again in page faults, 0.1-0.15 s of system time
    in ``packfatigue run``. Set in this process (``mallopt``) and for its
    children (the environment), only on glibc and unless the user set any
    ``MALLOC_*`` variable; the numbers do not change. True if set here.

    >>> from packfatigue._process import keep_freed_memory
    >>> keep_freed_memory({"MALLOC_ARENA_MAX": "2"})
    False
    """
    import platform

    env = os.environ if environ is None else environ
    if any(k.startswith("MALLOC_") for k in env) or platform.libc_ver()[0] != "glibc":
        return False
    env.update(MALLOC_ENV)
    if environ is None:
        try:
            import ctypes

            libc = ctypes.CDLL(None)
            libc.mallopt(-3, int(MALLOC_ENV["MALLOC_MMAP_THRESHOLD_"]))  # M_MMAP_THRESHOLD
            libc.mallopt(-1, int(MALLOC_ENV["MALLOC_TRIM_THRESHOLD_"]))  # M_TRIM_THRESHOLD
        except (OSError, AttributeError):  # no mallopt here: malloc as it was
            pass
    return True


def any_locale() -> None:
    """Output that the terminal's encoding cannot show is written with
    backslash escapes (``PYTHONIOENCODING=ascii``, a C locale), never an
    ``UnicodeEncodeError`` after the work is done."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None and getattr(stream, "errors", "strict") == "strict":
            try:
                reconfigure(errors="backslashreplace")
            except (ValueError, OSError):  # pragma: no cover - a stream that cannot
                pass
