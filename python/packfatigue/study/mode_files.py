"""Modes from Nastran in a study: ``[structure] battery_modes`` and
``vehicle_modes`` name SOL 103 result files (`packfatigue.modes_from_nastran`)
whose modes the shaker and the vehicle then take in place of modes computed
from a beam model. The deck (``battery``, ``vehicle``: a bulk-data file or
``"example"``) still gives the grids' coordinates, in ``battery_units`` /
``vehicle_units`` like the result file; the study's nodes (measuring
nodes, attachment points, hardpoints) must be grids of the result file.

>>> import packfatigue as pf
>>> from packfatigue.modes.nastran_results import write_punch
>>> from packfatigue.study.mode_files import load
>>> _ = write_punch(pf.modes(pf.structure.example_battery(), f_max_hz=100.0), "pack.pch")
>>> modes, geometry = load({"battery": "example", "battery_modes": "pack.pch",
...                         "battery_units": "si"}, "battery")
>>> modes.method, int(modes.is_rigid.sum()), geometry.n_nodes, "shaker_side" in geometry.groups
('nastran', 6, 152, True)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..modes.nastran_results import RIGID_HZ, modes_from_nastran
from ..modes.solve import Modes
from ..simulate.vehicle import CORNERS, default_vehicle
from ..structure import Model, example_battery

__all__ = ["MODE_KEYS", "MODE_SUFFIXES", "ModeFileError", "mode_file_problems", "load", "hardpoints"]

#: The structure keys that name a result file, and the deck key each goes with.
MODE_KEYS = {"vehicle_modes": "vehicle", "battery_modes": "battery"}

#: Suffixes of a result file (`packfatigue.modes_from_nastran`).
MODE_SUFFIXES = (".pch", ".op2")


class ModeFileError(ValueError):
    """A result file of ``[structure]`` that cannot be used (the message names the key)."""


def mode_file_problems(st: dict[str, Any], source: Path | None) -> list[tuple[str, str]]:
    """The configuration check of the mode keys of ``[structure]`` ``st``:
    each path resolved (in place, relative to the study file), its suffix
    and that it exists; (key, problem) pairs."""
    out = []
    for key in MODE_KEYS:
        v = st.get(key)
        if not isinstance(v, str):
            continue
        p = Path(v).expanduser()
        if not p.is_absolute() and source is not None:
            p = source.parent / p
        if p.suffix.lower() not in MODE_SUFFIXES:
            out.append((key, f"{v!r} is not a SOL 103 result file: give a punch file (.pch) or an "
                             "OP2 (.op2, read through pyNastran where it works)"))
        elif not p.is_file():
            out.append((key, f"no result file at {p}; give the path of a .pch or .op2 file "
                             "(relative to the study file)"))
        st[key] = str(p)
    return out


def load(st: dict[str, Any], what: str) -> tuple[Modes, Model]:
    """The modes of ``[structure] <what>_modes`` (``what``: ``"battery"`` or
    ``"vehicle"``), with the deck ``<what>`` giving the coordinates, and the
    geometry the study checks its nodes against: a `Model` of the file's
    grids (no elements), with the example's node groups for ``"example"``.

    Raises
    ------
    ModeFileError
        The file cannot be read, its grids are not in the deck, or it does
        not hold the 6 rigid-body modes of a free-free structure.
    """
    key = f"{what}_modes"
    path = Path(st[key])
    deck: Any = st[what]
    if deck == "example":
        deck = example_battery() if what == "battery" else default_vehicle().model
    try:
        modes = modes_from_nastran(path, deck=deck, units=st.get(f"{what}_units", "si"))
    except (ValueError, ImportError) as exc:
        raise ModeFileError(f"[structure] key {key!r}: {exc}") from None
    n_rigid = int(modes.is_rigid.sum())
    if n_rigid != 6:
        use = "shaker" if what == "battery" else "vehicle"
        raise ModeFileError(
            f"[structure] key {key!r}: {path.name} holds {n_rigid} rigid-body modes (below "
            f"{RIGID_HZ:g} Hz); the {use} takes the free-free modes with all 6: run SOL 103 without "
            "constraints and with EIGRL V1 blank (or below 0)")
    geometry = Model(name=f"{what} modes file {path.name}")
    for n, xyz in zip(modes.node_ids, modes.coordinates):
        geometry.add_node(int(n), *(float(v) for v in xyz))
    if isinstance(deck, Model):
        geometry.groups.update(deck.groups)
    return modes, geometry


def hardpoints(st: dict[str, Any]) -> list[Any] | None:
    """The vehicle's hardpoints: ``[structure] hardpoints``, or with
    ``vehicle_modes`` on the example the example's ``hardpoint_*`` groups."""
    if st.get("hardpoints") is None and st.get("vehicle_modes") and st["vehicle"] == "example":
        return [f"hardpoint_{c}" for c in CORNERS]
    return st.get("hardpoints")
