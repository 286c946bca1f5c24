"""Statistics used to compare signals: RMS, skewness, kurtosis, crest factor
and the Welch PSD.

Every function takes one signal shaped ``(n_samples,)`` or several shaped
``(n_channels, n_samples)``: the samples run along the last axis and all
channels are handled at once (a 1-D input gives a float, a 2-D input one
value per channel). NaN or inf samples are refused with a ``ValueError``
(never a NaN result); so are empty signals, and constant ones where the
statistic divides by the standard deviation. Values whose squares (or
fourth powers) would overflow or underflow a float64, such as 1e200, are
scaled by their largest magnitude first: the statistics come out right,
never inf, NaN or "constant".

Definitions (population moments, no bias correction)::

    rms          = sqrt(mean(x**2))                  (not mean-removed)
    skewness     = E[(x - mu)**3] / sigma**3
    kurtosis     = E[(x - mu)**4] / sigma**4 - 3      (excess: 0 for Gaussian)
    pearson_kurtosis = E[(x - mu)**4] / sigma**4      (3 for Gaussian)
    crest_factor = max|x| / rms
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .._validate import finite_signal, number

if TYPE_CHECKING:  # imported where used: `import packfatigue` must not import polars
    import polars as pl

__all__ = [
    "rms",
    "skewness",
    "kurtosis",
    "pearson_kurtosis",
    "crest_factor",
    "welch_psd",
    "compare_psd",
]


_checked = finite_signal


def _out(v: np.ndarray) -> Any:
    return float(v) if np.ndim(v) == 0 else v


def _scaled(a: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray | float]:
    """``a`` divided by its largest magnitude per channel when that is above
    ``limit`` or below ``1 / limit`` (its powers would not fit a float64),
    and the divisor; else ``a`` itself (the same bits) and 1."""
    m = np.max(np.abs(a), axis=-1, keepdims=True) if a.size else np.ones(a.shape[:-1] + (1,))
    if not np.any((m > limit) | ((m < 1.0 / limit) & (m > 0))):
        return a, 1.0
    k = np.where(m > 0, m, 1.0)
    return a / k, k[..., 0]


def _rms(a: np.ndarray) -> np.ndarray:
    b, k = _scaled(a, 1e150)
    return np.sqrt(np.mean(b * b, axis=-1)) * k


def rms(x: npt.ArrayLike) -> Any:
    """Root mean square along the last axis (not mean-removed).

    Parameters
    ----------
    x : array_like, shape ``(n_samples,)`` or ``(n_channels, n_samples)``

    Returns
    -------
    float or numpy.ndarray of shape ``(n_channels,)``
        In the units of ``x``.

    Examples
    --------
    >>> from packfatigue import stats
    >>> stats.rms([3.0, -3.0, 3.0, -3.0])
    3.0
    """
    return _out(_rms(_checked(x)))


def _central(a: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    a = _scaled(a, 1e70)[0]  # the moments' ratios do not depend on the scale
    d = a - a.mean(axis=-1, keepdims=True)
    m2 = np.mean(d * d, axis=-1)
    scale = np.max(np.abs(a), axis=-1)
    const = m2 <= (1e-14 * scale) ** 2
    if np.any(const):
        which = "" if a.ndim == 1 else f" (channel {int(np.flatnonzero(const)[0])})"
        raise ValueError(
            f"the signal is constant{which}: its {name} is undefined (it divides by the "
            "standard deviation)"
        )
    return d, m2


def skewness(x: npt.ArrayLike) -> Any:
    """Skewness ``E[(x - mu)^3] / sigma^3`` along the last axis (0 for a
    symmetric distribution).

    Examples
    --------
    >>> from packfatigue import stats
    >>> round(stats.skewness([0.0, 0.0, 0.0, 4.0]), 6)  # m3 = 6, m2 = 3: 6 / 3**1.5
    1.154701
    """
    a = _checked(x)
    d, m2 = _central(a, "skewness")
    return _out(np.mean(d**3, axis=-1) / m2**1.5)


def pearson_kurtosis(x: npt.ArrayLike) -> Any:
    """Pearson kurtosis ``E[(x - mu)^4] / sigma^4`` (3 for a Gaussian).

    Examples
    --------
    >>> from packfatigue import stats
    >>> stats.pearson_kurtosis([1.0, -1.0, 1.0, -1.0])  # a square wave
    1.0
    """
    a = _checked(x)
    d, m2 = _central(a, "kurtosis")
    return _out(np.mean(d**4, axis=-1) / m2**2)


def kurtosis(x: npt.ArrayLike) -> Any:
    """Excess kurtosis ``gamma_2 = E[(x - mu)^4] / sigma^4 - 3`` (0 for a
    Gaussian, > 0 for the leptokurtic loads of roads). The Pearson value is
    `pearson_kurtosis`.

    See Also
    --------
    pearson_kurtosis
        Without the 3 subtracted.

    Examples
    --------
    >>> import numpy as np
    >>> from packfatigue import stats
    >>> round(stats.kurtosis(np.sin(np.linspace(0, 2 * np.pi, 100_001))), 4)  # sine: -1.5
    -1.5
    """
    return _out(np.asarray(pearson_kurtosis(x)) - 3.0)


def crest_factor(x: npt.ArrayLike) -> Any:
    """Crest factor ``max|x| / rms(x)`` along the last axis.

    Examples
    --------
    >>> from packfatigue import stats
    >>> stats.crest_factor([1.0, -1.0, 1.0, -1.0])
    1.0
    """
    a = _checked(x)
    r = _rms(a)
    if np.any(r == 0):
        raise ValueError("the signal is all zeros: its crest factor is undefined")
    return _out(np.max(np.abs(a), axis=-1) / r)


def _fs(fs_hz: Any) -> float:
    fs = number(fs_hz, "fs_hz", "Hz")
    if not (np.isfinite(fs) and fs > 0):
        raise ValueError(f"fs_hz must be a finite sample rate > 0 [Hz]; got {fs_hz!r}")
    return fs


def welch_psd(
    x: npt.ArrayLike,
    fs_hz: float,
    *,
    nperseg: int | None = None,
    resolution_hz: float | None = None,
    detrend: str | bool = "constant",
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD by Welch's method, as ``scipy.signal.welch`` computes it
    (periodic Hann windows, 50 % overlap, density scaling, the segments'
    mean), in numpy: scipy.signal's import alone takes about 0.8 s, more
    than the PSDs of a whole report.

    Parameters
    ----------
    x : array_like, shape ``(n_samples,)`` or ``(n_channels, n_samples)``
        Signal in any unit ``u`` (g, m/s^2, m ...).
    fs_hz : float
        Sample rate [Hz].
    nperseg : int, optional
        Samples per segment. Default: from ``resolution_hz`` if given, else
        ``min(n_samples, 4096)``.
    resolution_hz : float, optional
        Frequency resolution [Hz] wanted instead of ``nperseg``
        (``nperseg = round(fs_hz / resolution_hz)``).
    detrend : {"constant", "linear", False}, default "constant"
        What is removed from each segment before its window: its mean, its
        least-squares line, or nothing.

    Returns
    -------
    f : numpy.ndarray, shape ``(n_freq,)``
        Frequencies [Hz], 0 to ``fs_hz / 2``.
    psd : numpy.ndarray, shape ``(n_freq,)`` or ``(n_channels, n_freq)``
        One-sided PSD [u^2/Hz]: its integral over f is the mean square.

    See Also
    --------
    compare_psd
        Against a profile, in bands.

    Examples
    --------
    >>> import numpy as np
    >>> from packfatigue import stats
    >>> x = np.random.default_rng(0).standard_normal(2**16)  # white, variance 1
    >>> f, p = stats.welch_psd(x, 1000.0, nperseg=1024)
    >>> bool(abs(np.mean(p[1:-1]) - 2 / 1000.0) < 1e-4)  # 2 sigma^2 / fs
    True
    """
    if detrend not in ("constant", "linear", False):
        raise ValueError(f"detrend must be 'constant', 'linear' or False; got {detrend!r}")
    a = _checked(x)
    fs = _fs(fs_hz)
    n = a.shape[-1]
    if nperseg is not None and resolution_hz is not None:
        raise ValueError("give nperseg or resolution_hz, not both")
    if resolution_hz is not None:
        r = float(resolution_hz)
        if not (np.isfinite(r) and r > 0):
            raise ValueError(f"resolution_hz must be > 0 [Hz]; got {resolution_hz!r}")
        seg = int(round(fs / r))
    elif nperseg is not None:
        seg = int(nperseg)
    else:
        seg = min(n, 4096)
    if seg < 2:
        raise ValueError(f"a Welch segment needs at least 2 samples; got nperseg = {seg}")
    if seg > n:
        raise ValueError(
            f"nperseg = {seg} is longer than the signal ({n} samples); use a coarser "
            "resolution_hz or a longer signal"
        )
    return _welch(a, fs, seg, detrend)


