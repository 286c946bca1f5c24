"""The version of packfatigue, for modules that write it into their outputs:
the compiled core's, which is the installed package's (maturin takes both
from the workspace's Cargo.toml), also when run from a source tree. Read
from the core rather than from the installed metadata: importlib.metadata
alone costs 60 ms of every ``import packfatigue``.

>>> from packfatigue._version import __version__
>>> __version__.count(".") >= 1
True
"""

from __future__ import annotations

from ._core import __version__ as _core_version

__all__ = ["__version__"]

__version__: str = _core_version
