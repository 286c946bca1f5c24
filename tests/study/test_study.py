"""The study end to end on a reduced study (short roads, few modes), its
configuration errors, its output directory and its command line."""

import json
import re

import numpy as np
import polars as pl
import pytest

import packfatigue as pf
from packfatigue import cli
from packfatigue.study import DEFAULT_TOML, Study, StudyConfigError, report
from packfatigue.study import prepare as study_prepare

NODES = [41000101, 41000148, 41000149, 41000152]
# The reference study's repetitions (METHOD.md), typed in.
REFERENCE_REPETITIONS = {"pothole": 83539, "iso8608_class_d": 41744, "washboard_in_phase": 250556,
                         "washboard_out_of_phase": 505037, "cobblestone": 567672}

REDUCED_TOML = """\
name = "reduced"
seed = 7

[modes]
f_max_hz = 60.0

[simulation]
fs_hz = 800.0

[report]
psd_resolution_hz = 4.0
rainflow_bins = 8

[[roads]]
name = "pothole"
type = "pothole"
first_m = 2.0
spacing_m = 2.0
speed_kmh = 30.0
length_m = 12.5
allow_unusual = ["length_m"]  # a short block, for a fast test
proving_ground_km = 0.16

[[roads]]
name = "washboard_out_of_phase"
type = "washboard"
phase = "out"
speed_kmh = 40.0
length_m = 11.1
allow_unusual = ["length_m"]  # a short block, for a fast test
proving_ground_km = 1.29

[[shakers]]
name = "iso"
profile = "iso12405-1-like"
duration_per_axis_h = 21.0
simulated_s = 1.0
allow_unusual = ["simulated_s"]  # a short block, for a fast test

[[shakers]]
name = "sae"
profile = "sae-j2380-like"
duration_per_axis_h = 7.95
simulated_s = 1.0
allow_unusual = ["simulated_s"]  # a short block, for a fast test
"""


