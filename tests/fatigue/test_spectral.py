"""Spectral fatigue estimates against FLife (the same five methods on shared
PSDs; FLife counts amplitudes with N = C S^-k, so its life T / C is our
duration over the amplitude damage), against the rainflow count of a long
Gaussian signal, and bad inputs."""

from __future__ import annotations

import numpy as np
import pytest

import packfatigue as pf
from packfatigue.fatigue.spectral import METHODS, spectral_damage, spectral_moments

FLife = pytest.importorskip("FLife")

F = np.linspace(0.0, 500.0, 5001)
PSDS = {
    "bimodal": np.exp(-(((F - 20) / 5) ** 2)) + 0.3 * np.exp(-(((F - 150) / 20) ** 2)),
    "broad": np.where((F > 10) & (F < 300), 1e-2, 0.0),
}
CLASSES = {"narrowband": "Narrowband", "wirsching_light": "WirschingLight",
           "tovo_benasciutti": "TovoBenasciutti", "dirlik": "Dirlik", "zhao_baker": "ZhaoBaker"}


@pytest.mark.parametrize("name", sorted(PSDS))
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("beta", [3.0, 5.0])
def test_the_five_methods_match_flife(name, method, beta):
    g = PSDS[name]
    sd = FLife.SpectralData(input={"PSD": g, "f": F})
    life = getattr(FLife, CLASSES[method])(sd).get_life(C=1.0, k=beta)
    t = 3600.0
    amp = spectral_damage((F, g), duration_s=t, beta=beta, method=method, measure="amplitude")
    assert amp == pytest.approx(t / life, rel=1e-9)
    rng = spectral_damage((F, g), duration_s=t, beta=beta, method=method)
    assert rng == pytest.approx(2**beta * amp, rel=1e-12)


def test_dirlik_against_the_rainflow_of_a_gaussian_signal():
    prof = pf.PsdProfile([5.0, 30.0, 200.0], [0.01, 0.05, 0.005], unit="(m/s^2)^2/Hz")
    fs, dur = 2000.0, 600.0
    x = pf.synthesize(prof, duration_s=dur, fs_hz=fs, rng=11)
    counted = pf.pseudo_damage(x, beta=4.0)
    est = spectral_damage(prof, duration_s=dur, beta=4.0, method="dirlik")
    assert est == pytest.approx(counted, rel=0.08)
    # the narrow band bounds it from above on a wide band
    assert spectral_damage(prof, duration_s=dur, beta=4.0, method="narrowband") > counted


def test_moments_of_a_flat_band():
    p = pf.PsdProfile([10.0, 20.0], [2.0, 2.0], unit="(m/s^2)^2/Hz")
    m = spectral_moments(p)
    assert m[0] == pytest.approx(20.0, rel=1e-9)
    assert m[2] == pytest.approx(2.0 * (20**3 - 10**3) / 3, rel=1e-6)


def test_bad_inputs():
    with pytest.raises(ValueError, match="method must be one of"):
        spectral_damage((F, PSDS["broad"]), duration_s=1.0, method="rainflow")
    with pytest.raises(ValueError, match="duration_s"):
        spectral_damage((F, PSDS["broad"]), duration_s=-1.0)
    with pytest.raises(ValueError, match="increasing"):
        spectral_damage((F[::-1], PSDS["broad"]), duration_s=1.0)
    with pytest.raises(TypeError, match="PsdProfile or a"):
        spectral_damage(3.0, duration_s=1.0)
