"""The verdict of a study, node by node, and what it rests on.

Two criteria, one verdict. A node is *covered in pseudo-damage* when the
shaker test is at least as damaging as all the roads together for the
target distance (vehicle / shaker <= 1); the *margin* is shaker / vehicle
(above 1: covered with that margin; below 1: the shaker falls short by
that factor). It is *covered in FDS* when the test's fatigue damage
spectrum (for its duration) is at least the roads' (for the target
distance) at every natural frequency of ``[tailoring]`` (the ``fds``
table of the spectra stage): the lowest test / mission ratio and the f0
where it falls are the criterion. The verdict is "covered" only where both
cover; otherwise ``verdict_reason`` says what fails and where ("covered in
pseudo-damage; not at 15.1 Hz: FDS 0.054"), and ``disagreement`` says in
one sentence why the two criteria part. Next to it:

* which roads carry the vehicle damage (each road's share of it);
* the S-N exponent beta at which the verdict would flip: each load's
  cycles are counted once (the same repeated-block counting as the
  tables) and kept by range, so its damage for any beta is summed from
  them, exactly, and the ratio's crossing of 1 is found between beta = 1
  and 12;
* the caveats: the modelling choices the numbers rest on (a rigid shaker
  fixture, stand-in profiles, linear corners, unsourced road parameters).

>>> import packfatigue as pf
>>> res = pf.Study.default().run()
>>> v = res.verdict()
>>> v.table.columns[:5]
['node', 'shaker', 'axis', 'verdict', 'margin']
>>> all((r["verdict"] == "covered") == (r["pseudo_damage_verdict"] == r["fds_verdict"] == "covered")
...     for r in v.table.iter_rows(named=True))
True
>>> bool((v.table["margin"] * v.table["ratio_vehicle_to_shaker"] - 1.0).abs().max() < 1e-12)
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import polars as pl

from ..fatigue.rainflow import DamageOverflowError
from ..structure.examples import MOUNT_STIFFNESS
from .axes import group_tests, reference_tests, study_axes, test_group
from .lengths import road_start
from .loads import Load
from .spec import StudyLike
from .stages import road_tyre

if TYPE_CHECKING:  # pragma: no cover
    from .prepare import Prepared

__all__ = ["Verdict", "build_verdict", "combined_verdict", "flip_betas", "caveats", "fds_criterion",
           "verdict_words", "BETA_RANGE"]

#: The exponents searched for a flip of the verdict.
BETA_RANGE: tuple[float, float] = (1.0, 12.0)


@dataclass(frozen=True)
class Verdict:
    """The verdict per node and axis against the first shaker test (each of
    its axes against the roads' accelerations along that axis).

    Attributes
    ----------
    table : polars.DataFrame
        One row per axis and node: ``node``, ``shaker`` (the test along
        that axis), ``axis``, ``verdict`` ("covered" where
        both criteria cover, else "not covered"), ``margin`` (shaker /
        vehicle), ``ratio_vehicle_to_shaker``, the damages, ``top_road``,
        ``top_road_share`` (its share of the vehicle damage), ``flip_beta``
        (the beta at which the pseudo-damage verdict flips, nearest to the
        study's; null when it does not flip between 1 and 12),
        ``pseudo_damage_verdict``, ``fds_min_ratio`` (the lowest test /
        mission FDS ratio over the f0 range), ``fds_min_f0_hz`` (where it
        falls), ``fds_verdict`` (null without an ``fds`` table),
        ``verdict_reason`` (the verdict in words), ``disagreement`` (why the
        two criteria part, in one sentence; null where they agree), and,
        for a study counted as the reference counted (amplitude in g,
        beta 5), ``reference_ratio_vehicle_to_shaker`` (published),
        ``reference_verdict`` and ``agrees_with_reference`` (the
        pseudo-damage conclusions compared; null otherwise).
    road_shares : polars.DataFrame
        ``node``, ``road``, ``share``: each road's share of the vehicle
        damage (and ``axis``, where the test runs along several).
    combined : polars.DataFrame
        The combined line per node over the axes (`combined_verdict`).
    caveats : list of str
        What the numbers rest on, in words.
    """

    table: pl.DataFrame
    road_shares: pl.DataFrame
    caveats: list[str]
    combined: pl.DataFrame | None = None


def _damage_at(loads: Sequence[Load], beta: float, measure: str, residue: str) -> np.ndarray:
    """(n_loads, n_nodes) pseudo-damage of every load repeated to the target
    (inf where it overflows: no flip is looked for there), from each load's
    cycles counted once and kept (`Load.cycle_ranges`)."""
    rows = []
    for ld in loads:
        try:
            d = ld.cycle_ranges(residue, ld.repetitions).pseudo_damage(
                beta=beta, measure=measure)  # type: ignore[arg-type]
            rows.append(np.atleast_1d(d))
        except DamageOverflowError:
            rows.append(np.full(np.atleast_2d(ld.acceleration_m_per_s2).shape[0], np.inf))
    return np.vstack(rows)


def flip_betas(loads: Sequence[Load], shaker: str, beta: float, measure: str, residue: str,
               *, beta_range: tuple[float, float] = BETA_RANGE) -> list[float | None]:
    """Per node, the beta nearest to ``beta`` at which vehicle / shaker crosses 1.

    Parameters
    ----------
    loads : sequence of Load
        The roads (``kind == "road"``) and the shaker test named ``shaker``
        (its loads: one per profile it runs in sequence, summed).
    shaker : str
    beta : float
        The study's exponent: the crossing nearest to it is reported.
    measure, residue : str
        As the study counts.
    beta_range : (float, float)
        Where to look.

    Returns
    -------
    list of float or None
        One per node (None: no flip in ``beta_range``), to 1e-3.
    """
    roads = [ld for ld in loads if ld.kind == "road"]
    sh = [ld for ld in loads if ld.kind == "shaker" and ld.test == shaker]
    if not roads or not sh:
        return []

    def log_ratio(b: float) -> np.ndarray:
        v = _damage_at(roads, b, measure, residue).sum(axis=0)
        s = _damage_at(sh, b, measure, residue).sum(axis=0)
        with np.errstate(divide="ignore"):
            return np.log(v) - np.log(s)

    grid = np.linspace(beta_range[0], beta_range[1], 23)  # steps of 0.5, then bisection
    vals = np.vstack([log_ratio(float(b)) for b in grid])  # (n_beta, n_nodes)
    n = vals.shape[1]
    lo, hi, flo = np.zeros(n), np.zeros(n), np.zeros(n)
    found = np.zeros(n, dtype=bool)
    for j in range(n):
        col = vals[:, j]
        ok = np.isfinite(col)
        cross = [k for k in range(len(grid) - 1)
                 if ok[k] and ok[k + 1] and (col[k] == 0 or col[k] * col[k + 1] < 0)]
        if cross:
            k = min(cross, key=lambda k: abs(0.5 * (grid[k] + grid[k + 1]) - beta))
            lo[j], hi[j], flo[j], found[j] = grid[k], grid[k + 1], col[k], True
    # bisection to 1e-3 (the ratio is smooth in beta), every node in the same
    # pass: each node's own midpoints, each load's nodes counted at once
    # (`_damage_each`), the same steps and bits as one node after another
    for _ in range(40):
        todo = found & (hi - lo >= 1e-3)
        if not todo.any():
            break
        mid = np.where(todo, 0.5 * (lo + hi), np.where(found, lo, beta))
        v = _damage_each(roads, mid, todo, measure, residue).sum(axis=0)
        s = _damage_each(sh, mid, todo, measure, residue).sum(axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            fm = np.log(v) - np.log(s)
        same = (fm < 0) == (flo < 0)
        lo, flo = np.where(todo & same, mid, lo), np.where(todo & same, fm, flo)
        hi = np.where(todo & ~same, mid, hi)
    return [round(0.5 * (float(a) + float(b)), 3) if f else None for a, b, f in zip(lo, hi, found)]


def _damage_each(loads: Sequence[Load], betas: np.ndarray, wanted: np.ndarray, measure: str,
                 residue: str) -> np.ndarray:
    """(n_loads, n_nodes): each load's pseudo-damage at node ``j`` for the
    exponent ``betas[j]``, repeated to the target: column ``j`` is
    ``_damage_at(loads, betas[j])``'s, to the bit, for every ``wanted`` node
    (inf where a node's damage at its beta overflows, as there)."""
    rows = []
    for ld in loads:
        c = ld.cycle_ranges(residue, ld.repetitions)
        try:
            rows.append(np.atleast_1d(c.pseudo_damage_each(betas, measure=measure)))  # type: ignore[arg-type]
        except DamageOverflowError:  # rare: each wanted node as `_damage_at` counts it
            row = np.full(betas.size, np.inf)
            for j in np.flatnonzero(wanted):
                row[j] = _damage_at([ld], float(betas[j]), measure, residue)[0, j]
            rows.append(row)
    return np.vstack(rows)


def fds_criterion(fds: pl.DataFrame | None, test: str) -> dict[int, tuple[float, float]]:
    """Per node, the lowest test / mission FDS ratio of shaker test ``test``
    over the table's natural frequencies and the f0 [Hz] where it falls
    (the lowest f0 of a tie); empty without an ``fds`` table.

    >>> t = pl.DataFrame({"node": [1, 1, 1], "f0_hz": [5.0, 10.0, 20.0], "test": ["iso"] * 3,
    ...                   "test_over_mission": [3.0, 0.5, 0.5]})
    >>> fds_criterion(t, "iso")
    {1: (0.5, 10.0)}
    """
    if fds is None or fds.height == 0:
        return {}
    out: dict[int, tuple[float, float]] = {}
    for (node,), g in fds.filter(pl.col("test") == test).group_by("node", maintain_order=True):
        r = g["test_over_mission"].to_numpy()
        k = int(np.argmin(r))
        out[int(node)] = (float(r[k]), float(g["f0_hz"][k]))
    return out


def verdict_words(ratio: float, fds: tuple[float, float] | None, q: float = 10.0
                  ) -> tuple[str, str, str, str | None, str | None]:
    """The verdict of one node from its two criteria.

    Parameters
    ----------
    ratio : float
        Vehicle / shaker pseudo-damage.
    fds : (float, float) or None
        The lowest test / mission FDS ratio and its f0 [Hz] (`fds_criterion`);
        None: no FDS criterion (the verdict rests on pseudo-damage alone).
    q : float, default 10
        The oscillators' quality factor, for the sentence on disagreement.

    Returns
    -------
    (verdict, pseudo_damage_verdict, reason, fds_verdict, disagreement)
        ``verdict`` is "covered" only where both criteria cover; ``reason``
        says what fails and where; ``disagreement`` (None where the two
        agree) says why they part.

    >>> verdict_words(0.069, (0.054, 15.13))[2]
    'covered in pseudo-damage; not at 15.1 Hz: FDS 0.054'
    >>> verdict_words(0.5, (2.0, 40.0))[:3]
    ('covered', 'covered', 'covered in pseudo-damage (margin 2) and in FDS (lowest 2 at 40 Hz)')
    """
    pd_ok = ratio <= 1.0
    pd_verdict = "covered" if pd_ok else "not covered"
    pd_text = (f"covered in pseudo-damage (margin {1 / ratio:.3g})" if pd_ok and ratio > 0
               else "covered in pseudo-damage" if pd_ok
               else f"not covered in pseudo-damage (the roads give {ratio:.3g} times the test's)")
    if fds is None:
        return (pd_verdict, pd_verdict, pd_text + "; no FDS criterion (no fds table)", None, None)
    low, f0 = fds
    fds_ok = low >= 1.0
    fds_verdict = "covered" if fds_ok else "not covered"
    if pd_ok and fds_ok:
        return ("covered", pd_verdict, f"{pd_text} and in FDS (lowest {low:.3g} at {f0:.3g} Hz)",
                fds_verdict, None)
    fds_text = (f"covered in FDS (lowest {low:.3g} at {f0:.3g} Hz)" if fds_ok
                else f"not at {f0:.3g} Hz: FDS {low:.2g}")
    reason = ("covered in pseudo-damage" if pd_ok else pd_text) + "; " + fds_text
    why = None
    if pd_ok and not fds_ok:
        why = (f"the test is more damaging over all its cycles, but the roads concentrate their "
               f"damage near {f0:.3g} Hz, where the test gives only {low:.2g} of theirs: a part "
               f"of the pack resonating there (Q about {q:g}) would fail on the road first")
    elif fds_ok and not pd_ok:
        why = (f"the test covers every single oscillator of Q = {q:g} over the f0 range, but not "
               "the node's own response: the roads' damage there comes from content no one "
               "oscillator sees (transient, non-Gaussian peaks spread over many frequencies, "
               "or frequencies outside the f0 range)")
    return ("not covered", pd_verdict, reason, fds_verdict, why)


def _fds_caveat(fds: pl.DataFrame | None, test: str, config: dict[str, Any]) -> str:
    tl = config["tailoring"]
    beta = float(config["damage"]["beta"])
    if fds is None or fds.height == 0:
        return ("FDS criterion: not computed (fewer than two natural frequencies of [tailoring] "
                "below the loads' Nyquist frequency); the verdict rests on pseudo-damage alone")
    f = fds.filter(pl.col("test") == test)["f0_hz"].unique().sort().to_numpy()
    cut = (f" (the [tailoring] range {float(tl['f0_min_hz']):g}-{float(tl['f0_max_hz']):g} Hz "
           "cut below the Nyquist frequency of the loads as kept)"
           if f.size and f.max() < float(tl["f0_max_hz"]) * (1 - 1e-9) else "")
    return (f"FDS criterion: the lowest ratio of the {test!r} test's fatigue damage spectrum (for "
            f"its duration, blocks counted steady) to the roads' (every road for the target "
            f"distance, each block's oscillators from rest) over {f.size} natural frequencies, log-spaced from "
            f"{f.min():.3g} to {f.max():.3g} Hz{cut}: single-degree-of-freedom oscillators of "
            f"Q = {float(tl['q']):g} on each node's acceleration along the test's axis, sum of "
            "range^b with "
            f"b = beta = {beta:g}; it assumes a part's damage is that of one such oscillator at "
            "its natural frequency, with one Basquin exponent (another Q or beta gives other "
            "numbers)")


def build_verdict(loads: Sequence[Load], tables: dict[str, pl.DataFrame], config: dict[str, Any],
                  notes: Sequence[str] = ()) -> Verdict:
    """The verdict from a study's loads, tables and configuration."""
    from .reference_study import PUBLISHED_RATIOS, counts_as_reference

    refs = reference_tests(config)
    d = config["damage"]
    fds = tables.get("fds")
    q = float(config["tailoring"]["q"])
    as_reference = counts_as_reference(config)
    rows = []
    share_parts = []
    for axis, ref in refs.items():
        tot = tables["totals"].filter(pl.col("shaker") == ref)
        on_axis = [ld.on_axis(axis) if ld.kind == "road" else ld for ld in loads]
        flips = flip_betas(on_axis, ref, float(d["beta"]), d["measure"], d["residue"])
        crit = fds_criterion(fds, ref)
        t_loads = tables["loads"].filter((pl.col("kind") == "road") & (pl.col("axis") == axis))
        shares = (t_loads.with_columns(
            (pl.col("pseudo_damage") / pl.col("pseudo_damage").sum().over("node")).alias("share"))
            .select("node", pl.col("load").alias("road"), "share"))
        share_parts.append(shares.with_columns(pl.lit(axis).alias("axis")))
        for k, (node, vd, sd, r) in enumerate(tot.select(
                "node", "vehicle_pseudo_damage", "shaker_pseudo_damage",
                "ratio_vehicle_to_shaker").iter_rows()):
            s = shares.filter(pl.col("node") == node).sort("share", descending=True)
            top, top_share = (s["road"][0], float(s["share"][0])) if s.height else (None, math.nan)
            c = crit.get(int(node))
            verdict, pd_verdict, reason, fds_verdict, why = verdict_words(float(r), c, q)
            pub = PUBLISHED_RATIOS.get(int(node)) if as_reference and axis == "z" else None
            pub_verdict = None if pub is None else ("covered" if pub <= 1.0 else "not covered")
            rows.append({"node": int(node), "shaker": ref, "axis": axis, "verdict": verdict,
                         "margin": 1.0 / r if r else math.inf, "ratio_vehicle_to_shaker": float(r),
                         "vehicle_pseudo_damage": float(vd), "shaker_pseudo_damage": float(sd),
                         "top_road": top, "top_road_share": top_share,
                         "flip_beta": flips[k] if k < len(flips) else None,
                         "pseudo_damage_verdict": pd_verdict,
                         "fds_min_ratio": None if c is None else c[0],
                         "fds_min_f0_hz": None if c is None else c[1],
                         "fds_verdict": fds_verdict, "verdict_reason": reason, "disagreement": why,
                         "reference_ratio_vehicle_to_shaker": pub, "reference_verdict": pub_verdict,
                         "agrees_with_reference": None if pub_verdict is None
                         else pub_verdict == pd_verdict})
    table = pl.DataFrame(rows, schema=VERDICT_SCHEMA)
    shares = pl.concat(share_parts) if share_parts else pl.DataFrame(
        schema={"node": pl.Int64, "road": pl.String, "share": pl.Float64, "axis": pl.String})
    if tuple(refs) == ("z",):
        shares = shares.drop("axis")  # a vertical-only study's shares, as they always were
    notes = list(notes)
    names = list(refs.values())
    notes.append(_fds_caveat(fds, names[0], config) + (
        f" (the same for {', '.join(repr(n) for n in names[1:])}, each along its own axis)"
        if len(names) > 1 else ""))
    off = [(ld.name, float(np.max(ld.corners["wheel_off_fraction"]))) for ld in loads
           if ld.corners is not None]
    lifted = [(n, f) for n, f in off if f > 0]
    if lifted:
        notes.append("vehicle: wheels leave the road (largest of the four corners) on "
                     + ", ".join(f"{n} {100 * f:.1f} % of the time" for n, f in lifted))
    elif off:
        notes.append("vehicle: no wheel leaves the road on any road")
    return Verdict(table=table, road_shares=shares, caveats=notes, combined=combined_verdict(table))


def combined_verdict(table: pl.DataFrame) -> pl.DataFrame:
    """The combined line of a verdict per axis: per node, "covered" only
    where every axis is covered (in pseudo-damage and in FDS), the worst
    axis (largest vehicle / shaker) and its ratio, and the ratio of the
    damages summed over the axes (a sum of pseudo-damages of different
    axes, for ranking only: an x cycle and a z cycle do not load one part
    alike).

    >>> t = pl.DataFrame({"node": [1, 1], "axis": ["x", "z"], "verdict": ["covered", "not covered"],
    ...                   "ratio_vehicle_to_shaker": [0.5, 4.0], "vehicle_pseudo_damage": [1.0, 8.0],
    ...                   "shaker_pseudo_damage": [2.0, 2.0], "fds_min_ratio": [2.0, 0.5],
    ...                   "fds_min_f0_hz": [10.0, 5.0]})
    >>> combined_verdict(t).row(0)[:6]
    (1, 'x, z', 'not covered', 'z', 4.0, 2.25)
    >>> combined_verdict(t)["verdict_reason"][0]
    'not covered along z (pseudo-damage 4, FDS 0.5 at 5 Hz); the largest vehicle / shaker pseudo-damage is 4, along z'
    """
    rows = []
    for (node,), g in table.group_by("node", maintain_order=True):
        axes = g["axis"].to_list()
        r = g["ratio_vehicle_to_shaker"].to_numpy()
        k = int(np.argmax(r))
        ok = all(v == "covered" for v in g["verdict"])
        vs, ss = float(g["vehicle_pseudo_damage"].sum()), float(g["shaker_pseudo_damage"].sum())
        why = []
        for r_ in g.iter_rows(named=True):
            if r_["verdict"] == "covered":
                continue
            ratio = float(r_["ratio_vehicle_to_shaker"])
            low = r_.get("fds_min_ratio")
            what = ([f"pseudo-damage {ratio:.3g}"] if ratio > 1.0 else []) + (
                [f"FDS {float(low):.2g} at {float(r_['fds_min_f0_hz']):.3g} Hz"]
                if low is not None and float(low) < 1.0 else [])
            why.append(f"{r_['axis']} ({', '.join(what) or 'not covered'})")
        reason = (f"covered along every axis ({', '.join(axes)}; the closest, {axes[k]}, at "
                  f"{float(r[k]):.3g} of the test's damage)" if ok else
                  f"not covered along {', '.join(why)}; the largest vehicle / shaker "
                  f"pseudo-damage is {float(r[k]):.3g}, along {axes[k]}")
        rows.append({"node": int(node), "axes": ", ".join(axes),
                     "verdict": "covered" if ok else "not covered", "worst_axis": axes[k],
                     "worst_ratio_vehicle_to_shaker": float(r[k]),
                     "ratio_summed_over_axes": vs / ss if ss > 0 else math.inf,
                     "verdict_reason": reason})
    return pl.DataFrame(rows, schema={
        "node": pl.Int64, "axes": pl.String, "verdict": pl.String, "worst_axis": pl.String,
        "worst_ratio_vehicle_to_shaker": pl.Float64, "ratio_summed_over_axes": pl.Float64,
        "verdict_reason": pl.String})


#: The columns of `Verdict.table`.
VERDICT_SCHEMA: dict[str, Any] = {
    "node": pl.Int64, "shaker": pl.String, "axis": pl.String, "verdict": pl.String, "margin": pl.Float64,
    "ratio_vehicle_to_shaker": pl.Float64, "vehicle_pseudo_damage": pl.Float64,
    "shaker_pseudo_damage": pl.Float64, "top_road": pl.String, "top_road_share": pl.Float64,
    "flip_beta": pl.Float64, "pseudo_damage_verdict": pl.String, "fds_min_ratio": pl.Float64,
    "fds_min_f0_hz": pl.Float64, "fds_verdict": pl.String, "verdict_reason": pl.String,
    "disagreement": pl.String, "reference_ratio_vehicle_to_shaker": pl.Float64,
    "reference_verdict": pl.String, "agrees_with_reference": pl.Boolean}


def caveats(study: StudyLike, prep: Prepared, loads: Sequence[Any] = ()) -> list[str]:
    """The modelling choices a study's numbers rest on, in words, for the
    report next to the verdict (with the notes the simulations of ``loads``
    left)."""
    out: list[str] = []
    cfg = study.config
    rigid, held, stand_in, vertical = [], [], [], []
    fixtures = prep.fixtures
    for i, (sh, prof) in enumerate(zip(cfg["shakers"], prep.profiles)):
        name = sh["name"]
        if "measured" in sh:
            out.append(f"shaker test {name!r}: measured accelerations from {sh['measured']}")
            continue
        fx = fixtures[i]
        if fx is None or fx.kind == "rigid":
            rigid.append(f"{name!r} ({len(prep.attachments[i])} points)")
        else:
            held.append(f"shaker test {name!r}: {fx.describe(len(prep.attachments[i]))}")
        if set(group_tests(cfg, test_group(sh))) == {"z"}:
            vertical.append(repr(name))
        for p in prof or []:  # the profiles the test runs in sequence
            if str(p.meta.get("confidence", "")).startswith("representative") and \
                    repr(p.name) not in stand_in:
                stand_in.append(repr(p.name))
    if rigid:
        out.append("shaker: the battery is bolted to a rigid fixture in " + ", ".join(rigid)
                   + ": every attachment point follows the table exactly and the fixture's "
                   "own stiffness is not modelled ([[shakers]] fixture = \"springs\" or "
                   "\"model\" gives it one)")
    out += held
    out += [n for n in prep.notes if n not in out]  # cards the Nastran reader skipped
    for ld in loads:
        out += [n for n in getattr(ld, "notes", ()) if n not in out]
    if stand_in:
        out.append("shaker: the profiles " + ", ".join(stand_in) + " are stand-ins, not the "
                   "standards' tables (load a licensed table with packfatigue.standards.load)")
    if vertical:
        out.append("shaker: only the vertical axis is driven in " + ", ".join(vertical)
                   + " (the standards also prescribe the two horizontal axes)")
    axes = study_axes(cfg)
    if set(axes) - {"z"}:
        groups = list(dict.fromkeys(test_group(sh) for sh in cfg["shakers"]))
        for g in groups:
            gt = group_tests(cfg, g)
            if set(gt) - {"z"}:
                out.append(f"shaker: {g!r} drives the pack along {', '.join(gt)} one after another "
                           "(one test per axis, each counted along its own axis; the responses "
                           "across the axis are not counted)")
        out += horizontal_caveats(cfg)
    step = float(cfg["simulation"].get("output_step_s", 0.0))
    if step > 0.0:
        out.append(f"vehicle: WARNING, the outputs are kept only every {step:g} s "
                   f"([simulation] output_step_s), so nothing above {0.5 / step:g} Hz counts; "
                   "this reproduces the reference study's flaw, for comparison only")
    corner = getattr(prep.vehicle, "corner_model", "linear")
    if corner == "linear":
        out.append("vehicle: linear corners; the tyre can pull the wheel down when it would "
                   "leave the road and gravity is left out, so roads that make the wheels hop "
                   "(washboard, potholes) are the least trustworthy")
    else:
        out.append("vehicle: nonlinear corners (a tyre that cannot pull, static preloads under "
                   "gravity, bump and rebound stops) in the vertical; no suspension kinematics "
                   "(the horizontal tyre forces: the lines on x and y)")
    cams = [r["name"] for r in cfg["roads"] if road_tyre(cfg, r) is not None]
    points = [r["name"] for r in cfg["roads"] if road_tyre(cfg, r) is None]
    if cams:
        out.append("tyre: enveloping by the tandem elliptical cam on " + ", ".join(cams)
                   + " (the cam of the tyre named in the 'tyre:' line; one cam for the four "
                   "wheels, at their mean static load)")
    if points:
        radius = getattr(prep.vehicle, "tyre_radius_m", None)
        wheel = (f"on the envelope of a rigid wheel of radius {radius:g} m rolling over the road "
                 "(no vertical wall reaches the tyre), without the contact patch's enveloping"
                 if radius else "sampled at a point (vertical walls reach the tyre)")
        out.append("tyre: point contact on " + ", ".join(points) + f", {wheel}; fine where the "
                   "road's wavelengths are long against the contact patch")
    out += start_caveats(cfg["roads"])
    out += road_caveats(cfg["roads"], prep.roads)
    if cfg["structure"].get("vehicle") == "example" and not cfg["structure"].get("vehicle_modes"):
        k = ", ".join(f"{v:.3g}" for v in MOUNT_STIFFNESS[:3])
        out.append("vehicle: the example pack hangs on 35 compliant mounts of an estimated "
                   f"stiffness ({k} N/m in x, y, z each), not a measured or published one; the "
                   "body's modes near the pack depend on it (docs/structure.md, the range)")
    out.append("the shaker test stands for the target distance by assumption (its duration "
               "per axis), as in the reference study")
    return out


def start_caveats(roads_cfg: Sequence[dict[str, Any]]) -> list[str]:
    """How the roads' blocks start (``start``, study/lengths.py), in words."""
    steady = [r["name"] for r in roads_cfg if road_start(r) == "steady"]
    rest = [r["name"] for r in roads_cfg if road_start(r) != "steady"]
    out = []
    if steady:
        out.append("roads: " + ", ".join(steady) + " counted in their steady state, after a "
                   "lead-in of their own surface as long as the shortest block (start = "
                   "\"steady\"): the damage per second of the road, repeated as the usage "
                   "repeats it; the transient of a real entry from a smooth road is not counted")
    if rest:
        out.append("roads: " + ", ".join(rest) + " counted from the car at rest on the road's "
                   "start (start = \"rest\"): the damage of one pass from a smooth road")
    return out


def road_caveats(roads_cfg: Sequence[dict[str, Any]], built: Sequence[Any]) -> list[str]:
    """What each measured or generated block road rests on: a measured
    surface (its source, the patch's length and how it is extended), a
    generated block road (calibrated or the reference's recipe)."""
    how = {"tiles": "by whole tiles at several lateral offsets, each with its end-to-end trend "
                    "removed",
           "random": "by tiles at random lateral offsets and directions, each with its "
                     "end-to-end trend removed",
           "mirror": "by one line of the patch forwards and backwards",
           "none": "not at all"}
    out: list[str] = []
    for r, road in zip(roads_cfg, built):
        if r["type"] == "crg" and road is not None:
            patch = road.period_m / max(len(road.tiles), 1)
            out.append(f"roads: {r['name']!r} is measured: {road.source or road.surface}; the "
                       f"{patch:.3g} m patch is extended to {r['length_m']:g} m "
                       f"{how.get(road.extend, '')}, so it holds no wavelength longer than the "
                       "patch (a real track's long waves and grade are missing), and the "
                       "surface's reference line is driven as if straight (docs/roads.md)")
        elif r["type"] == "iso8608_blocks" and r.get("road_class") is not None:
            out.append(f"roads: {r['name']!r} is generated by the reference study's recipe (a "
                       f"class {r['road_class']} road cut into blocks); the block sizes and joints "
                       "are packfatigue's choices, not sourced values")
        elif r["type"] == "iso8608_blocks":
            out.append(f"roads: {r['name']!r} is generated, calibrated to the measured Belgian "
                       "block's PSD, stone pitch and track coherence (docs/roads.md); through the "
                       "default vehicle it damages 0.4 to 1.0 times the measured block (its "
                       "flat-topped stones lift the wheels half as often)")
    return out


def horizontal_caveats(cfg: dict[str, Any]) -> list[str]:
    """What the vehicle's x and y loads rest on: the roads' (the vertical
    input, and the obstacles' longitudinal force where asked) and the
    manoeuvres' (docs/axes.md, "Vehicle loads in x and y")."""
    out = []
    if cfg["vehicle"].get("obstacle_forces", False):
        out.append("vehicle: on the roads, x and y come from the vertical road input (pitch, roll, "
                   "flexible modes) and the obstacles' longitudinal force on the tyres (the contact "
                   "force tilted by the effective forward slope, Schmeitz et al. 2007, with the "
                   "tyre force of a first pass without it; docs/axes.md)")
    else:
        out.append("vehicle: on the roads, x and y come from the vertical road input alone "
                   "(pitch, roll, flexible modes; no obstacle force on the tyres: [vehicle] "
                   "obstacle_forces = false; docs/axes.md)")
    names = [m["name"] for m in cfg.get("manoeuvres", [])]
    if names:
        out.append("vehicle: the manoeuvres " + ", ".join(names) + " drive tyre forces in x and y "
                   "through a single-track model (the tyre file's Magic Formula and friction, "
                   "static axle loads, no combined slip), an estimated corner compliance (fore-aft "
                   "and lateral wheel modes near 15 and 30 Hz) and no anti-dive or roll-centre "
                   "geometry; their events_per_1000_km are estimates unless measured")
    else:
        out.append("vehicle: no braking, traction or cornering load ([[manoeuvres]]): the x and "
                   "y vehicle damages lack them")
    return out
