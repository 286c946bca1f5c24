"""Nastran coordinate systems (CORD1R/1C/1S, CORD2R/2C/2S): where a grid's
coordinates (CP) and its displacement components (CD) point, in basic axes.

A system has an origin ``o`` and axes ``R`` (columns: its unit x, y, z in
basic). A point given in it is ``o + R p(local)``, with ``p`` the point
itself (rectangular), ``(r cos t, r sin t, z)`` (cylindrical, ``t`` in
degrees) or ``(r sin t cos f, r sin t sin f, r cos t)`` (spherical). Its
displacement axes at a point are ``R`` (rectangular) or the local
``(r, t, z)`` / ``(r, t, f)`` unit vectors there.

>>> import numpy as np
>>> from packfatigue.structure.coords import CoordSystem
>>> c = CoordSystem.from_points(5, "R", [0, 0, 0], [0, 0, 1], [0, 1, 0])  # x along basic y
>>> c.to_basic([1.0, 0.0, 0.0]).round(12).tolist()
[0.0, 1.0, 0.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CoordSystem", "BASIC"]


@dataclass(frozen=True)
class CoordSystem:
    """A coordinate system: ``kind`` "R", "C" or "S", origin [m] and axes in basic."""

    cid: int
    kind: str
    origin: np.ndarray
    axes: np.ndarray  # (3, 3), columns x, y, z

    @classmethod
    def from_points(cls, cid: int, kind: str, a, b, c) -> CoordSystem:
        """From its origin ``a``, a point ``b`` on its z axis and a point ``c``
        in its x-z plane, all in basic [m] (the CORD2x definition)."""
        a, b, c = (np.asarray(v, dtype=float) for v in (a, b, c))
        z = b - a
        nz = float(np.linalg.norm(z))
        if nz == 0.0:
            raise ValueError("the point on the z axis is the origin")
        z = z / nz
        y = np.cross(z, c - a)
        ny = float(np.linalg.norm(y))
        if ny <= 1e-12 * max(nz, float(np.linalg.norm(c - a))):
            raise ValueError("the point in the x-z plane lies on the z axis")
        y = y / ny
        x = np.cross(y, z)
        return cls(int(cid), kind, a, np.column_stack([x, y, z]))

    def local_rect(self, p) -> np.ndarray:
        """A point given in this system -> its rectangular local coordinates."""
        p = np.asarray(p, dtype=float)
        if self.kind == "R":
            return p
        if self.kind == "C":
            r, t, z = p[0], math.radians(p[1]), p[2]
            return np.array([r * math.cos(t), r * math.sin(t), z])
        r, t, f = p[0], math.radians(p[1]), math.radians(p[2])
        return np.array([r * math.sin(t) * math.cos(f), r * math.sin(t) * math.sin(f), r * math.cos(t)])

    def to_basic(self, p) -> np.ndarray:
        """A point given in this system, in basic [m]."""
        return self.origin + self.axes @ self.local_rect(p)

    def displacement_axes(self, x_basic) -> np.ndarray:
        """The displacement directions (columns 1, 2, 3) at a point given in
        basic, in basic."""
        if self.kind == "R":
            return self.axes
        q = self.axes.T @ (np.asarray(x_basic, dtype=float) - self.origin)
        rho = math.hypot(q[0], q[1])
        if self.kind == "C":
            if rho == 0.0:
                raise ValueError(f"a grid on the axis of cylindrical system {self.cid} has no radial direction")
            er = np.array([q[0] / rho, q[1] / rho, 0.0])
            et = np.array([-q[1] / rho, q[0] / rho, 0.0])
            return self.axes @ np.column_stack([er, et, [0.0, 0.0, 1.0]])
        r = float(np.linalg.norm(q))
        if rho == 0.0 or r == 0.0:
            raise ValueError(f"a grid on the polar axis of spherical system {self.cid} has no meridian direction")
        er = q / r
        ef = np.array([-q[1] / rho, q[0] / rho, 0.0])
        et = np.cross(ef, er)
        return self.axes @ np.column_stack([er, et, ef])


BASIC = CoordSystem(0, "R", np.zeros(3), np.eye(3))
