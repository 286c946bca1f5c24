"""The ``packfatigue`` command.

``packfatigue damage FILE --beta 5`` prints the rainflow summary and the
pseudo-damage of each channel of a signal file (.csv, .npy, .mat, .uff,
the formats a study reads); ``--example`` uses the bundled example signal.
``packfatigue modes`` prints the modes of an example structure or of a
Nastran bulk-data file; ``run`` and ``init`` run and write studies;
``explain A.toml --toward B.toml`` (or ``--toward reference``) gives the
chain of switches between two studies. Bad
input is an error message and exit status 2, never a traceback.

>>> from packfatigue.cli import build_parser
>>> args = build_parser().parse_args(["run", "study.toml", "--out", "results"])
>>> args.command, args.study, args.out
('run', 'study.toml', 'results')
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence

from ._process import any_locale, keep_freed_memory, one_blas_thread
from ._version import __version__

__all__ = ["main", "one_blas_thread"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(2, f"packfatigue: error: {message}\n")


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def _repeats(text: str) -> int:
    """``--repeats``: a whole number >= 1."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1 or n >= 2**63:
        raise argparse.ArgumentTypeError(
            f"must be a whole number of repetitions >= 1 (the load counted N times end to end); "
            f"got {text!r}")
    return n


def _workers(text: str) -> int:
    """``--workers``: a whole number >= 1."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if not 1 <= n <= 4096:
        raise argparse.ArgumentTypeError(
            f"must be a whole number of worker processes from 1 to 4096; got {text!r}")
    return n


def _cmd_damage(args: argparse.Namespace) -> int:
    from .fatigue import RainflowCounter
    from .fatigue.rainflow import check_beta, check_damage, check_hysteresis
    from .signals import example_signal_path, read_signal

    if args.example and args.file:
        raise ValueError("give either FILE or --example, not both")
    path = example_signal_path() if args.example else args.file
    if path is None:
        raise ValueError("give a signal file (FILE: .csv, .npy, .mat or .uff) or --example")
    check_beta(args.beta)
    check_hysteresis(args.hysteresis)
    columns = args.columns.split(",") if args.columns else None
    sig = read_signal(path, columns=columns, variable=args.variable)
    rows = []
    damages: list[float] = []
    for k, name in enumerate(sig.names):
        if args.repeats == 1:
            # streamed: a memory-mapped .npy of any size stays small
            c = RainflowCounter(beta=args.beta, measure=args.measure, hysteresis=args.hysteresis)
            c.push(sig.data[k])
            s = c.finish(args.residue).stats
        else:
            from . import _core
            from ._validate import as_signal

            b = float(args.beta)
            s = dict(_core.pseudo_damage_1d(
                as_signal(sig.data[k], ndims=(1,)), b, args.residue, args.hysteresis, args.repeats
            ))
            s["damage"] *= 1.0 if args.measure == "range" else 2.0**-b
        check_damage(s["damage"], s["max_range"], args.beta, measure=args.measure,
                     repeats=args.repeats, what=f" of channel {name}")
        damages.append(float(s["damage"]))
        rows.append((name, *(_fmt(s[key]) for key in ("full_cycles", "half_cycles", "max_range", "damage"))))
    unit = f"[unit^{args.beta:g}]"
    header = ("channel", "full cycles", "half cycles", "max range", f"pseudo-damage {unit}")
    if args.csv:  # every row, machine-readable, nothing else on stdout
        print(",".join(("channel", "full_cycles", "half_cycles", "max_range", "pseudo_damage")))
        for r in rows:
            print(",".join((_csv_cell(r[0]), *r[1:])))
        return 0
    n_ch, n_s = sig.data.shape
    print(f"signal: {path}")
    print(
        f"channels: {n_ch}, samples: {n_s}"
        + (f", sample interval: {sig.dt_s:g} s" if sig.dt_s else "")
    )
    if n_ch > n_s:
        print(f"note: {n_ch} channels of {n_s} samples each; if the file's columns are the "
              "channels, save it transposed (channels x samples: numpy.save(f, x.T))")
    print(
        f"rainflow: four-point, residue={args.residue}, hysteresis={args.hysteresis:g}; "
        f"pseudo-damage d = sum n S^beta, S = cycle {args.measure}, beta = {args.beta:g}"
        + (f", load repeated {args.repeats} times" if args.repeats != 1 else "")
    )
    shown = rows
    if len(rows) > MAX_ROWS:  # a summary: the most damaging channels, then the spread
        order = sorted(range(len(rows)), key=lambda k: -damages[k])
        shown = [rows[k] for k in order[:MAX_ROWS]]
        d = sorted(damages)
        print(f"the {MAX_ROWS} most damaging of {len(rows)} channels (--csv for every row); "
              f"pseudo-damage over all channels: min {_fmt(d[0])}, median "
              f"{_fmt(d[len(d) // 2])}, max {_fmt(d[-1])}")
    widths = [max(len(h), *(len(r[i]) for r in shown)) for i, h in enumerate(header)]
    print("  ".join(h.rjust(w) for h, w in zip(header, widths)))
    for r in shown:
        print("  ".join(v.rjust(w) for v, w in zip(r, widths)))
    return 0


#: Channels ``damage`` prints one per line; more are summarised (``--csv``: all).
MAX_ROWS = 20


def _csv_cell(text: str) -> str:
    return f'"{text.replace(chr(34), chr(34) * 2)}"' if any(c in text for c in ',"\n') else text


def _cmd_modes(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .modes import modes, plot_mode
    from .structure import Model, example_battery, example_vehicle, read_bdf

    if args.example and args.model:
        raise ValueError("give either a Nastran file (MODEL) or --example, not both")
    if not args.example and not args.model:
        raise ValueError("give a Nastran bulk-data file (MODEL: .bdf, .dat, .nas) or "
                         "--example battery|vehicle")
    if args.model:
        p = Path(args.model)
        if p.is_dir():
            raise ValueError(f"{p} is a directory; give a Nastran bulk-data file (.bdf, .dat, "
                             ".nas)")
        if not p.is_file():
            raise FileNotFoundError(f"no Nastran file at {p}; give the path of a bulk-data file "
                                    "(.bdf, .dat, .nas) or --example battery|vehicle")
        from .structure.nastran import UNIT_SYSTEMS

        if args.units not in UNIT_SYSTEMS:
            raise ValueError(f"--units must be one of {', '.join(UNIT_SYSTEMS)} (the unit system "
                             f"of {p.name}); got {args.units!r}")
        model = read_bdf(p, units=args.units)
    else:
        examples: dict[str, Callable[[], Model]] = {
            "battery": example_battery, "vehicle": example_vehicle}
        model = examples[args.example]()
    md = modes(model, f_max_hz=None if args.n_modes else args.f_max, n_modes=args.n_modes)
    print(f"model: {model!r}")
    print(f"modes: {len(md)} ({md.method} solver), rigid-body: {int(md.is_rigid.sum())}")
    print(f"{'mode':>5}  {'frequency [Hz]':>15}  rigid")
    for n, f, r in zip(md.numbers, md.frequencies_hz, md.is_rigid):
        print(f"{n:>5}  {f:>15.3f}  {'yes' if r else ''}")
    picture = _modes_picture(args)
    if picture is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        flex = [k for k in range(len(md)) if not md.is_rigid[k]][:4]
        fig = plt.figure(figsize=(12, 9))
        for i, k in enumerate(flex):
            ax = fig.add_subplot(2, 2, i + 1, projection="3d")
            plot_mode(md, k, model=model, ax=ax)
        fig.tight_layout()
        try:
            fig.savefig(picture, dpi=110)
        except OSError as exc:
            from ._files import unwritable

            raise unwritable(exc, picture) from None
        finally:
            plt.close(fig)
        print(f"mode shapes: {picture}")
    return 0


def _modes_picture(args: argparse.Namespace):  # -> Path | None
    """Where ``modes`` draws the mode shapes: ``--plot FILE``, else
    ``--out DIR``/modes.png, else nowhere (no file the user did not ask for)."""
    from pathlib import Path

    from ._files import check_parent

    if args.plot is not None and args.plot != "none":
        return check_parent(Path(args.plot))
    if args.out is None or args.plot == "none":
        return None
    out = Path(args.out).expanduser()
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file; give a folder for modes.png")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        from ._files import unwritable

        raise unwritable(exc, out / "modes.png") from None
    return out / "modes.png"


def _add_modes_parser(sub) -> None:
    d = sub.add_parser(
        "modes",
        help="natural frequencies and mode shapes of a structure",
        description="Modes of a Nastran bulk-data file or of the example battery or vehicle; "
        "prints the frequencies, and with --out DIR saves a picture of the first flexible mode "
        "shapes there.",
    )
    d.add_argument("model", nargs="?", help="Nastran bulk-data file (.bdf, .dat, .nas), read by "
                   "packfatigue.structure.read_bdf")
    d.add_argument("--units", default="si",
                   help="unit system of MODEL: si (m, kg, s; the default), mm-t-s (mm, tonne, s) "
                   "or mm-kg-ms")
    d.add_argument("--example", choices=("battery", "vehicle"), help="use an example structure")
    d.add_argument("--f-max", type=float, default=200.0, help="highest frequency [Hz] (default 200)")
    d.add_argument("--n-modes", type=int, default=None, help="number of modes instead of --f-max")
    d.add_argument("--out", default=None,
                   help="folder to write the picture of the first flexible mode shapes to "
                   "(DIR/modes.png); without it (or --plot) no file is written")
    d.add_argument("--plot", default=None,
                   help="picture file of the mode shapes instead of DIR/modes.png ('none': no "
                   "picture)")
    d.set_defaults(func=_cmd_modes)


def _side_by_side(table) -> str:
    rows = [("load", "node", "packfatigue", "reference", "ratio")]
    for load, node, mine, ref, r in table.select("load", "node", "packfatigue_g5", "reference_g5",
                                                  "ratio").iter_rows():
        rows.append((str(load), "table" if node is None else str(node),
                     "-" if mine is None else f"{mine:.3g}", f"{ref:.3g}",
                     "-" if r is None else f"{r:.3g}"))
    w = [max(len(r[k]) for r in rows) for k in range(5)]
    return "\n".join("  ".join(c.rjust(x) if k else c.ljust(x) for k, (c, x) in
                               enumerate(zip(r, w))) for r in rows)


def _cmd_run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .study import plot_worker  # the standard library only

    keep_freed_memory()  # before the run's arrays, and the plot worker's
    if not args.no_report:
        plot_worker.prestart()  # its imports overlap this process's and the simulations
    try:
        from .study import Study, StudyError
        from .study.result import check_writable, output_lock
    except BaseException:
        plot_worker.discard()
        raise

    out = Path(args.out).expanduser().absolute()
    try:
        if args.study:
            study = Study.from_toml(args.study)
        else:
            study = Study.reference() if args.reference else Study.default()
        check_writable(out)  # before the simulations, not after them
        with output_lock(out):  # a second run into the same --out is refused
            print(f"study: {args.study or 'the default study (packfatigue init to edit it)'}",
                  file=sys.stderr)
            result = study.run(progress=not args.no_progress)
            out = result.write(out, report=not args.no_report)
    except (StudyError, FileExistsError) as exc:
        print(f"packfatigue: error: {exc}", file=sys.stderr)
        return 2
    finally:
        plot_worker.discard()
    print(result.summary())
    if args.reference:
        from .study.reference_study import NOTES, compare

        try:
            table = compare(result)
        except ValueError as exc:
            print(f"packfatigue: error: {exc}", file=sys.stderr)
            return 2
        print("the reference study side by side (S = cycle amplitude in g, beta = 5, "
              "for 100,000 miles) [g^5]:")
        print(_side_by_side(table))
        print("they differ because (modelling choices, not fitted):")
        for n in NOTES:
            print(f"  - {n}")
    print(f"report: {out / 'report.html'}" if not args.no_report else f"tables: {out / 'tables'}")
    global _DONE_WITHOUT_TEARDOWN
    _DONE_WITHOUT_TEARDOWN = True  # every file written and closed, no worker left
    return 0


def _cmd_init(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ._files import write_text
    from .study import DEFAULT_TOML

    p = Path(args.path)
    if p.is_dir():
        raise ValueError(f"{p} is a directory; give the name of the study file to write, e.g. "
                         f"{p / 'study.toml'}")
    if p.exists() and not args.force:
        raise ValueError(f"{p} exists; choose another name or pass --force to overwrite it")
    if args.reference:
        from .study.reference_study import reference_toml

        write_text(p, reference_toml())
    else:
        write_text(p, DEFAULT_TOML)
    print(f"wrote the default study to {p}; edit it, then: packfatigue run {p}")
    return 0


def _add_study_parsers(sub) -> None:
    r = sub.add_parser(
        "run",
        help="run a study (the default one without STUDY) and write its report",
        description="Run the shaker-versus-vehicle study of a TOML file (or the embedded "
        "default study), print the summary and write tables, plots and report.html.",
    )
    r.add_argument("study", nargs="?", help="study file (.toml, see `packfatigue init`)")
    r.add_argument("--out", default="packfatigue-out",
                   help="output directory (default packfatigue-out); replaced only when "
                   "it was written by packfatigue")
    r.add_argument("--no-progress", action="store_true", help="no progress bars")
    r.add_argument("--reference", action="store_true",
                   help="count as the reference study did (amplitude, g) and print its published "
                        "numbers next to packfatigue's")
    r.add_argument("--no-report", action="store_true",
                   help="write the tables and summary only, no plots or report.html (faster)")
    r.set_defaults(func=_cmd_run)
    i = sub.add_parser(
        "init",
        help="write the default study as a commented TOML file to edit",
        description="Write the default study as a commented TOML file.",
    )
    i.add_argument("path", help="file to write, e.g. study.toml")
    i.add_argument("--force", action="store_true", help="overwrite an existing file")
    i.add_argument("--reference", action="store_true",
                   help="the default study counted as the reference did (amplitude, g)")
    i.set_defaults(func=_cmd_init)


def _cmd_explain(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .study import Study, StudyError
    from .study.result import check_writable

    out = Path(args.out).expanduser().absolute()
    try:
        a = Study.from_toml(args.study) if args.study else Study.default()
        b = "reference" if args.toward == "reference" else Study.from_toml(args.toward)
        if not (out / "runs").is_dir():  # a directory with runs/ is an explain's own
            check_writable(out)  # before the runs, not after them
        order = [k.strip() for k in args.order.split(",") if k.strip()] if args.order else None
        client = "inprocess" if args.in_process else args.scheduler
        print(f"explain: {args.study or 'the default study'} toward {args.toward}",
              file=sys.stderr)
        from .sweep.chain import explain

        ex = explain(a, b, order=order, client=client, workers=args.workers, out=out / "runs",
                     progress=not args.no_progress)
        ex.write(out)
    except (StudyError, FileExistsError) as exc:
        print(f"packfatigue: error: {exc}", file=sys.stderr)
        return 2
    print(ex.summary())
    print(f"report: {out / 'report.html'}; table: {out / 'tables' / 'explain.csv'}")
    return 0


def _add_explain_parser(sub) -> None:
    e = sub.add_parser(
        "explain",
        help="the chain of modelling choices between two studies, one switch at a time",
        description="Switch the keys that differ between study A (STUDY, or the default study) "
        "and study B (--toward B.toml, or 'reference': the reference study's stated choices) one "
        "at a time, cumulatively, and give per step and node the vehicle / shaker ratio, the "
        "step's factor, the one-at-a-time factor and their interaction; write the waterfall, "
        "the table (CSV and Parquet) and report.html (docs/verdict.md).",
    )
    e.add_argument("study", nargs="?", help="study A (.toml; default: the default study)")
    e.add_argument("--toward", required=True,
                   help="study B (.toml), or 'reference' for the reference study's stated choices")
    e.add_argument("--order", default=None,
                   help="comma-separated keys (toward reference: step names) to switch first, "
                   "in this order; the others follow in the default order")
    e.add_argument("--out", default="packfatigue-explain",
                   help="output directory (default packfatigue-explain); its runs/ keeps the "
                   "finished runs, which a second call does not run again")
    e.add_argument("--workers", type=int, default=None,
                   help="workers of the local Dask cluster (1: in-process; default: the "
                   "machine's cores)")
    e.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    e.add_argument("--in-process", action="store_true", help="no Dask: one run after the other")
    e.add_argument("--no-progress", action="store_true", help="no progress bar")
    e.set_defaults(func=_cmd_explain)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .sweep.command import run_command

    return run_command(args)


def _add_sweep_parser(sub) -> None:
    # here, not in packfatigue.sweep: importing that package imports the
    # study, polars and scipy, which `packfatigue --help` must not wait for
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
    s.add_argument("--workers", type=_workers, default=None,
                   help="worker processes of the local cluster (default: one per core)")
    s.add_argument("--in-process", action="store_true", help="no Dask: one variant after the other")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_sweep)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="packfatigue",
        description="Vibration durability of EV battery packs: shaker test versus roads, "
        "by rainflow pseudo-damage.",
    )
    p.add_argument("--version", action="version", version=f"packfatigue {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    d = sub.add_parser(
        "damage",
        help="rainflow summary and pseudo-damage of a signal file",
        description="Rainflow-count each channel of a signal file (.csv, .npy, .mat, .uff) and "
        "print its pseudo-damage d = sum n_i S_i^beta.",
    )
    d.add_argument("file", nargs="?", help="signal file: .csv (comma-separated, header line, "
                   "one column per channel, optional time column), .npy (1-D, or channels x "
                   "samples), .mat (a numeric variable, one channel per column) or .uff/.unv "
                   "(type-58 data sets)")
    d.add_argument("--example", action="store_true", help="use the bundled example signal")
    d.add_argument("--beta", type=float, default=5.0, help="S-N exponent (default 5)")
    d.add_argument("--measure", choices=("range", "amplitude"), default="range",
                   help="S is the cycle range (default) or amplitude")
    d.add_argument("--residue", choices=("half", "discard", "full"), default="half",
                   help="residue convention (default half, ASTM E1049-85)")
    d.add_argument("--hysteresis", type=float, default=0.0,
                   help="ignore reversals smaller than this, in signal units (default 0)")
    d.add_argument("--repeats", type=_repeats, default=1,
                   help="count the load repeated N times end to end (default 1)")
    d.add_argument("--columns", help="comma-separated CSV columns to count (default: all but time)")
    d.add_argument("--variable", help="the .mat variable to count (default: the only one)")
    d.add_argument("--csv", action="store_true",
                   help="print every channel's row as CSV and nothing else (without it, more "
                   f"than {MAX_ROWS} channels are summarised)")
    d.set_defaults(func=_cmd_damage)
    _add_modes_parser(sub)
    _add_study_parsers(sub)
    _add_sweep_parser(sub)
    _add_explain_parser(sub)
    return p


def _quiet_broken_pipe() -> int:
    """``packfatigue damage ... | head``: the reader has gone; end quietly
    with the status a shell gives a process killed by SIGPIPE."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # the flush at exit must not fail again
    except (OSError, ValueError, AttributeError):  # pragma: no cover - no real stdout
        pass
    return 141


