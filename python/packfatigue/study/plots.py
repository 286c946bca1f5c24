"""The plots of a study report (PNG, matplotlib Agg on `Figure` objects, no
pyplot state): PSDs and rainflow matrices per node, modal participation,
damage per load, the roads and the shaker drive, the damage spectra and the
tailored test.

The numbers behind the plots (Welch PSDs, rainflow matrices for the target
distance) are computed first, then drawn with few artists (one axes where
one will do, images rather than meshes, one colour bar per figure), which
keeps the report to a few seconds. Accelerations are shown in g and PSDs in
g^2/Hz (the units of test standards); the tables stay SI.

>>> from packfatigue.study import plots
>>> sorted(plots.PLOTS)[:3]
['damage.png', 'fds.png', 'participation.png']
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import polars as pl

from ..fatigue import rainflow_matrix
from ..signals import stats
from ..units import G
from . import plot_style as style
from .axes import AXIS_WORDS, reference_tests, study_axes
from .plot_style import forget_figures
from .spec import ResultLike

__all__ = ["PLOTS", "PlotSource", "plan", "plan_of_loads", "plot_names", "forget_figures"]

#: Plot file names (without node suffix) and what they show.
PLOTS: dict[str, str] = {
    "psd_<node>.png": "PSD of the vertical acceleration at each node, every load over it",
    "rainflow_<node>.png": "rainflow matrices (range against mean) of every load at each node, "
                           "cycles for the target distance, one colour scale",
    "participation.png": "RMS of the modal participation factors per load and mode",
    "damage.png": "pseudo-damage per load and node for the target distance, log scale",
    "roads.png": "the road profiles (left and right track)",
    "shaker_drive.png": "the shaker drives (one row per test, its axes or profiles overlaid) "
                        "and their PSDs against the profiles",
    "fds.png": "fatigue damage spectra of the roads and of each shaker test at each node, and "
               "their ratio",
    "tailored.png": "the tailored test PSD per duration against the shaker profiles",
}

#: PSD plots show this many decades below the highest value of the node.
PSD_DECADES = 6.0


class PlotSource(Protocol):
    """What the drawing reads: the study's configuration, the loads, the tables."""

    @property
    def study(self) -> Any: ...
    @property
    def loads(self) -> list[Any]: ...
    @property
    def tables(self) -> dict[str, pl.DataFrame]: ...


@dataclass(frozen=True)
class _LightStudy:
    config: dict[str, Any]


@dataclass(frozen=True)
class _Light:
    """A result as the drawing needs it, small enough to hand to the plot
    worker: the loads without their time histories (the PSDs and rainflow
    matrices are computed before), their modal coordinates as one column of
    RMS values (whose RMS is itself)."""

    study: _LightStudy
    loads: list[Any]
    tables: dict[str, pl.DataFrame]


def _light(res: ResultLike) -> _Light:
    loads = []
    for ld in res.loads:
        q = None if ld.modal is None else np.asarray(ld.modal)
        rms = None if q is None else (np.sqrt(np.mean(q * q, axis=1))[:, None] if q.size
                                      else np.zeros((q.shape[0], 0)))
        loads.append(replace(ld, acceleration_m_per_s2=np.zeros((len(ld.nodes), 0)), modal=rms,
                             acceleration_xyz=None, _on_axis={}))
    return _Light(_LightStudy(res.study.config), loads, dict(res.tables))


# ------------------------------------------------------------ the numbers
def _signals(res: ResultLike, j: int) -> list[tuple[np.ndarray, float]]:
    """Every load's vertical acceleration at node ``j`` [g], with its rate."""
    return [(np.ascontiguousarray(ld.acceleration_m_per_s2[j] / G), float(ld.fs_hz))
            for ld in res.loads]


def _psds(signals: list[tuple[np.ndarray, float]], reso: float) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for x, fs in signals:
        seg = max(8, min(x.size, int(round(fs / reso))))
        out.append(stats.welch_psd(x, fs, nperseg=seg))
    return out


