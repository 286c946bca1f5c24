"""One self-contained ``report.html`` of a study run: the verdict and its
caveats, the conclusion in numbers, the inputs, the tables, the plots
(`packfatigue.study.plots`, embedded as base64), the config, the package
version and the seed.

>>> from packfatigue.study import report
>>> "damage.png" in report.PLOTS
True
"""

from __future__ import annotations

import base64
import gc
import html
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from .._version import __version__
from .axes import reference_group, study_axes
from .plot_style import drawing
from .plot_worker import draw_shared
from .plots import PLOTS, forget_figures, plan, plot_names
from .progress import Progress
from .reference_study import NOTES, compare, is_comparable
from .spec import ResultLike
from .spectra import DISAGREE

__all__ = ["write_report", "plot_names", "PLOTS"]


# ------------------------------------------------------------------- html
_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:2em auto;
max-width:1100px;color:#222;line-height:1.4;padding:0 1em}
h1{font-size:1.6em;margin-bottom:0.2em}h2{border-bottom:1px solid #ccc;padding-bottom:0.2em;
margin-top:1.8em}h3{margin-bottom:0.3em}
table{border-collapse:collapse;font-size:0.82em;margin:0.5em 0 1em}
th,td{border:1px solid #ddd;padding:2px 6px;text-align:right}th{background:#f3f3f3}
td.s{text-align:left}.concl{background:#f4f4f4;border-left:4px solid #888;padding:0.6em 1em}
tr.covered td{background:#e3f4e3}tr.notcovered td{background:#fbe3e3}td.v{font-weight:bold}
.caveats{background:#fff8e5;border-left:4px solid #d9a400;padding:0.6em 1em}
.concl li{margin:0.2em 0}pre{background:#f7f7f7;padding:0.8em;overflow:auto;font-size:0.8em}
figure{margin:1em 0}figcaption{font-size:0.85em;color:#555}img{max-width:100%;
border:1px solid #eee}.wide{overflow-x:auto}.meta{color:#555;font-size:0.9em}nav a{margin-right:1em}
"""


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if not np.isfinite(v):
            return str(v)
        return f"{v:.5g}"
    return str(v)


def _table_html(name: str, df: pl.DataFrame) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in df.columns)
    body = []
    for row in df.iter_rows():
        cells = "".join(
            f'<td class="s">{html.escape(_fmt(v))}</td>' if isinstance(v, str) or v is None
            else f"<td>{html.escape(_fmt(v))}</td>" for v in row)
        body.append(f"<tr>{cells}</tr>")
    table = f"<div class=\"wide\"><table><tr>{head}</tr>{''.join(body)}</table></div>"
    if df.height > 30:
        table = f"<details><summary>show the {df.height} rows</summary>{table}</details>"
    return (f'<h3 id="table-{name}">table: {html.escape(name)}</h3>'
            f'<p class="meta">tables/{name}.csv and tables/{name}.parquet, {df.height} rows</p>'
            + table)


_TABLE_TEXT = {
    "modes": "Modes of the vehicle and of the battery up to f_max_hz; kept: used in the "
             "simulations (rigid-body and hand-dropped modes are not).",
    "repetitions": "How often each load is repeated to stand for the target distance.",
    "loads": "Per load, node and axis: RMS, excess kurtosis, crest factor and pseudo-damage of "
             "the acceleration along the axis (a road along every axis the shaker tests drive, a "
             "shaker test along its own), for one block and repeated; ratio to the first shaker "
             "test along the same axis.",
    "totals": "Per node and shaker test: all roads together, along the test's axis, against it.",
    "participation": "The most participating modes per load (RMS of the modal participation).",
    "shaker_comparison": "The shaker profiles compared with the first one, node by node.",
    "fds": "Fatigue damage spectra [m^b] per node and natural frequency: the roads for the target "
           "distance, each shaker test for its duration, and their ratio (below 1: the test "
           "falls short of the roads there).",
    "tailored": "The tailored test PSD per duration [g^2/Hz], its expected largest response over "
                "the roads' largest, and the time compression (road time over test time).",
    "tailored_check": "The tailored drive through the shaker simulation: vehicle over tailored "
                      "test, beside vehicle over the first standard test (1 = reproduced).",
    "multiaxial": "Per load and node: the multiaxial equivalent's damage ([damage] multiaxial; "
                  "psd_sum: the sum of the x, y and z PSDs, Preumont and Piefort's equivalent "
                  "with Q = I on the accelerations, by the spectral method, a Gaussian "
                  "estimate), one block and repeated.",
    "multiaxial_totals": "Per node: the roads' multiaxial equivalent against the first test's "
                         "group (all its axes), and the ratio; a measure of the node's motion "
                         "in all directions together, not of a part's stress.",
    "spectral": "Per load and node, one block: rainflow pseudo-damage against the spectral "
                "estimate from the block's periodogram; disagree: a Gaussian load off by more than "
                "the factor DISAGREE.",
}


def _verdict_html(res: ResultLike) -> str:
    """The verdict box: per node the verdict of the two criteria (pseudo-damage
    and FDS) coloured, what fails and where, the margin, the lowest FDS
    ratio, the roads that carry the damage and the beta at which the
    pseudo-damage verdict flips; why the criteria disagree where they do;
    with the reference's counting, its own conclusion beside ours; the
    caveats."""
    v = res.verdict()
    beta = float(res.study.config["damage"]["beta"])
    km = float(res.study.config["usage"]["target_km"])
    t = v.table
    with_ref = "reference_ratio_vehicle_to_shaker" in t.columns and \
        t["reference_ratio_vehicle_to_shaker"].null_count() < t.height
    rows, why = [], []
    many = t["axis"].n_unique() > 1  # a test along several axes: a column for the axis
    for r in t.iter_rows(named=True):
        m = float(r["margin"])
        margin = (f"the shaker gives {m:.3g} times the vehicle's damage" if m >= 1 else
                  f"the shaker falls short: the vehicle gives {1 / m:.3g} times its damage")
        sh = v.road_shares.filter(pl.col("node") == r["node"])
        if "axis" in sh.columns:
            sh = sh.filter(pl.col("axis") == r["axis"])
        sh = sh.sort("share", descending=True)
        roads = ", ".join(f"{html.escape(str(n))} {100 * float(x):.0f} %"
                          for n, x in sh.select("road", "share").iter_rows()
                          if float(x) >= 0.01) or "-"
        fb = r["flip_beta"]
        flip = (f"{fb:.3g}" if fb is not None else "not between 1 and 12")
        fds = ("-" if r.get("fds_min_ratio") is None else
               f"{float(r['fds_min_ratio']):.3g} at {float(r['fds_min_f0_hz']):.3g} Hz")
        cls = "covered" if r["verdict"] == "covered" else "notcovered"
        ref = ""
        if with_ref:
            pub = r["reference_ratio_vehicle_to_shaker"]
            agree = r["agrees_with_reference"]
            ref = (f"<td>{'-' if pub is None else f'{float(pub):.4g}'}</td>"
                   f'<td class="s">{html.escape(str(r["reference_verdict"] or "-"))}</td>'
                   f'<td class="s">{"-" if agree is None else ("yes" if agree else "<b>no</b>")}</td>')
        axis_cell = f'<td>{html.escape(str(r["axis"]))}</td>' if many else ""
        rows.append(f'<tr class="{cls}"><td>{r["node"]}</td>{axis_cell}'
                    f'<td class="v">{r["verdict"]}</td>'
                    f'<td class="s">{html.escape(str(r["verdict_reason"]))}</td>'
                    f'<td>{float(r["ratio_vehicle_to_shaker"]):.3g}</td>'
                    f'<td class="s">{html.escape(margin)}</td><td>{html.escape(fds)}</td>{ref}'
                    f'<td class="s">{roads}</td><td>{flip}</td></tr>')
        if r.get("disagreement"):
            why.append(f"node {r['node']}" + (f" along {r['axis']}" if many else "")
                       + f": {r['disagreement']}")
    first = html.escape(str(res.study.config["shakers"][0]["name"] if not many
                            else reference_group(res.study.config)))
    head = (f"<p>Is the <b>{first}</b> shaker test at least as damaging as the roads for "
            f"{km:,.0f} km? Per measuring node (beta = {beta:g}), by two criteria: the "
            "pseudo-damage of the node's response (vehicle / shaker at most 1) and the fatigue "
            "damage spectrum (test / roads at least 1 at every natural frequency). Covered only "
            "where both cover."
            + (" Along each axis the test drives, against the roads' accelerations along that "
               "axis, and combined (covered only where every axis is)." if many else "")
            + "</p>")
    ref_head = ("<th>reference vehicle / shaker</th><th>reference verdict</th>"
                "<th>same conclusion</th>" if with_ref else "")
    table = ("<div class=\"wide\"><table><tr><th>node</th>" + ("<th>axis</th>" if many else "")
             + "<th>verdict</th><th>why</th>"
             "<th>vehicle / shaker</th><th>margin</th><th>lowest FDS test / roads</th>"
             f"{ref_head}<th>roads carrying the vehicle damage</th><th>pseudo-damage verdict "
             "flips at beta</th></tr>" + "".join(rows) + "</table></div>")
    dis = ""
    if why:
        dis = ("<p><b>Where the two criteria disagree:</b></p><ul>"
               + "".join(f"<li>{html.escape(w)}</li>" for w in why) + "</ul>")
    refp = ""
    if with_ref:
        n_agree = int(t["agrees_with_reference"].sum())
        refp = (f"<p>The reference study concluded that the vehicle is "
                f"{t['reference_ratio_vehicle_to_shaker'].min():.3g} to "
                f"{t['reference_ratio_vehicle_to_shaker'].max():.3g} times more damaging than its "
                f"(measured) shaker test at these nodes; counted its way, packfatigue's "
                f"pseudo-damage conclusion agrees at {n_agree} of {t.height} nodes (ours: vehicle "
                f"over the simulated {first} test). <code>packfatigue explain --toward "
                "reference</code> gives the chain of choices between the two.</p>")
    cav = ""
    if v.caveats:
        cav = ('<div class="caveats"><p><b>What these numbers rest on</b></p><ul>'
               + "".join(f"<li>{html.escape(c)}</li>" for c in v.caveats) + "</ul></div>")
    comb = ""
    if many and v.combined is not None:
        crows = "".join(
            f'<tr class="{"covered" if c["verdict"] == "covered" else "notcovered"}">'
            f'<td>{c["node"]}</td><td>{html.escape(c["axes"])}</td><td class="v">{c["verdict"]}</td>'
            f'<td class="s">{html.escape(c["verdict_reason"])}</td>'
            f'<td>{c["worst_axis"]}</td><td>{float(c["worst_ratio_vehicle_to_shaker"]):.3g}</td>'
            f'<td>{float(c["ratio_summed_over_axes"]):.3g}</td></tr>'
            for c in v.combined.iter_rows(named=True))
        comb = ("<p><b>Combined over the axes</b> (table verdict_combined; the damages summed "
                "over the axes are for ranking only: cycles along different axes do not load a "
                "part alike):</p><div class=\"wide\"><table><tr><th>node</th><th>axes</th>"
                "<th>verdict</th><th>why</th><th>worst axis</th><th>vehicle / shaker there</th>"
                "<th>summed over the axes</th></tr>" + crows + "</table></div>")
    return head + table + comb + dis + refp + cav


def _bands(f: np.ndarray, below: np.ndarray) -> str:
    """The frequency ranges [Hz] where ``below`` holds, as text."""
    out, k = [], 0
    while k < f.size:
        if below[k]:
            e = k
            while e + 1 < f.size and below[e + 1]:
                e += 1
            out.append(f"{f[k]:.3g} Hz" if e == k else f"{f[k]:.3g} to {f[e]:.3g} Hz")
            k = e + 1
        else:
            k += 1
    return ", ".join(out)


def _check_table(chk: pl.DataFrame | None) -> str:
    """Vehicle / test per node: the tailored tests beside the standard."""
    if chk is None or chk.height == 0:
        return ""
    hours = list(dict.fromkeys(chk["duration_h"].to_list()))
    many = "axis" in chk.columns and chk["axis"].n_unique() > 1
    refs = ", ".join(html.escape(str(r)) for r in chk["reference_test"].unique(maintain_order=True))
    head = ("<tr><th>node</th>" + ("<th>axis</th>" if many else "")
            + "".join(f"<th>tailored {h:g} h</th>" for h in hours) + f"<th>{refs}</th></tr>")
    rows = []
    keys = ["node", "axis"] if "axis" in chk.columns else ["node"]
    for key, g in chk.group_by(*keys, maintain_order=True):
        cells = "".join(f"<td>{_fmt(float(g.filter(pl.col('duration_h') == h)['vehicle_over_tailored'][0]))}"
                        "</td>" for h in hours)
        axis_cell = f"<td>{html.escape(str(key[1]))}</td>" if many else ""
        rows.append(f"<tr><td>{key[0]}</td>{axis_cell}{cells}"
                    f"<td>{_fmt(float(g['vehicle_over_reference'][0]))}</td></tr>")
    return ("<p>Vehicle / test pseudo-damage per node through the shaker simulation (1 = the "
            "test reproduces the roads; table tailored_check):</p><div class=\"wide\"><table>"
            + head + "".join(rows) + "</table></div>")


def _spectra_html(res: ResultLike) -> str:
    """The damage spectra, the tailored test and the spectral estimates."""
    t = res.tables
    if "fds" not in t or t["fds"].height == 0:
        return ""
    tl = res.study.config["tailoring"]
    beta = float(res.study.config["damage"]["beta"])
    items = []
    for (node, test), g in t["fds"].group_by("node", "test", maintain_order=True):
        f, r = g["f0_hz"].to_numpy(), g["test_over_mission"].to_numpy()
        short = _bands(f, r < 1.0)
        items.append(f"node {node}, {test}: the test's FDS is {np.min(r):.3g} to {np.max(r):.3g} "
                     "times the roads'" + (f"; it falls short at {short}" if short else
                                           "; it covers the roads at every natural frequency"))
    parts = ['<h2 id="spectra">Damage spectra and the tailored test</h2>',
             f"<p>Fatigue damage spectra (FDS): sum of range^b of oscillators of Q = {tl['q']:g} "
             f"on each node's acceleration along the test's axis (the roads' along the same axis), "
             f"b = beta = {beta:g}, {int(tl['n_f0'])} natural "
             f"frequencies from {tl['f0_min_hz']:g} to {tl['f0_max_hz']:g} Hz; the roads for the "
             "target distance against each shaker test for its duration (plot fds.png, "
             "table fds). They assume the pack's damage is that of single-degree-of-freedom "
             "oscillators at each frequency with one Basquin exponent."
             + (f" The spectra stop at {top:.3g} Hz, below the Nyquist frequency of the loads as "
                f"kept ({res.loads[0].fs_hz:g} Hz, [simulation] output_step_s)."
                if (top := float(t['fds']['f0_hz'].to_numpy().max())) < float(tl["f0_max_hz"]) * (1 - 1e-9)
                else "") + "</p><ul>"
             + "".join(f"<li>{html.escape(i)}</li>" for i in items) + "</ul>"]
    chk = t.get("tailored_check")
    tail = t.get("tailored")
    if tail is not None and tail.height:
        lis = []
        if "axis" not in tail.columns:
            tail = tail.with_columns(axis=pl.lit("z"))
        many = tail["axis"].n_unique() > 1
        for (h, axis), g in tail.group_by("duration_h", "axis", maintain_order=True):
            ers = g["ers_test_over_roads"].to_numpy()
            fname = f"tailored-{float(h):g}h" if axis == "z" else f"tailored-{axis}-{float(h):g}h"
            line = (f"{float(h):g} h{f' along {axis}' if many else ''}: profiles/{fname}.csv, "
                    "time compression "
                    f"{float(g['compression'][0]):.3g}; its expected largest response is "
                    f"{np.nanmin(ers):.3g} to {np.nanmax(ers):.3g} times the roads' largest"
                    + (" (more severe in peak than the roads: a Gaussian test of compressed time "
                       "peaks higher than the road blocks)" if np.nanmax(ers) > 1 else ""))
            lis.append(line)
        parts.append("<p>The tailored test: the roads' FDS referred to the table through the "
                     "first simulated shaker test (the pack's transmissibility at each natural "
                     "frequency), the largest over the nodes, inverted for the test duration "
                     "(Miles' narrow-band approximation; a linear pack between table and nodes). "
                     "Drive synthesised from it and run on that test's fixture:</p><ul>"
                     + "".join(f"<li>{html.escape(x)}</li>" for x in lis) + "</ul>"
                     + _check_table(chk))
    sp = t.get("spectral")
    if sp is not None and sp.height:
        g = sp.filter(pl.col("gaussian_drive"))
        bad = g.filter(pl.col("disagree"))
        method = html.escape(str(tl["spectral_method"]))
        if g.height == 0:
            msg = "no load has a Gaussian drive"
        elif bad.height == 0:
            r = g["spectral_over_rainflow"].to_numpy()
            msg = (f"on every Gaussian load the {method} estimate is within a factor {DISAGREE:g} "
                   f"of the rainflow count ({np.nanmin(r):.3g} to {np.nanmax(r):.3g} times)")
        else:
            msg = ("<b>the estimate and the rainflow count disagree</b> on Gaussian loads, which "
                   "points to a problem (a drive that is not what its PSD says, a block too short "
                   "for its lowest mode): " + ", ".join(
                       f"{html.escape(a)} at {n} ({r:.3g} times)" for a, n, r in bad.select(
                           "load", "node", "spectral_over_rainflow").iter_rows()))
        parts.append(f"<p>Spectral fatigue estimates (table spectral, {method} on the periodogram "
                     f"of each block): {msg}. The roads are not Gaussian (obstacles, a nonlinear "
                     "vehicle): that is why the study counts in the time domain.</p>")
    return "".join(parts)


def write_report(res: ResultLike, out: Path) -> Path:
    """Write the plots to ``out/plots`` and ``out/report.html``.

    Parameters
    ----------
    res : ResultLike
    out : pathlib.Path
        An existing directory (the temporary one of `ResultLike.write`).

    Returns
    -------
    pathlib.Path
        The HTML file.
    """
    pdir = out / "plots"
    pdir.mkdir(exist_ok=True)
    jobs = plan(res)
    # shared with a second process where the machine has the cores (plot_worker)
    figs = [(name, caption) for name, caption, _ in jobs]
    cfg = res.study.config
    parts = [f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>packfatigue study {html.escape(str(cfg['name']))}</title>"
             f"<style>{_CSS}</style></head><body>"]
    parts.append(f"<h1>Battery pack durability: shaker test against the roads</h1>"
                 f"<p class=\"meta\">study <b>{html.escape(str(cfg['name']))}</b> &middot; "
                 f"seed {res.study.seed} &middot; packfatigue {html.escape(__version__)} &middot; "
                 f"sample rate {res.fs_hz:g} Hz</p>")
    spectra = _spectra_html(res)
    parts.append("<nav><a href=\"#conclusion\">conclusion</a><a href=\"#inputs\">inputs</a>"
                 + ("<a href=\"#spectra\">spectra</a>" if spectra else "")
                 + "<a href=\"#tables\">tables</a><a href=\"#plots\">plots</a>"
                 "<a href=\"#config\">config</a><a href=\"#run\">run</a></nav>")
    parts.append('<h2 id="conclusion">Verdict</h2>' + _verdict_html(res))
    parts.append('<div class="concl"><ul>'
                 + "".join(f"<li>{html.escape(s)}</li>" for s in res.conclusion())
                 + "</ul></div>")
    if "shaker_comparison" in res.tables:
        sc = res.tables["shaker_comparison"]
        lis = [f"on node {n} the {s} test gives {r:.3g} times the damage of the {rf} test"
               for n, s, rf, r in sc.select("node", "shaker", "reference_shaker",
                                            "ratio_to_reference").iter_rows()]
        parts.append("<p>Shaker profiles compared:</p><ul>"
                     + "".join(f"<li>{html.escape(s)}</li>" for s in lis) + "</ul>")
    if is_comparable(res):
        side = compare(res)
        parts.append('<h2 id="reference">The reference study side by side</h2><p>Counted as '
                     "the reference counted (S = cycle amplitude in g, beta = 5), for 100,000 "
                     "miles [g^5]; ratio = packfatigue / reference. The published numbers are "
                     "for comparing, never for fitting. They differ because:</p><ul>"
                     + "".join(f"<li>{html.escape(n)}</li>" for n in NOTES) + "</ul>"
                     + _table_html("reference_comparison", side).split("</p>", 1)[1])
    parts.append(spectra)
    # inputs
    d = cfg["damage"]
    st = cfg["structure"]
    src = {k: html.escape(st[k]) + (f" (modes from {html.escape(st[k + '_modes'])})"
                                     if st.get(k + "_modes") else "") for k in ("vehicle", "battery")}
    parts.append('<h2 id="inputs">Inputs</h2><ul>'
                 f"<li>vehicle: {src['vehicle']}; battery: "
                 f"{src['battery']}; measuring nodes: "
                 f"{', '.join(str(n) for n in st['measuring_nodes'])}</li>"
                 f"<li>modes up to {cfg['modes']['f_max_hz']:g} Hz, damping ratio "
                 f"{cfg['modes']['damping_ratio']:g}</li>"
                 f"<li>target distance {cfg['usage']['target_km']:,.0f} km</li>"
                 f"<li>pseudo-damage d = sum n S^beta, beta = {d['beta']:g}, S = cycle "
                 f"{html.escape(d['measure'])}, residue {html.escape(d['residue'])}, of the "
                 + ("vertical acceleration [m/s^2]" if study_axes(cfg) == ("z",) else
                    f"acceleration along {', '.join(study_axes(cfg))} [m/s^2], each axis "
                    "counted on its own (docs/axes.md)") + "</li></ul>")
    road_rows = pl.DataFrame([{k: (", ".join(map(str, v)) if isinstance(v, (list, tuple)) else v)
                               for k, v in r.items()} for r in cfg["roads"]],
                             infer_schema_length=None)
    parts.append("<h3>roads</h3>" + _table_html("roads-input", road_rows).split("</p>", 1)[1])
    sh_rows = pl.DataFrame([{k: (", ".join(map(str, v)) if isinstance(v, (list, tuple)) else v)
                             for k, v in s.items()} for s in cfg["shakers"]],
                           infer_schema_length=None)
    parts.append("<h3>shakers</h3>" + _table_html("shakers-input", sh_rows).split("</p>", 1)[1])
    # tables
    parts.append('<h2 id="tables">Tables</h2>')
    for name, df in res.tables.items():
        parts.append(_table_html(name, df).replace(
            "</h3>", f"</h3><p>{html.escape(_TABLE_TEXT.get(name, ''))}</p>", 1))
    # plots: drawn once the text is made, which the plot worker, drawing
    # already, overlaps
    collecting = gc.isenabled()
    gc.disable()  # the collector's passes over the figures' reference cycles: 7 % of the drawing
    try:
        with drawing():
            draw_shared(jobs, pdir, Progress(res.progress).iter)
    finally:
        forget_figures()
        if collecting:
            gc.enable()
    parts.append('<h2 id="plots">Plots</h2>')
    for name, caption in figs:
        data = base64.b64encode((pdir / name).read_bytes()).decode("ascii")
        parts.append(f'<figure id="plot-{html.escape(name)}"><img alt="{html.escape(name)}" '
                     f'src="data:image/png;base64,{data}"><figcaption>plots/{html.escape(name)}: '
                     f"{html.escape(caption)}</figcaption></figure>")
    text = res.study.text if res.study.text else res.study.to_toml()
    parts.append(f'<h2 id="config">Config</h2><p class="meta">study.toml (seed '
                 f"{res.study.seed})</p><pre>{html.escape(text)}</pre>")
    tim = "".join(f"<tr><td class=\"s\">{html.escape(k)}</td><td>{v:.2f}</td></tr>"
                  for k, v in res.timings.items())
    parts.append(f'<h2 id="run">Run</h2><p>packfatigue {html.escape(__version__)}, seed '
                 f"{res.study.seed}</p><table><tr><th>stage</th><th>seconds</th></tr>{tim}"
                 "</table></body></html>")
    path = out / "report.html"
    path.write_text("".join(parts), encoding="utf-8")
    return path


# ------------------------------------------------------------- the chain
def waterfall_html(ex: Any, png: bytes) -> str:
    """The waterfall section of a chain between two studies
    (`packfatigue.study.explain.Explanation`): the plot, then per step the
    ratio after it and its factor, with the one-at-a-time factor and the
    interaction, one column group per node."""
    t = ex.table
    nodes = t["node"].unique(maintain_order=True).to_list()
    head = ("<tr><th>step</th><th>switch</th><th>keys</th>"
            + "".join(f"<th>{n}: ratio</th><th>factor</th><th>one at a time</th>"
                      "<th>interaction</th>" for n in nodes) + "</tr>")
    body = []
    for (k, name), g in t.group_by("step", "name", maintain_order=True):
        by = {r["node"]: r for r in g.iter_rows(named=True)}
        keys = html.escape(str(g["keys"][0]))
        if len(keys) > 80:
            keys = keys[:77] + "..."
        cells = ""
        for n in nodes:
            r = by.get(n)
            cells += "".join(f"<td>{_fmt(None if r is None else r[c])}</td>" for c in (
                "ratio", "factor", "one_at_a_time_factor", "interaction"))
        body.append(f'<tr><td>{k}</td><td class="s">{html.escape(str(name))}</td>'
                    f'<td class="s">{keys}</td>{cells}</tr>')
    d = ex.direct
    mm = float(d["relative_mismatch"].max())
    data = base64.b64encode(png).decode("ascii")
    unexplained = (" The last row, <b>unexplained</b>, is the published ratio (over the "
                   "reference's measured shaker test) over the chain's end: what the stated "
                   "choices do not account for (its unstated road parameters, tyre, FE models "
                   "and measured shaker test)." if ex.published else "")
    return ('<h2 id="waterfall">The chain, step by step</h2>'
            f"<p>From <b>{html.escape(ex.a_name)}</b> toward <b>{html.escape(ex.b_name)}</b>, "
            "one switch at a time, cumulatively: the ratio is vehicle / shaker pseudo-damage "
            "after the step, the factor its change by the step, the one-at-a-time factor the "
            "same switch on the first study alone, the interaction their quotient (1: the "
            f"switch acts the same whatever came before it). The step factors multiply to the "
            f"ratio of the second study run directly, to {mm:.1e}.{unexplained}</p>"
            f'<figure><img alt="waterfall" src="data:image/png;base64,{data}"><figcaption>'
            "plots/waterfall.png: log10(vehicle / shaker) after each step, one line per node "
            "(below 0: the shaker covers)</figcaption></figure>"
            f'<div class="wide"><table>{head}{"".join(body)}</table></div>'
            '<p class="meta">tables/explain.csv and tables/explain.parquet; tables/direct.csv: '
            "the second study run directly against the product of the factors</p>")


def write_explain_report(ex: Any, out: Path) -> Path:
    """``out/report.html`` of a chain (its plot in ``out/plots/waterfall.png``)."""
    png = (out / "plots" / "waterfall.png").read_bytes()
    parts = [f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>packfatigue explain {html.escape(ex.a_name)} toward "
             f"{html.escape(ex.b_name)}</title><style>{_CSS}</style></head><body>"
             "<h1>What moves the verdict: the chain between two studies</h1>"
             f"<p class=\"meta\">packfatigue {html.escape(__version__)}</p>",
             waterfall_html(ex, png), "</body></html>"]
    path = out / "report.html"
    path.write_text("".join(parts), encoding="utf-8")
    return path
