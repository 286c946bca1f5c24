"""How the report's plots are drawn: fixed-layout figures, log axes whose
minor grid is one artist, light PNG compression, colours told apart, and the
figures a process keeps to draw the next node's plot into (`KEPT`): each
choice made because the drawing's time went there (`packfatigue.study.plots`
draws the plots with them).

>>> from packfatigue.study.plot_style import colors
>>> len(colors(12)), len(set(colors(12)))
(12, 12)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["KEPT", "RC", "colors", "drawing", "figure", "forget_figures", "log_axes", "log_ticks", "minor_log_grid",
           "save", "title"]


#: The settings the plots are drawn with (`drawing`): text without hinting,
#: a tenth of the drawing time less than FreeType's autohinter, and as
#: legible at these sizes.
RC: Any = {"text.hinting": "no_hinting"}


def drawing() -> Any:
    """A context in which the plots are drawn: matplotlib's settings `RC`,
    the caller's own restored after (both processes of a report draw in
    it, so a plot is the same bytes whoever draws it)."""
    import matplotlib

    return matplotlib.rc_context(RC)


def figure(w: float = 8.0, h: float = 4.5) -> Any:
    from matplotlib.figure import Figure

    # no layout engine: a fixed layout draws several times faster
    fig = Figure(figsize=(w, h), dpi=90)
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.11, top=0.9, wspace=0.45, hspace=0.75)
    return fig


def title(ax: Any, text: str, **kw: Any) -> None:
    # a title at a given height: matplotlib then skips placing it above the
    # tick labels, which measured every tick label's box (a third of the time)
    ax.set_title(text, y=1.0, **kw)


def log_axes(ax: Any) -> Any:
    """``ax`` on log scales, set once: ``loglog`` sets both scales again at
    each line (with shared axes, on every sibling), a third of the FDS
    plot's time."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    return ax


def log_ticks(ax: Any, which: str = "xy", *, minor_grid: bool = True) -> None:
    """Ticks and grid of a log axis: labels at the decades in plain text (no
    mathtext to typeset), a major grid line at each, and with ``minor_grid``
    minor grid lines at 2 and 5 drawn as one artist (`_MinorLogGrid`) instead
    of minor ticks: each tick is five artists, and the ticks were most of the
    report's drawing time."""
    from matplotlib.ticker import LogFormatter, LogLocator, NullLocator

    for name in which:
        axis = ax.xaxis if name == "x" else ax.yaxis
        axis.set_major_locator(LogLocator(base=10.0, numticks=8))
        axis.set_major_formatter(LogFormatter(base=10.0, labelOnlyBase=True))
        axis.set_minor_locator(NullLocator())
        if minor_grid:
            ax.add_artist(minor_log_grid(ax, name))
    ax.grid(True, which="major", axis="both" if which == "xy" else which, lw=0.3)


def minor_log_grid(ax: Any, name: str) -> Any:
    """Grid lines at 2 and 5 times each decade of the ``name`` axis of
    ``ax``, as one line collection placed when the axes are drawn (so at the
    limits they have then), styled as the major grid."""
    import matplotlib
    from matplotlib.collections import LineCollection

    class _MinorLogGrid(LineCollection):
        def draw(self, renderer: Any) -> None:
            lo, hi = sorted(ax.get_xlim() if name == "x" else ax.get_ylim())
            if lo > 0 and np.isfinite(hi):
                decades = np.arange(np.floor(np.log10(lo)), np.ceil(np.log10(hi)) + 1)
                at = (np.array([2.0, 5.0])[:, None] * 10.0**decades).ravel()
                at = np.sort(at[(at >= lo) & (at <= hi)])
                self.set_segments([[(v, 0.0), (v, 1.0)] if name == "x" else [(0.0, v), (1.0, v)]
                                   for v in at])
                super().draw(renderer)

    rc = matplotlib.rcParams
    return _MinorLogGrid(
        [], colors=rc["grid.color"], linewidths=0.3, linestyles=rc["grid.linestyle"],
        alpha=rc["grid.alpha"], zorder=1.5,  # below the lines (2), as the gridlines are
        transform=ax.get_xaxis_transform() if name == "x" else ax.get_yaxis_transform())


def save(fig: Any, path: Path) -> None:
    # light PNG compression: encoding at the default level took a third of the time
    fig.savefig(path, format="png", metadata={"Software": None}, pil_kwargs={"compress_level": 1})


#: Figures a process keeps to draw the next node's plot of the same kind
#: into (axes, ticks and legend made once), with the result they belong to;
#: `forget_figures` empties it when a report's plots are drawn.
KEPT: dict[str, tuple[Any, Any]] = {}


def forget_figures() -> None:
    """Drop the figures kept for the next node's plots."""
    KEPT.clear()


def colors(n: int) -> list[Any]:
    """``n`` colours told apart: tab10, or tab20 for more than ten series
    (tab10 repeated would give two loads one colour)."""
    import matplotlib

    k = 10 if n <= 10 else 20
    cmap = matplotlib.colormaps[f"tab{k}"]
    return [cmap(i % k) for i in range(n)]