def _rainflow_matrices(res: ResultLike, j: int) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """Cycles for the target distance (each load repeated), on common edges."""
    bins = int(res.study.config["report"]["rainflow_bins"])
    residue = res.study.config["damage"]["residue"]
    xs = [ld.acceleration_m_per_s2[j] / G for ld in res.loads]
    lo = min(float(np.min(x)) for x in xs)
    hi = max(float(np.max(x)) for x in xs)
    if hi <= lo:
        lo, hi = lo - 0.5, lo + 0.5
    er = np.linspace(0.0, hi - lo, bins + 1)
    em = np.linspace(lo, hi, bins + 1)
    counts = [rainflow_matrix(x, bins=(er, em), residue=residue, repeats=ld.repetitions).counts
              for x, ld in zip(xs, res.loads)]
    return counts, er, em


# ------------------------------------------------------------------ plots
def _psd_node(res: PlotSource, j: int, signals: list[tuple[np.ndarray, float]],
              path: Path) -> None:
    psds = _psds(signals, float(res.study.config["report"]["psd_resolution_hz"]))
    kept = style.KEPT.get("psd")
    if kept is None or kept[0] is not res:
        kept = (res, _psd_figure(res, psds))
        style.KEPT["psd"] = kept
    fig = kept[1]
    ax = fig.axes[0]
    top = 0.0
    for line, (_, p) in zip(ax.get_lines(), psds):
        line.set_ydata(np.maximum(p[1:], 1e-30))
        top = max(top, float(np.max(p[1:])) if p.size > 1 else 0.0)
    prof = next((ld.excitation["profile"] for ld in res.loads
                 if ld.excitation.get("profile") is not None), None)
    if prof is not None:
        top = max(top, float(np.max(prof.psd)))
    # the limits from the data of this node alone, as a new figure would set them
    ax.relim()
    ax.autoscale(True)
    ax.set_xlim(1.0, None)
    if top > 0:
        ax.set_ylim(top * 10.0**-PSD_DECADES, top * 3.0)
    style.title(ax, f"node {res.loads[0].nodes[j]}: PSD of the acceleration each load is counted by "
                 f"({PSD_DECADES:g} decades shown)", fontsize=10)
    style.save(fig, path)


def _psd_figure(res: PlotSource, psds: list[tuple[np.ndarray, np.ndarray]]) -> Any:
    """The PSD plot's figure, its lines holding the first node's data: the
    next nodes' plots are drawn into it (their ticks and legend made once)."""
    fig = style.figure(9.6, 4.5)
    fig.subplots_adjust(right=0.74)
    ax = style.log_axes(fig.add_subplot())
    for ld, (f, p), c in zip(res.loads, psds, style.colors(len(res.loads))):
        ls = "--" if ld.kind == "shaker" else "-"
        ax.plot(f[1:], np.maximum(p[1:], 1e-30), ls, color=c, lw=1.0, label=ld.name)
    for ld in res.loads:
        prof = ld.excitation.get("profile")
        if prof is not None:
            ax.plot(prof.freq_hz, prof.psd, "k:", lw=1.2, label=f"{prof.name} (table input)")
            break
    style.log_ticks(ax)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [g^2/Hz]")
    # beside the axes, placed once: "best" searched every line's points (a
    # third of the plot's drawing) and could still cover a curve
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig


def _rainflow_node(res: PlotSource, j: int,
                   data: tuple[list[np.ndarray], np.ndarray, np.ndarray], path: Path) -> None:
    from matplotlib.colors import LogNorm
    from matplotlib.ticker import LogFormatter, LogLocator, MaxNLocator

    counts, er, em = data
    shape = counts[0].shape if counts else (1, 1)
    kept = style.KEPT.get("rainflow")
    if kept is None or kept[0] is not res or kept[1][0] != shape:
        kept = (res, _rainflow_figure(res, shape))
        style.KEPT["rainflow"] = kept
    (nr, nm), fig, ax, im, cb, (rows, cols, gx, gy) = kept[1]
    pos = [c[c > 0] for c in counts]
    vmax = max((float(p.max()) for p in pos if p.size), default=1.0)
    vmin = min((float(p.min()) for p in pos if p.size), default=0.5)
    mosaic = np.full((rows * (nr + gy) - gy, cols * (nm + gx) - gx), np.nan)
    for k, c in enumerate(counts):
        r, q = divmod(k, cols)
        x0, y0 = q * (nm + gx), (rows - 1 - r) * (nr + gy)
        mosaic[y0:y0 + nr, x0:x0 + nm] = np.where(c > 0, c, np.nan)
    im.set_data(mosaic)
    im.set_norm(LogNorm(vmin=min(vmin, vmax / 10.0), vmax=max(vmax, 1.0)))
    cb.locator = LogLocator(base=10.0, numticks=8)
    cb.formatter = LogFormatter(base=10.0, labelOnlyBase=True)
    cb.minorticks_off()
    # ticks: the mean under each column of panels, the range beside each row
    mt = [v for v in MaxNLocator(nbins=3).tick_values(em[0], em[-1]) if em[0] <= v <= em[-1]]
    rt = [v for v in MaxNLocator(nbins=3).tick_values(er[0], er[-1]) if er[0] <= v <= er[-1]]
    xs = [(q * (nm + gx) + (v - em[0]) / (em[-1] - em[0]) * nm, f"{v:g}")
          for q in range(cols) for v in mt]
    ys = [(r * (nr + gy) + (v - er[0]) / (er[-1] - er[0]) * nr, f"{v:g}")
          for r in range(rows) for v in rt]
    ax.set_xticks([x for x, _ in xs], [t for _, t in xs])
    ax.set_yticks([y for y, _ in ys], [t for _, t in ys])
    km = float(res.study.config["usage"]["target_km"])
    fig.suptitle(f"node {res.loads[0].nodes[j]}: rainflow matrices, cycles for {km:,.0f} km "
                 "(one colour scale, the same axes in every panel)", fontsize=10)
    style.save(fig, path)


