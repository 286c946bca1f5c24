"""Signal statistics: golden values, scipy parity, channels, refusals."""

import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import packfatigue as pf
from packfatigue import stats


def _sine(n=200_000, cycles=50):
    return np.sin(2 * np.pi * cycles * np.arange(n) / n)


def test_sine_closed_forms():
    x = 2.0 * _sine()
    assert stats.rms(x) == pytest.approx(2.0 / np.sqrt(2), rel=1e-12)
    assert stats.kurtosis(x) == pytest.approx(-1.5, abs=1e-9)
    assert stats.pearson_kurtosis(x) == pytest.approx(1.5, abs=1e-9)
    assert stats.skewness(x) == pytest.approx(0.0, abs=1e-9)
    assert stats.crest_factor(x) == pytest.approx(np.sqrt(2), rel=1e-9)


def test_uniform_and_two_point_distributions():
    u = np.linspace(-1, 1, 1_000_001)  # uniform: excess kurtosis -6/5
    assert stats.kurtosis(u) == pytest.approx(-1.2, abs=1e-5)
    assert stats.pearson_kurtosis([1.0, -1.0] * 10) == pytest.approx(1.0)
    # skewed: 0,0,0,4 -> m2 = 3, m3 = 6
    assert stats.skewness([0.0, 0.0, 0.0, 4.0]) == pytest.approx(6 / 3**1.5)


def test_gaussian_sample_is_near_zero_excess():
    x = np.random.default_rng(1).standard_normal(400_000)
    assert abs(stats.kurtosis(x)) < 0.03
    assert abs(stats.skewness(x)) < 0.02


def test_channels_at_once_equal_one_by_one():
    rng = np.random.default_rng(2)
    x = rng.standard_normal((3, 1000)) * [[1.0], [2.0], [5.0]]
    for fn in (stats.rms, stats.kurtosis, stats.skewness, stats.crest_factor,
               stats.pearson_kurtosis):
        both = fn(x)
        assert both.shape == (3,)
        assert both == pytest.approx([fn(row) for row in x], rel=1e-12)


@pytest.mark.parametrize("fn", [stats.rms, stats.kurtosis, stats.skewness, stats.crest_factor])
def test_bad_input_is_refused(fn):
    with pytest.raises(ValueError, match="NaN"):
        fn([1.0, np.nan, 2.0])
    with pytest.raises(ValueError, match="no samples"):
        fn([])
    with pytest.raises(TypeError):
        fn(["a", "b"])
    with pytest.raises(ValueError, match="1-D"):
        fn(np.zeros((2, 2, 2)))


def test_constant_signals():
    with pytest.raises(ValueError, match="constant"):
        stats.kurtosis([2.0, 2.0, 2.0])
    with pytest.raises(ValueError, match="constant"):
        stats.skewness(np.ones((2, 5)))
    with pytest.raises(ValueError, match="zeros"):
        stats.crest_factor([0.0, 0.0])
    assert stats.rms([2.0, 2.0]) == 2.0


@settings(max_examples=40, deadline=None)
@given(
    hnp.arrays(np.float64, st.integers(5, 60),
               elements=st.floats(-1e3, 1e3, allow_nan=False, allow_subnormal=False)),
)
def test_parity_with_scipy_stats(x):
    if np.std(x) < 1e-6 * max(1.0, np.max(np.abs(x))):
        return
    assert stats.kurtosis(x) == pytest.approx(scipy.stats.kurtosis(x, fisher=True, bias=True),
                                              rel=1e-7, abs=1e-8)
    assert stats.skewness(x) == pytest.approx(scipy.stats.skew(x, bias=True), rel=1e-7, abs=1e-8)


def test_welch_white_noise_level_and_units():
    fs = 1000.0
    x = np.random.default_rng(3).standard_normal(2**17) * 3.0  # variance 9
    f, p = stats.welch_psd(x, fs, nperseg=1024)
    assert f[0] == 0.0 and f[-1] == fs / 2
    assert np.mean(p[1:-1]) == pytest.approx(2 * 9.0 / fs, rel=0.01)  # one-sided density
    # the integral of the density is the mean square
    assert np.sum(p) * (f[1] - f[0]) == pytest.approx(9.0, rel=0.02)


