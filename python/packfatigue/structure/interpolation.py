"""Nastran's RBE3 as multipoint constraints: the reference point moves as
the rigid body that best fits, in weighted least squares, the motion of the
independent points.

With ``r_i`` the position of independent point ``i`` relative to the
reference point, ``s_ic`` the row of its component ``c`` in the rigid-body
motion ``u_i = t + theta x r_i`` of the reference's six DOFs ``(t,
theta)``, and ``w_i`` its weight, the reference's motion is

    u_ref = (S^T W S)^-1 S^T W u_ind

so each reference component is a linear combination of the independent
components: the terms returned here, which the core eliminates as it does a
rigid link's dependent DOFs. The independent components are translations
(1, 2, 3); a reference component the points do not determine (rotation
about the line through collinear points) is refused.

>>> from packfatigue.structure.interpolation import rbe3_terms
>>> xyz = {1: (0.0, 0.0, 0.0), 2: (-1.0, 0.0, 0.0), 3: (1.0, 0.0, 0.0)}
>>> terms = rbe3_terms(7, 1, "3", ((1.0, "123", (2, 3)),), xyz)
>>> [(n, c, round(v, 12)) for n, c, v in terms[0][1]]
[(2, 3, 0.5), (3, 3, 0.5)]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["rbe3_terms"]


def _row(r: np.ndarray, c: int) -> np.ndarray:
    """Component ``c`` (1-3) of a point at ``r`` under unit motions
    (tx, ty, tz, rx, ry, rz) of the reference."""
    return {1: np.array([1.0, 0, 0, 0, r[2], -r[1]]),
            2: np.array([0, 1.0, 0, -r[2], 0, r[0]]),
            3: np.array([0, 0, 1.0, r[1], -r[0], 0])}[c]


def rbe3_terms(eid: int, reference: int, refc: str, groups: Sequence[tuple[float, str, Sequence[int]]],
               xyz: Mapping[int, Any]) -> list[tuple[int, list[tuple[int, int, float]]]]:
    """Per reference component in ``refc``: its terms (node, component,
    coefficient) on the independent points' components."""
    comps = sorted({int(c) for c in str(refc)})
    if not comps or any(c not in range(1, 7) for c in comps):
        raise ValueError(f"RBE3 {eid}: REFC must be components 1-6, got {refc!r}")
    x0 = np.asarray(xyz[reference], dtype=float)
    rows, weights, dofs = [], [], []
    for w, cs, nodes in groups:
        if not (np.isfinite(w) and w > 0):
            raise ValueError(f"RBE3 {eid}: the weights must be > 0, got {w}")
        cc = sorted({int(c) for c in str(cs)})
        if not cc or any(c not in (1, 2, 3) for c in cc):
            raise ValueError(f"RBE3 {eid}: independent components {cs!r} are not read; give "
                             "translations (1, 2, 3) only")
        for n in nodes:
            if int(n) == int(reference):
                raise ValueError(f"RBE3 {eid}: the reference node {reference} is also independent")
            r = np.asarray(xyz[n], dtype=float) - x0
            for c in cc:
                rows.append(_row(r, c))
                weights.append(w)
                dofs.append((int(n), c))
    if not rows:
        raise ValueError(f"RBE3 {eid}: no independent points")
    s = np.array(rows)
    wt = np.array(weights)
    a = s.T @ (wt[:, None] * s)
    scale = float(np.abs(a).max()) or 1.0
    vals, vecs = np.linalg.eigh(a / scale)
    keep = vals > 1e-10 * vals.max()
    pinv = (vecs[:, keep] / vals[keep]) @ vecs[:, keep].T / scale
    coef = pinv @ (s.T * wt[None, :])  # (6, m)
    out = []
    null = vecs[:, ~keep]
    names = ("x", "y", "z", "rotation about x", "rotation about y", "rotation about z")
    for c in comps:
        e = np.zeros(6)
        e[c - 1] = 1.0
        if null.size and np.abs(null.T @ e).max() > 1e-8:
            raise ValueError(f"RBE3 {eid}: the independent points do not determine the "
                             f"{names[c - 1]} of reference node {reference} (component {c}); "
                             "leave it out of REFC or add points off the line")
        out.append((c, [(n, k, float(v)) for (n, k), v in zip(dofs, coef[c - 1]) if v != 0.0]))
    return out