def main(argv: Sequence[str] | None = None) -> int:
    one_blas_thread()  # before numpy loads (the command's process, and its workers)
    any_locale()
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "command", None):
            parser.print_help()
            return 0
        try:
            rc = int(args.func(args))
        except BrokenPipeError:
            raise
        except (ValueError, TypeError, ImportError, OSError) as exc:  # OSError: the files
            print(f"packfatigue: error: {exc}", file=sys.stderr)
            rc = 2
        except KeyboardInterrupt:
            print("packfatigue: interrupted", file=sys.stderr)
            rc = 130
        sys.stdout.flush()  # here, where a closed pipe is caught, not at exit
        return rc
    except BrokenPipeError:
        return _quiet_broken_pipe()


#: Set by a command whose work is all written and closed, and whose process
#: may end at once (`console`).
_DONE_WITHOUT_TEARDOWN = False


def console() -> None:
    """The ``packfatigue`` command: `main`, then, after ``packfatigue run``,
    the process ends without the interpreter's teardown (freeing the
    study's arrays and modules one by one took 0.08-0.13 s of the run); the
    other commands (a sweep's cluster, for one) end as Python ends them."""
    rc = main()
    if _DONE_WITHOUT_TEARDOWN:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):  # a closed pipe: nothing more to say
                pass
        os._exit(rc)
    sys.exit(rc)


if __name__ == "__main__":
    console()
