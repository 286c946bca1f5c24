"""A second process that draws part of a report's plots, so the report takes
about half the time on a machine with two cores or more.

The worker is a plain subprocess (``python -m packfatigue.study.plot_worker``),
never a ``multiprocessing`` child, so a user's script is never imported again
and needs no ``if __name__ == "__main__"`` guard. It imports matplotlib as
soon as it starts (the command line starts it before the simulations, so
that cost is hidden), then reads the plot jobs: each batch pickled into a
file, whose name comes down its stdin. The plots of the loads alone (PSDs,
rainflow matrices, roads, drives, participation) are handed over as soon
as the loads are simulated (`offer_loads`, called by `Study.run`), so the
worker draws them while the damage and spectra stages run; the rest when
the report is written. The two processes then take the jobs from opposite
ends; each job is claimed by creating a marker file exclusively, so no
plot is drawn twice, and whatever the worker does not finish (it failed,
or took too long) the main process draws. The plots are the same bytes
whoever draws them, and in whichever order.

``PACKFATIGUE_PLOT_WORKERS=0`` draws everything in the main process (the
test suite does, to keep its processes few); the default is one worker when
the machine has more than one core.

>>> from packfatigue.study.plot_worker import workers_wanted
>>> workers_wanted({"PACKFATIGUE_PLOT_WORKERS": "0"})
0
"""

from __future__ import annotations

import contextlib
import gc
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

__all__ = ["PlotWorker", "workers_wanted", "prestart", "offer_loads", "discard", "draw_shared",
           "ENV"]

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
        #: jobs sent before the report (`offer`), and the folder they are drawn into
        self._early: list[Job] = []
        self._workdir: Path | None = None
        self._sent = 0  # job files written
        try:
            self._proc = subprocess.Popen(
                COMMAND,
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env)
        except OSError:
            self._proc = None

    def _send(self, proc: subprocess.Popen[bytes] | None, jobs: list[Job], folder: Path,
              from_back: bool) -> bool:
        """Write the jobs to a file in ``folder`` and their file's name down
        the pipe: a few bytes, so this process never waits on a worker
        that is still importing or drawing."""
        if proc is None or proc.stdin is None:
            return False
        self._sent += 1
        path = folder / f".jobs-{self._sent}"
        try:
            tmp = path.with_suffix(".part")
            tmp.write_bytes(pickle.dumps(jobs, protocol=pickle.HIGHEST_PROTOCOL))
            tmp.replace(path)
            pickle.dump((path, folder, from_back), proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            proc.stdin.flush()
        except (OSError, pickle.PicklingError, TypeError, AttributeError):
            return False
        return True

    def offer(self, jobs: list[Job]) -> None:
        """Hand the worker plots whose numbers are ready before the report
        is (the loads' plots, while the damage and spectra stages run): it
        draws them, in order, into a folder of its own, from which `draw`
        moves them into the report. Once; nothing happens if it fails."""
        if self._proc is None or self._early or not jobs:
            return
        try:
            folder = Path(tempfile.mkdtemp(prefix="packfatigue-plots-"))
        except OSError:
            return
        if self._send(self._proc, jobs, folder, False):
            self._early, self._workdir = list(jobs), folder
        else:
            shutil.rmtree(folder, ignore_errors=True)

    def draw(self, jobs: list[Job], pdir: Path,
             progress: Callable[[list[Any], str], Iterator[Any]]) -> None:
        """Draw every job into ``pdir``, sharing them with the worker."""
        proc, self._proc = self._proc, None
        folder = self._workdir or pdir
        offered = {name for name, _, _ in self._early}
        late = [job for job in jobs if job[0] not in offered]
        early = [job for job in reversed(jobs) if job[0] in offered]
        try:
            self._draw(proc, jobs, late, early, folder, progress)
            if folder != pdir:
                for name, _, _ in jobs:
                    shutil.move(folder / name, pdir / name)
        finally:
            if folder != pdir:
                shutil.rmtree(folder, ignore_errors=True)
            self._early, self._workdir = [], None

    def _draw(self, proc: subprocess.Popen[bytes] | None, jobs: list[Job], late: list[Job],
              early: list[Job], folder: Path,
              progress: Callable[[list[Any], str], Iterator[Any]]) -> None:
        # the worker takes the late jobs from the back once it has drawn the
        # early ones; this process the late ones from the front, then the
        # early ones from the back: each plot is claimed by one of them
        sent = self._send(proc, late, folder, True)
        if proc is not None and proc.stdin is not None:
            with contextlib.suppress(OSError):
                proc.stdin.close()
            proc.stdin = None  # communicate() below only reads
        if not sent and proc is not None:
            # a worker that took no jobs, or whose pipe broke: stopped before
            # this process draws everything (so no plot is half drawn by both)
            proc.kill()
            _stop(proc)
            proc = None
        mine: set[str] = set()
        for name, _, draw in progress(late + early, "plots"):
            if proc is None or _claim(folder, name):
                draw(folder / name)
                mine.add(name)
        done: set[str] = set()
        if proc is not None and proc.stdout is not None:
            try:
                out, _ = proc.communicate(timeout=WAIT_S)
                if proc.returncode == 0:
                    done = {ln for ln in out.decode("utf-8", "replace").splitlines() if ln}
            except Exception:  # a timeout or a broken pipe: this process draws the rest
                proc.kill()
                _stop(proc)
        for name, _, draw in jobs:  # what the worker did not finish
            if name not in mine and name not in done:
                draw(folder / name)
        for leftover in [*(f".claim-{name}" for name, _, _ in jobs),
                         *(f".jobs-{k}" for k in range(1, self._sent + 1))]:
            with contextlib.suppress(FileNotFoundError):
                (folder / leftover).unlink()

    def close(self) -> None:
        """Stop the worker if it was never used, and drop its folder."""
        proc, self._proc = self._proc, None
        if proc is not None:
            _stop(proc)
        if self._workdir is not None:
            shutil.rmtree(self._workdir, ignore_errors=True)
        self._early, self._workdir = [], None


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


def offer_loads(config: Mapping[str, Any], loads: list[Any]) -> None:
    """With a prestarted worker (a report is coming), hand it the plots of
    the loads now (`PlotWorker.offer`); `Study.run` calls it once the loads
    are simulated."""
    if _SHARED is not None:
        from .plots import plan_of_loads

        _SHARED.offer(plan_of_loads(config, loads))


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

    import matplotlib
    from matplotlib.figure import Figure

    from . import plots  # noqa: F401  (the modules the jobs' functions live in)
    from .plot_style import RC

    matplotlib.rcParams.update(RC)  # as the main process draws (`plot_style.drawing`)

    fig = Figure(figsize=(1, 1), dpi=50)  # the font cache and the Agg canvas, warmed
    fig.add_subplot().set_title("warm", y=1.0)
    fig.savefig(io.BytesIO(), format="png")
    gc.disable()  # a short-lived process: the collector's passes over matplotlib's cycles cost 7 %
    while True:
        try:
            path, folder, from_back = pickle.load(sys.stdin.buffer)
        except EOFError:
            # the main process waits for this process to end before it
            # writes the report: end now, without tearing matplotlib down
            sys.stdout.flush()
            os._exit(0)
        jobs = pickle.loads(path.read_bytes())
        for name, _, draw in (reversed(jobs) if from_back else jobs):
            if _claim(folder, name):
                draw(folder / name)
                sys.stdout.write(name + "\n")
                sys.stdout.flush()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_serve())
