"""Simulation, the fourth stage of the method: the exact LTI integrator
(general state space and uncoupled modes), the sample-rate rule, the shaker
test (the pack on the table) and the full vehicle (flexible body on four
corners over a road), each returning a `SimulationResult`.
See ``docs/simulation.md``.

>>> import numpy as np, packfatigue as pf
>>> res = pf.simulate_lti([[-1.0]], [[1.0]], [[1.0]], None, np.ones(1000), fs_hz=100.0)
>>> round(float(res.outputs[0, -1]), 4)  # the step response of 1 / (s + 1) after 10 s
1.0
"""

from __future__ import annotations

from . import shaker, vehicle
from .fixture import Fixture
from .integrate import LtiIntegrator, LtiResponse, simulate_lti
from .modal import ModalResponse, simulate_modal
from .rates import (
    DEFAULT_DAMPING,
    SampleRateWarning,
    check_sample_rate,
    choose_sample_rate,
    modal_damping,
)
from .result import SimulationResult
from .wheels import WheelInputs, wheel_inputs

__all__ = [
    "DEFAULT_DAMPING",
    "Fixture",
    "LtiIntegrator",
    "LtiResponse",
    "ModalResponse",
    "SampleRateWarning",
    "SimulationResult",
    "WheelInputs",
    "check_sample_rate",
    "choose_sample_rate",
    "modal_damping",
    "shaker",
    "simulate_lti",
    "simulate_modal",
    "vehicle",
    "wheel_inputs",
]
