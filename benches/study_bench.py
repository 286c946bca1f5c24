"""The default study end to end, as a user runs it: ``packfatigue run`` in a
fresh process (wall time, interpreter start and imports included) and the
stage timings it prints, with the plot worker (the default on a machine with
two cores or more) and without it (``PACKFATIGUE_PLOT_WORKERS=0``), the two
alternating so the machine's noise hits both alike.

    python benches/study_bench.py [--runs 3]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time


def one(workers: str, out: str) -> tuple[float, dict[str, float]]:
    env = dict(os.environ, PACKFATIGUE_PLOT_WORKERS=workers)
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "packfatigue.cli", "run", "--out", out, "--no-progress"],
                       env=env, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    line = next(ln for ln in p.stdout.splitlines() if ln.startswith("stages [s]:"))
    stages = {k: float(v) for k, v in re.findall(r"(\w+) ([0-9.]+)", line.split(":", 1)[1])}
    return wall, stages


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    d = tempfile.mkdtemp()
    rows: dict[str, list[tuple[float, dict[str, float]]]] = {"1": [], "0": []}
    try:
        for _ in range(args.runs):
            for w in ("1", "0"):
                rows[w].append(one(w, os.path.join(d, f"out{w}")))
    finally:
        shutil.rmtree(d, ignore_errors=True)
    for w, label in (("1", "with the plot worker"), ("0", "one process")):
        walls = [r[0] for r in rows[w]]
        print(f"{label}: wall {min(walls):.2f}-{max(walls):.2f} s")
        for k in rows[w][0][1]:
            v = [r[1][k] for r in rows[w]]
            print(f"  {k:8s} {min(v):.2f}-{max(v):.2f} s")


if __name__ == "__main__":
    main()