def _rainflow_figure(res: PlotSource, shape: tuple[int, int]) -> tuple[Any, ...]:
    """The rainflow plot's figure without a node's numbers: the next nodes'
    plots are drawn into it (every load's panel the same size at every node)."""
    from matplotlib.collections import LineCollection
    from matplotlib.colors import LogNorm

    n = len(res.loads)
    cols = min(4, n)
    rows = (n + cols - 1) // cols
    fig = style.figure(2.8 * cols + 1.0, 2.5 * rows)
    fig.subplots_adjust(left=0.07, right=0.88, bottom=0.1, top=0.86)
    # every panel has the same axes: the panels as one image (a mosaic with
    # gaps) on one pair of axes, ticked in each panel's own units; one axes
    # per panel was most of the report's drawing time
    nr, nm = shape
    gx, gy = max(2, nm // 4), max(2, nr // 3)
    ax = fig.add_subplot()
    frames = []
    for k, ld in enumerate(res.loads):
        r, q = divmod(k, cols)
        x0, y0 = q * (nm + gx), (rows - 1 - r) * (nr + gy)
        frames.append([(x0, y0), (x0 + nm, y0), (x0 + nm, y0 + nr), (x0, y0 + nr), (x0, y0)])
        ax.text(x0 + nm / 2, y0 + nr + 0.3, ld.name, ha="center", va="bottom", fontsize=8)
    empty = np.full((rows * (nr + gy) - gy, cols * (nm + gx) - gx), np.nan)
    im = ax.imshow(empty, origin="lower", aspect="auto", norm=LogNorm(vmin=1.0, vmax=10.0),
                   cmap="viridis", interpolation="nearest",
                   extent=(0, empty.shape[1], 0, empty.shape[0]))
    ax.add_collection(LineCollection(frames, colors="0.6", linewidths=0.6))
    ax.set_frame_on(False)
    ax.tick_params(labelsize=6, length=2)
    ax.set_xlabel("mean [g] (each column of panels)", fontsize=7)
    ax.set_ylabel("range [g] (each row of panels)", fontsize=7)
    cax = fig.add_axes((0.9, 0.15, 0.015, 0.65))
    cb = fig.colorbar(im, cax=cax)
    cb.ax.tick_params(labelsize=6)
    style.title(cax, "cycles", fontsize=7)
    return shape, fig, ax, im, cb, (rows, cols, gx, gy)


def _participation(res: PlotSource, path: Path) -> None:
    loads = [ld for ld in res.loads if ld.modal is not None]
    fig = style.figure(9.0, 1.2 + 0.45 * max(1, len(loads)))
    fig.subplots_adjust(left=0.22, right=0.9, bottom=0.25, top=0.8)
    ax = fig.add_subplot()
    if not loads:
        ax.text(0.5, 0.5, "no modal participation (measured loads only)", ha="center")
        ax.set_axis_off()
        style.save(fig, path)
        return
    freqs = sorted({round(float(f), 6) for ld in loads for f in np.asarray(ld.mode_frequencies_hz)})
    col = {f: i for i, f in enumerate(freqs)}
    grid = np.full((len(loads), len(freqs)), np.nan)
    notes = []
    for r, ld in enumerate(loads):
        q = np.asarray(ld.modal)
        rms = np.sqrt(np.mean(q * q, axis=1)) if q.size else np.zeros(0)
        tot = float(rms.max()) if rms.size else 0.0
        for f, v in zip(np.asarray(ld.mode_frequencies_hz), rms):
            grid[r, col[round(float(f), 6)]] = v / tot if tot > 0 else 0.0
        if ld.kind == "shaker" and tot == 0.0:
            notes.append(ld.name)
    im = ax.imshow(grid, aspect="auto", cmap="magma_r", vmin=0.0, vmax=1.0,
                   interpolation="nearest")
    ax.set_yticks(np.arange(len(loads)))
    ax.set_yticklabels([ld.name for ld in loads], fontsize=7)
    step = max(1, len(freqs) // 12)
    ax.set_xticks(np.arange(0, len(freqs), step))
    ax.set_xticklabels([f"{freqs[i]:.0f}" for i in range(0, len(freqs), step)], fontsize=6)
    ax.set_xlabel("mode frequency [Hz]", fontsize=8)
    cax = fig.add_axes((0.92, 0.25, 0.015, 0.55))
    fig.colorbar(im, cax=cax).ax.tick_params(labelsize=6)
    title = "RMS of each mode's participation factor, relative to the load's largest"
    if notes:
        title += (f"\nno mode participates in the {len(notes)} shaker load(s): the battery is "
                  "tied to a rigid table and moves with it as a rigid body")
    style.title(ax, title, fontsize=8)
    style.save(fig, path)


def _damage(res: PlotSource, path: Path) -> None:
    """Pseudo-damage per load and node: one panel per axis the study counts
    (one, as always, for a vertical-only study); a load has one colour in
    every panel, and one legend holds every panel's series."""
    axes = study_axes(res.study.config)
    refs = reference_tests(res.study.config)
    fig = style.figure(9.0, 4.5 if len(axes) == 1 else 3.4 * len(axes))
    panels = [fig.add_subplot(len(axes), 1, k + 1) for k in range(len(axes))]
    series = [_damage_series(res, axis, refs.get(axis)) for axis in axes]
    names = list(dict.fromkeys(name for ss in series for name, _ in ss))
    colour = dict(zip(names, style.colors(len(names))))
    handles: dict[str, Any] = {}
    for ax, axis, ss in zip(panels, axes, series):
        handles.update(_damage_panel(res, ax, ss, colour))
        if len(axes) > 1:
            ax.text(0.01, 0.97, f"along {axis} ({AXIS_WORDS[axis]})", transform=ax.transAxes,
                    fontsize=8, va="top")
    km = res.study.config["usage"]["target_km"]
    rows = -(-len(handles) // 6)
    style.title(panels[0], f"pseudo-damage per load and node for {km:,.0f} km", pad=14 + 11 * rows)
    panels[0].legend(list(handles.values()), list(handles), fontsize=6.5, ncol=min(6, len(handles)),
                     loc="lower center", bbox_to_anchor=(0.5, 1.04))
    fig.subplots_adjust(top=0.78 if len(axes) == 1 else 0.86, left=0.1)
    style.save(fig, path)


def _damage_series(res: PlotSource, axis: str, ref: str | None) -> list[tuple[str, np.ndarray]]:
    """One axis's bars: the loads counted along it, the vehicle total against
    the first test's along it, a test of several profiles' total."""
    t = res.tables["loads"].filter(pl.col("axis") == axis)
    loads = t["load"].unique(maintain_order=True).to_list()
    totals = res.tables["totals"].filter(pl.col("axis") == axis)
    series = [(name, t.filter(pl.col("load") == name)["pseudo_damage"].to_numpy()) for name in loads]
    if ref is not None:
        veh = totals.filter(pl.col("shaker") == ref)["vehicle_pseudo_damage"].to_numpy()
        series.insert(sum(1 for ld in res.loads if ld.kind == "road"), ("vehicle total", veh))
    # a shaker test of several profiles: its total (the number it is compared by)
    for test in totals["shaker"].unique(maintain_order=True).to_list():
        parts = [ld.name for ld in res.loads if ld.kind == "shaker" and ld.test == test]
        if len(parts) > 1:
            tot = totals.filter(pl.col("shaker") == test)["shaker_pseudo_damage"].to_numpy()
            series.insert(max(i for i, (n, _) in enumerate(series) if n in parts) + 1,
                          (f"{test} total", tot))
    return series


def _damage_panel(res: PlotSource, ax: Any, series: list[tuple[str, np.ndarray]],
                  colour: dict[str, Any]) -> dict[str, Any]:
    """Draw one axis's bars, one collection of rectangles per series (a
    patch per bar, each widening the limits, was a fifth of the plot's
    time); their legend handles by name."""
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Patch

    nodes = res.tables["loads"]["node"].unique(maintain_order=True).to_list()
    handles = {}
    w = 0.8 / len(series)
    x = np.arange(len(nodes))
    ax.set_yscale("log")
    top = max(float(np.max(v)) for _, v in series)
    floor = top * 1e-7 if top > 0 else 1e-300  # loads 7 decades below the largest are noise
    for k, (name, v) in enumerate(series):
        hatch = "//" if name.endswith(" total") else None
        left = x + (k - (len(series) - 1) / 2) * w - w / 2
        height = np.maximum(v, floor)
        bars = [[(a, floor), (a, h), (a + w, h), (a + w, floor)] for a, h in zip(left, height)]
        edge = "k" if hatch else "none"
        ax.add_collection(PolyCollection(bars, facecolors=[colour[name]], edgecolors=edge,
                                         linewidths=0.4, hatch=hatch, zorder=2), autolim=False)
        handles[name] = Patch(facecolor=colour[name], edgecolor=edge, hatch=hatch, lw=0.4,
                              label=name)
    ax.set_xlim(-0.5, len(nodes) - 0.5)
    ax.set_ylim(floor, top * 5 if top > 0 else 1.0)
    style.log_ticks(ax, "y")
    ax.set_xticks(x)
    ax.set_xticklabels([str(n) for n in nodes])
    ax.set_xlabel("node")
    beta = res.study.config["damage"]["beta"]
    unit = res.study.config["damage"]["unit"]
    ax.set_ylabel(f"pseudo-damage [({unit})^{beta:g}]")
    return handles


def _roads(res: PlotSource, path: Path) -> None:
    loads = [ld for ld in res.loads if ld.kind == "road" and "x_m" in ld.excitation]
    n = max(1, len(loads))
    fig = style.figure(8.0, 1.8 * n)
    for k, ld in enumerate(loads):
        ax = fig.add_subplot(n, 1, k + 1)
        x, z = ld.excitation["x_m"], ld.excitation["z_m"]
        ax.plot(x, 1e3 * z[0], lw=0.7, label="left track")
        ax.plot(x, 1e3 * z[1], lw=0.7, alpha=0.8, label="right track")
        ax.set_ylabel("height [mm]", fontsize=7)
        style.title(ax, ld.name, fontsize=8)
        ax.tick_params(labelsize=6)
        if k == 0:
            ax.legend(fontsize=6, loc="upper right")
    if loads:
        fig.axes[-1].set_xlabel("distance along the road [m]")
    style.save(fig, path)


def _shaker_drive(res: PlotSource, path: Path) -> None:
    from .axes import test_group

    loads = [ld for ld in res.loads if ld.kind == "shaker" and "drive_m_per_s2" in ld.excitation]
    # one row per test (its axes or profiles overlaid): a panel per drive
    # was 12 axes for the default study, most of the report's drawing time
    group_of = {sh["name"]: test_group(sh) for sh in res.study.config["shakers"]}
    groups: dict[str, list[Any]] = {}
    for ld in loads:
        groups.setdefault(group_of.get(ld.test or "", ld.test or ld.name), []).append(ld)
    n = max(1, len(groups))
    fig = style.figure(9.0, 2.8 * n)
    colors = style.colors(max((len(g) for g in groups.values()), default=1))
    for k, (group, lds) in enumerate(groups.items()):
        ax = fig.add_subplot(n, 2, 2 * k + 1)
        ax2 = style.log_axes(fig.add_subplot(n, 2, 2 * k + 2))
        top = 0.0
        for c, ld in enumerate(lds):
            a = ld.excitation["drive_m_per_s2"] / G
            t = np.arange(a.size) / ld.fs_hz
            m = t <= 0.25
            label = ld.name if len(lds) == 1 else ld.name[len(group):].lstrip("/") or ld.name
            ax.plot(t[m], a[m], lw=0.6, color=colors[c], label=label)
            f, p = stats.welch_psd(a, ld.fs_hz, resolution_hz=1.0)
            ax2.plot(f[1:], np.maximum(p[1:], 1e-30), lw=0.7, color=colors[c], label=label)
            prof = ld.excitation["profile"]
            ax2.plot(prof.freq_hz, prof.psd, "--", color="k", lw=0.9)
            top = max(top, float(np.max(prof.psd)))
            ax2.set_xlim(1.0, ld.fs_hz / 2)
        ax.set_xlabel("time [s]", fontsize=7)
        ax.set_ylabel("table acceleration [g]", fontsize=7)
        style.title(ax, f"{group}: drives, first 0.25 s", fontsize=8)
        ax.tick_params(labelsize=6)
        ax2.set_ylim(top * 1e-4, top * 5)
        style.log_ticks(ax2)
        ax2.set_xlabel("frequency [Hz]", fontsize=7)
        ax2.set_ylabel("PSD [g^2/Hz]", fontsize=7)
        style.title(ax2, f"{group}: drive PSDs (Welch) against the profiles (dashed)", fontsize=8)
        ax2.tick_params(labelsize=6)
        ax2.legend(fontsize=6, loc="lower left")
    if not loads:
        ax = fig.add_subplot()
        ax.text(0.5, 0.5, "no simulated shaker drive (measured shaker loads)", ha="center")
        ax.set_axis_off()
    style.save(fig, path)


def _fds(res: PlotSource, path: Path) -> None:
    t = res.tables["fds"]
    nodes = list(dict.fromkeys(t["node"].to_list()))
    tests = list(dict.fromkeys(t["test"].to_list()))
    n = len(nodes)
    fig = style.figure(3.2 * n + 1.0, 5.6)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.1, top=0.88, wspace=0.08, hspace=0.12)
    colors = style.colors(len(tests))
    # one row of FDS, one of ratios, each row on one y scale: tick labels on
    # the outer panels only (each label is several artists to draw)
    axes = fig.subplots(2, n, sharex=True, sharey="row", squeeze=False)
    for a in axes.flat:
        style.log_axes(a)
    for k, node in enumerate(nodes):
        tn = t.filter(pl.col("node") == node)
        ax, ax2 = axes[0, k], axes[1, k]
        many = "axis" in tn.columns and tn["axis"].n_unique() > 1
        styles = {"x": ":", "y": "-.", "z": "-"}
        for axis in (tn["axis"].unique(maintain_order=True).to_list() if "axis" in tn.columns
                     else ["z"]):  # the roads along each axis a test drives
            first = tn.filter(pl.col("axis") == axis) if "axis" in tn.columns else tn
            first = first.filter(pl.col("test") == first["test"][0])
            ax.plot(first["f0_hz"], np.maximum(first["mission_fds"].to_numpy(), 1e-300),
                      "k" + styles[axis], lw=1.6,
                      label=f"roads along {axis}, target distance" if many else
                      "roads, target distance")
        for test, c in zip(tests, colors):
            g = tn.filter(pl.col("test") == test)
            ax.plot(g["f0_hz"], np.maximum(g["test_fds"].to_numpy(), 1e-300), "--", color=c,
                      lw=1.1, label=f"{test}, its duration")
            ax2.plot(g["f0_hz"], g["test_over_mission"], "o-", ms=2.5, color=c, lw=0.9, label=test)
        ax2.axhline(1.0, color="k", lw=0.8)
        for a in (ax, ax2):
            style.log_ticks(a, "x")
            style.log_ticks(a, "y", minor_grid=False)  # the FDS spans some 16 decades
            a.tick_params(labelsize=7)
            a.label_outer()
        style.title(ax, f"node {node}", fontsize=9)
        ax2.set_xlabel("natural frequency f0 [Hz]", fontsize=8)
        if k == 0:
            ax.set_ylabel("FDS [m^b]", fontsize=8)
            ax2.set_ylabel("test / roads (below 1: short)", fontsize=8)
            ax.legend(fontsize=6)
    fig.suptitle("fatigue damage spectra: the roads against each shaker test (along its axis)",
                 fontsize=10)
    style.save(fig, path)


def _tailored_plot(res: PlotSource, path: Path) -> None:
    t = res.tables["tailored"]
    fig = style.figure()
    ax = style.log_axes(fig.add_subplot())
    if "axis" not in t.columns:
        t = t.with_columns(axis=pl.lit("z"))
    many = t["axis"].n_unique() > 1
    keys = t.select("duration_h", "axis").unique(maintain_order=True).rows()
    for (h, axis), c in zip(keys, style.colors(len(keys))):
        g = t.filter((pl.col("duration_h") == h) & (pl.col("axis") == axis))
        ax.plot(g["f0_hz"], g["psd_g2_per_hz"], "-", color=c, lw=1.6,
                  label=f"tailored, {h:g} h" + (f", along {axis}" if many else ""))
    seen = set()
    for ld in res.loads:
        prof = ld.excitation.get("profile")
        if prof is not None and ld.name not in seen:
            seen.add(ld.name)
            ax.plot(prof.freq_hz, prof.psd, ":", lw=1.1, label=f"{ld.name} ({prof.name})")
    style.log_ticks(ax)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [g^2/Hz]")
    style.title(ax, "the tailored test against the shaker profiles (table input)", fontsize=10)
    ax.legend(fontsize=7)
    style.save(fig, path)


# ------------------------------------------------------------ the plan
def plan(res: ResultLike, *, with_data: bool = True) -> list[tuple[str, str, Callable[[Path], None]]]:
    """(file name, caption, draw(path)) for every plot of ``res``; with
    ``with_data`` the numbers behind them are computed here, now."""
    out: list[tuple[str, str, Callable[[Path], None]]] = []
    nodes = res.loads[0].nodes
    signals = [_signals(res, j) if with_data else [] for j in range(len(nodes))]
    flows = [_rainflow_matrices(res, j) if with_data else ([], np.zeros(0), np.zeros(0))
             for j in range(len(nodes))]
    light = _light(res) if with_data else res
    for j, node in enumerate(nodes):
        out.append((f"psd_{node}.png", f"node {node}: PSD of every load",
                    partial(_psd_node, light, j, signals[j])))
    for j, node in enumerate(nodes):
        out.append((f"rainflow_{node}.png",
                    f"node {node}: rainflow matrices for the target distance, one colour scale",
                    partial(_rainflow_node, light, j, flows[j])))
    out.append(("participation.png", PLOTS["participation.png"], partial(_participation, light)))
    out.append(("damage.png", PLOTS["damage.png"], partial(_damage, light)))
    out.append(("roads.png", PLOTS["roads.png"], partial(_roads, light)))
    out.append(("shaker_drive.png", PLOTS["shaker_drive.png"], partial(_shaker_drive, light)))
    if "fds" in res.tables and res.tables["fds"].height:
        out.append(("fds.png", PLOTS["fds.png"], partial(_fds, light)))
    if "tailored" in res.tables and res.tables["tailored"].height:
        out.append(("tailored.png", PLOTS["tailored.png"], partial(_tailored_plot, light)))
    return out


#: The plots drawn from the loads alone, before the tables exist (`plan_of_loads`).
_OF_LOADS = ("psd_", "rainflow_", "participation.png", "roads.png", "shaker_drive.png")


def plan_of_loads(config: Mapping[str, Any], loads: list[Any]
                  ) -> list[tuple[str, str, Callable[[Path], None]]]:
    """The jobs of `plan` that read the loads only, not the tables: drawn
    by the plot worker while the rest of the study runs (the same plots as
    `plan`'s jobs of the same names)."""
    pending: Any = _Light(_LightStudy(dict(config)), list(loads), {})
    jobs = [job for job in plan(pending) if job[0].startswith(_OF_LOADS)]
    # the worker draws them in this order and the main process, once it has
    # drawn the rest, takes them from the back: the long ones first, the
    # nodes' plots (drawn into a kept figure, the shortest) last, so the two
    # end close together
    def kind(job: tuple[str, str, Callable[[Path], None]]) -> int:
        return next(k for k, prefix in enumerate(_OF_LOADS) if job[0].startswith(prefix))

    return sorted(jobs, key=lambda job: -kind(job))


def plot_names(res: ResultLike) -> list[str]:
    """The PNG files a report of ``res`` holds."""
    return [name for name, _, _ in plan(res, with_data=False)]
