"""Mission spectra of a study and the tailored test: the equivalent PSD
inverts the PSD expressions, independent passes count as one signal of
passes from rest, and end to end a drive synthesised from the tailored PSD
reproduces the vehicle's damage far better than the standard's drive."""

from __future__ import annotations

import numpy as np
import polars as pl
import pytest

import packfatigue as pf
from packfatigue.tailoring import (
    equivalent_psd,
    fds,
    fds_from_psd,
    mission_ers,
    mission_fds,
    shaker_fds,
)

G = 9.80665


def test_the_equivalent_psd_inverts_the_fds_of_a_psd():
    # a shaped profile's FDS over 2 h, inverted for a 30 min test: the same
    # levels times (2 h / 30 min)^(2 / b), within 10 % where the slopes are
    # gentle (Miles' approximation takes the PSD as flat across f0 / Q; it
    # is 16 to 29 % off on a -8 dB/octave slope)
    prof = pf.PsdProfile([5.0, 20.0, 60.0, 200.0], [0.01, 0.04, 0.04, 0.012])
    f0 = np.geomspace(8.0, 150.0, 10)
    d = fds_from_psd(prof, 7200.0, f0_hz=f0, b=5.0)
    eq = equivalent_psd(d, f0, test_duration_s=1800.0, b=5.0, mission_duration_s=7200.0)
    want = prof.at(f0) * 4.0 ** (2 / 5)
    np.testing.assert_allclose(eq.profile.psd, want, rtol=0.10)
    assert eq.compression == 4.0
    # written and read back as a profile
    back = pf.PsdProfile.from_csv(_tmp_csv(eq.profile))
    np.testing.assert_allclose(back.psd, eq.profile.psd, rtol=1e-12)


def _tmp_csv(profile):
    import tempfile
    from pathlib import Path

    p = Path(tempfile.mkdtemp()) / "tailored.csv"
    return profile.to_csv(p)


def test_independent_passes_are_one_signal_of_passes_from_rest():
    # a burst followed by silence long enough for the oscillators to come to
    # rest: three passes counted as independent = the signal of three passes
    fs = 1000.0
    t = np.arange(4000) / fs
    burst = np.where(t < 0.5, np.sin(2 * np.pi * 17.0 * t) * np.hanning(4000)[:4000] * 20.0, 0.0)
    f0 = [12.0, 30.0, 60.0]
    three = fds(burst, fs, f0_hz=f0, repeats=3, periodic=False)
    np.testing.assert_allclose(three, fds(np.tile(burst, 3), fs, f0_hz=f0), rtol=1e-6)


def test_a_tailored_drive_reproduces_the_vehicle_damage(tmp_path):
    res = pf.Study.default().run()
    node = 41000101
    f0 = np.geomspace(5.0, 190.0, 24)
    mf = mission_fds(res, node, f0)
    tf = shaker_fds(res, node, f0)
    assert np.all(mf > 0) and np.all(tf > 0)
    eq = equivalent_psd(mf, f0, test_duration_s=21 * 3600.0)
    # too severe in peak against the roads' largest responses: refused, saying so
    with pytest.raises(ValueError, match="more severe in peak than the roads"):
        equivalent_psd(mf, f0, test_duration_s=21 * 3600.0, mission_ers=mission_ers(res, node, f0))
    # the tailored drive on the rigid table (the node sees the table), counted as the study counts
    fs, block = res.fs_hz, 10.0
    drive = pf.synthesize(eq.profile, duration_s=block, fs_hz=fs, rng=3) * G
    d_tailored = pf.pseudo_damage(drive, beta=5.0, repeats=int(21 * 3600 / block))
    tot = res.tables["totals"].filter((pl.col("shaker") == "iso12405-1-like") & (pl.col("node") == node))
    vehicle, iso = tot["vehicle_pseudo_damage"][0], tot["shaker_pseudo_damage"][0]
    tailored_ratio, iso_ratio = vehicle / d_tailored, vehicle / iso
    assert 0.5 < tailored_ratio < 2.0, tailored_ratio          # 0.88 here
    assert abs(np.log10(tailored_ratio)) < 0.2 * abs(np.log10(iso_ratio))  # ISO: 0.069
