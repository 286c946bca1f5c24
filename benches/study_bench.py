"""The default study end to end, as a user runs it: ``packfatigue run`` in a
fresh process (wall time, interpreter start and imports included) and the
stage timings it prints, per variant, the variants run in turn within each
round so that the machine's noise hits them alike:

- ``report``: the default (the report, the plot worker, the modes cache
  warm, OpenBLAS on one thread);
- ``report, one process``: the plots drawn in the main process only
  (``PACKFATIGUE_PLOT_WORKERS=0``);
- ``no report``: ``--no-report``;
- ``no report, cold cache``: a new, empty modes cache each run (the first
  run of a structure);
- ``no report, OpenBLAS 2 threads``: ``OPENBLAS_NUM_THREADS=2`` (the
  threads the command no longer starts).

With ``--baseline DIR`` (the ``python`` folder of another checkout, its
compiled core in place, e.g. ``git worktree add /tmp/base <commit>`` and
a copy of ``_core.abi3.so``), ``baseline: report`` and ``baseline: no
report`` run that code in the same rounds (``PYTHONPATH=DIR``).

The runs have their bytecode compiled, as an installed package does (pip
compiles it at install): ``PYTHONDONTWRITEBYTECODE`` is dropped, so the
warm-up run writes it for a source checkout (recompiling every module
costs about 0.2 s a run).

Each variant's ratio to its reference (``report`` or ``no report``) is the
median over the rounds of the ratio within a round. The load average
before and after is printed: on a shared machine quote it with the times.

    python benches/study_bench.py [--runs 3] [--variants report "no report"] [--baseline DIR]
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

#: name: (extra arguments, extra environment, fresh cache each run, reference)
VARIANTS: dict[str, tuple[list[str], dict[str, str], bool, str | None]] = {
    "report": ([], {}, False, None),
    "report, one process": ([], {"PACKFATIGUE_PLOT_WORKERS": "0"}, False, "report"),
    "no report": (["--no-report"], {}, False, None),
    "no report, cold cache": (["--no-report"], {}, True, "no report"),
    "no report, OpenBLAS 2 threads": (["--no-report"], {"OPENBLAS_NUM_THREADS": "2"}, False,
                                      "no report"),
}


def one(args: list[str], env: dict[str, str], out: str) -> tuple[float, dict[str, float]]:
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "packfatigue.cli", "run", "--out", out, "--no-progress",
                        *args], env=env, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    line = next(ln for ln in p.stdout.splitlines() if ln.startswith("stages [s]:"))
    stages = {k: float(v) for k, v in re.findall(r"(\w+) ([0-9.]+)", line.split(":", 1)[1])}
    return wall, stages


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next(ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover - not on Linux
        return "n/a"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--baseline", help="the python folder of the code to compare with")
    args = ap.parse_args()
    names = list(args.variants)
    if args.baseline:
        for ref in ("report", "no report"):
            extra = VARIANTS[ref][0]
            VARIANTS[f"baseline: {ref}"] = (extra, {"PYTHONPATH": os.path.abspath(args.baseline)},
                                            True, ref)
            names.append(f"baseline: {ref}")
    d = tempfile.mkdtemp()
    warm = os.path.join(d, "cache")
    # as an installed package runs: its bytecode compiled (pip compiles at
    # install; the warm-up run below writes it for a source checkout)
    base = {k: v for k, v in os.environ.items()
            if k not in ("OPENBLAS_NUM_THREADS", "PYTHONDONTWRITEBYTECODE")}
    rows: dict[str, list[tuple[float, dict[str, float]]]] = {n: [] for n in names}
    print(f"machine: {machine()}")
    print(f"load average (1, 5, 15 min) before: {load()}")
    try:
        # the warm cache: one run first, not counted
        one(["--no-report"], dict(base, PACKFATIGUE_CACHE_DIR=warm), os.path.join(d, "warmup"))
        for r in range(args.runs):
            for n in names:
                extra, env, cold, _ = VARIANTS[n]
                cache = os.path.join(d, f"cold{r}") if cold else warm
                rows[n].append(one(extra, dict(base, PACKFATIGUE_CACHE_DIR=cache, **env),
                                   os.path.join(d, f"out{names.index(n)}")))
    finally:
        shutil.rmtree(d, ignore_errors=True)
    print(f"load average (1, 5, 15 min) after: {load()}")
    print(f"{args.runs} rounds; ranges are min-max over the rounds")
    for n in names:
        walls = [w for w, _ in rows[n]]
        ref = VARIANTS[n][3]
        ratio = ""
        if ref in rows:
            q = [w / rw for (w, _), (rw, _) in zip(rows[n], rows[ref])]
            ratio = f", {statistics.median(q):.2f}x the wall of '{ref}' (median within a round)"
        print(f"{n}: wall {min(walls):.2f}-{max(walls):.2f} s (median {statistics.median(walls):.2f}){ratio}")
        for k in rows[n][0][1]:
            v = [s[k] for _, s in rows[n]]
            share = [100.0 * s[k] / s["total"] for _, s in rows[n]] if k != "total" else []
            pct = f"  ({min(share):.0f}-{max(share):.0f} % of the stages)" if share else ""
            line = f"  {k:8s} {min(v):.2f}-{max(v):.2f} s{pct}"
            if ref in rows and k in rows[ref][0][1]:
                q = [s[k] / rs[k] for (_, s), (_, rs) in zip(rows[n], rows[ref]) if rs[k] > 0]
                if q:
                    line += f"  x{statistics.median(q):.2f}"
            print(line)


if __name__ == "__main__":
    main()
