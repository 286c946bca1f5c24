"""The command line on bad input: clear errors and exit status 2, never a
traceback or a NaN; ``damage`` reads every format the study reads and
``modes`` a Nastran deck; ``run --out`` refused before the simulation when it
cannot be written, and one run at a time into one output directory."""

from __future__ import annotations

import errno
import os
import signal
import socket
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import packfatigue as pf
from packfatigue.cli import main
from packfatigue.study.result import lock_path

ASTM = np.array([-2, 1, -3, 5, -1, 3, -4, 4, -2], dtype=float)  # ASTM E1049-85: beta 1 -> 23

DECK = """\
$ 1 m steel cantilever, 10 CBARs, SI
BEGIN BULK
MAT1,7,2.1+11,,0.3,7850.
PBAR,3,7,1.-4,1.-9,1.-9,2.-9,0.
""" + "".join(f"GRID,{100 + k},,{k / 10:.1f},0.,0.\n" for k in range(11)) + "".join(
    f"CBAR,{1000 + k},3,{100 + k},{101 + k},0.,0.,1.\n" for k in range(10)) + """\
SPC1,1,123456,100
ENDDATA
"""

STUDY = """\
name = "cli"
seed = 7
[modes]
f_max_hz = 60.0
[simulation]
fs_hz = 800.0
[[roads]]
name = "pothole"
type = "pothole"
first_m = 2.0
spacing_m = 2.0
speed_kmh = 30.0
length_m = 12.5
allow_unusual = ["length_m"]  # a short block, for a fast test
proving_ground_km = 0.16
[[shakers]]
name = "iso"
profile = "iso12405-1-like"
duration_per_axis_h = 21.0
simulated_s = 1.0
allow_unusual = ["simulated_s"]  # a short block, for a fast test
"""


def _err(capsys):
    got = capsys.readouterr()
    assert "Traceback" not in got.err
    return got.err


# ---------------------------------------------------------- damage
def _last_damage(out: str) -> float:
    return float(out.strip().splitlines()[-1].split()[-1])


def test_damage_reads_mat_and_uff_as_the_study_does(tmp_path, capsys):
    import scipy.io

    scipy.io.savemat(tmp_path / "s.mat", {"acc": ASTM[:, None]})  # one column: one channel
    assert main(["damage", str(tmp_path / "s.mat"), "--beta", "1"]) == 0
    assert _last_damage(capsys.readouterr().out) == pytest.approx(23.0)
    pyuff = pytest.importorskip("pyuff")
    s = pyuff.prepare_58(
        binary=0, id1="astm", id2="", id3="", id4="", id5="", func_type=1, ver_num=0,
        load_case_id=0, rsp_ent_name="pt", rsp_node=1, rsp_dir=3, ref_ent_name="pt",
        ref_node=0, ref_dir=0, ord_data_type=4, num_pts=ASTM.size, abscissa_spacing=1,
        abscissa_min=0.0, abscissa_inc=0.01, z_axis_value=0.0, abscissa_spec_data_type=17,
        abscissa_len_unit_exp=0, abscissa_force_unit_exp=0, abscissa_temp_unit_exp=0,
        abscissa_axis_units_lab="s", ordinate_spec_data_type=12, ordinate_len_unit_exp=0,
        ordinate_force_unit_exp=0, ordinate_temp_unit_exp=0, ordinate_axis_units_lab="g",
        orddenom_spec_data_type=0, orddenom_len_unit_exp=0, orddenom_force_unit_exp=0,
        orddenom_temp_unit_exp=0, orddenom_axis_units_lab="", z_axis_spec_data_type=0,
        z_axis_len_unit_exp=0, z_axis_force_unit_exp=0, z_axis_temp_unit_exp=0,
        z_axis_axis_units_lab="", data=ASTM, x=np.arange(ASTM.size) * 0.01)
    pyuff.UFF(str(tmp_path / "s.uff")).write_sets([s], mode="overwrite")
    assert main(["damage", str(tmp_path / "s.uff"), "--beta", "1"]) == 0
    out = capsys.readouterr().out
    assert "astm" in out and "sample interval: 0.01 s" in out
    assert _last_damage(out) == pytest.approx(23.0, rel=1e-6)


def test_damage_picks_a_mat_variable(tmp_path, capsys):
    import scipy.io

    scipy.io.savemat(tmp_path / "two.mat", {"acc": ASTM[:, None], "other": np.zeros((5, 1))})
    assert main(["damage", str(tmp_path / "two.mat")]) == 2
    assert "name the one to read" in _err(capsys)
    assert main(["damage", str(tmp_path / "two.mat"), "--variable", "acc", "--beta", "1"]) == 0
    assert _last_damage(capsys.readouterr().out) == pytest.approx(23.0)


