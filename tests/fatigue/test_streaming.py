"""The streaming counter on a file far larger than the memory it may use,
and the `packfatigue damage` command."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import packfatigue as pf
from packfatigue.cli import main
from packfatigue.signals import example_signal_path, read_signal

N_SAMPLES = 40_000_000  # 320 MB on disk: more than the 200 MB budget


@pytest.fixture(scope="module")
def big_npy(tmp_path_factory):
    path = tmp_path_factory.mktemp("big") / "signal.npy"
    block = 1 << 22
    rng = np.random.default_rng(1)
    with open(path, "wb") as f:  # written piece by piece: this process stays small too
        np.lib.format.write_array_header_1_0(
            f, {"descr": "<f8", "fortran_order": False, "shape": (N_SAMPLES,)}
        )
        for s in range(0, N_SAMPLES, block):
            rng.standard_normal(min(block, N_SAMPLES - s)).tofile(f)
    return path


def test_memmap_is_counted_within_200_mb(big_npy):
    # a fresh interpreter, so the peak resident memory (VmHWM, reset by exec,
    # unlike ru_maxrss) is the count's own
    code = textwrap.dedent(
        f"""
        import numpy as np, packfatigue as pf
        x = np.load({str(big_npy)!r}, mmap_mode="r")
        c = pf.RainflowCounter(beta=3)
        c.push(x)
        c.finish()
        hwm = open("/proc/self/status").read().split("VmHWM:")[1].split()[0]
        print(c.damage, c.samples, hwm)
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    damage, samples, maxrss_kb = out.stdout.split()
    assert int(samples) == N_SAMPLES
    assert int(maxrss_kb) < 200 * 1024, f"peak resident memory {int(maxrss_kb) / 1024:.0f} MB"
    # the same damage as counting the first and second halves in one go
    x = np.load(big_npy, mmap_mode="r")
    c = pf.RainflowCounter(beta=3, chunk_samples=1 << 23)
    c.push(np.asarray(x[: N_SAMPLES // 2]))
    c.push(np.asarray(x[N_SAMPLES // 2 :]))
    assert float(damage) == pytest.approx(c.finish().damage, rel=1e-12)


def test_damage_command_on_the_example(capsys):
    assert main(["damage", "--example", "--beta", "5"]) == 0
    out = capsys.readouterr().out
    sig = read_signal(example_signal_path())
    d = pf.pseudo_damage(sig.data[0], beta=5)
    assert "acc_z_g" in out
    assert f"{d:.6g}" in out
    assert "sample interval: 0.001 s" in out


def test_damage_command_on_npy_and_csv(tmp_path, capsys):
    x = np.array([[-2, 1, -3, 5, -1, 3, -4, 4, -2], [0, 1, 0, 1, 0, 1, 0, 1, 0]], dtype=float)
    np.save(tmp_path / "s.npy", x)
    assert main(["damage", str(tmp_path / "s.npy"), "--beta", "1"]) == 0
    out = capsys.readouterr().out
    # beta = 1: d = sum of count * range; ASTM example: 1.5+6+3+8+4.5 = 23
    assert "23" in out.split("ch0")[1].split("\n")[0]
    (tmp_path / "s.csv").write_text("t,a,b\n0,0,1\n0.5,2,1\n1.0,0,1\n")
    assert main(["damage", str(tmp_path / "s.csv"), "--beta", "2", "--columns", "a"]) == 0
    out = capsys.readouterr().out
    assert "sample interval: 0.5 s" in out and out.rstrip().endswith("4")


def test_damage_command_errors(tmp_path, capsys):
    assert main(["damage", str(tmp_path / "missing.npy")]) == 2
    assert "no signal file" in capsys.readouterr().err
    (tmp_path / "bad.csv").write_text("t,a\n0,1\n1,\n2,3\n")
    assert main(["damage", str(tmp_path / "bad.csv")]) == 2
    # the empty cell on line 3 (sample 1) is named with its line, column and sample
    assert "bad.csv:3: column 'a', sample 1: an empty cell" in capsys.readouterr().err
    assert main(["damage"]) == 2
    np.save(tmp_path / "c.npy", np.zeros(3, dtype=complex))
    assert main(["damage", str(tmp_path / "c.npy")]) == 2


def test_console_script_runs():
    out = subprocess.run(
        [sys.executable, "-m", "packfatigue.cli", "damage", "--example"],
        capture_output=True, text=True, check=True,
    )
    assert "pseudo-damage" in out.stdout
