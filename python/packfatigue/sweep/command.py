"""The ``packfatigue sweep`` command: run a sweep file on a local Dask
cluster (or the one ``--scheduler`` or ``DASK_SCHEDULER_ADDRESS`` names),
store the finished variants as they come, write the table and the report.
The exit status is 0 when every variant ran, 1 when some failed (their
errors are in the table), 2 for a bad sweep file.

>>> from packfatigue.sweep.command import add_parser
>>> import argparse
>>> p = argparse.ArgumentParser(); add_parser(p.add_subparsers(dest="command"))
>>> p.parse_args(["sweep", "s.toml", "--in-process"]).in_process
True
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["add_parser", "run_command"]


def run_command(args: argparse.Namespace) -> int:
    from ..study import StudyError
    from . import run_spec
    from .spec import SweepConfigError, SweepSpec

    try:
        spec = SweepSpec.from_toml(args.sweep)
    except SweepConfigError as exc:
        print(f"packfatigue: error: {exc}", file=sys.stderr)
        return 2
    client: Any = "inprocess" if args.in_process else args.scheduler
    try:
        res = run_spec(spec, client=client, out=args.out, progress=not args.no_progress)
    except StudyError as exc:
        print(f"packfatigue: error: {exc}", file=sys.stderr)
        return 2
    out = res.write(args.out)
    n = res.table["variant"].n_unique()
    print(f"sweep ({spec.method}): {n} variants, {res.failed} failed, {res.skipped} done before; "
          f"table: {out / 'table.parquet'}; report: {out / 'report.html'}")
    if res.sensitivity is not None:
        print(res.sensitivity)
    return 1 if res.failed else 0


def add_parser(sub: Any) -> None:
    s = sub.add_parser(
        "sweep",
        help="run a study over parameter variants (grid, LHS, Morris, Sobol', seeds) on Dask",
        description="Run the study of a sweep file over its parameter variants on Dask "
        "distributed (a local cluster by default) and write the gathered table and report "
        "(docs/sweep.md).",
    )
    s.add_argument("sweep", help="sweep file (.toml): study, method, samples, [[parameters]]")
    s.add_argument("--out", default="packfatigue-sweep",
                   help="output directory (default packfatigue-sweep); finished variants are kept "
                   "there and not run again")
    s.add_argument("--scheduler", default=None,
                   help="address of an existing Dask scheduler (default: DASK_SCHEDULER_ADDRESS, "
                   "else a local cluster sized to the machine)")
    s.add_argument("--in-process", action="store_true", help="no Dask: one variant after the other")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(func=run_command)
