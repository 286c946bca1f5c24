"""Signals: load histories read from files (CSV, NPY, MAT and UFF type-58,
the formats a study reads) and their statistics (RMS, skewness, kurtosis, crest factor, Welch
PSD and PSD comparison in bands).

Time histories are float64 arrays shaped ``(n_channels, n_samples)`` (or
``(n_samples,)`` for one channel), in SI units.

>>> import packfatigue as pf
>>> sig = pf.read_signal(pf.signals.example_signal_path())
>>> sig.data.ndim in (1, 2)
True
"""

from __future__ import annotations

from . import stats
from .io import Signal, example_signal_path, read_signal

__all__ = ["Signal", "read_signal", "example_signal_path", "stats"]
