"""Issue 26: arrays and files, files and processes, scripts and logs.

Each test names what the code before it did (``was: ...``); the expected
values are closed forms (the ASTM E1049-85 example, 23 at beta 1) or
what the issue asks for, never the code's own output."""

from __future__ import annotations

import errno
import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import packfatigue as pf
from packfatigue.cli import main

ASTM = np.array([-2, 1, -3, 5, -1, 3, -4, 4, -2], dtype=float)  # ASTM E1049-85: beta 1 -> 23
ROOT = Path(__file__).resolve().parents[1]


def _err(capsys):
    got = capsys.readouterr()
    assert "Traceback" not in got.err
    return got


def _cli(*args, env=None, stdin=None, **kw):
    """The installed command in a child process (for pipes and encodings)."""
    e = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, "-m", "packfatigue.cli", *args], capture_output=True,
                          env=e, stdin=stdin, timeout=300, **kw)


# ----------------------------------------------------- (N, 1) is one channel
def test_a_column_is_one_channel_in_pseudo_damage_and_rainflow():
    col = ASTM[:, None]
    assert pf.pseudo_damage(col, beta=1) == pytest.approx([23.0])  # was: 9 channels of 0
    c = pf.rainflow(col)
    assert set(c["channel"].to_list()) == {0} and c["count"].sum() == pytest.approx(4.0)
    assert pf.stats.rms(col) == pytest.approx([np.sqrt(np.mean(ASTM**2))])


def test_a_column_is_one_channel_in_the_streaming_counter_and_the_matrix():
    cnt = pf.RainflowCounter(beta=1)
    cnt.push(ASTM[:, None])  # was: "push() takes 1-D chunks"
    assert cnt.finish().damage == pytest.approx(23.0)
    m = pf.rainflow_matrix(ASTM[:, None], bins=4)
    assert m.total() == pytest.approx(4.0)


def test_a_column_npy_is_one_channel_in_the_damage_command(tmp_path, capsys):
    np.save(tmp_path / "col.npy", ASTM[:, None])
    assert main(["damage", str(tmp_path / "col.npy"), "--beta", "1"]) == 0
    out = _err(capsys).out
    assert "channels: 1, samples: 9" in out  # was: channels: 9, samples: 1
    assert float(out.strip().splitlines()[-1].split()[-1]) == pytest.approx(23.0)


# ------------------------------------------------- many channels: a summary
def test_many_channels_are_summarised_and_csv_gives_every_row(tmp_path, capsys):
    x = np.vstack([ASTM * (k + 1) for k in range(60)])  # channel k: 23 (k + 1) at beta 1
    np.save(tmp_path / "many.npy", x)
    assert main(["damage", str(tmp_path / "many.npy"), "--beta", "1"]) == 0
    out = _err(capsys).out.splitlines()
    assert len(out) < 40  # was: one line per channel (60 + 4)
    assert any("most damaging of 60 channels" in line for line in out)
    top = [line for line in out if re.match(r"\s*ch\d+\s", line)]
    assert top[0].split()[0] == "ch59" and float(top[0].split()[-1]) == pytest.approx(23.0 * 60)
    assert main(["damage", str(tmp_path / "many.npy"), "--beta", "1", "--csv"]) == 0
    rows = _err(capsys).out.strip().splitlines()
    assert rows[0] == "channel,full_cycles,half_cycles,max_range,pseudo_damage"
    assert len(rows) == 61
    d = {r.split(",")[0]: float(r.split(",")[-1]) for r in rows[1:]}
    assert d["ch0"] == pytest.approx(23.0) and d["ch9"] == pytest.approx(230.0)


def test_channels_by_columns_get_a_hint(tmp_path, capsys):
    np.save(tmp_path / "cols.npy", np.vstack([ASTM, ASTM]).T)  # (9, 2): columns are channels
    assert main(["damage", str(tmp_path / "cols.npy"), "--beta", "1"]) == 0
    assert "save it transposed" in _err(capsys).out


def test_a_closed_pipe_ends_quietly(tmp_path):
    np.save(tmp_path / "many.npy", np.tile(ASTM, (3000, 1)))
    with subprocess.Popen([sys.executable, "-m", "packfatigue.cli", "damage",
                           str(tmp_path / "many.npy"), "--csv"],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE) as p:
        assert p.stdout is not None and p.stderr is not None
        p.stdout.readline()
        p.stdout.close()  # as `| head -1` does
        err = p.stderr.read().decode()
        p.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipe" not in err  # was: a BrokenPipeError traceback
    assert p.returncode == 141