def _welch(a: np.ndarray, fs: float, seg: int, detrend: str | bool) -> tuple[np.ndarray, np.ndarray]:
    """Welch's average of ``a``'s segments of ``seg`` samples, half
    overlapping (the last samples that fill no segment are left out)."""
    step = seg - seg // 2
    count = (a.shape[-1] - seg) // step + 1
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(seg) / seg)  # periodic Hann
    scale = 1.0 / (fs * float(np.sum(window * window)))
    nf = seg // 2 + 1
    total = np.zeros(a.shape[:-1] + (nf,))
    t = np.arange(seg, dtype=np.float64) - (seg - 1) / 2.0  # centred: the line's two terms part
    tt = float(t @ t)
    for k in range(0, count, 64):  # 64 segments at a time: bounded memory for long signals
        idx = (np.arange(k, min(count, k + 64)) * step)[:, None] + np.arange(seg)
        s = a[..., idx]  # (..., segments, seg), a copy
        if detrend == "constant":
            s = s - s.mean(axis=-1, keepdims=True)
        elif detrend == "linear":
            s = s - s.mean(axis=-1, keepdims=True)
            s = s - (s @ t / tt)[..., None] * t
        spec = np.fft.rfft(s * window, axis=-1)
        total += np.sum(spec.real**2 + spec.imag**2, axis=-2)
    p = total * (scale / count)
    if seg % 2:
        p[..., 1:] *= 2.0
    else:
        p[..., 1:-1] *= 2.0
    return np.fft.rfftfreq(seg, 1.0 / fs), p


