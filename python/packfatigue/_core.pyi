# Type stubs of the compiled module packfatigue._core (checked with mypy.stubtest).
# The public, documented API is in packfatigue/__init__.py; these are private.
from typing import Any
from typing import final as _final_rf

import numpy as np
import numpy.typing as npt

__version__: str

def _panic_for_test() -> None: ...

# the copy of the SIMD kernels that runs ("portable", "avx2", "avx512"),
# and every copy this CPU runs
def simd() -> str: ...
def simd_available() -> list[str]: ...

# rainflow / pseudo-damage
def rainflow_cycles(
    x: npt.NDArray[np.float64], residue: str, hysteresis: float
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.float64],
]: ...
def pseudo_damage_1d(
    x: npt.NDArray[np.float64], beta: float, residue: str, hysteresis: float, repeats: int,
    threads: int = 1,
) -> dict[str, float]: ...
def pseudo_damage_2d(
    x: npt.NDArray[np.float64], beta: float, residue: str, hysteresis: float, repeats: int,
    threads: int = 0,
) -> npt.NDArray[np.float64]: ...
def rainflow_matrix(
    x: npt.NDArray[np.float64],
    kind: str,
    edges_a: npt.NDArray[np.float64],
    edges_b: npt.NDArray[np.float64],
    residue: str,
    hysteresis: float,
    repeats: int,
) -> tuple[npt.NDArray[np.float64], float]: ...
def finite_min_max(x: npt.NDArray[np.float64]) -> tuple[float, float]: ...
def fds_ers(
    a: npt.NDArray[np.float64],
    fs_hz: float,
    f0_hz: npt.NDArray[np.float64],
    zeta: float,
    beta: float,
    residue: str,
    repeats: int,
    periodic: bool,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

@_final_rf
class FdsStream:
    def __new__(
        cls,
        fs_hz: float,
        f0_hz: npt.NDArray[np.float64],
        zeta: float,
        beta: float,
        residue: str,
        repeats: int,
    ) -> FdsStream: ...
    def push(self, a: npt.NDArray[np.float64]) -> None: ...
    @property
    def samples(self) -> int: ...
    def finish(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

@_final_rf
class CycleRanges:
    def __new__(
        cls, x: npt.NDArray[np.float64], residue: str, hysteresis: float, repeats: int
    ) -> CycleRanges: ...
    def damage(self, beta: float, scale: float) -> npt.NDArray[np.float64]: ...
    def damage_each(
        self, betas: npt.NDArray[np.float64], scale: float
    ) -> npt.NDArray[np.float64]: ...
    def max_range(self) -> npt.NDArray[np.float64]: ...
    def __len__(self) -> int: ...

@_final_rf
class RainflowCounter:
    def __new__(
        cls,
        beta: float,
        hysteresis: float,
        keep_cycles: bool,
        matrix_kind: str | None = None,
        edges_a: npt.NDArray[np.float64] | None = None,
        edges_b: npt.NDArray[np.float64] | None = None,
    ) -> RainflowCounter: ...
    def push(self, x: npt.NDArray[np.float64]) -> None: ...
    @property
    def samples(self) -> int: ...
    def finish(self, residue: str) -> None: ...
    def stats(self) -> dict[str, float]: ...
    def cycles(
        self,
    ) -> (
        tuple[
            npt.NDArray[np.float64],
            npt.NDArray[np.float64],
            npt.NDArray[np.int64],
            npt.NDArray[np.int64],
            npt.NDArray[np.float64],
        ]
        | None
    ): ...
    def matrix(self) -> tuple[npt.NDArray[np.float64], float] | None: ...

# structures and modes (fe.rs, modal.rs)
from typing import final

@final
class FeModel:
    @property
    def n_free(self) -> int: ...
    @property
    def rigid_admissible(self) -> int: ...
    def autospc_dofs(self) -> npt.NDArray[np.int64]: ...
    def free_dofs(self) -> npt.NDArray[np.int64]: ...
    def k_csc(
        self,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.int64]]: ...
    def m_csc(
        self,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.int64]]: ...
    def expansion_csr(
        self,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.int64]]: ...
    def rigid_body_mass(self) -> npt.NDArray[np.float64]: ...

# model: {"nodes", "beams", "shells", "solids", "masses", "springs", "rigids",
# "spcs", ...}, each a dict of named arrays (keys: see
# rust/packfatigue-py/src/structure.rs); node references are 0-based indices
def assemble(
    model: dict[str, Any], lumped: bool, autospc: bool = False, k6rot: float = 0.0
) -> FeModel: ...
def fe_modes(
    model: FeModel, n_modes: int | None, lambda_max: float | None, method: str, sigma: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_], str]: ...
def fe_reduce(
    model: FeModel, masters: npt.NDArray[np.int64], n_fixed_modes: int
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
]: ...

# exact LTI integration (first-order hold)
from typing import final as _final

@_final
class LtiIntegrator:
    @staticmethod
    def modal(
        omega: npt.NDArray[np.float64],
        zeta: npt.NDArray[np.float64],
        modal_input: npt.NDArray[np.float64],
        c: npt.NDArray[np.float64],
        d: npt.NDArray[np.float64],
        h: float,
        x0: npt.NDArray[np.float64] | None,
        keep: list[int],
    ) -> LtiIntegrator: ...
    @staticmethod
    def state_space(
        a: npt.NDArray[np.float64],
        b: npt.NDArray[np.float64],
        c: npt.NDArray[np.float64],
        d: npt.NDArray[np.float64],
        h: float,
        method: str,
        max_condition: float,
        x0: npt.NDArray[np.float64] | None,
    ) -> LtiIntegrator: ...
    def push(
        self, u: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def state(self) -> npt.NDArray[np.float64]: ...
    @property
    def method(self) -> str: ...
    @property
    def condition(self) -> float: ...
    @property
    def samples(self) -> int: ...
    @property
    def step(self) -> float: ...
    def eigenvalues(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

# the vehicle with nonlinear corners (tyre contact, end stops)
def dilate(
    z: npt.NDArray[np.float64], d: list[int], lift: npt.NDArray[np.float64], edge: bool
) -> npt.NDArray[np.float64]: ...
def axle_inverse(
    params: list[float], force: npt.NDArray[np.float64], hi: float
) -> npt.NDArray[np.float64]: ...
def single_track(
    v: npt.NDArray[np.float64],
    delta: npt.NDArray[np.float64],
    kappa: npt.NDArray[np.float64],
    ax: npt.NDArray[np.float64],
    phi: npt.NDArray[np.float64],
    h: float,
    vehicle: list[float],
    front: list[float],
    rear: list[float],
    y0: list[float],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

@_final_rf
class NonlinearVehicle:
    def __new__(
        cls,
        a: npt.NDArray[np.float64],
        b_road: npt.NDArray[np.float64],
        b_force: npt.NDArray[np.float64],
        c_out: npt.NDArray[np.float64],
        d_out: npt.NDArray[np.float64],
        c_feedback: npt.NDArray[np.float64],
        keep: list[int],
        corners: npt.NDArray[np.float64],
        h: float,
        substeps: int,
        method: str = "auto",
    ) -> NonlinearVehicle: ...
    def run(
        self, u: npt.NDArray[np.float64], x0: npt.NDArray[np.float64] | None = None
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        int,
    ]: ...
    @property
    def method(self) -> str: ...
    @property
    def condition(self) -> float: ...
