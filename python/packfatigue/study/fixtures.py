"""The shaker fixture of each ``[[shakers]]`` test, built and checked at the
``check`` stage (`packfatigue.Fixture`):

* ``fixture = "rigid"`` (default): spherical joints to a rigid table;
* ``fixture = "springs"``: ``fixture_stiffness_n_per_m`` (a number, three
  ``[kx, ky, kz]``, or a CSV file with one row per attachment point:
  ``node, kx_n_per_m, ky_n_per_m, kz_n_per_m`` and optionally
  ``cx_n_s_per_m, cy_n_s_per_m, cz_n_s_per_m``) and
  ``fixture_damping_n_s_per_m`` (a number or three; default 0);
* ``fixture = "model"``: ``fixture_model`` (a Nastran bulk-data file, in
  ``fixture_model_units``, or ``"example"``: a steel bracket under every
  attachment point) and ``fixture_table_nodes`` (its nodes bolted to the
  table: IDs or group names; ``["table"]`` for the example).

>>> import packfatigue as pf
>>> from packfatigue.study.fixtures import build_fixture
>>> battery = pf.structure.example_battery()
>>> fx, problems = build_fixture({"name": "t", "fixture": "springs",
...     "fixture_stiffness_n_per_m": [1e7, 1e7, 5e7]}, 0, battery, [41000101], None)
>>> fx.kind, problems
('springs', [])
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..simulate.fixture import Fixture, per_attachment_dof
from ..structure import example_fixture, read_bdf
from .config import resolve_path

__all__ = ["FIXTURE_KEYS", "build_fixture"]

#: The keys of each fixture kind (beyond ``fixture`` itself).
FIXTURE_KEYS: dict[str, tuple[str, ...]] = {
    "rigid": (),
    "springs": ("fixture_stiffness_n_per_m", "fixture_damping_n_s_per_m"),
    "model": ("fixture_model", "fixture_model_units", "fixture_table_nodes"),
}

_STIFF = ("kx_n_per_m", "ky_n_per_m", "kz_n_per_m")
_DAMP = ("cx_n_s_per_m", "cy_n_s_per_m", "cz_n_s_per_m")


def _constants(value: Any, key: str) -> Any:
    """A number or a list of three numbers, as given in the TOML."""
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool)) or (
        isinstance(value, list) and len(value) == 3
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value))
    if not ok:
        raise ValueError(f"{key} must be a number, three numbers [x, y, z] or (stiffness only) "
                         f"the path of a CSV file; got {value!r}")
    return value


def _per_point_csv(path: Path, attachments: list[int]) -> tuple[np.ndarray, np.ndarray | None]:
    import polars as pl

    if not path.is_file():
        raise ValueError(f"no file at {path}")
    try:
        t = pl.read_csv(path, comment_prefix="#")
    except Exception as exc:  # polars raises several kinds for a bad file
        raise ValueError(f"{path.name} cannot be read as CSV: {exc}") from None
    missing = [c for c in ("node", *_STIFF) if c not in t.columns]
    if missing:
        raise ValueError(f"{path.name} lacks the column(s) {missing}; give node, "
                         + ", ".join(_STIFF) + " [N/m] and optionally " + ", ".join(_DAMP) + " [N s/m]")
    has_c = all(c in t.columns for c in _DAMP)
    rows = {int(n): k for k, n in enumerate(t["node"].to_list())}
    absent = [n for n in attachments if n not in rows]
    if absent:
        raise ValueError(f"{path.name} has no row for attachment point(s) {absent[:5]}; give one row "
                         "per attachment point")
    order = [rows[n] for n in attachments]
    k = t.select(_STIFF).to_numpy().astype(float)[order]
    c = t.select(_DAMP).to_numpy().astype(float)[order] if has_c else None
    return k, c


def build_fixture(sh: dict[str, Any], i: int, battery: Any, attachments: list[int],
                  source: Path | None) -> tuple[Fixture | None, list[str]]:
    """The `Fixture` of ``[[shakers]]`` test ``i`` (None for a measured one),
    and the problems found (each naming the key)."""
    kind = sh.get("fixture", "rigid")
    head = f"[[shakers]] #{i + 1} ({sh.get('name')})"
    wrong = [k for other, keys in FIXTURE_KEYS.items() if other != kind for k in keys
             if k in sh and k not in FIXTURE_KEYS.get(kind, ())]
    problems = [f"{head} key {k!r}: belongs to fixture = "
                f"{next(o for o, ks in FIXTURE_KEYS.items() if k in ks)!r}, but fixture = {kind!r}"
                for k in wrong]
    if "measured" in sh:
        if kind != "rigid":
            problems.append(f"{head} key 'fixture': a measured test brings its accelerations; "
                            "remove the fixture keys")
        return None, problems
    try:
        if kind == "rigid":
            fx = Fixture.rigid()
        elif kind == "springs":
            if "fixture_stiffness_n_per_m" not in sh:
                raise ValueError("fixture = 'springs' needs fixture_stiffness_n_per_m [N/m]")
            kv = sh["fixture_stiffness_n_per_m"]
            cv = _constants(sh.get("fixture_damping_n_s_per_m", 0.0), "fixture_damping_n_s_per_m")
            if isinstance(kv, str):
                k, c_file = _per_point_csv(resolve_path(source, kv), attachments)
                if c_file is not None and "fixture_damping_n_s_per_m" in sh:
                    raise ValueError("the dampers are given twice: in the CSV file and in "
                                     "fixture_damping_n_s_per_m; keep one")
                fx = Fixture.springs(k, c_file if c_file is not None else cv)
            else:
                fx = Fixture.springs(_constants(kv, "fixture_stiffness_n_per_m"), cv)
        elif kind == "model":
            fx = _model_fixture(sh, battery, source)
        else:
            raise ValueError(f"fixture must be 'rigid', 'springs' or 'model'; got {kind!r}")
    except (ValueError, TypeError) as exc:
        return None, [*problems, f"{head}: {exc}"]
    problems += _check_against(fx, battery, attachments, head)
    return fx, problems


def _model_fixture(sh: dict[str, Any], battery: Any, source: Path | None) -> Fixture:
    spec = sh.get("fixture_model")
    if not isinstance(spec, str):
        raise ValueError("fixture = 'model' needs fixture_model: a Nastran bulk-data file or "
                         "\"example\" (a bracket under every attachment point)")
    if spec == "example":
        if battery is None:
            raise ValueError("fixture_model = \"example\" needs the battery model")
        model = example_fixture(battery)
        label = "example brackets"
        table = sh.get("fixture_table_nodes", ["table"])
    else:
        path = resolve_path(source, spec)
        if not path.is_file():
            raise ValueError(f"fixture_model: no Nastran file at {path}")
        model = read_bdf(path, units=sh.get("fixture_model_units", "si"),
                         name=f"fixture model {path.name}")
        label = path.name
        if "fixture_table_nodes" not in sh:
            raise ValueError("fixture_table_nodes is needed: the fixture's node IDs bolted to "
                             "the table")
        table = sh["fixture_table_nodes"]
    nodes: list[int] = []
    for item in table:
        if isinstance(item, str):
            if item not in model.groups:
                raise ValueError(f"fixture_table_nodes: the fixture has no node group {item!r}")
            nodes += [int(n) for n in model.groups[item]]
        else:
            nodes.append(int(item))
    return Fixture.from_model(model, nodes, source=label)


def _check_against(fx: Fixture, battery: Any, attachments: list[int], head: str) -> list[str]:
    """The fixture's constants or nodes against the pack's attachment points."""
    if battery is None or not attachments:
        return []
    try:
        if fx.kind == "springs":
            assert fx.stiffness_n_per_m is not None and fx.damping_n_s_per_m is not None
            per_attachment_dof(fx.stiffness_n_per_m, len(attachments), "fixture_stiffness_n_per_m")
            per_attachment_dof(fx.damping_n_s_per_m, len(attachments), "fixture_damping_n_s_per_m")
        elif fx.kind == "model":
            assert fx.model is not None
            xyz = fx.model.coordinates()
            for n, p in zip(attachments, battery.coordinates(attachments)):
                d = np.linalg.norm(xyz - p, axis=1)
                if d.min() > fx.tolerance_m:
                    raise ValueError(f"no fixture node within {fx.tolerance_m:g} m of attachment "
                                     f"point {n} (nearest {d.min():.3g} m away)")
    except ValueError as exc:
        return [f"{head}: {exc}"]
    return []
