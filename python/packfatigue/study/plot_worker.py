"""A second process that draws part of a report's plots, so the report takes
about half the time on a machine with two cores or more.

The worker is a plain subprocess (``python -m packfatigue.study.plot_worker``),
never a ``multiprocessing`` child, so a user's script is never imported again
and needs no ``if __name__ == "__main__"`` guard. It imports matplotlib as
soon as it starts (the command line starts it before the simulations, so
that cost is hidden), then reads the plot jobs (pickled) on its stdin. The
two processes take the jobs from opposite ends of the list; each job is
claimed by creating a marker file exclusively, so no plot is drawn twice,
and whatever the worker does not finish (it failed, or took too long) the
main process draws. The plots are the same bytes whoever draws them.

``PACKFATIGUE_PLOT_WORKERS=0`` draws everything in the main process (the
test suite does, to keep its processes few); the default is one worker when
the machine has more than one core.

>>> from packfatigue.study.plot_worker import workers_wanted
>>> workers_wanted({"PACKFATIGUE_PLOT_WORKERS": "0"})
0
"""

from __future__ import annotations

import contextlib
import os
import pickle
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

__all__ = ["PlotWorker", "workers_wanted", "prestart", "discard", "draw_shared", "ENV"]

ENV = "PACKFATIGUE_PLOT_WORKERS"

#: The worker's command line.
COMMAND = [sys.executable, "-m", "packfatigue.study.plot_worker"]

#: How long the main process waits for the worker's last plots [s].
WAIT_S = 120.0

Job = tuple[str, str, Callable[[Path], None]]


def workers_wanted(environ: Mapping[str, str] | None = None) -> int:
    """0 or 1: whether a plot worker is used (``PACKFATIGUE_PLOT_WORKERS``,
    default 1 on a machine with more than one core)."""
    env = os.environ if environ is None else environ
    raw = env.get(ENV, "").strip()
    if raw:
        try:
            return 1 if int(raw) > 0 else 0
        except ValueError:
            return 0
    return 1 if (os.cpu_count() or 1) > 1 else 0


def _claim(pdir: Path, name: str) -> bool:
    try:
        fd = os.open(pdir / f".claim-{name}", os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return False
    os.close(fd)
    return True


class PlotWorker:
    """The worker process, started now and warming up (imports) at once."""

    def __init__(self) -> None:
        env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
        self._proc: subprocess.Popen[bytes] | None
        try:
            self._proc = subprocess.Popen(
                COMMAND,
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env)
        except OSError:
            self._proc = None

    def draw(self, jobs: list[Job], pdir: Path,
             progress: Callable[[list[Any], str], Iterator[Any]]) -> None:
        """Draw every job into ``pdir``, sharing them with the worker."""
        proc, self._proc = self._proc, None
        sent = False
        if proc is not None and proc.stdin is not None:
            try:
                proc.stdin.write(pickle.dumps((jobs, pdir), protocol=pickle.HIGHEST_PROTOCOL))
                proc.stdin.close()
                proc.stdin = None  # sent: communicate() below only reads
                sent = True
            except (OSError, pickle.PicklingError, TypeError, AttributeError):
                sent = False
        mine: set[str] = set()
        for name, _, draw in progress(jobs, "plots"):
            if not sent or _claim(pdir, name):
                draw(pdir / name)
                mine.add(name)
        done: set[str] = set()
        if sent and proc is not None and proc.stdout is not None:
            deadline = time.monotonic() + WAIT_S
            try:
                out, _ = proc.communicate(timeout=max(1.0, deadline - time.monotonic()))
                if proc.returncode == 0:
                    done = {ln for ln in out.decode("utf-8", "replace").splitlines() if ln}
            except Exception:  # a timeout or a broken pipe: the main process draws the rest
                proc.kill()
                _stop(proc)
        elif proc is not None:
            _stop(proc)
        for name, _, draw in jobs:  # what the worker did not finish
            if name not in mine and name not in done:
                draw(pdir / name)
        for name, _, _ in jobs:
            with contextlib.suppress(FileNotFoundError):
                (pdir / f".claim-{name}").unlink()

    def close(self) -> None:
        """Stop the worker if it was never used."""
        proc, self._proc = self._proc, None
        if proc is not None:
            _stop(proc)


def _stop(proc: subprocess.Popen[bytes]) -> None:
    for pipe in (proc.stdin, proc.stdout):
        if pipe is not None:
            with contextlib.suppress(OSError):
                pipe.close()
    try:
        proc.wait(timeout=5.0)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


_SHARED: PlotWorker | None = None


def prestart() -> None:
    """Start the shared worker now (the command line does, before the
    simulations), if workers are wanted."""
    global _SHARED
    if _SHARED is None and workers_wanted():
        _SHARED = PlotWorker()


def discard() -> None:
    """Stop the shared worker if nothing used it (the run failed)."""
    global _SHARED
    worker, _SHARED = _SHARED, None
    if worker is not None:
        worker.close()


def draw_shared(jobs: list[Job], pdir: Path, progress: Callable[[list[Any], str], Iterator[Any]]
                ) -> None:
    """Draw the jobs with the prestarted worker, a new one, or alone."""
    global _SHARED
    worker, _SHARED = _SHARED, None
    if worker is None and workers_wanted() and len(jobs) >= 4:
        worker = PlotWorker()
    if worker is None:
        for name, _, draw in progress(jobs, "plots"):
            draw(pdir / name)
        return
    worker.draw(jobs, pdir, progress)


def _serve() -> int:  # pragma: no cover - runs in the worker process
    import io

    from matplotlib.figure import Figure

    from . import plots  # noqa: F401  (the modules the jobs' functions live in)

    fig = Figure(figsize=(1, 1), dpi=50)  # the font cache and the Agg canvas, warmed
    fig.add_subplot().set_title("warm", y=1.0)
    fig.savefig(io.BytesIO(), format="png")
    data = sys.stdin.buffer.read()
    if not data:
        return 0
    jobs, pdir = pickle.loads(data)
    for name, _, draw in reversed(jobs):
        if _claim(pdir, name):
            draw(pdir / name)
            sys.stdout.write(name + "\n")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_serve())
