"""The whole method from one configuration: the shaker test of a battery pack
against full-vehicle simulations on proving-ground roads, by rainflow
pseudo-damage for the same usage (100,000 miles by default).

>>> import packfatigue as pf
>>> study = pf.Study.default()          # the embedded default study
>>> [r["name"] for r in study.config["roads"]][:2]
['pothole', 'iso8608_class_d']

``study.run(progress=True)`` returns a `StudyResult` whose tables are
polars DataFrames; ``result.write("packfatigue-out")`` writes the tables
(CSV and Parquet), the plots (PNG) and a self-contained ``report.html``.
Every key of the configuration and every output is described in
``docs/study.md``.

Stages of a run (each one timed in ``result.timings``):

``check``
    the configuration (at construction), then the models (the examples or
    the Nastran files of ``[structure]``): hardpoints, attachment and
    measuring node IDs and node groups, the roads and the shaker profiles
    are built and checked before any simulation starts;
``modes``
    modes of the vehicle and of the battery up to ``f_max_hz``;
``shaker``
    per shaker test, for each profile it runs in sequence (the
    ``sae-j2380-like`` test: three): the drive (random phases, seeded), the
    table displacement (high-passed) and the battery's response; or the
    measured accelerations read from file;
``vehicle``
    per road: the full-vehicle response at constant speed;
``damage``
    RMS, excess kurtosis, crest factor and pseudo-damage of the vertical
    acceleration of every measuring node, for each load repeated to stand
    for the target distance (exact repeated-block rainflow);
``report``
    plots and ``report.html`` (in `StudyResult.write`).
"""

from __future__ import annotations

import copy
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from . import config as schema
from .config import DEFAULT_TOML
from .errors import StudyConfigError
from .multiaxial import multiaxial_tables
from .plot_worker import offer_loads
from .prepare import prepare
from .progress import Progress, Timer
from .result import StudyResult
from .spectra import spectra_tables
from .stages import solve_modes, study_loads
from .tables import build_tables
from .verdict import caveats

__all__ = ["Study"]