def _write(tmp_path, text, name="study.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    d = tmp_path_factory.mktemp("reduced")
    p = _write(d, REDUCED_TOML)
    s = Study.from_toml(p)
    return s, s.run()


# ------------------------------------------------------------ the default
def test_default_study_is_the_init_file(tmp_path):
    assert cli.main(["init", str(tmp_path / "s.toml")]) == 0
    s = Study.from_toml(tmp_path / "s.toml")
    assert s.config == Study.default().config
    assert s.nodes == tuple(NODES)
    assert [r["name"] for r in s.config["roads"]] == list(REFERENCE_REPETITIONS)
    assert [r["speed_kmh"] for r in s.config["roads"]] == [30.0, 60.0, 40.0, 40.0, 40.0]
    assert s.config["damage"]["beta"] == 5.0
    assert s.config["shakers"][0]["duration_per_axis_h"] == 21.0
    # init refuses to overwrite
    assert cli.main(["init", str(tmp_path / "s.toml")]) == 2
    # the written-back TOML of a study is the same study
    assert Study.from_text(s.to_toml()).config == s.config


def test_an_empty_config_is_the_default_study():
    # the schema's defaults and the default study's TOML are one source: a
    # study given nothing is the default study, key for key
    assert Study.from_dict({}).config == Study.default().config


def test_the_schema_takes_its_defaults_from_the_toml_file():
    from packfatigue.study import config as schema

    # every default of the schema is the value the data file gives (not a copy)
    for sec, fields in schema.SECTIONS.items():
        for key, f in fields.items():
            if key in schema.DEFAULTS[sec] and not f.optional:
                assert f.default == schema.DEFAULTS[sec][key], (sec, key)
    assert schema.DEFAULT_TOML.startswith("# packfatigue study")


def test_default_repetitions_are_the_reference():
    prep = study_prepare.prepare(Study.default())
    got = dict(zip(prep.usage["road"].to_list(), prep.usage["repetitions"].to_list()))
    assert got == REFERENCE_REPETITIONS
    assert prep.fs_hz == 2000.0  # 10 points per period of 200 Hz


# --------------------------------------------------------- reduced study
def test_tables_have_the_expected_shape(reduced):
    s, r = reduced
    n_loads = 2 + 1 + 3  # two roads, the iso test, the three profiles of the sae test
    assert set(r.tables) == {"modes", "repetitions", "loads", "corners", "totals",
                             "participation", "shaker_comparison",
                             "fds", "tailored", "tailored_check", "spectral"}
    loads = r.tables["loads"]
    assert loads.height == n_loads * len(NODES)
    assert loads.columns == ["load", "kind", "test", "node", "axis", "rms_m_per_s2", "rms_g",
                             "kurtosis_excess",
                             "crest_factor", "pseudo_damage_block", "repetitions",
                             "pseudo_damage", "ratio_to_shaker", "wheel_off_fraction"]
    assert loads["axis"].unique().to_list() == ["z"]  # a vertical-only study counts z alone
    # the corners: four per road, fractions in [0, 1], a tyre that never pulls
    corners = r.tables["corners"]
    assert corners.height == 2 * 4
    assert corners["wheel_off_fraction"].is_between(0.0, 1.0).all()
    assert (corners["min_tyre_force_n"] >= 0.0).all()
    assert loads.filter(pl.col("kind") == "shaker")["wheel_off_fraction"].is_null().all()
    assert r.tables["totals"].height == 2 * len(NODES)
    assert r.tables["shaker_comparison"].height == len(NODES)
    assert r.tables["repetitions"].height == n_loads
    part = r.tables["participation"]
    for ld in r.loads:  # the 5 most participating modes, or all when fewer
        got = part.filter(pl.col("load") == ld.name)
        assert got.height == min(5, ld.modal.shape[0])
        assert got["rank"].to_list() == list(range(1, got.height + 1))
        assert (got["rms"].diff().drop_nulls() <= 0).all()
    assert part.filter(pl.col("kind") == "shaker")["mode"].to_list() == [7] * 4  # 45 Hz bending
    modes = r.tables["modes"]
    assert set(modes["structure"].unique()) == {"vehicle", "battery"}
    assert (modes.filter(pl.col("kind") == "rigid")["kept"] == False).all()  # noqa: E712
    assert (modes.filter(pl.col("kind") == "elastic")["frequency_hz"] <= 60.0).all()
    assert modes.filter(pl.col("structure") == "battery", pl.col("kind") == "rigid").height == 6


def test_repetitions_follow_the_usage_rule(reduced):
    s, r = reduced
    reps = r.tables["repetitions"]
    # roads: share = km / total km to 0.001 %, km to 0.1 km, / track length
    total = 0.16 + 1.29
    for name, km, length in (("pothole", 0.16, 12.5), ("washboard_out_of_phase", 1.29, 11.1)):
        share = round(100 * km / total, 3)
        road_km = round(share / 100 * 160934.0, 1)
        row = reps.filter(pl.col("load") == name)
        assert row["repetitions"][0] == round(road_km * 1000 / length)
    # shakers: 21 h of 1 s blocks; the sae test's three profiles 2.65 h of 1 s blocks each
    sh = dict(zip(reps["load"].to_list(), reps["repetitions"].to_list()))
    assert sh["iso"] == 21 * 3600
    assert [sh[f"sae/{k}"] for k in (1, 2, 3)] == [round(2.65 * 3600)] * 3
    assert sum(sh[f"sae/{k}"] for k in (1, 2, 3)) == round(7.95 * 3600)
    assert reps.filter(pl.col("test") == "sae")["duration_per_axis_s"].to_list() == [9540.0] * 3


def test_damage_is_the_repeated_block_and_ratios_hold(reduced):
    s, r = reduced
    loads = r.tables["loads"]
    for ld in r.loads:
        rows = loads.filter(pl.col("load") == ld.name).sort("node")
        a = ld.acceleration_m_per_s2
        assert a.shape[0] == 4 and np.isfinite(a).all()
        for j in range(4):
            # independent: the cycles of one block scaled by hand, and the exact repeat
            x = a[j]
            cyc = pf.rainflow(x)
            d1 = float((cyc["count"] * cyc["range"] ** 5).sum())
            assert rows["pseudo_damage_block"][j] == pytest.approx(d1, rel=1e-9)
            dn = pf.pseudo_damage(x, beta=5, repeats=ld.repetitions)
            assert rows["pseudo_damage"][j] == pytest.approx(dn, rel=1e-12)
            # the repeated damage is between N x (closed cycles) and N x (block)
            closed = pf.pseudo_damage(x, beta=5, residue="discard")
            assert ld.repetitions * closed * (1 - 1e-12) <= dn
            assert rows["rms_m_per_s2"][j] == pytest.approx(np.sqrt(np.mean(x * x)), rel=1e-12)
            assert rows["rms_g"][j] == pytest.approx(rows["rms_m_per_s2"][j] / 9.80665)
            m = x - x.mean()
            k = np.mean(m**4) / np.mean(m**2) ** 2 - 3
            assert rows["kurtosis_excess"][j] == pytest.approx(k, rel=1e-9, abs=1e-9)
    ref = loads.filter(pl.col("load") == "iso").sort("node")["pseudo_damage"].to_numpy()
    for name in ("pothole", "washboard_out_of_phase", "sae/1", "sae/2", "sae/3"):
        got = loads.filter(pl.col("load") == name).sort("node")
        assert np.allclose(got["ratio_to_shaker"].to_numpy(), got["pseudo_damage"].to_numpy() / ref)
    # a test of several profiles: its damage is the sum over them
    sae = sum(loads.filter(pl.col("load") == f"sae/{k}").sort("node")["pseudo_damage"].to_numpy()
              for k in (1, 2, 3))
    tot_sae = r.tables["totals"].filter(pl.col("shaker") == "sae").sort("node")
    assert np.allclose(tot_sae["shaker_pseudo_damage"].to_numpy(), sae, rtol=1e-12)
    cmp = r.tables["shaker_comparison"].sort("node")
    assert np.allclose(cmp["ratio_to_reference"].to_numpy(), sae / ref, rtol=1e-12)
    tot = r.tables["totals"].filter(pl.col("shaker") == "iso").sort("node")
    veh = (loads.filter(pl.col("kind") == "road").group_by("node").agg(pl.col("pseudo_damage").sum())
           .sort("node")["pseudo_damage"].to_numpy())
    assert np.allclose(tot["vehicle_pseudo_damage"].to_numpy(), veh, rtol=1e-12)
    assert np.allclose(tot["ratio_vehicle_to_shaker"].to_numpy(), veh / ref, rtol=1e-12)
    # the conclusion names every node with its ratio
    text = " ".join(r.conclusion())
    for node, ratio in r.ratios().items():
        assert f"on node {node} the vehicle loads are {ratio:.3g} times the shaker's" in text


def test_the_shaker_block_repeats_seamlessly(reduced):
    s, r = reduced
    sh = next(ld for ld in r.loads if ld.name == "iso")
    a = sh.acceleration_m_per_s2[0]
    assert a.size == 800  # 1 s at 800 Hz
    # rigid table: the pack follows the table (the drive above the high-pass)
    drive = sh.excitation["drive_m_per_s2"]
    assert np.allclose(a, drive, atol=1e-9 * np.abs(drive).max())
    # the drive's RMS is the profile's (band above 5 Hz), within the random spread
    prof = sh.excitation["profile"]
    assert np.sqrt(np.mean(drive**2)) / 9.80665 == pytest.approx(prof.rms(5.0), rel=0.05)


def test_same_config_and_seed_same_bytes(reduced, tmp_path):
    s, r = reduced
    r2 = Study.from_text(REDUCED_TOML).run()
    a = r.write(tmp_path / "a", report=False)
    b = r2.write(tmp_path / "b", report=False)
    names = sorted(p.name for p in (a / "tables").iterdir())
    # 7 tables, the 4 of the spectra, the verdict and the road shares, CSV and Parquet
    assert len(names) == 26
    for n in names:
        assert (a / "tables" / n).read_bytes() == (b / "tables" / n).read_bytes(), n
    # another seed changes the random loads
    other = Study.from_text(REDUCED_TOML.replace("seed = 7", "seed = 8")).run()
    assert not other.tables["loads"].equals(r.tables["loads"])


def test_report_names_every_table_and_plot(reduced, tmp_path):
    s, r = reduced
    out = r.write(tmp_path / "out")
    html = (out / "report.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and html.rstrip().endswith("</html>")
    for name in r.tables:
        assert f'id="table-{name}"' in html
        assert (out / "tables" / f"{name}.csv").is_file()
        assert (out / "tables" / f"{name}.parquet").is_file()
        assert pl.read_parquet(out / "tables" / f"{name}.parquet").equals(r.tables[name])
    plots = report.plot_names(r)
    assert len(plots) == 2 * 4 + 4 + 2  # psd and rainflow per node, 4 more, fds and tailored
    for name in plots:
        png = (out / "plots" / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        assert f'alt="{name}"' in html
    # images are embedded, nothing is linked from outside
    assert html.count("data:image/png;base64,") == len(plots)
    assert not re.search(r'src="(?!data:)', html)
    assert "on node 41000101 the vehicle loads are" in html
    assert f"packfatigue {pf.__version__}" in html and "seed 7" in html
    assert "f_max_hz = 60.0" in html  # the config
    info = json.loads((out / "run.json").read_text())
    assert info["seed"] == 7 and info["packfatigue"] == pf.__version__
    assert set(info["timings_s"]) == {"check", "modes", "shaker", "vehicle", "damage", "spectra",
                                      "report"}
    assert (out / "study.toml").read_text() == REDUCED_TOML
    assert (out / "summary.txt").read_text().startswith("packfatigue")


def test_interrupted_write_leaves_the_previous_report(reduced, tmp_path, monkeypatch):
    s, r = reduced
    out = r.write(tmp_path / "out", report=False)
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}

    def interrupted(res, d):
        (d / "plots").mkdir()
        (d / "plots" / "half.png").write_bytes(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "write_report", interrupted)
    with pytest.raises(KeyboardInterrupt):
        r.write(out)
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no temporary sibling left
    # a first write that fails leaves nothing at all
    with pytest.raises(KeyboardInterrupt):
        r.write(tmp_path / "new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_foreign_directory_is_never_replaced(reduced, tmp_path):
    s, r = reduced
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.docx").write_text("precious")
    with pytest.raises(FileExistsError, match="was not written by packfatigue"):
        r.write(tmp_path / "mine")
    assert (tmp_path / "mine" / "thesis.docx").read_text() == "precious"


# --------------------------------------------------------- measured shaker
@pytest.mark.parametrize("suffix", [".csv", ".npy", ".mat", ".uff"])
def test_measured_shaker_accelerations(tmp_path, suffix):
    dt = 0.00466
    n = int(round(60.0 / dt))  # the study's 60 s measurement
    rng = np.random.default_rng(3)
    acc_g = rng.standard_normal((4, n)) * 0.5
    if suffix == ".csv":
        cols = {"time_s": np.arange(n) * dt, **{f"a{k}": acc_g[k] for k in range(4)}}
        pl.DataFrame(cols).write_csv(tmp_path / "meas.csv")
        extra = ""
    elif suffix == ".npy":
        np.save(tmp_path / "meas.npy", acc_g)
        extra = f"sample_interval_s = {dt}\n"
    elif suffix == ".mat":
        import scipy.io

        scipy.io.savemat(tmp_path / "meas.mat", {"acc": acc_g.T})
        extra = f"sample_interval_s = {dt}\nvariable = \"acc\"\n"
    else:  # universal file format, type-58 time histories written by pyuff
        pyuff = pytest.importorskip("pyuff")
        sets = [
            pyuff.prepare_58(
                binary=0, id1=f"acc{k}", id2="", id3="", id4="", id5="",
                func_type=1, ver_num=0, load_case_id=0,
                rsp_ent_name="pt", rsp_node=k + 1, rsp_dir=3,
                ref_ent_name="pt", ref_node=0, ref_dir=0,
                ord_data_type=4, num_pts=n, abscissa_spacing=1, abscissa_min=0.0,
                abscissa_inc=dt, z_axis_value=0.0,
                abscissa_spec_data_type=17, abscissa_len_unit_exp=0, abscissa_force_unit_exp=0,
                abscissa_temp_unit_exp=0, abscissa_axis_units_lab="s",
                ordinate_spec_data_type=12, ordinate_len_unit_exp=0, ordinate_force_unit_exp=0,
                ordinate_temp_unit_exp=0, ordinate_axis_units_lab="g",
                orddenom_spec_data_type=0, orddenom_len_unit_exp=0, orddenom_force_unit_exp=0,
                orddenom_temp_unit_exp=0, orddenom_axis_units_lab="",
                z_axis_spec_data_type=0, z_axis_len_unit_exp=0, z_axis_force_unit_exp=0,
                z_axis_temp_unit_exp=0, z_axis_axis_units_lab="",
                data=acc_g[k], x=np.arange(n) * dt,
            )
            for k in range(4)
        ]
        pyuff.UFF(str(tmp_path / "meas.uff")).write_sets(sets, mode="overwrite")
        # the file holds the values as written in text: compare with those
        acc_g = np.vstack([d["data"] for d in pyuff.UFF(str(tmp_path / "meas.uff")).read_sets()])
        extra = ""
    text = REDUCED_TOML.split("[[shakers]]")[0] + (
        '[[shakers]]\nname = "measured"\nduration_per_axis_h = 21.0\n'
        f'measured = "meas{suffix}"\nunit = "g"\n' + extra)
    s = Study.from_toml(_write(tmp_path, text))
    r = s.run()
    reps = r.tables["repetitions"].filter(pl.col("load") == "measured")
    assert reps["repetitions"][0] == 1260
    assert reps["block_s"][0] == pytest.approx(60.0, abs=dt)
    got = r.tables["loads"].filter(pl.col("load") == "measured").sort("node")
    want = pf.pseudo_damage(acc_g * 9.80665, beta=5, repeats=1260)
    assert np.allclose(got["pseudo_damage"].to_numpy(), want, rtol=1e-12)
    assert "shaker_comparison" not in r.tables


# ----------------------------------------------------------- bad configs
def _problems(tmp_path, text):
    p = _write(tmp_path, text)
    with pytest.raises(StudyConfigError) as e:
        Study.from_toml(p).run()
    return str(e.value), p


def _line_of(text, needle):
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_unknown_key_suggests_the_nearest_with_file_and_line(tmp_path):
    text = DEFAULT_TOML.replace("beta = 5.0", "betta = 5.0").replace(
        "speed_kmh = 60.0", "speed = 60.0")
    msg, p = _problems(tmp_path, text)
    assert f"{p}:{_line_of(text, 'betta')}: [damage] key 'betta': unknown key; did you mean 'beta'?" in msg
    assert (f"{p}:{_line_of(text, 'speed = 60.0')}: [[roads]] #2 (iso8608_class_d) key 'speed': "
            "unknown key; did you mean 'speed_kmh'?") in msg
    assert "3 problems" in msg and "missing key 'speed_kmh'" in msg


def test_unknown_top_level_and_section(tmp_path):
    msg, _ = _problems(tmp_path, 'sed = 3\n[damages]\nbeta = 5.0\n')
    assert "'sed': unknown key; did you mean 'seed'?" in msg
    assert "'damages': unknown key; did you mean 'damage'?" in msg


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("speed_kmh = 30.0", "speed_kmh = -30.0", "[[roads]] #1 (pothole) key 'speed_kmh': must be > 0 [km/h]; got -30.0 (negative"),
        ("length_m = 166.7", "length_m = -1.0", "key 'length_m': must be > 0 [m]"),
        ("speed_kmh = 30.0", 'speed_kmh = "30 km/h"', "(write the number only; the unit is in the key's name [km/h])"),
        ('measure = "range"', 'measure = "ranges"', "must be one of 'range', 'amplitude'; got 'ranges'"),
        ('type = "washboard"\nphase = "in"', 'type = "washbord"\nphase = "in"', "must be one of 'pothole', 'iso8608', 'washboard', 'crg', 'iso8608_blocks'"),
        ("phase = \"out\"\namplitude_m", "depth_m = 0.1\nphase = \"out\"\namplitude_m", "unknown key for this type; 'depth_m' belongs to type 'pothole'"),
        ("fs_hz = 0.0", "fs_hz = 100.0", "100 Hz cannot represent modes up to f_max_hz = 200 Hz"),
        ('profile = "iso12405-1-like"', 'profile = "iso12405-1"', "unknown profile 'iso12405-1'"),
        ('profile = "iso12405-1-like"', 'profile = "missing.csv"', "no PSD profile file at"),
        ('vehicle = "example"', 'vehicle = "car.bdf"', "[structure] key 'vehicle': no Nastran file at"),
        ("simulated_s = 10.0\nhighpass_hz = 5.0\n# Battery", "simulated_s = 1e6\nhighpass_hz = 5.0\n# Battery", "longer than the test duration"),
    ],
)
def test_bad_values_give_the_promised_messages(tmp_path, old, new, message):
    assert old in DEFAULT_TOML
    text = DEFAULT_TOML.replace(old, new, 1)
    msg, p = _problems(tmp_path, text)
    assert message in msg, msg
    assert str(p) in msg


def test_shares_that_do_not_add_up(tmp_path):
    text = REDUCED_TOML.replace("proving_ground_km = 0.16", "share_percent = 40.0").replace(
        "proving_ground_km = 1.29", "share_percent = 50.0")
    msg, _ = _problems(tmp_path, text)
    assert "the shares add up to 90 %, not 100 %" in msg
    mixed = REDUCED_TOML.replace("proving_ground_km = 0.16", "share_percent = 40.0")
    msg, _ = _problems(tmp_path, mixed)
    assert "not a mix" in msg


def test_missing_measured_file(tmp_path):
    text = REDUCED_TOML + '\n[[shakers]]\nname = "m"\nmeasured = "nowhere.csv"\n'
    msg, p = _problems(tmp_path, text)
    assert f"no file at {tmp_path / 'nowhere.csv'}" in msg
    assert f"{p}:{_line_of(text, 'nowhere')}:" in msg


def test_bad_nodes_are_reported_before_any_simulation(tmp_path, monkeypatch):
    def no_simulation(*a, **k):  # the run must stop before the modes and simulations
        raise AssertionError("a simulation started")

    monkeypatch.setattr("packfatigue.study.study.solve_modes", no_simulation)
    text = REDUCED_TOML.replace("[modes]", "[structure]\nmeasuring_nodes = [41000101, 123]\n\n[modes]")
    text = text.replace('simulated_s = 1.0\nallow_unusual = ["simulated_s"]  # a short block, for a fast test\n\n[[shakers]]',
                        'simulated_s = 1.0\nallow_unusual = ["simulated_s"]  # a short block, for a fast test\n'
                        'attachment_nodes = ["shaker_sides", 41000148]\n\n[[shakers]]')
    msg, p = _problems(tmp_path, text)
    assert f"{p}:{_line_of(text, 'measuring_nodes')}:" in msg
    assert "node 123 is not in the" in msg
    assert "has no node group 'shaker_sides'; did you mean 'shaker_side'?" in msg


def test_bad_road_parameters_and_drops_are_reported(tmp_path):
    text = REDUCED_TOML.replace("first_m = 2.0", "first_m = 20.0")
    msg, _ = _problems(tmp_path, text)
    assert "[[roads]] #1 (pothole)" in msg and "beyond length_m" in msg
    text = REDUCED_TOML.replace("f_max_hz = 60.0", "f_max_hz = 60.0\ndrop_vehicle = [999]")
    msg, _ = _problems(tmp_path, text)
    assert "drop_vehicle: mode 999 is not among the vehicle's modes" in msg


def test_invalid_toml_names_the_line(tmp_path):
    msg, p = _problems(tmp_path, 'seed = 1\n[damage\nbeta = 5\n')
    assert str(p) in msg and "line 2" in msg


# ------------------------------------------------------------------ CLI
def test_cli_run_writes_the_report_and_prints_the_summary(tmp_path, capsys):
    p = _write(tmp_path, REDUCED_TOML)
    out = tmp_path / "report"
    assert cli.main(["run", str(p), "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("packfatigue ")
    assert "vehicle / shaker" in printed and "stages [s]: check" in printed
    # every stage with its time and its share of their total
    line = next(ln for ln in printed.splitlines() if ln.startswith("stages [s]:"))
    stages = re.findall(r"(\w+) ([0-9.]+) \(([0-9]+) %\)", line)
    assert [k for k, _, _ in stages] == ["check", "modes", "shaker", "vehicle", "damage",
                                         "spectra", "report"]
    total = float(re.search(r"\(total ([0-9.]+)\)", line).group(1))
    assert abs(sum(float(v) for _, v, _ in stages) - total) <= 0.01 * len(stages)
    for _, v, share in stages:
        # the share is rounded to 1 %, v and the total each to 0.005 s
        assert abs(int(share) - 100 * float(v) / total) <= 0.5 + 2 * 100 * 0.005 / total
    assert f"report: {out / 'report.html'}" in printed
    assert (out / "report.html").is_file()


def test_cli_bad_config_exits_2_with_the_message(tmp_path, capsys):
    p = _write(tmp_path, DEFAULT_TOML.replace("beta = 5.0", "beta = -5.0"))
    assert cli.main(["run", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "[damage] key 'beta': must be > 0" in err
    assert not (tmp_path / "o").exists()
    assert cli.main(["run", str(tmp_path / "none.toml")]) == 2
    assert "packfatigue init" in capsys.readouterr().err


def test_the_summary_lists_every_shaker_test(reduced):
    _, res = reduced
    text = res.summary()
    # was: only the first shaker test (iso) appeared
    assert "vehicle / shaker for each of the 2 shaker tests" in text
    tot = res.tables["totals"]
    lines = text.splitlines()
    head = next(k for k, line in enumerate(lines) if "for each of the 2 shaker tests" in line)
    assert lines[head + 1].split() == ["node", "iso", "sae"]
    for row in lines[head + 2: head + 2 + tot["node"].n_unique()]:
        node, *ratios = row.split()
        for name, got in zip(("iso", "sae"), ratios):
            t = tot.filter((tot["node"] == int(node)) & (tot["shaker"] == name))
            want = t["vehicle_pseudo_damage"][0] / t["shaker_pseudo_damage"][0]
            assert float(got) == pytest.approx(want, rel=5e-3)  # printed to 3 digits
