"""The plot worker: a report drawn by two processes is the same, byte for
byte, as one drawn by one; a worker that fails, or claims a plot and dies,
costs time but no plot; the switch."""

import hashlib
import sys

import pytest

from packfatigue.study import Study, plot_worker

SMALL = """\
seed = 4
[modes]
f_max_hz = 60.0
[simulation]
fs_hz = 800.0
[report]
psd_resolution_hz = 4.0
rainflow_bins = 8
[[roads]]
name = "washboard"
type = "washboard"
speed_kmh = 40.0
length_m = 11.1
allow_unusual = ["length_m"]  # a short block, for a fast test
proving_ground_km = 1.0
[[shakers]]
name = "iso"
profile = "iso12405-1-like"
duration_per_axis_h = 21.0
simulated_s = 1.0
allow_unusual = ["simulated_s"]  # a short block, for a fast test
"""


@pytest.fixture(scope="module")
def result():
    return Study.from_text(SMALL).run()


def _digests(d):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((d / "plots").iterdir())}


@pytest.fixture(scope="module")
def serial(result, tmp_path_factory):
    d = result.write(tmp_path_factory.mktemp("serial") / "out")
    return _digests(d)


def test_two_processes_draw_the_same_report(result, serial, tmp_path, monkeypatch):
    monkeypatch.setenv(plot_worker.ENV, "1")
    d = result.write(tmp_path / "out")
    assert _digests(d) == serial
    assert len(serial) >= 8
    assert not list((d / "plots").glob(".claim-*"))  # no marker left behind


@pytest.mark.parametrize("command", [
    ["false"],  # never starts reading
    [sys.executable, "-c", "import sys; sys.stdin.buffer.read(); sys.exit(3)"],  # reads, then fails
    # claims the last plot and dies without drawing it
    [sys.executable, "-c", "import os, pickle, sys; path, pdir, _ = pickle.load(sys.stdin.buffer); "
     "jobs = pickle.loads(path.read_bytes()); "
     "os.close(os.open(pdir / ('.claim-' + jobs[-1][0]), os.O_CREAT | os.O_EXCL | os.O_WRONLY)); "
     "sys.exit(1)"],
])
def test_a_failing_worker_loses_no_plot(result, serial, tmp_path, monkeypatch, command):
    monkeypatch.setenv(plot_worker.ENV, "1")
    monkeypatch.setattr(plot_worker, "COMMAND", command)
    d = result.write(tmp_path / "out")
    assert _digests(d) == serial


def test_the_switch():
    assert plot_worker.workers_wanted({plot_worker.ENV: "0"}) == 0
    assert plot_worker.workers_wanted({plot_worker.ENV: "2"}) == 1
    assert plot_worker.workers_wanted({plot_worker.ENV: "many"}) == 0
    # prestarted and never used: stopped cleanly
    plot_worker.prestart()
    plot_worker.discard()
    assert plot_worker._SHARED is None


def test_a_kept_figure_draws_what_a_new_one_draws(result, tmp_path):
    """The next node's plot is drawn into the figure the last node's was
    (its axes, ticks and legend made once): each such plot is the same,
    byte for byte, as one drawn alone into a new figure, in either order."""
    from packfatigue.study import plots

    jobs = plots.plan(result)
    kinds = {}
    for name, _, draw in jobs:
        kinds.setdefault(name.split("_")[0], []).append((name, draw))
    kept = {k: v for k, v in kinds.items() if len(v) > 1}
    assert {"psd", "rainflow"} <= set(kept)
    for entries in kept.values():
        # drawn in turn, each after the others of its kind, once forwards, once backwards
        seq = {}
        for order in (entries, entries[::-1]):
            plots.forget_figures()
            for name, draw in order:
                draw(tmp_path / name)
                seq.setdefault(name, set()).add((tmp_path / name).read_bytes())
        for name, draw in entries:
            plots.forget_figures()
            draw(tmp_path / name)
            assert seq[name] == {(tmp_path / name).read_bytes()}, name
    plots.forget_figures()


@pytest.mark.parametrize("command", [
    None,  # the real worker: it draws the loads' plots while the study runs
    # takes the first batch (the loads' plots), claims its first plot and dies
    [sys.executable, "-c", "import os, pickle, sys; path, pdir, _ = pickle.load(sys.stdin.buffer); "
     "jobs = pickle.loads(path.read_bytes()); "
     "os.close(os.open(pdir / ('.claim-' + jobs[0][0]), os.O_CREAT | os.O_EXCL | os.O_WRONLY)); "
     "sys.exit(1)"],
])
def test_plots_of_the_loads_drawn_during_the_run(serial, tmp_path, monkeypatch, command):
    """A prestarted worker gets the loads' plots when `Study.run` has
    simulated them; the report is the same bytes as one process's, and
    nothing is left in the worker's folder or the report's."""
    monkeypatch.setenv(plot_worker.ENV, "1")
    if command is not None:
        monkeypatch.setattr(plot_worker, "COMMAND", command)
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr("tempfile.tempdir", str(scratch))
    plot_worker.prestart()
    try:
        res = Study.from_text(SMALL).run()
        assert plot_worker._SHARED is not None and len(plot_worker._SHARED._early) >= 4
        d = res.write(tmp_path / "out")
    finally:
        plot_worker.discard()
    assert _digests(d) == serial
    assert not list(scratch.iterdir())  # the worker's folder removed
    assert sorted(p.name for p in (d / "plots").iterdir()) == sorted(serial)  # no claims, no job files


def test_a_run_that_fails_after_the_offer_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv(plot_worker.ENV, "1")
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr("tempfile.tempdir", str(scratch))
    plot_worker.prestart()
    Study.from_text(SMALL).run()  # offered; then the run is abandoned (as the CLI does on an error)
    assert list(scratch.iterdir())
    plot_worker.discard()
    assert not list(scratch.iterdir())


def test_the_callers_matplotlib_settings_are_restored(result, serial, tmp_path):
    """The report draws with its own settings (`plot_style.RC`) and gives
    the caller's back: a user's own figures after a report look as before."""
    import matplotlib

    from packfatigue.study.plot_style import RC

    before = {k: matplotlib.rcParams[k] for k in RC}
    assert before != RC  # matplotlib's defaults: the report's differ
    d = result.write(tmp_path / "out")
    assert {k: matplotlib.rcParams[k] for k in RC} == before
    assert _digests(d) == serial