def test_welch_sine_power_and_channels():
    fs, n = 1024.0, 2**15
    t = np.arange(n) / fs
    x = np.vstack([np.sin(2 * np.pi * 64 * t), 2 * np.sin(2 * np.pi * 128 * t)])
    f, p = stats.welch_psd(x, fs, resolution_hz=1.0)
    assert p.shape == (2, f.size)
    df = f[1] - f[0]
    assert np.sum(p, axis=1) * df == pytest.approx([0.5, 2.0], rel=1e-3)
    with pytest.raises(ValueError, match="longer than the signal"):
        stats.welch_psd(x[0, :100], fs, nperseg=1000)
    with pytest.raises(ValueError, match="fs_hz"):
        stats.welch_psd(x, 0.0)


@pytest.mark.parametrize("n, seg", [(10_000, 1024), (10_001, 1023), (4096, 4096), (777, 2), (200_003, 101)])
@pytest.mark.parametrize("detrend", ["constant", "linear", False])
def test_welch_equals_scipy(n, seg, detrend):
    """packfatigue's Welch (numpy, no scipy.signal import) against
    scipy.signal.welch with the same settings, one and several channels, odd
    and even segments, every detrend, a remainder that fills no segment."""
    import scipy.signal

    rng = np.random.default_rng(n + seg)
    x = rng.standard_normal((3, n)) * [[1.0], [1e-3], [50.0]] + np.arange(n) * 1e-3 + 4.0
    f, p = stats.welch_psd(x, 512.0, nperseg=seg, detrend=detrend)
    fs_, ps = scipy.signal.welch(x, fs=512.0, window="hann", nperseg=seg, noverlap=seg // 2,
                                 detrend=detrend, scaling="density", axis=-1)
    np.testing.assert_allclose(f, fs_, rtol=1e-15)
    # atol: rounding of the signal itself (a line fitted to 2 samples leaves 1e-30)
    np.testing.assert_allclose(p, ps, rtol=1e-9, atol=1e-20 * float(np.max(x * x)))
    f1, p1 = stats.welch_psd(x[2], 512.0, nperseg=seg, detrend=detrend)
    np.testing.assert_allclose(p1, p[2], rtol=1e-12)  # a channel alone
    with pytest.raises(ValueError, match="detrend"):
        stats.welch_psd(x, 512.0, nperseg=seg, detrend="quadratic")


def test_compare_psd_db_golden():
    ref = pf.PsdProfile([10.0, 100.0], [1.0, 1.0])
    f = np.linspace(0, 200, 4001)
    t = stats.compare_psd(f, 2.0 * ref.at(f), ref, bands=[20.0, 40.0, 80.0])
    assert t["db"].to_list() == pytest.approx([10 * np.log10(2)] * 2, abs=1e-9)
    t2 = stats.compare_psd(f, np.vstack([ref.at(f), 0.5 * ref.at(f)]), ref, bands="octave",
                           f_lo_hz=20.0, f_hi_hz=80.0)
    assert t2["channel"].to_list() == [0, 0, 1, 1]
    assert t2["db"].to_list() == pytest.approx([0, 0, -3.0103, -3.0103], abs=1e-4)
    third = stats.compare_psd(f, ref.at(f), (f, ref.at(f)), bands="third-octave",
                              f_lo_hz=20.0, f_hi_hz=80.0)
    assert third.height == 6
    assert third["db"].to_list() == pytest.approx([0.0] * 6, abs=1e-12)
    with pytest.raises(ValueError, match="shape"):
        stats.compare_psd(f, np.ones(3), ref)


@pytest.mark.parametrize("k", [1e200, 1e-200, 1e300])
def test_huge_and_tiny_values_give_the_statistics_of_the_signal_scaled(k):
    # values whose squares do not fit a float64 (the measured file of 1e200 of
    # issue 15 gave RuntimeWarnings, then "the signal is constant"): RMS
    # scales with k, the shape statistics do not depend on it
    x = 2.0 * _sine(20_000, 7)
    both = np.vstack([x, x[::-1] + 0.5])
    assert stats.rms(k * x) == pytest.approx(k * 2.0 / np.sqrt(2), rel=1e-12)
    assert stats.kurtosis(k * x) == pytest.approx(-1.5, abs=1e-9)
    assert stats.skewness(k * x) == pytest.approx(0.0, abs=1e-9)
    assert stats.crest_factor(k * x) == pytest.approx(np.sqrt(2), rel=1e-9)
    assert np.allclose(stats.kurtosis(k * both), stats.kurtosis(both), rtol=0, atol=1e-12)
    assert np.allclose(stats.rms(k * both) / k, stats.rms(both), rtol=1e-12)
