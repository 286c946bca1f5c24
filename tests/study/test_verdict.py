"""The verdict: covered or not, margin, road shares and the beta at which it
flips, against closed forms on loads whose cycles are known by construction."""

import math

import numpy as np
import polars as pl
import pytest

import packfatigue as pf
from packfatigue.study.loads import Load
from packfatigue.study.verdict import flip_betas


def _square(range_: float, n_peaks: int) -> np.ndarray:
    """0, r, 0, r, ..., 0: every cycle of it has the range r."""
    x = np.zeros(2 * n_peaks + 1)
    x[1::2] = range_
    return x


def _load(name, kind, x, reps):
    a = np.vstack([x, 0.5 * x])  # two nodes: the second at half the level
    return Load(name=name, kind=kind, acceleration_m_per_s2=np.ascontiguousarray(a),
                fs_hz=100.0, repetitions=reps, nodes=(1, 2))


def test_the_flip_beta_is_the_closed_form_crossing():
    # road: n_v cycles of range A; shaker: n_s cycles of range B < A, more of them.
    # D_v(b) = n_v A^b, D_s(b) = n_s B^b (residue 'discard' counts the closed cycles),
    # equal where b* = ln(n_s / n_v) / ln(A / B), the same at both nodes (the half
    # level scales both by 2^-b)
    A, B = 4.0, 2.0
    road = _load("road", "road", _square(A, 10), 1)
    shaker = _load("shaker", "shaker", _square(B, 400), 1)
    # every cycle has range A (B): D = (number of cycles) * range^b
    n_v = pf.rainflow(road.acceleration_m_per_s2[0], residue="discard")["count"].sum()
    n_s = pf.rainflow(shaker.acceleration_m_per_s2[0], residue="discard")["count"].sum()
    assert n_v > 0 and n_s > n_v
    expected = math.log(n_s / n_v) / math.log(A / B)
    got = flip_betas([road, shaker], "shaker", 5.0, "range", "discard")
    assert got[0] == pytest.approx(expected, abs=2e-3)
    assert got[1] == pytest.approx(expected, abs=2e-3)


def test_no_flip_when_one_side_dominates_at_every_beta():
    road = _load("road", "road", _square(4.0, 50), 10)
    shaker = _load("shaker", "shaker", _square(2.0, 10), 10)  # fewer and smaller cycles
    assert flip_betas([road, shaker], "shaker", 5.0, "range", "discard") == [None, None]


@pytest.fixture(scope="module")
def result():
    return pf.Study.default().run()


def test_verdict_agrees_with_the_totals_and_flips_where_the_ratio_crosses_one(result):
    v = result.verdict()
    nodes = list(result.study.nodes)
    # the default's first test runs along x, y and z: a verdict per axis and node
    assert v.table["axis"].unique(maintain_order=True).to_list() == ["x", "y", "z"]
    assert v.table["node"].to_list() == nodes * 3
    assert any(c.startswith("FDS criterion:") and "Q = 10" in c and "b = beta = 5" in c
               for c in v.caveats)
    for axis in ("x", "y", "z"):
        t = v.table.filter(pl.col("axis") == axis)
        fds = result.tables["fds"].filter(pl.col("test") == t["shaker"][0])
        assert set(fds["axis"]) == {axis}
        for r in t.iter_rows(named=True):
            assert (r["pseudo_damage_verdict"] == "covered") == (r["ratio_vehicle_to_shaker"] <= 1.0)
            assert r["margin"] * r["ratio_vehicle_to_shaker"] == pytest.approx(1.0, rel=1e-12)
            # the FDS criterion: the lowest test / mission ratio of the node and where it falls
            g = fds.filter(pl.col("node") == r["node"])
            low = float(g["test_over_mission"].min())
            assert r["fds_min_ratio"] == low
            assert r["fds_min_f0_hz"] in g.filter(pl.col("test_over_mission") == low)["f0_hz"].to_list()
            assert (r["fds_verdict"] == "covered") == (low >= 1.0)
            # one verdict: covered only where both criteria cover
            assert (r["verdict"] == "covered") == (r["ratio_vehicle_to_shaker"] <= 1.0 and low >= 1.0)
            assert (r["disagreement"] is None) == (r["pseudo_damage_verdict"] == r["fds_verdict"])
        # shares of the vehicle damage along the axis add up to one per node
        sums = v.road_shares.filter(pl.col("axis") == axis).group_by("node").agg(
            pf_sum=pl.col("share").sum())
        assert np.allclose(sums["pf_sum"].to_numpy(), 1.0, rtol=1e-12)
        # at each flip beta the verdict really changes: counted again directly on either side
        ref = t["shaker"][0]
        roads = [ld.on_axis(axis) for ld in result.loads if ld.kind == "road"]
        sh = next(ld for ld in result.loads if ld.name == ref)
        for j, fb in enumerate(t["flip_beta"].to_list()):
            if fb is None:
                continue

            def ratio(b, j=j, roads=roads, sh=sh):
                veh = sum(float(pf.pseudo_damage(ld.acceleration_m_per_s2[j], beta=b,
                                                 repeats=ld.repetitions)) for ld in roads)
                return veh / float(pf.pseudo_damage(sh.acceleration_m_per_s2[j], beta=b,
                                                    repeats=sh.repetitions))
            assert (ratio(fb - 0.01) - 1.0) * (ratio(fb + 0.01) - 1.0) < 0