def _band_edges(bands: Any, f_lo: float, f_hi: float) -> np.ndarray:
    if isinstance(bands, str):
        per = {"octave": 1, "third-octave": 3, "1/3-octave": 3, "sixth-octave": 6}.get(bands)
        if per is None:
            raise ValueError(
                f"unknown bands {bands!r}; use 'octave', 'third-octave', 'sixth-octave' "
                "or give the band edges [Hz]"
            )
        n = max(1, int(np.ceil(per * np.log2(f_hi / f_lo) - 1e-9)))
        return f_lo * (f_hi / f_lo) ** (np.arange(n + 1) / n)
    e = np.asarray(bands, dtype=np.float64)
    if e.ndim != 1 or e.size < 2 or not np.all(np.diff(e) > 0) or not np.isfinite(e).all():
        raise ValueError("band edges must be a 1-D increasing array of at least 2 frequencies [Hz]")
    return e


def compare_psd(
    f_hz: npt.ArrayLike,
    psd: npt.ArrayLike,
    reference: Any,
    *,
    bands: str | Sequence[float] = "third-octave",
    f_lo_hz: float | None = None,
    f_hi_hz: float | None = None,
) -> pl.DataFrame:
    """Compare a PSD with a reference band by band, in dB.

    In each band the mean square of ``psd`` (its integral over the band,
    trapezoidal on its own grid) is divided by that of the reference and
    written as ``10 log10(ratio)`` dB: 0 dB is a match, +-1 dB the usual
    shaker tolerance band on the average.

    Parameters
    ----------
    f_hz : array_like, shape ``(n_freq,)``
        Frequencies of ``psd`` [Hz] (e.g. from `welch_psd`).
    psd : array_like, shape ``(n_freq,)`` or ``(n_channels, n_freq)``
        The PSD to check [u^2/Hz].
    reference : PsdProfile or (f_hz, psd) pair
        The target. A profile is integrated exactly over each band.
    bands : {"octave", "third-octave", "sixth-octave"} or array_like
        Fractional-octave bands between ``f_lo_hz`` and ``f_hi_hz``, or the
        band edges [Hz].
    f_lo_hz, f_hi_hz : float, optional
        Range for fractional-octave bands (default: the reference's band).

    Returns
    -------
    polars.DataFrame
        ``f_lo_hz``, ``f_hi_hz``, ``f_centre_hz`` (geometric), ``reference``
        and ``measured`` mean squares [u^2] and ``db``; with a 2-D ``psd``
        a leading ``channel`` column.

    See Also
    --------
    welch_psd
        The PSD of a signal.

    Examples
    --------
    >>> import numpy as np, packfatigue as pf
    >>> from packfatigue import stats
    >>> ref = pf.PsdProfile([10.0, 100.0], [1.0, 1.0])
    >>> f = np.linspace(0, 200, 2001)
    >>> t = stats.compare_psd(f, 2.0 * ref.at(f), ref, bands=[20.0, 40.0, 80.0])
    >>> [round(v, 2) for v in t["db"]]  # twice the power: +3.01 dB
    [3.01, 3.01]
    """
    import polars as pl

    from ..excitation.psd import PsdProfile

    f = np.asarray(f_hz, dtype=np.float64)
    p = np.asarray(psd, dtype=np.float64)
    if f.ndim != 1 or p.shape[-1] != f.size or p.ndim not in (1, 2):
        raise ValueError(
            f"psd must have shape (n_freq,) or (n_channels, n_freq) with n_freq = len(f_hz) "
            f"= {f.size}; got {p.shape}"
        )
    if not (np.isfinite(f).all() and np.isfinite(p).all()):
        raise ValueError("f_hz and psd must be finite (no NaN or inf)")
    if isinstance(reference, PsdProfile):
        lo_def, hi_def = reference.f_min_hz, reference.f_max_hz

        def ref_ms(a: float, b: float) -> float:
            return reference.mean_square(a, b)
    else:
        try:
            rf, rp = (np.asarray(v, dtype=np.float64) for v in reference)
        except (TypeError, ValueError):
            raise TypeError("reference must be a PsdProfile or a pair (f_hz, psd)") from None
        if rf.ndim != 1 or rp.shape != rf.shape:
            raise ValueError("the reference pair must be two 1-D arrays of the same length")
        lo_def, hi_def = float(rf[rf > 0][0]) if (rf > 0).any() else float(rf[0]), float(rf[-1])

        def ref_ms(a: float, b: float) -> float:
            return _band_integral(rf, rp, a, b)

    lo = lo_def if f_lo_hz is None else float(f_lo_hz)
    hi = hi_def if f_hi_hz is None else float(f_hi_hz)
    edges = _band_edges(bands, lo, hi)
    rows: dict[str, list[Any]] = {k: [] for k in ("channel", "f_lo_hz", "f_hi_hz",
                                                 "f_centre_hz", "reference", "measured", "db")}
    p2 = p[np.newaxis] if p.ndim == 1 else p
    for c in range(p2.shape[0]):
        for a, b in zip(edges[:-1], edges[1:]):
            r = ref_ms(float(a), float(b))
            m = _band_integral(f, p2[c], float(a), float(b))
            db = 10.0 * np.log10(m / r) if (r > 0 and m > 0) else (
                0.0 if r == m else (-np.inf if m == 0 else np.inf)
            )
            for k, v in zip(rows, (c, a, b, np.sqrt(a * b), r, m, db)):
                rows[k].append(v)
    df = pl.DataFrame(rows, schema={"channel": pl.Int64, **{k: pl.Float64 for k in list(rows)[1:]}})
    return df.drop("channel") if p.ndim == 1 else df


def _band_integral(f: np.ndarray, p: np.ndarray, a: float, b: float) -> float:
    """Trapezoidal integral of the sampled ``p(f)`` over ``[a, b]``
    (linear interpolation at the band edges)."""
    if b <= a:
        return 0.0
    inner = (f > a) & (f < b)
    ff = np.concatenate(([a], f[inner], [b]))
    pp = np.concatenate(([np.interp(a, f, p)], p[inner], [np.interp(b, f, p)]))
    return float(np.sum(0.5 * (pp[1:] + pp[:-1]) * np.diff(ff)))