@pytest.mark.parametrize("content, message", [
    (b"", "is empty (0 bytes)"),                                    # was: EOFError traceback
    (np.random.default_rng(2).bytes(400), "is not a NumPy .npy file"),  # was: "allow_pickle="
])
def test_damage_on_a_bad_npy(tmp_path, capsys, content, message):
    (tmp_path / "x.npy").write_bytes(content)
    assert main(["damage", str(tmp_path / "x.npy")]) == 2
    err = _err(capsys)
    assert message in err and "allow_pickle" not in err


@pytest.mark.parametrize("n", ["-3", "0", "2.5", "many"])
def test_damage_repeats_must_be_a_whole_number_from_1(tmp_path, capsys, n):
    np.save(tmp_path / "s.npy", ASTM)
    with pytest.raises(SystemExit) as e:  # argparse: usage and exit 2, was: OverflowError
        main(["damage", str(tmp_path / "s.npy"), "--repeats", n])
    assert e.value.code == 2
    assert "argument --repeats: must be a whole number of repetitions >= 1" in _err(capsys)


def test_damage_that_overflows_is_an_error_not_nan(tmp_path, capsys):
    np.save(tmp_path / "huge.npy", ASTM * 1e200)
    assert main(["damage", str(tmp_path / "huge.npy")]) == 2  # was: "nan" and exit 0
    err = _err(capsys)
    assert "the pseudo-damage of channel ch0 overflows" in err and "smaller beta" in err
    np.save(tmp_path / "s.npy", 10 * ASTM)
    for extra in ([], ["--repeats", "3"]):
        assert main(["damage", str(tmp_path / "s.npy"), "--beta", "400", *extra]) == 2
        assert "overflows" in _err(capsys)


@pytest.mark.parametrize("arg, value", [("--beta", "nan"), ("--beta", "-1"),
                                        ("--hysteresis", "-0.5")])
def test_damage_bad_numbers(tmp_path, capsys, arg, value):
    np.save(tmp_path / "s.npy", ASTM)
    assert main(["damage", str(tmp_path / "s.npy"), arg, value]) == 2
    assert arg.strip("-") in _err(capsys)


# ----------------------------------------------------------- modes
def test_modes_reads_a_nastran_deck(tmp_path, capsys):
    (tmp_path / "beam.bdf").write_text(DECK)
    assert main(["modes", str(tmp_path / "beam.bdf"), "--n-modes", "4", "--plot", "none"]) == 0
    out = capsys.readouterr().out
    # Euler-Bernoulli cantilever: f1 = (1.8751^2 / 2 pi) sqrt(E I / (rho A L^4))
    f1 = 1.8751041**2 / (2 * np.pi) * np.sqrt(2.1e11 * 1e-9 / (7850.0 * 1e-4))
    got = [float(line.split()[1]) for line in out.splitlines() if line.strip().startswith("1 ")]
    assert got and got[0] == pytest.approx(f1, rel=0.01)


def test_modes_bad_input(tmp_path, capsys):
    assert main(["modes"]) == 2
    assert "give a Nastran bulk-data file" in _err(capsys)
    assert main(["modes", str(tmp_path / "none.bdf")]) == 2
    assert "no Nastran file at" in _err(capsys)
    assert main(["modes", str(tmp_path)]) == 2
    assert "is a directory" in _err(capsys)
    (tmp_path / "beam.bdf").write_text(DECK)
    assert main(["modes", str(tmp_path / "beam.bdf"), "--example", "battery"]) == 2
    assert "not both" in _err(capsys)
    assert main(["modes", str(tmp_path / "beam.bdf"), "--units", "inch"]) == 2
    assert "--units must be one of si, mm-t-s, mm-kg-ms (the unit system of beam.bdf); got " \
           "'inch'" in _err(capsys)


# ------------------------------------------------------- run --out
@pytest.fixture
def study(tmp_path):
    p = tmp_path / "study.toml"
    p.write_text(STUDY)
    return p


@pytest.fixture
def no_simulation(monkeypatch):
    def fail(*a, **k):
        raise AssertionError("a simulation started")

    monkeypatch.setattr("packfatigue.study.study.solve_modes", fail)


def _run(study, out, *extra):
    return main(["run", str(study), "--out", str(out), "--no-progress", "--no-report", *extra])


def test_out_on_a_read_only_location_is_refused_before_the_simulation(
        study, tmp_path, capsys, monkeypatch, no_simulation):
    import packfatigue.study.result as result

    def read_only(*a, **k):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))

    monkeypatch.setattr(result.tempfile, "mkdtemp", read_only)
    assert _run(study, tmp_path / "ro" / "out") == 2  # was: a traceback after the simulation
    err = _err(capsys)
    assert f"cannot write {tmp_path / 'ro' / 'out'}: {tmp_path} is not writable" in err
    assert "Read-only file system" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.toml"]  # nothing left behind


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only directory")
def test_out_in_a_directory_without_write_permission(study, tmp_path, capsys, no_simulation):
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o555)
    try:
        assert _run(study, ro / "out") == 2
        assert "is not writable" in _err(capsys)
    finally:
        ro.chmod(0o755)


