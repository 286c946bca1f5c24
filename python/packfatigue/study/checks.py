"""Checks of the ``check`` stage that need more than one key: the modal
damping, a shaker test's high-pass against the band of each profile it
runs, the levels no shaker can reach, and measured values whose
pseudo-damage cannot be a float64. Each check returns ``(key, message)``
pairs; `packfatigue.study.prepare` puts the file and line in front.

The shaker bounds are deliberately far beyond any real test, so that they
catch a wrong unit or a mistyped level, never a hard test:

* `MAX_RMS_G`: 100 g RMS. A random drive's peaks reach three times its RMS
  and more; electrodynamic shakers are rated at around 100 g sine peak on
  the bare table (less with a pack on it), so 100 g RMS (300 g peaks) is
  beyond any of them. Battery-pack profiles are of the order of 1 to 2 g RMS
  (the built-in ``iso12405-1-like``: 1.32 g).
* `MAX_STROKE_M`: 1 m peak to peak (six RMS of the table displacement, the
  3-sigma peaks either way). Electrodynamic shakers stroke some 25 to
  100 mm peak to peak, long-stroke hydraulic tables a few hundred mm; the
  ``iso12405-1-like`` profile needs 13 mm.

>>> from packfatigue import standards
>>> from packfatigue.study.checks import displacement_rms_m, profile_problems
>>> p = standards.profile("iso12405-1-like")
>>> round(displacement_rms_m(p) * 1e3, 2)   # [mm]
2.21
>>> profile_problems({"name": "iso", "highpass_hz": 5.0}, 0, [p])
[]
>>> profile_problems({"name": "iso", "highpass_hz": 8.0}, 0, [p])[0][0]
'highpass_hz'
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..fatigue.rainflow import TINY
from ..units import G

__all__ = ["MAX_RMS_G", "MAX_STROKE_M", "displacement_rms_m", "modes_problems", "tailoring_problems",
           "profile_problems", "measured_damage_problems"]

#: The highest RMS acceleration a shaker profile may have [g] (see above).
MAX_RMS_G = 100.0

#: The largest table stroke a shaker profile may need, peak to peak [m],
#: taken as six RMS of the table displacement (see above).
MAX_STROKE_M = 1.0


def displacement_rms_m(profile: Any) -> float:
    """RMS table displacement [m] of an acceleration PSD profile (in g^2/Hz
    or (m/s^2)^2/Hz): the exact integral of ``PSD / (2 pi f)^4`` over its
    band, the profile being a power law between breakpoints."""
    f = np.asarray(profile.freq_hz, dtype=np.float64)
    k = G**2 if profile.unit == "g^2/Hz" else 1.0
    p = np.asarray(profile.psd, dtype=np.float64) * k / (2.0 * np.pi) ** 4
    total = 0.0
    for f1, f2, p1, p2 in zip(f[:-1], f[1:], p[:-1], p[1:]):
        b = np.log(p2 / p1) / np.log(f2 / f1)  # PSD = p1 (f / f1)^b, times f^-4
        e = b - 3.0
        if abs(e) < 1e-12:
            total += p1 * f1**-b * np.log(f2 / f1)
        else:
            total += p1 * f1**-b * (f2**e - f1**e) / e
    return float(np.sqrt(total))


def modes_problems(modes: dict[str, Any]) -> list[tuple[str, str]]:
    """``[modes]``: a modal damping ratio of 1 or more (critical damping: no
    resonance, and not the modal superposition the simulations step)."""
    z = modes.get("damping_ratio")
    if z is not None and z >= 1.0:
        return [("damping_ratio", f"[modes] key 'damping_ratio': {z:g} is critical damping or "
                 "more (no mode would resonate); give the ratio of critical damping, below 1: "
                 "about 0.01 to 0.05 for bolted structures (0.01 = 1 %; not a percentage)")]
    return []


def tailoring_problems(tailoring: dict[str, Any], fs_hz: float) -> list[tuple[str, str]]:
    """``[tailoring]``: the natural frequencies in order and below the
    Nyquist frequency of the simulations (an oscillator above it cannot be
    seen in the sampled responses)."""
    lo, hi = tailoring.get("f0_min_hz"), tailoring.get("f0_max_hz")
    if lo is None or hi is None:
        return []
    if lo >= hi:
        return [("f0_min_hz", f"[tailoring] key 'f0_min_hz': {lo:g} Hz is not below f0_max_hz = "
                 f"{hi:g} Hz; give f0_min_hz < f0_max_hz")]
    if hi >= fs_hz / 2:
        return [("f0_max_hz", f"[tailoring] key 'f0_max_hz': {hi:g} Hz is not below fs_hz / 2 = "
                 f"{fs_hz / 2:g} Hz of the simulations; give f0_max_hz below {fs_hz / 2:g} Hz, or "
                 "raise [simulation] fs_hz")]
    return []


def profile_problems(sh: dict[str, Any], i: int, profiles: list[Any]) -> list[tuple[str, str]]:
    """A simulated ``[[shakers]]`` test: ``highpass_hz`` above the lowest
    breakpoint of a profile it runs (the table would not run the band below
    it), and levels beyond `MAX_RMS_G` or `MAX_STROKE_M`."""
    head = f"[[shakers]] #{i + 1} ({sh.get('name')})"
    out: list[tuple[str, str]] = []
    hp = sh.get("highpass_hz")
    for p in profiles:
        band = f"{p.f_min_hz:g} to {p.f_max_hz:g} Hz"
        if hp is not None and hp > p.f_min_hz:
            cut = "the whole band" if hp >= p.f_max_hz else f"its band from {p.f_min_hz:g} to " \
                f"{hp:g} Hz"
            out.append(("highpass_hz", f"{head} key 'highpass_hz': {hp:g} Hz is above the "
                        f"lowest breakpoint of profile {p.name!r} ({band}); the table would not "
                        f"run {cut}: give highpass_hz <= {p.f_min_hz:g} Hz (the high-pass only "
                        "keeps the table from drifting), or a profile that starts higher"))
        rms_g = p.to_unit("g^2/Hz").rms()
        if rms_g > MAX_RMS_G:
            out.append(("profile", f"{head} key 'profile': profile {p.name!r} has an RMS of "
                        f"{rms_g:.4g} g, beyond any shaker (bound: {MAX_RMS_G:g} g RMS, "
                        "docs/study.md); check its levels and its unit (a '# unit:' line, "
                        "g^2/Hz unless it says (m/s^2)^2/Hz)"))
        stroke = 6.0 * displacement_rms_m(p)
        if stroke > MAX_STROKE_M:
            out.append(("profile", f"{head} key 'profile': profile {p.name!r} needs a table "
                        f"stroke of {stroke:.3g} m peak to peak (six RMS of the displacement, "
                        f"from {p.f_min_hz:g} Hz), beyond any shaker table (bound: "
                        f"{MAX_STROKE_M:g} m, docs/study.md); check its levels at the low "
                        "frequencies and its unit"))
    return out


def measured_damage_problems(acc_m_per_s2: np.ndarray, damage: dict[str, Any],
                             names: list[str]) -> list[tuple[str, str]]:
    """Measured accelerations whose pseudo-damage overflows a float64 (or,
    for a channel that is not constant, underflows to 0) with the study's
    ``[damage]`` keys: the largest cycle alone, a half cycle from the lowest
    to the highest value, has ``S**beta`` beyond the largest float."""
    beta = float(damage["beta"])
    k = (1.0 / G if damage["unit"] == "g" else 1.0) * (
        0.5 if damage["measure"] == "amplitude" else 1.0)
    s = (np.max(acc_m_per_s2, axis=1) - np.min(acc_m_per_s2, axis=1)) * k
    out: list[tuple[str, str]] = []
    with np.errstate(divide="ignore"):
        log_d = beta * np.log10(s) + np.log10(0.5)
    for c in np.flatnonzero(log_d > np.log10(np.finfo(np.float64).max)):
        out.append(("measured", f"channel {names[c]}: a cycle {damage['measure']} of "
                    f"{s[c]:.3g} {damage['unit']} gives a pseudo-damage of 1e{log_d[c]:+.0f} "
                    f"with beta = {beta:g}, beyond the largest float (1.8e+308): check the "
                    "file's values and unit = \"g\" or \"m/s^2\", or give a smaller [damage] "
                    "beta"))
    for c in np.flatnonzero((s > 0) & (log_d + np.log10(2.0) < np.log10(TINY))):
        out.append(("measured", f"channel {names[c]}: a cycle {damage['measure']} of at most "
                    f"{s[c]:.3g} {damage['unit']} gives a pseudo-damage of 1e{log_d[c]:+.0f} "
                    f"with beta = {beta:g}, below the smallest float (2.2e-308): check the "
                    "file's values and unit, or give a smaller [damage] beta"))
    return out