# ------------------------------------------------------------------- CSV
def test_csv_trailing_blank_lines_are_ignored(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("time_s,acc\n" + "".join(f"{k * 0.01},{v}\n" for k, v in enumerate(ASTM))
                 + "\n\n")
    sig = pf.read_signal(p)  # was: "an empty cell is not a finite number"
    assert sig.data.shape == (1, 9) and sig.dt_s == pytest.approx(0.01)


def test_csv_a_blank_line_between_rows_is_skipped_and_errors_keep_their_line(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("t,acc\n0,1\n\n0.1,2\n0.2,x\n")
    with pytest.raises(ValueError, match=r"s\.csv:5: column 'acc'"):
        pf.read_signal(p)
    p.write_text("t,acc\n0,1\n\n0.1,2\n0.2,3\n")
    assert pf.read_signal(p).data.tolist() == [[1.0, 2.0, 3.0]]


def test_csv_spaces_after_the_separators(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("time_s, acc_z_g\n" + "".join(f"{k * 0.01}, {v}\n" for k, v in enumerate(ASTM)))
    sig = pf.read_signal(p)  # was: "' 1.0' is not a finite number"
    assert sig.names == ["acc_z_g"] and sig.data[0].tolist() == ASTM.tolist()
    assert pf.read_signal(p, columns=["acc_z_g"]).data.shape == (1, 9)


def test_a_one_row_csv_with_a_time_column(tmp_path):
    from packfatigue.study.measured import read_measured

    p = tmp_path / "one.csv"
    p.write_text("time_s,acc\n0.0,1.0\n")
    assert pf.read_signal(p).data.shape == (1, 1)
    with pytest.raises(ValueError, match="holds only 1 sample per channel") as e:
        read_measured({"measured": str(p)}, 1)
    assert "no time column" not in str(e.value)  # was: "has no time column"


# ----------------------------------------------------- files and processes
def test_init_on_a_full_disk_is_an_error_not_a_traceback(capsys):
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full here")
    assert main(["init", "/dev/full", "--force"]) == 2  # was: OSError traceback
    err = _err(capsys).err
    assert "cannot write /dev/full: no space left" in err


def test_init_into_a_missing_folder_says_to_create_it(tmp_path, capsys):
    target = tmp_path / "no" / "such" / "study.toml"
    assert main(["init", str(target)]) == 2  # was: FileNotFoundError without the folder's name
    err = _err(capsys).err
    assert f"the folder {target.parent} does not exist" in err and "mkdir -p" in err


def test_init_into_a_read_only_folder(tmp_path, capsys, monkeypatch):
    import packfatigue._files as files

    def refuse(*a, **k):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))

    monkeypatch.setattr(files.tempfile, "mkstemp", refuse)  # root ignores chmod: refuse here
    assert main(["init", str(tmp_path / "study.toml")]) == 2  # was: PermissionError traceback
    assert "permission denied (a read-only folder?)" in _err(capsys).err
    assert not (tmp_path / "study.toml").exists()


def test_writers_give_the_reason_for_a_full_disk(tmp_path, monkeypatch):
    import packfatigue._files as files

    real = files.os.replace

    def full(*a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(files.os, "replace", full)
    prof = pf.PsdProfile([5.0, 200.0], [0.01, 0.01])
    with pytest.raises(OSError, match="no space left"):
        prof.to_csv(tmp_path / "p.csv")
    with pytest.raises(OSError, match="no space left"):
        pf.structure.write_bdf(pf.structure.example_battery(), tmp_path / "b.bdf")
    monkeypatch.setattr(files.os, "replace", real)
    assert sorted(q.name for q in tmp_path.iterdir()) == []  # no temporary file left


@pytest.fixture
def study_file(tmp_path):
    from test_cli import STUDY

    p = tmp_path / "study.toml"
    p.write_text(STUDY)
    return p


def test_a_killed_runs_temporary_folders_are_removed_by_the_next_run(study_file, tmp_path,
                                                                      capsys):
    out = tmp_path / "res"
    left = [tmp_path / ".res.tmp-abc123", tmp_path / ".res.old-4242"]
    for q in left:  # what kill -9 during a run leaves
        (q / "tables").mkdir(parents=True)
    other = tmp_path / ".other.tmp-xyz"
    other.mkdir()
    assert main(["run", str(study_file), "--out", str(out), "--no-progress", "--no-report"]) == 0
    err = _err(capsys).err
    assert "removed 2 unfinished output folders of an interrupted run" in err
    assert not any(q.exists() for q in left)  # was: left there for ever
    assert other.exists()  # another output's are not ours


@pytest.mark.parametrize("where", ["installed", "source"])
def test_out_inside_the_package_is_refused(where, capsys, monkeypatch):
    import packfatigue

    pkg = Path(packfatigue.__file__).resolve().parent
    if where == "source":
        pkg = ROOT / "python" / "packfatigue"
    monkeypatch.setattr("packfatigue.study.study.solve_modes",
                        lambda *a, **k: (_ for _ in ()).throw(AssertionError("simulated")))
    assert main(["run", "--out", str(pkg / "data" / "out"), "--no-progress",
                 "--no-report"]) == 2  # was: accepted, a report inside the package
    err = _err(capsys).err
    assert "inside the packfatigue package" in err
    assert not (pkg / "data" / "out").exists()


def test_a_run_in_an_ascii_locale_exits_0(study_file, tmp_path):
    study_file.write_text(study_file.read_text().replace('name = "cli"',
                                                          'name = "Pr\u00fcfstand \u2013 Stra\u00dfe"'))
    r = _cli("run", str(study_file), "--out", str(tmp_path / "o"), "--no-progress",
             "--no-report", env={"PYTHONIOENCODING": "ascii"})
    assert r.returncode == 0, r.stderr.decode()  # was: exit 2 after writing everything
    assert b"Traceback" not in r.stderr and b"Pr\\xfcfstand \\u2013 Stra\\xdfe" in r.stdout


def test_text_the_locale_cannot_show_is_escaped(monkeypatch, capsys):
    import io

    from packfatigue import cli

    buf = io.BytesIO()
    stream = io.TextIOWrapper(buf, encoding="ascii")
    monkeypatch.setattr(sys, "stdout", stream)
    cli.any_locale()
    print("beta \u03b2 = 5, 25 \u00b0C")  # was: UnicodeEncodeError, exit 2 after the work
    stream.flush()
    assert buf.getvalue() == b"beta \\u03b2 = 5, 25 \\xb0C\n"


# ------------------------------------------------------- scripts and logs
def test_progress_off_a_terminal_is_one_line_per_stage(monkeypatch, capsys):
    from packfatigue.study.progress import LineBar, Progress

    assert list(Progress(True).iter([1, 2, 3], "vehicle")) == [1, 2, 3]
    err = capsys.readouterr().err
    assert err == "packfatigue: vehicle: 3 loads\n"  # was: tqdm's carriage-return frames
    bar = LineBar(4, "sweep", "variant")
    bar.update(4)
    bar.set_postfix(failed=1)
    bar.close()
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "packfatigue: sweep: 4 variants"
    assert lines[1].startswith("packfatigue: sweep: 4 of 4 done in ") and "failed 1" in lines[1]


def test_reprs_are_short():
    md = pf.modes(pf.structure.example_battery(), f_max_hz=200.0)
    r = repr(md)
    assert len(r) < 700 and r.startswith("Modes(")  # was: every frequency and shape, 10^5 chars
    assert f"<{len(md)} values:" in r
    sig = pf.read_signal(pf.signals.example_signal_path())
    assert len(repr(sig)) < 300 and "array (1, 4000)" in repr(sig)
    assert repr(pf.Study.default()) == "Study('default', seed 1: 5 roads, 4 shaker tests, beta 5)"


def test_a_study_results_repr_is_short(study_file):
    res = pf.Study.from_toml(study_file).run()
    r = repr(res)
    assert len(r) < 700 and r.startswith("StudyResult(")  # was: every table and load, in full
    assert "loads=<2 items>" in r and re.search(r"tables=<\d+ entries: modes, ", r)


def test_modes_writes_no_file_unless_asked(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["modes", "--example", "battery", "--n-modes", "8"]) == 0
    assert list(tmp_path.iterdir()) == []  # was: modes.png in the current folder
    assert main(["modes", "--example", "battery", "--n-modes", "8", "--out", "pics"]) == 0
    assert (tmp_path / "pics" / "modes.png").is_file()
    assert f"mode shapes: {Path('pics') / 'modes.png'}" in capsys.readouterr().out


def test_sweep_workers_argument():
    from packfatigue.cli import build_parser

    args = build_parser().parse_args(["sweep", "s.toml", "--workers", "2"])
    assert args.workers == 2  # was: "unrecognized arguments: --workers"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["sweep", "s.toml", "--workers", "0"])


def test_sweep_workers_sizes_the_local_cluster(monkeypatch):
    run = importlib.import_module("packfatigue.sweep.run")
    seen = {}

    class Cluster:
        def __init__(self, n_workers, **kw):
            seen["n"] = n_workers

    class Dist:
        LocalCluster = Cluster

        @staticmethod
        def Client(c):
            return c

    monkeypatch.setattr(run, "need", lambda name: Dist)
    run._client(None, 8, 3)
    assert seen["n"] == 3
    run._client(None, 2, 3)
    assert seen["n"] == 2  # never more workers than tasks


@pytest.mark.parametrize("text, hint", [
    ('methd = "grid"\n', "did you mean 'method'?"),
    ('method = "sobl"\n[[parameters]]\nkey = "damage.beta"\nrange = [3.0, 8.0]\n',
     "did you mean 'sobol'?"),
    ('[[parameters]]\nkey = "damage.beat"\nvalues = [3.0]\n', "did you mean 'beta'?"),
    ('[[parameters]]\nkey = "damge.beta"\nvalues = [3.0]\n', "did you mean 'damage'?"),
    ('[[parameters]]\nkey = "damage.beta"\nvalue = [3.0]\n', "did you mean 'values'?"),
])
def test_sweep_file_typos_get_a_did_you_mean(text, hint):
    from packfatigue.sweep.spec import SweepConfigError, SweepSpec

    with pytest.raises(SweepConfigError) as e:
        SweepSpec.from_text(text)
    assert hint in str(e.value)  # was: the list of known names only


# ------------------------------------------------------- ranges with reasons
def _refused_config(text):
    from packfatigue.study.errors import StudyConfigError

    with pytest.raises(StudyConfigError) as e:
        pf.Study.from_text(text)
    return str(e.value)


@pytest.mark.parametrize("beta", [0.5, 50.0])
def test_an_absurd_beta_is_refused_with_its_range_and_why(beta):
    from packfatigue.study.config import DEFAULT_TOML

    msg = _refused_config(DEFAULT_TOML.replace("beta = 5.0", f"beta = {beta}"))
    # was: accepted
    assert f"[damage] key 'beta': {beta!r} is outside the plausible range 2 to 20" in msg
    assert "welded joints" in msg and 'allow_unusual = ["beta"]' in msg


def test_an_unusual_value_meant_is_accepted_by_name():
    from packfatigue.study.config import DEFAULT_TOML

    text = DEFAULT_TOML.replace("beta = 5.0", 'beta = 25.0\nallow_unusual = ["beta"]')
    s = pf.Study.from_text(text)
    assert s.config["damage"]["beta"] == 25.0
    assert pf.Study.from_text(s.to_toml()).config == s.config  # the opt-in round-trips
    msg = _refused_config(DEFAULT_TOML.replace("beta = 5.0", 'beta = 25.0\nallow_unusual = "beta"'))
    assert "must be a list" in msg


def test_a_road_at_3000_kmh_is_refused():
    from packfatigue.study.config import DEFAULT_TOML

    msg = _refused_config(DEFAULT_TOML.replace("speed_kmh = 30.0", "speed_kmh = 3000.0", 1))
    assert "[[roads]] #1 (pothole) key 'speed_kmh': 3000.0 is outside the plausible range " \
           "1 to 160 km/h" in msg  # was: accepted


def test_the_default_study_is_within_every_range():
    from packfatigue.study import ranges

    s = pf.Study.default()
    assert list(ranges.range_problems(s.config, s.to_dict())) == []


def test_a_measured_files_keys_on_a_simulated_test_are_errors():
    from packfatigue.study.config import DEFAULT_TOML

    text = DEFAULT_TOML.replace("simulated_s = 10.0", "simulated_s = 10.0\nsample_interval_s = 0.001",
                                1)
    msg = _refused_config(text)
    assert "key 'sample_interval_s': has no effect for a simulated test" in msg


# --------------------------------------------------- minimum lengths (item 1)
@pytest.fixture(scope="module")
def default_modes():
    from packfatigue.study.prepare import prepare
    from packfatigue.study.stages import solve_modes

    s = pf.Study.default()
    prep = prepare(s)
    return s, prep, solve_modes(s, prep)  # the default study passes the length check


def _lengths_refused(text):
    from packfatigue.study.errors import StudyConfigError
    from packfatigue.study.prepare import prepare
    from packfatigue.study.stages import solve_modes

    s = pf.Study.from_text(text)
    with pytest.raises(StudyConfigError) as e:
        solve_modes(s, prepare(s))
    return str(e.value)


def test_a_road_shorter_than_the_wheelbase_and_settling_is_refused(default_modes):
    from packfatigue.study.config import DEFAULT_TOML
    from packfatigue.study.lengths import road_minimum_m, settling_s

    _, prep, modes = default_modes
    wb = prep.vehicle.wheelbase_m
    f1 = float(modes.vehicle_sim.frequencies_hz[~modes.vehicle_sim.is_rigid].min())
    # the closed form, written out: wheelbase + v ln(100) / (zeta 2 pi f1)
    want = wb + 40.0 / 3.6 * np.log(100.0) / (0.01 * 2 * np.pi * f1)
    assert road_minimum_m(40.0, wb, f1, 0.01) == pytest.approx(want)
    assert settling_s(f1, 0.01) == pytest.approx(np.log(100.0) / (0.01 * 2 * np.pi * f1))
    text = DEFAULT_TOML.replace("length_m = 111.1", "length_m = 0.5", 1)
    msg = _lengths_refused(text)  # was: accepted, the ratio changed 64 times
    assert f"key 'length_m': 0.5 m is shorter than the shortest block that counts, {want:.1f} m " \
           "at 40 km/h" in msg and 'allow_unusual = ["length_m"]' in msg
    from packfatigue.study.prepare import prepare
    from packfatigue.study.stages import solve_modes

    ok = pf.Study.from_text(text.replace("length_m = 0.5", 'length_m = 0.5\n'
                                         'allow_unusual = ["length_m"]', 1))
    solve_modes(ok, prepare(ok))  # opted in by name: accepted


def test_a_shaker_block_of_0_05_s_is_refused(default_modes):
    from packfatigue.study.config import DEFAULT_TOML

    msg = _lengths_refused(DEFAULT_TOML.replace("simulated_s = 10.0", "simulated_s = 0.05", 1))
    # iso12405-1-like starts at 5 Hz: 20 periods are 4 s          was: accepted
    assert "key 'simulated_s': 0.05 s is shorter than the shortest block whose damage rate is " \
           "steady, 4.00 s (20 periods of the profile's lowest frequency, 5 Hz)" in msg


def _washboard_rates(default_modes, name, lengths, start):
    import copy

    from packfatigue.study.prepare import prepare
    from packfatigue.study.stages import road_load

    s0, _, modes = default_modes
    i = [r["name"] for r in s0.config["roads"]].index(name)
    rate = []
    for L in lengths:
        cfg = copy.deepcopy(s0.to_dict())
        cfg["roads"][i].update(length_m=round(L, 1), start=start)
        s = pf.Study.from_dict(cfg)
        ld = road_load(s, prepare(s), modes, i, s.config["roads"][i])
        assert ld.acceleration_m_per_s2.shape[1] == round(round(L, 1) / (40 / 3.6) * ld.fs_hz)
        n = ld.repetitions  # as the study counts it: the block repeated, end to end
        rate.append(np.asarray(pf.pseudo_damage(ld.acceleration_m_per_s2, beta=5.0, repeats=n))
                    / (n * ld.duration_s))
    return rate


@pytest.mark.parametrize("name", ["washboard_in_phase", "washboard_out_of_phase"])
def test_a_road_at_its_minimum_length_has_the_damage_rate_of_a_long_one(default_modes, name):
    """The tolerance of docs/study.md: a deterministic road (both washboards,
    started in their steady state, the default) at L_min has a damage per
    second within 5 % of a block three times as long, at every node."""
    from packfatigue.study.lengths import road_minimum_m

    _, prep, modes = default_modes
    f1 = float(modes.vehicle_sim.frequencies_hz[~modes.vehicle_sim.is_rigid].min())
    lmin = road_minimum_m(40.0, prep.vehicle.wheelbase_m, f1, 0.01)
    short, long = _washboard_rates(default_modes, name, (lmin, 3 * lmin), "steady")
    r = short / long
    assert np.all(np.abs(r - 1) < 0.05), r


def test_from_rest_the_out_of_phase_washboard_beats_and_the_steady_start_removes_it(default_modes):
    """Why the lead-in: from rest, the out-of-phase washboard (14.4 Hz at
    40 km/h against the body's 12.7 Hz torsion) beats and its damage rate at
    L_min is more than 5 % above a long block's (the start's excess fades as
    1 / L),
    and the steady start gives the long block's rate without it."""
    from packfatigue.study.lengths import road_minimum_m

    _, prep, modes = default_modes
    f1 = float(modes.vehicle_sim.frequencies_hz[~modes.vehicle_sim.is_rigid].min())
    lmin = road_minimum_m(40.0, prep.vehicle.wheelbase_m, f1, 0.01)
    short, long = _washboard_rates(default_modes, "washboard_out_of_phase", (lmin, 3 * lmin),
                                   "rest")
    assert np.all(short / long > 1.05), short / long  # outside the 5 % tolerance
    steady, = _washboard_rates(default_modes, "washboard_out_of_phase", (3 * lmin,), "steady")
    assert np.all(np.abs(steady / long - 1) < 0.10)  # the same road once settled
    assert np.all(steady < long)  # less the start's excess


def test_a_shaker_block_at_its_minimum_has_the_mean_damage_rate_of_a_long_one(default_modes):
    """The tolerance of docs/study.md: 40 seeds of iso12405-1-like blocks of
    T_min = 4 s have a mean damage per second within 5 % of 80 s blocks'."""
    from packfatigue.study.lengths import shaker_minimum_s
    from packfatigue.study.prepare import stage_rng
    from packfatigue.study.stages import simulated_shaker

    s, prep, modes = default_modes
    sh = s.config["shakers"][0]
    prof = prep.profiles[0][0]
    f1 = float(modes.battery_sim.frequencies_hz[~modes.battery_sim.is_rigid].min())
    tmin = shaker_minimum_s(prof.f_min_hz, f1, 0.01)
    assert tmin == pytest.approx(20.0 / 5.0)

    def rate(t, seed):
        ld = simulated_shaker(s, prep, modes, 0, dict(sh, simulated_s=t), prof, "iso", 3600.0,
                              stage_rng(seed, 2, 0))
        return np.asarray(pf.pseudo_damage(ld.acceleration_m_per_s2, beta=5.0)) / ld.duration_s

    long = np.mean([rate(80.0, seed) for seed in range(101, 107)], axis=0)
    short = np.mean([rate(tmin, seed) for seed in range(1, 41)], axis=0)
    assert np.all(np.abs(short / long - 1) < 0.05), short / long


def test_sweep_out_inside_the_package_is_refused_before_any_variant(tmp_path, capsys):
    import packfatigue

    pkg = Path(packfatigue.__file__).resolve().parent
    (tmp_path / "s.toml").write_text('method = "grid"\n[[parameters]]\nkey = "damage.beta"\n'
                                     "values = [3.0]\n")
    assert main(["sweep", str(tmp_path / "s.toml"), "--in-process", "--no-progress",
                 "--out", str(pkg / "sweep-out")]) == 2  # was: variants stored in the package
    assert "inside the packfatigue package" in _err(capsys).err
    assert not (pkg / "sweep-out").exists()


def test_a_full_disk_while_writing_the_report_keeps_the_previous_one(study_file, tmp_path,
                                                                      monkeypatch):
    from packfatigue.study import StudyError
    from packfatigue.study.result import StudyResult

    res = pf.Study.from_toml(study_file).run()
    out = res.write(tmp_path / "out", report=False)
    before = (out / "summary.txt").read_text()

    def full(self, d, with_report=True):
        (d / "tables").mkdir()
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(d / "tables" / "loads.csv"))

    monkeypatch.setattr(StudyResult, "_write_into", full)
    with pytest.raises(StudyError, match=r"\(loads.csv\): no space left on the device") as e:
        res.write(out, report=False)  # was: OSError traceback
    assert "a previous report there is kept" in str(e.value)
    assert (out / "summary.txt").read_text() == before
    assert sorted(q.name for q in tmp_path.iterdir()) == ["out", "study.toml"]  # no .tmp-