@dataclass(frozen=True)
class Study:
    """A study: what to compare and how, checked when it is made.

    Make one with `default`, `from_toml` or `from_dict`;
    the configuration is ``study.config`` (a plain dict, defaults filled in,
    file paths resolved). Every key is in ``docs/study.md``.

    Examples
    --------
    >>> import packfatigue as pf
    >>> s = pf.Study.default()
    >>> s.config["damage"]["beta"], s.config["usage"]["target_km"]
    (5.0, 160934.0)
    """

    config: dict[str, Any]
    source: Path | None = None
    text: str | None = None

    # ----- construction
    @classmethod
    def default(cls) -> Study:
        """The default study: the example SUV and battery, the five reference
        roads at their reference speeds, the ISO 12405-1-like (21 h, vertical
        axis only) and SAE J2380-like (three vertical profiles of 2.65 h in
        sequence, 7 h 57 min) shaker tests, beta = 5 at the
        four measuring nodes, all for 100,000 miles."""
        return cls.from_text(DEFAULT_TOML)

    @classmethod
    def reference(cls, *, stated: bool = False) -> Study:
        """The default study counted as the reference study counted (S the
        cycle amplitude in g, beta = 5), so that
        `packfatigue.study.reference_study.compare` can put its numbers next
        to the published ones (``packfatigue run --reference``).

        ``stated=True``: with every stated choice of the reference as well
        (`packfatigue.study.reference_study.REFERENCE_STEPS`: the 0.025 s
        output step, the rigid shaker table, its road recipes, point
        contact, linear corners) and one assumed (road blocks from rest:
        the reference does not say how they start), the end of
        ``packfatigue explain --toward reference``."""
        from .reference_study import reference_toml

        if stated:
            from .explain import stated_config

            return cls.from_dict(stated_config())
        return cls.from_text(reference_toml())

    @classmethod
    def from_text(cls, text: str, *, source: str | Path | None = None) -> Study:
        """A study from TOML text (``source``: the file it came from, for
        messages and relative paths)."""
        src = Path(source) if source is not None else None
        try:
            raw = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            where = f"{src}: " if src else ""
            raise StudyConfigError([f"{where}not valid TOML: {exc}"]) from None
        return cls(schema.validate(raw, source=src, text=text), src, text)

    @classmethod
    def from_toml(cls, path: str | Path) -> Study:
        """A study from a TOML file (as written by ``packfatigue init``).

        Raises
        ------
        FileNotFoundError
            No such file, or a directory (the message names its .toml files).
        StudyConfigError
            Every problem found, each with the key, the file and line, and
            what would be valid.
        """
        p = Path(path)
        if p.is_dir():
            found = sorted(q.name for q in p.glob("*.toml"))[:5]
            raise FileNotFoundError(
                f"{p} is a directory, not a study file; give the path of a .toml file "
                + (f"in it ({', '.join(found)})" if found else f"(e.g. {p / 'study.toml'})"))
        if not p.is_file():
            raise FileNotFoundError(f"no study file at {p}; write one with `packfatigue init {p}`")
        return cls.from_text(p.read_text(encoding="utf-8"), source=p)

    @classmethod
    def from_dict(cls, config: dict[str, Any], *, source: str | Path | None = None) -> Study:
        """A study from a dict shaped like the TOML file."""
        return cls(schema.validate(config, source=Path(source) if source else None), None, None)

    def to_dict(self) -> dict[str, Any]:
        """A deep copy of the configuration, to change and pass to `from_dict`."""
        return copy.deepcopy(self.config)

    def to_toml(self) -> str:
        """The configuration as TOML (defaults filled in)."""
        return schema.to_toml(self.config)

    def __repr__(self) -> str:
        c = self.config
        src = f", from {self.source}" if self.source else ""
        return (f"Study({c['name']!r}, seed {c['seed']}: {len(c['roads'])} roads, "
                f"{len(c['shakers'])} shaker tests, beta {c['damage']['beta']:g}{src})")

    @property
    def seed(self) -> int:
        """The study's seed."""
        return int(self.config["seed"])

    @property
    def nodes(self) -> tuple[int, ...]:
        """The measuring nodes."""
        return tuple(int(n) for n in self.config["structure"]["measuring_nodes"])

    # ----- the chain toward another study
    def explain(self, other: Study | str, *, order: list[str] | None = None,
                progress: bool = False) -> Any:
        """The chain of switches from this study to ``other`` (a `Study`, or
        ``"reference"``: the reference study's stated choices, one named step
        each, closed by its published ratios): per step and node the ratio,
        the step's factor, the one-at-a-time factor and their interaction
        (`packfatigue.study.explain.explain`). The runs are made here, one
        after the other; `packfatigue.sweep.chain.explain` (and ``packfatigue
        explain``) makes them on the sweep engine (Dask, resumable).

        Returns
        -------
        packfatigue.study.explain.Explanation
        """
        from .explain import explain

        return explain(self, other, order=order, progress=progress)

    # ----- the run
    def run(self, *, progress: bool = False) -> StudyResult:
        """Run the study.

        Parameters
        ----------
        progress : bool, default False
            Show progress bars (tqdm, on stderr) over the long stages.

        Returns
        -------
        StudyResult

        Raises
        ------
        StudyConfigError
            Node IDs or node groups not in the models, road parameters the
            road cannot take: found before any simulation starts.
        StudyError
            A simulation this installation does not have.
        """
        timer = Timer()
        bar = Progress(progress)
        with timer.stage("check"):
            prep = prepare(self)
        with timer.stage("modes"):
            modes = solve_modes(self, prep)
        loads = study_loads(self, prep, modes, bar, timer)
        offer_loads(self.config, loads)  # a report's plot worker draws their plots meanwhile
        with timer.stage("damage"):
            tables = build_tables(self, prep, modes, loads, bar)
        with timer.stage("spectra"):
            tables.update(spectra_tables(self, prep, modes, loads, tables))
            tables.update(multiaxial_tables(self, loads))  # [damage] multiaxial, an option
        return StudyResult(study=self, tables=tables, loads=loads, timings=timer.timings,
                           fs_hz=prep.fs_hz, mode_sets=modes,
                           progress=bool(progress), caveats=caveats(self, prep, loads))
