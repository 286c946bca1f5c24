"""The cycles of a load counted once and kept by range, so that its
pseudo-damage for any S-N exponent (and either measure) comes without
counting again: what a search over beta (the study's flip of the verdict)
or a sweep of counting-only keys needs.

Every cycle is kept as counted (its range and weight, 8 to 16 bytes; no
binning), and the damage sums the same terms the same exact way as
`pseudo_damage`, so both give the same float, to the bit, at every beta.

>>> import numpy as np, packfatigue as pf
>>> x = np.random.default_rng(1).standard_normal(10_000)
>>> c = pf.cycle_ranges(x, repeats=1000)
>>> [c.pseudo_damage(beta=b) == pf.pseudo_damage(x, beta=b, repeats=1000) for b in (3.0, 5.0, 7.5)]
[True, True, True]
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .._validate import as_signal, choice
from .rainflow import (
    MEASURES,
    TINY,
    Measure,
    Residue,
    check_beta,
    check_damage,
    check_hysteresis,
    check_repeats,
)

__all__ = ["CycleRanges", "cycle_ranges"]


class CycleRanges:
    """The cycles of a load (one signal or each channel), kept by range.

    Made by `cycle_ranges`; `pseudo_damage` gives the damage for any
    ``beta`` and ``measure`` without counting again.
    """

    def __init__(self, x: np.ndarray, residue: str, hysteresis: float, repeats: int):
        self._one = x.ndim == 1
        self._core = _core.CycleRanges(np.atleast_2d(x), residue, hysteresis, repeats)
        self.repeats = repeats
        self.residue = residue
        #: per channel, the largest cycle range (one signal) or the signal's
        #: range (2-D): what `pseudo_damage` names when a damage overflows
        self.max_range = (self._core.max_range() if self._one or not x.shape[1]
                          else np.ptp(x, axis=1))

    def __len__(self) -> int:
        """Cycles and half cycles kept (all channels)."""
        return len(self._core)

    def pseudo_damage(self, *, beta: float = 5.0, measure: Measure = "range") -> Any:
        """``sum_i n_i S_i**beta`` of the kept cycles: `pseudo_damage` of the
        same load, residue and repeats, to the bit (a float for one signal,
        one value per channel for a 2-D load). A damage that does not fit a
        float64 is refused with `DamageOverflowError`, as there."""
        b = check_beta(beta)
        out = self._checked(b, measure, lambda scale: self._core.damage(b, scale))
        return float(out[0]) if self._one else out

    def pseudo_damage_each(self, betas: npt.ArrayLike, *, measure: Measure = "range") -> np.ndarray:
        """Channel ``i``'s pseudo-damage at its own exponent ``betas[i]``:
        `pseudo_damage` of that channel at that beta, to the bit (one pass
        for every channel, as a search over beta per channel needs).
        Refused as there: a damage that does not fit a float64."""
        b = np.array([check_beta(v) for v in np.atleast_1d(np.asarray(betas, dtype=np.float64))])
        n = len(self.max_range)
        if b.size != n:
            raise ValueError(f"{b.size} exponents for {n} channels; give one per channel")
        return self._checked(b, measure, lambda scale: self._core.damage_each(b, scale))

    def _checked(self, b: Any, measure: str, damage: Any) -> np.ndarray:
        """The channels' damages ``damage(scale)`` (scale 1 for ranges) at
        the exponent(s) ``b`` in ``measure``, refused where one does not fit
        a float64: what `pseudo_damage` and `pseudo_damage_each` share."""
        measure = choice(measure, "measure", MEASURES)
        out = damage(1.0)
        if measure == "amplitude":  # the amplitudes themselves: S / 2 may fit where S**beta does not
            scale = 2.0**-b
            with np.errstate(invalid="ignore", over="ignore"):  # inf * 0: redone below
                out = out * scale
            redo = ~np.isfinite(out) | (scale < TINY)
            if redo.any():
                out = np.where(redo, damage(0.5), out)
        if not np.isfinite(out).all():
            bs = np.broadcast_to(b, out.shape)
            for c in np.flatnonzero(~np.isfinite(out)):
                check_damage(out[c], self.max_range[c], float(bs[c]), measure=measure,  # type: ignore[arg-type]
                             repeats=self.repeats, channel=None if self._one else int(c))
        return out


def cycle_ranges(
    x: npt.ArrayLike,
    *,
    residue: Residue = "half",
    repeats: int = 1,
    hysteresis: float = 0.0,
) -> CycleRanges:
    """Count a load once and keep its cycles by range.

    Parameters
    ----------
    x : array_like, shape ``(n_samples,)`` or ``(n_channels, n_samples)``
        The load history, any units.
    residue : {"half", "discard", "full"}, default "half"
        Residue convention (see `rainflow`).
    repeats : int, default 1
        The history repeated end to end, counted exactly as `pseudo_damage`
        counts it.
    hysteresis : float, default 0.0
        Reversals smaller than this (signal units) are ignored.

    Returns
    -------
    CycleRanges
        ``.pseudo_damage(beta=..., measure=...)`` for any exponent.

    See Also
    --------
    pseudo_damage
        One exponent, without keeping the cycles.

    Examples
    --------
    >>> import packfatigue as pf
    >>> c = pf.cycle_ranges([0.0, 2.0, 0.0])  # two half cycles of range 2
    >>> c.pseudo_damage(beta=2), c.pseudo_damage(beta=3), c.pseudo_damage(beta=2, measure="amplitude")
    (4.0, 8.0, 1.0)
    """
    n = check_repeats(repeats)
    h = check_hysteresis(hysteresis)
    a = as_signal(x)
    return CycleRanges(a, residue, h, n)