def test_the_report_and_the_summary_state_the_verdict_and_the_caveats(result, tmp_path):
    out = result.write(tmp_path / "out")
    html = (out / "report.html").read_text()
    assert '<h2 id="conclusion">Verdict</h2>' in html
    # a row per node and axis, and the combined line per node
    assert html.count('<tr class="covered">') + html.count('<tr class="notcovered">') == 4 * 3 + 4
    assert "rigid fixture" in html and "stand-ins" in html
    assert (out / "tables" / "verdict.csv").is_file()
    assert "rigid fixture" in (out / "caveats.txt").read_text()
    s = result.summary()
    assert "verdict" in s and "caveat: shaker: the battery is bolted to a rigid fixture" in s


def test_run_without_report_writes_tables_only(tmp_path, capsys):
    from packfatigue import cli

    toml = tmp_path / "s.toml"
    toml.write_text(pf.Study.default().to_toml().replace("simulated_s = 10.0", "simulated_s = 1.0\nallow_unusual = [\"simulated_s\"]"))
    assert cli.main(["run", str(toml), "--out", str(tmp_path / "o"), "--no-report",
                     "--no-progress"]) == 0
    assert not (tmp_path / "o" / "report.html").exists()
    assert (tmp_path / "o" / "tables" / "totals.csv").is_file()
    assert "tables:" in capsys.readouterr().out


# ------------------------------------------------------------ two criteria
@pytest.mark.parametrize("ratio, fds, verdict, reason", [
    (0.5, (2.0, 40.0), "covered",
     "covered in pseudo-damage (margin 2) and in FDS (lowest 2 at 40 Hz)"),
    (0.069, (0.054, 15.13), "not covered", "covered in pseudo-damage; not at 15.1 Hz: FDS 0.054"),
    (3.2, (1.5, 100.0), "not covered",
     "not covered in pseudo-damage (the roads give 3.2 times the test's); covered in FDS "
     "(lowest 1.5 at 100 Hz)"),
    (3.2, (0.2, 8.0), "not covered",
     "not covered in pseudo-damage (the roads give 3.2 times the test's); not at 8 Hz: FDS 0.2"),
    (1.0, (1.0, 5.0), "covered",
     "covered in pseudo-damage (margin 1) and in FDS (lowest 1 at 5 Hz)"),  # both at the limit
])
def test_the_verdict_in_words(ratio, fds, verdict, reason):
    from packfatigue.study.verdict import verdict_words

    v, pd_verdict, text, fds_verdict, why = verdict_words(ratio, fds, q=10.0)
    assert (v, text) == (verdict, reason)
    assert pd_verdict == ("covered" if ratio <= 1 else "not covered")
    assert fds_verdict == ("covered" if fds[0] >= 1 else "not covered")
    if pd_verdict == fds_verdict:
        assert why is None
    elif pd_verdict == "covered":  # damage concentrated at one frequency
        assert f"near {fds[1]:.3g} Hz" in why and "fail on the road first" in why
    else:
        assert "no one oscillator" in why


def test_without_an_fds_table_the_verdict_rests_on_pseudo_damage():
    from packfatigue.study.verdict import verdict_words

    v, _, text, fds_verdict, why = verdict_words(0.5, None)
    assert (v, fds_verdict, why) == ("covered", None, None)
    assert "no FDS criterion" in text


def test_the_summary_and_the_first_screen_give_both_criteria(result, tmp_path):
    text = result.summary()
    assert "lowest FDS" in text and "at [Hz]" in text
    for r in result.verdict().table.iter_rows(named=True):
        assert f"{r['node']} ({r['axis']}): {r['verdict_reason']}" in text
    from packfatigue.study.report import _verdict_html

    box = _verdict_html(result)
    assert "lowest FDS test / roads" in box and "Covered only where both cover" in box
    for r in result.verdict().table.iter_rows(named=True):
        assert r["verdict_reason"] in box
        if r["disagreement"]:
            assert r["disagreement"] in box


def test_the_flip_search_counts_each_load_once(monkeypatch):
    import packfatigue.fatigue.ranges as ranges

    counts = []
    real = ranges.CycleRanges.__init__

    def counted(self, *a, **kw):
        counts.append(1)
        real(self, *a, **kw)

    monkeypatch.setattr(ranges.CycleRanges, "__init__", counted)
    from packfatigue import _core

    monkeypatch.setattr(_core, "pseudo_damage_2d", None)  # nothing counted again
    road = _load("road", "road", _square(4.0, 10), 3)
    shaker = _load("shaker", "shaker", _square(2.0, 400), 2)
    got = flip_betas([road, shaker], "shaker", 5.0, "range", "discard")
    assert got[0] is not None and len(counts) == 2  # ~40 betas, one count per load


