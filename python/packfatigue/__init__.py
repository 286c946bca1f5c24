"""packfatigue: vibration durability of electric-vehicle battery packs.

Is the standard shaker test of a battery pack as damaging as the roads the
car will really drive? packfatigue compares both by rainflow pseudo-damage
for the same usage. The public API is the list below; ``packfatigue._core``
is the private compiled core.

>>> import packfatigue as pf
>>> x = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]  # ASTM E1049-85, X3
>>> float(pf.rainflow(x)["count"].sum())  # the standard's table: 4 cycles in all
4.0
"""

from __future__ import annotations

from . import reference, structure, units
from ._version import __version__
from .excitation import (
    DisplacementDrive,
    PsdProfile,
    displacement_drive,
    drive_blocks,
    roads,
    standards,
    synthesize,
)
from .fatigue import (
    RainflowCounter,
    RainflowMatrix,
    pseudo_damage,
    rainflow,
    rainflow_matrix,
    spectral_damage,
)
from .modes import (
    MAC_GOOD,
    Modes,
    automac,
    frequency_difference,
    mac_matrix,
    modal_participation,
    modes,
    modes_from_nastran,
    near_repeated_groups,
    pair_modes,
    pair_nodes,
    plot_mac,
    subspace_mac,
)
from .signals import read_signal, stats
from .simulate import (
    Fixture,
    LtiIntegrator,
    SampleRateWarning,
    check_sample_rate,
    choose_sample_rate,
    shaker,
    simulate_lti,
    simulate_modal,
    vehicle,
)
from .study import Study, StudyConfigError, StudyResult, repetitions_for_distance
from .sweep import SweepResult, sweep
from .tailoring import ers, ers_from_psd, fds, fds_from_psd

__all__ = [
    "__version__",
    # fatigue
    "rainflow",
    "pseudo_damage",
    "rainflow_matrix",
    "RainflowMatrix",
    "RainflowCounter",
    "spectral_damage",
    # signals
    "read_signal",
    # structures and modes
    "structure",
    "modes",
    "Modes",
    "modal_participation",
    "modes_from_nastran",
    # simulation (exact LTI integrator)
    "simulate_modal",
    "simulate_lti",
    "choose_sample_rate",
    "check_sample_rate",
    "SampleRateWarning",
    "LtiIntegrator",
    # shaker and full-vehicle simulations
    "shaker",
    "Fixture",
    "vehicle",
    # excitation
    "PsdProfile",
    "synthesize",
    "drive_blocks",
    "displacement_drive",
    "DisplacementDrive",
    "standards",
    "stats",
    "roads",
    "units",
    "reference",
    # correlation
    "pair_nodes",
    "mac_matrix",
    "automac",
    "pair_modes",
    "frequency_difference",
    "subspace_mac",
    "near_repeated_groups",
    "plot_mac",
    "MAC_GOOD",
    # the study
    "repetitions_for_distance",
    "Study",
    "StudyResult",
    "StudyConfigError",
    # sweeps and sensitivity (Dask distributed, SALib)
    "sweep",
    "SweepResult",
    # fatigue damage and extreme response spectra
    "fds",
    "ers",
    "fds_from_psd",
    "ers_from_psd",
]
