"""Nastran's library cross-sections (PBARL, PBEAML): area, second moments
and torsion constant from the dimensions, for the types whose conventions
are unambiguous. DIM1 runs along the element's y axis, DIM2 along z;
``I1`` (Nastran's plane-1 moment, packfatigue's ``iz``) is the integral of
y^2, ``I2`` (``iy``) of z^2.

* ``ROD`` (DIM1 = r): A = pi r^2, I1 = I2 = pi r^4 / 4, J = pi r^4 / 2.
* ``TUBE`` (DIM1 = outer r, DIM2 = inner r): the difference of two rods.
* ``BAR`` (DIM1 = b along y, DIM2 = h along z): A = b h, I1 = h b^3 / 12,
  I2 = b h^3 / 12, J = a c^3 (1/3 - 0.21 (c/a) (1 - (c/a)^4 / 12)) with
  a = max(b, h), c = min(b, h) (Roark's approximation, within 4 %).
* ``BOX`` with one wall thickness (DIM1 = b, DIM2 = h, DIM3 = DIM4 = t):
  the hollow rectangle, J = 2 t (b - t)^2 (h - t)^2 / (b + h - 2 t)
  (Bredt, thin wall).

Other types (I, CHAN, T, L, H, HAT, ...) are refused by name.

>>> from packfatigue.structure.library_sections import library_section
>>> a, i1, i2, j = library_section("BAR", [0.02, 0.01])
>>> round(a, 9), round(i1 / i2, 6)
(0.0002, 4.0)
"""

from __future__ import annotations

import math

__all__ = ["library_section", "LIBRARY_TYPES"]

#: The types read, with their number of dimensions.
LIBRARY_TYPES: dict[str, int] = {"ROD": 1, "TUBE": 2, "BAR": 2, "BOX": 4}


def library_section(kind: str, dims: list[float]) -> tuple[float, float, float, float]:
    """``(A, I1, I2, J)`` of a library section [file units]."""
    kind = kind.upper()
    if kind not in LIBRARY_TYPES:
        raise ValueError(f"section type {kind!r} is not read (only {', '.join(LIBRARY_TYPES)}); "
                         "give the section as a PBAR/PBEAM with A, I1, I2 and J")
    n = LIBRARY_TYPES[kind]
    if len(dims) < n:
        raise ValueError(f"a {kind} section needs {n} dimensions, got {len(dims)}")
    d = [float(v) for v in dims[:n]]
    if not all(math.isfinite(v) and v > 0 for v in d):
        raise ValueError(f"the {kind} dimensions must be > 0, got {d}")
    if kind == "ROD":
        r = d[0]
        i = math.pi * r**4 / 4
        return math.pi * r**2, i, i, 2 * i
    if kind == "TUBE":
        ro, ri = d
        if ri >= ro:
            raise ValueError(f"TUBE: the inner radius {ri} must be below the outer radius {ro}")
        i = math.pi * (ro**4 - ri**4) / 4
        return math.pi * (ro**2 - ri**2), i, i, 2 * i
    if kind == "BAR":
        b, h = d
        a_, c_ = max(b, h), min(b, h)
        q = c_ / a_
        j = a_ * c_**3 * (1.0 / 3.0 - 0.21 * q * (1 - q**4 / 12))
        return b * h, h * b**3 / 12, b * h**3 / 12, j
    b, h, t1, t2 = d
    if not math.isclose(t1, t2, rel_tol=1e-9):
        raise ValueError(f"BOX with two wall thicknesses ({t1}, {t2}) is not read (which wall each "
                         "is differs between codes); give it as a PBAR/PBEAM")
    t = t1
    if 2 * t >= min(b, h):
        raise ValueError(f"BOX: the wall thickness {t} leaves no hole in {b} x {h}")
    bi, hi = b - 2 * t, h - 2 * t
    area = b * h - bi * hi
    i1 = (h * b**3 - hi * bi**3) / 12
    i2 = (b * h**3 - bi * hi**3) / 12
    j = 2 * t * (b - t) ** 2 * (h - t) ** 2 / (b + h - 2 * t)
    return area, i1, i2, j
