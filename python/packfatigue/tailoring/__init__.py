"""Beyond the verdict: fatigue damage spectra and extreme response spectra
(Lalanne's mission synthesis), from time signals and from PSDs
(``docs/tailoring.md``).

>>> import packfatigue as pf
>>> p = pf.PsdProfile([10.0, 100.0], [0.01, 0.01])
>>> float(pf.fds_from_psd(p, 60.0, f0_hz=[50.0])[0]) > 0
True
"""

from __future__ import annotations

from .fds import FdsStream, ers, ers_from_psd, fds, fds_ers, fds_from_psd, oscillator_response
from .mission import EquivalentPsd, equivalent_psd, mission_ers, mission_fds, shaker_fds

__all__ = ["fds", "ers", "fds_ers", "FdsStream", "fds_from_psd", "ers_from_psd", "oscillator_response", "mission_fds",
           "mission_ers", "shaker_fds", "equivalent_psd", "EquivalentPsd"]
