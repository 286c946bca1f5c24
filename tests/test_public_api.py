"""The public API (``packfatigue.__all__``) and what importing it costs.

``import packfatigue`` imports its public names on first use
(``__getattr__``, PEP 562): every name must still resolve, be listed by
``dir()``, and agree with the explicit import list that type checkers read;
and importing the package, or running ``packfatigue --help`` or ``damage``,
must not import the heavy libraries that only other commands need.
"""

import ast
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import packfatigue as pf

#: loaded only by the commands and functions that need them
HEAVY = ("matplotlib", "scipy", "scipy.signal", "scipy.integrate", "polars", "tqdm", "dask",
         "distributed", "SALib", "pyarrow")


def _run(code: str, cwd: Path) -> subprocess.CompletedProcess:
    """``code`` in a new interpreter that imports the packfatigue under test."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(Path(pf.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd, env=env,
                          capture_output=True, text=True)


def _loaded_after(code: str, cwd: Path) -> list[str]:
    """The HEAVY modules in sys.modules after ``code`` ran in a new interpreter."""
    out = _run(textwrap.dedent(code) + textwrap.dedent(f"""
        import json, sys
        print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))
        """), cwd)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[-1])


def test_every_public_name_resolves_and_is_listed():
    missing = [n for n in pf.__all__ if n not in dir(pf)]
    assert not missing, f"dir(packfatigue) does not list {missing}"
    for name in pf.__all__:
        assert getattr(pf, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        pf.not_a_name  # noqa: B018


def test_public_names_are_the_objects_of_their_modules():
    import importlib

    for name, home in pf._HOME.items():
        if home:
            expected = getattr(importlib.import_module(home, "packfatigue"), name)
        else:
            expected = importlib.import_module(f"packfatigue.{name}")
        assert getattr(pf, name) is expected, name


def test_the_lazy_table_the_import_list_and_all_agree():
    # the names under `if TYPE_CHECKING:` (what mypy and readers see), the
    # run-time table and __all__ must be the same set
    tree = ast.parse(Path(pf.__file__).read_text(encoding="utf-8"))
    block = next(n for n in tree.body if isinstance(n, ast.If)
                 and isinstance(n.test, ast.Name) and n.test.id == "TYPE_CHECKING")
    imported = {a.asname or a.name for n in block.body if isinstance(n, ast.ImportFrom)
                for a in n.names}
    assert imported == set(pf._HOME), imported ^ set(pf._HOME)
    assert set(pf.__all__) == set(pf._HOME) | {"__version__"}, set(pf.__all__) ^ set(pf._HOME)


def test_functions_named_like_their_subpackage_stay_functions(tmp_path):
    # pf.modes and pf.sweep are functions of the subpackages packfatigue.modes
    # and packfatigue.sweep; importing those first must not hide them
    code = """
        import packfatigue as pf
        import packfatigue.modes.solve, packfatigue.sweep.spec
        from packfatigue.modes import correlation
        assert callable(pf.modes) and pf.modes.__module__ == "packfatigue.modes.solve", pf.modes
        assert callable(pf.sweep) and pf.sweep.__module__ == "packfatigue.sweep", pf.sweep
        from packfatigue import modes, sweep
        assert modes is pf.modes and sweep is pf.sweep
        print("ok")
        """
    out = _run(code, tmp_path)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_import_packfatigue_imports_no_heavy_library(tmp_path):
    assert _loaded_after("import packfatigue", tmp_path) == []


def test_the_help_and_the_damage_of_a_npy_file_import_no_heavy_library(tmp_path):
    np.save(tmp_path / "x.npy", np.sin(np.linspace(0.0, 20.0, 500)))
    code = """
        import contextlib, io
        from packfatigue.cli import main
        with contextlib.redirect_stdout(io.StringIO()):
            with contextlib.suppress(SystemExit):
                main(["--help"])
            assert main(["damage", "x.npy", "--beta", "3"]) == 0
        """
    assert _loaded_after(code, tmp_path) == []


def test_the_import_check_sees_a_heavy_import(tmp_path):
    # the check must be able to fail: a rainflow table is a polars DataFrame
    assert "polars" in _loaded_after("import packfatigue as pf; pf.rainflow([0.0, 1.0, 0.0])",
                                     tmp_path)


def test_the_plot_worker_starts_before_the_study_imports_anything_heavy(tmp_path):
    """`packfatigue run` starts its plot worker from `packfatigue.study`
    before the study's own imports (so the worker's overlap them): the
    package and `plot_worker` load no heavy library, and numpy neither;
    the study's names and submodules still resolve on first use."""
    assert _loaded_after("import packfatigue.study.plot_worker", tmp_path) == []
    out = _run("""
        import sys
        import packfatigue.study as s
        assert "numpy" not in sys.modules
        from packfatigue.study import Study, StudyError
        assert s.config.DEFAULT_TOML and s.Study is Study
        print(sorted(set(s.__all__) - set(dir(s))))
        """, tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