def test_kept_counts_follow_the_accelerations_and_stay_in_the_process():
    import pickle
    from dataclasses import replace

    ld = _load("road", "road", _square(4.0, 10), 3)
    d = ld.cycle_ranges("half", 3).pseudo_damage(beta=3.0)
    assert d.tolist() == pf.pseudo_damage(ld.acceleration_m_per_s2, beta=3.0, repeats=3).tolist()
    other = replace(ld, acceleration_m_per_s2=2.0 * ld.acceleration_m_per_s2)  # shares `counted`
    assert other.cycle_ranges("half", 3).pseudo_damage(beta=3.0).tolist() == (8.0 * d).tolist()
    back = pickle.loads(pickle.dumps(other))
    assert back.counted == {} and back.cycle_ranges("half", 3).pseudo_damage(beta=3.0).tolist() == (8.0 * d).tolist()


def _serial_flips(loads, shaker, beta, measure, residue):
    """The flip search one node after another, each bisection step counting
    every node at that node's midpoint: the slow, plain reference."""
    from packfatigue.study.verdict import BETA_RANGE, _damage_at

    roads = [ld for ld in loads if ld.kind == "road"]
    sh = [ld for ld in loads if ld.kind == "shaker" and ld.test == shaker]

    def log_ratio(b):
        with np.errstate(divide="ignore"):
            return (np.log(_damage_at(roads, b, measure, residue).sum(axis=0))
                    - np.log(_damage_at(sh, b, measure, residue).sum(axis=0)))

    grid = np.linspace(BETA_RANGE[0], BETA_RANGE[1], 23)
    vals = np.vstack([log_ratio(float(b)) for b in grid])
    out = []
    for j in range(vals.shape[1]):
        col = vals[:, j]
        ok = np.isfinite(col)
        cross = [k for k in range(len(grid) - 1)
                 if ok[k] and ok[k + 1] and (col[k] == 0 or col[k] * col[k + 1] < 0)]
        if not cross:
            out.append(None)
            continue
        k = min(cross, key=lambda k: abs(0.5 * (grid[k] + grid[k + 1]) - beta))
        lo, hi, flo = float(grid[k]), float(grid[k + 1]), float(col[k])
        while hi - lo >= 1e-3:
            mid = 0.5 * (lo + hi)
            fm = float(log_ratio(mid)[j])
            if (fm < 0) == (flo < 0):
                lo, flo = mid, fm
            else:
                hi = mid
        out.append(round(0.5 * (lo + hi), 3))
    return out


@pytest.mark.parametrize("measure", ["range", "amplitude"])
def test_every_node_searched_at_once_is_each_node_searched_alone(measure):
    """Random loads on five nodes, crossings at different betas (and a node
    without one): the search of all nodes in one pass gives each node's
    serial bisection's flip, exactly; and each channel's damage at its own
    beta is `pseudo_damage` of that channel at that beta, to the bit."""
    rng = np.random.default_rng(11)
    tails = np.array([1.0, 1.6, 0.7, 2.4, 1.0])[:, None]  # a crossing of its own at each node

    def load(name, kind, gauss, heavy, reps):
        x = gauss * rng.standard_normal((5, 3000))
        x += heavy * tails * rng.standard_t(2, size=(5, 3000))  # few large cycles
        return Load(name=name, kind=kind, acceleration_m_per_s2=np.ascontiguousarray(x),
                    fs_hz=100.0, repetitions=reps, nodes=(1, 2, 3, 4, 5))

    # the roads: fewer blocks with large cycles; the shaker: many Gaussian
    # blocks, so it wins at low beta and loses at high beta
    loads = [load("r1", "road", 0.2, 1.0, 3), load("r2", "road", 0.5, 0.3, 2),
             load("s", "shaker", 1.0, 0.0, 400)]
    loads[2].acceleration_m_per_s2[4] *= 1e-3  # node 5: the shaker far below, no flip
    got = flip_betas(loads, "s", 5.0, measure, "half")
    assert got == _serial_flips(loads, "s", 5.0, measure, "half")
    assert sum(g is not None for g in got) >= 3 and got[4] is None
    c = loads[0].cycle_ranges("half", 40)
    betas = np.array([1.5, 3.25, 5.0, 7.75, 11.0])
    each = c.pseudo_damage_each(betas, measure=measure)
    for j, b in enumerate(betas):
        assert each[j] == c.pseudo_damage(beta=float(b), measure=measure)[j]
    with pytest.raises(ValueError, match="one per channel"):
        c.pseudo_damage_each(betas[:3])
