"""The variants of a sweep: parameter sets by method (a full grid, listed
variants, Latin hypercube, Morris trajectories or Sobol' samples drawn by
SALib, seed replicates), each with a key for resuming, grouped by what they
must simulate (variants that differ only in the counting share one
simulation).

>>> from packfatigue.sweep.spec import Parameter, SweepSpec
>>> from packfatigue.sweep.variants import variants
>>> spec = SweepSpec(method="grid", parameters=[Parameter("damage.beta", (3.0, 5.0)),
...                                             Parameter("modes.damping_ratio", (0.01, 0.02))])
>>> [v.params for v in variants(spec)][:2]
[{'damage.beta': 3.0, 'modes.damping_ratio': 0.01}, {'damage.beta': 3.0, 'modes.damping_ratio': 0.02}]
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._version import __version__
from .spec import SweepSpec, counting_only, get_key, set_key, value_like

__all__ = ["Variant", "variants", "salib_problem", "salib_sample", "apply", "group_key", "need"]


@dataclass(frozen=True)
class Variant:
    """One study of the sweep: its number, its parameters (dotted key ->
    value) and a key made of them, the base study, the package version and
    the seed (a finished variant is found again by it)."""

    index: int
    params: dict[str, Any]
    key: str


def need(module: str) -> Any:
    """Import an optional dependency of the sweeps, or say how to install it."""
    import importlib

    from ..study import StudyError

    try:
        return importlib.import_module(module)
    except ImportError:
        raise StudyError(f"sweeps need {module.split('.')[0]}, which is not installed: "
                         "pip install 'packfatigue[sweep]' (Dask distributed and SALib)") from None


def salib_problem(spec: SweepSpec) -> dict[str, Any]:
    """The SALib problem of the ranged parameters."""
    from .spec import DISTRIBUTIONS

    # a parameter of listed values is sampled on [0, 1] and mapped to its list
    problem: dict[str, Any] = {"num_vars": len(spec.parameters), "names": [p.key for p in spec.parameters],
                               "bounds": [list(p.range) if p.range is not None else [0.0, 1.0]
                                          for p in spec.parameters]}
    if any(p.dist != "uniform" for p in spec.parameters):
        problem["dists"] = [DISTRIBUTIONS[p.dist][0] for p in spec.parameters]
        # SALib's triangular takes [low, high, peak as a fraction of the width]
        problem["bounds"] = [b + [0.5] if p.dist == "triangular" else b
                             for b, p in zip(problem["bounds"], spec.parameters)]
    return problem


def _matrix(spec: SweepSpec) -> list[dict[str, Any]]:
    ps = spec.parameters
    if spec.method == "grid":
        return [dict(zip([p.key for p in ps], combo))
                for combo in itertools.product(*(p.grid(spec.levels) for p in ps))]
    if spec.method == "variants":
        n = len(ps[0].values)
        return [{p.key: p.values[i] for p in ps} for i in range(n)]
    if spec.method == "seeds":
        base = spec.study.seed
        return [{"seed": base + i} for i in range(spec.samples)]
    out = []
    for row in salib_sample(spec):
        out.append({p.key: _value(p, float(v)) for p, v in zip(ps, row)})
    return out


def _value(p: Any, v: float) -> Any:
    if p.range is None:  # listed values: [0, 1] in len(values) equal parts
        return p.values[min(len(p.values) - 1, int(v * len(p.values)))]
    return int(round(v)) if p.integer else float(v)


def salib_sample(spec: SweepSpec) -> np.ndarray:
    """SALib's sample for the method (``(n_variants, n_parameters)``, in the
    problem's bounds), the same for the same spec and seed; the analysis
    takes it back."""
    problem = salib_problem(spec)
    if spec.method == "lhs":
        x = need("SALib.sample.latin").sample(problem, spec.samples, seed=spec.seed)
    elif spec.method == "morris":
        x = need("SALib.sample.morris").sample(problem, spec.samples, num_levels=4, seed=spec.seed)
    else:
        x = need("SALib.sample.sobol").sample(problem, spec.samples, calc_second_order=False,
                                              seed=spec.seed)
    return np.asarray(x)


def variants(spec: SweepSpec) -> list[Variant]:
    """Every variant of ``spec``, in the order of the method's sample."""
    base = spec.study.to_toml()
    out = []
    for i, params in enumerate(_matrix(spec)):
        blob = json.dumps({"params": params, "study": base, "version": __version__,
                           "method": spec.method, "seed": spec.seed}, sort_keys=True, default=str)
        out.append(Variant(i, params, hashlib.sha256(blob.encode()).hexdigest()[:20]))
    return out


def apply(config: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    """``config`` with the variant's values set (keeping each key's type)."""
    for key, v in params.items():
        set_key(config, key, value_like(get_key(config, key), v))
    return config


def group_key(params: dict[str, Any]) -> str:
    """Variants with the same group key share their simulation: the values
    of every parameter that is not counting-only."""
    sim = {k: v for k, v in params.items() if not counting_only(k)}
    return json.dumps(sim, sort_keys=True, default=str)