def test_out_on_a_foreign_directory_is_refused_before_the_simulation(
        study, tmp_path, capsys, no_simulation):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.docx").write_text("precious")
    assert _run(study, tmp_path / "mine") == 2  # was: found after the simulations
    assert "was not written by packfatigue" in _err(capsys)
    assert (tmp_path / "mine" / "thesis.docx").read_text() == "precious"


def test_out_on_a_mount_point_is_refused_before_the_simulation(
        study, tmp_path, capsys, monkeypatch, no_simulation):
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    real = os.path.ismount
    monkeypatch.setattr(os.path, "ismount", lambda p: Path(p) == mnt or real(p))
    assert _run(study, mnt) == 2
    err = _err(capsys)
    assert f"{mnt} is a mount point" in err and f"--out {mnt / 'packfatigue-out'}" in err


HOLDER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from packfatigue.study.result import output_lock
    with output_lock(Path(sys.argv[1])):
        print("held", flush=True)
        time.sleep(120)
""")


def _holder(out: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(Path(pf.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], stdout=subprocess.PIPE,
                            text=True, env=env)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
    return proc


def test_a_second_run_into_the_same_out_is_refused_then_a_dead_runs_lock_is_taken(
        study, tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    proc = _holder(out)  # another run writing into out (holding its lock)
    try:
        with monkeypatch.context() as m:
            m.setattr("packfatigue.study.study.solve_modes",
                      lambda *a, **k: (_ for _ in ()).throw(AssertionError("a simulation")))
            assert _run(study, out) == 2  # was: both exit 0 and one report lost
        err = _err(capsys)
        assert f"another packfatigue run (pid {proc.pid} on {socket.gethostname()}) is " \
               f"writing to {out}" in err
        assert str(lock_path(out)) in err
    finally:
        os.kill(proc.pid, signal.SIGKILL)  # dies holding the lock: the file stays
        proc.wait()
        assert proc.stdout is not None
        proc.stdout.close()
    assert lock_path(out).is_file()
    assert _run(study, out) == 0  # a dead process's lock does not block
    assert (out / "run.json").is_file() and not lock_path(out).exists()


@pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="start times from /proc")
def test_a_lock_of_a_reused_pid_is_stale(study, tmp_path, capsys):
    out = tmp_path / "out"
    # a live process (the test's parent) whose start time is not the lock's:
    # its pid was reused by another process since the run that locked died
    lock_path(out).write_text(f"{os.getppid()} {socket.gethostname()} 1\n")
    assert _run(study, out) == 0
    assert not lock_path(out).exists()


def test_the_console_command_ends_a_run_with_its_output_whole(study, tmp_path):
    """``packfatigue run`` (the console entry point) ends its process without
    the interpreter's teardown: everything it printed reaches a pipe, every
    file is written, the exit status is the run's; a failed run exits 2 as
    Python ends it."""
    out = tmp_path / "out"
    code = "import sys; from packfatigue.cli import console; sys.argv[1:] = sys.argv[2:]; console()"
    env = dict(os.environ, PACKFATIGUE_PLOT_WORKERS="1")
    done = subprocess.run([sys.executable, "-c", code, "packfatigue", "run", str(study), "--out",
                           str(out), "--no-progress"], capture_output=True, text=True,
                          timeout=600, env=env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.rstrip().endswith(f"report: {out / 'report.html'}")
    written = (out / "summary.txt").read_text().splitlines()
    assert [ln for ln in written if not ln.startswith("stages")] == [
        ln for ln in done.stdout.splitlines()[:len(written)] if not ln.startswith("stages")]
    assert (out / "report.html").read_text().rstrip().endswith("</html>")
    bad = subprocess.run([sys.executable, "-c", code, "packfatigue", "run", str(tmp_path / "none.toml")],
                         capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "error" in bad.stderr


def test_keep_freed_memory_sets_glibc_tunables_unless_the_user_did():
    import platform

    from packfatigue._process import MALLOC_ENV, keep_freed_memory

    env: dict[str, str] = {}
    if platform.libc_ver()[0] != "glibc":
        assert keep_freed_memory(env) is False and env == {}
        return
    assert keep_freed_memory(env) is True and env == MALLOC_ENV
    mine = {"MALLOC_TRIM_THRESHOLD_": "0"}
    assert keep_freed_memory(mine) is False and mine == {"MALLOC_TRIM_THRESHOLD_": "0"}
