"""The study, the last stage of the method: the shaker test of a battery
pack against full-vehicle simulations on proving-ground roads, by rainflow
pseudo-damage for the same usage, from one configuration (TOML or dict).

* `.config`: the schema, defaults from ``data/default_study.toml``,
  validation; `.errors`: the two errors;
* `.prepare`, `.stages`, `.tables`: the stages of a run;
* `.result`: `StudyResult` and writing it; `.report`: the
  plots and the HTML report; `.usage`: repetitions for a distance.

>>> import packfatigue as pf
>>> pf.Study.default().config["usage"]["target_km"]
160934.0
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING, Any

# The names are imported on first use (PEP 562, as the package root does):
# `packfatigue run` starts its plot worker (`plot_worker`, standard library
# only) before the study's modules, polars and numpy are imported, so the
# worker's own imports overlap the command's.
if TYPE_CHECKING:
    from .config import DEFAULT_TOML
    from .errors import StudyConfigError, StudyError
    from .loads import Load
    from .result import StudyResult
    from .study import Study
    from .usage import repetitions_for_distance, shaker_repetitions

#: public name -> the submodule it comes from
_HOME: dict[str, str] = {
    "Study": ".study", "StudyResult": ".result", "StudyConfigError": ".errors",
    "StudyError": ".errors", "Load": ".loads", "DEFAULT_TOML": ".config",
    "repetitions_for_distance": ".usage", "shaker_repetitions": ".usage",
}

__all__ = [
    "Study",
    "StudyResult",
    "StudyConfigError",
    "StudyError",
    "Load",
    "DEFAULT_TOML",
    "repetitions_for_distance",
    "shaker_repetitions",
]


def __getattr__(name: str) -> Any:
    """Import a public name on first use and keep it (PEP 562)."""
    home = _HOME.get(name)
    if home is None:
        if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
            return importlib.import_module(f".{name}", __name__)  # a submodule, as before
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(home, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
