"""SOL 103 modes from an OP2 file, through pyNastran: the optional path of
`packfatigue.modes_from_nastran`. pyNastran is not a dependency of
packfatigue, and pyNastran 1.4 does not import with numpy 2 (it calls the
removed ``np.in1d``); without a working ``import pyNastran.op2.op2`` an
OP2 is refused with an ``ImportError`` that says to export a punch file.

>>> from packfatigue.modes.nastran_op2 import pynastran_problem
>>> problem = pynastran_problem()   # None where pyNastran imports
>>> problem is None or "pyNastran.op2.op2" in problem
True
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["pynastran_problem", "read_op2_modes"]


def pynastran_problem() -> str | None:
    """Why ``import pyNastran.op2.op2`` fails here, or None when it works."""
    try:
        import pyNastran.op2.op2  # noqa: F401
    except Exception as exc:  # ImportError, or pyNastran 1.4 under numpy 2: no np.in1d
        return (f"`import pyNastran.op2.op2` fails with numpy {np.__version__} "
                f"({type(exc).__name__}: {exc})")
    return None


def read_op2_modes(path: Path, subcase: int | None, geometry: bool) -> tuple[Any, ...]:
    """The real eigenvectors of an OP2 in its own units: mode numbers,
    eigenvalues, grid IDs, shapes ``(6 n, m)`` (grid points only), the
    grids' basic coordinates (``geometry`` and the file has them, else
    None) and the generalised masses (None when the file has no LAMA
    table).

    Raises
    ------
    ImportError
        pyNastran cannot be imported.
    ValueError
        No eigenvectors, complex modes, an ambiguous subcase, grids with a
        CD system when the coordinates come from the file.
    """
    problem = pynastran_problem()
    if problem is not None:
        raise ImportError(
            f"{path.name}: reading an OP2 file needs pyNastran importable with this numpy, and "
            f"{problem}. Export the modes as a punch file instead (DISP(PUNCH) = ALL in the "
            "SOL 103 case control) and read the .pch")
    from pyNastran.op2.op2 import read_op2

    op2 = read_op2(str(path), load_geometry=geometry, debug=None)
    vectors = dict(getattr(op2, "eigenvectors", {}) or {})
    if not vectors:
        raise ValueError(f"{path}: no eigenvectors: SOL 103 writes them to the OP2 with "
                         "DISP = ALL and PARAM,POST,-1 (or -2)")
    keys = list(vectors)
    if subcase is None:
        if len(keys) > 1:
            raise ValueError(f"{path}: eigenvectors of subcases {keys}; choose one with subcase=")
        key = keys[0]
    elif subcase in vectors:
        key = subcase
    else:
        raise ValueError(f"{path}: no subcase {subcase}; the file has {keys}")
    vec = vectors[key]
    if getattr(vec, "is_complex", False):
        raise ValueError(f"{path}: complex modes are not read; packfatigue takes real normal modes")
    data = np.asarray(vec.data, dtype=float)              # (modes, points, 6)
    ng = np.asarray(vec.node_gridtype)
    grid = ng[:, 1] == 1                                   # 1: GRID; scalar and extra points dropped
    ids = ng[grid, 0].astype(np.int64)
    data = data[:, grid, :]
    numbers = np.asarray(vec.modes, dtype=np.int64)
    lam = np.asarray(vec.eigns, dtype=float)
    shapes = np.ascontiguousarray(data.reshape(data.shape[0], -1).T)
    gm = None
    for table in (getattr(op2, "eigenvalues", {}) or {}).values():
        mode = np.asarray(getattr(table, "mode", []), dtype=np.int64)
        if mode.size and set(numbers.tolist()) <= set(mode.tolist()):
            pos = {int(k): i for i, k in enumerate(mode)}
            gm = np.asarray(table.generalized_mass, dtype=float)[[pos[int(n)] for n in numbers]]
            break
    xyz = None
    nodes = getattr(op2, "nodes", None) or {}
    if geometry and all(int(n) in nodes for n in ids):
        cd = sorted({int(nodes[int(n)].cd) for n in ids} - {0})
        if cd:
            raise ValueError(f"{path}: grids with output coordinate systems CD {cd[:5]}: give the "
                             "deck (deck=), whose coordinate systems turn the shapes into basic axes")
        xyz = np.array([nodes[int(n)].get_position() for n in ids], dtype=float)
    return numbers, lam, ids, shapes, xyz, gm
