"""Packaging: the core works without the optional extras, one version source, lazy imports."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path

ROOT = Path(__file__).parents[1]

#: a meta-path finder that makes the optional extras look uninstalled
BLOCK = textwrap.dedent("""
    import importlib.abc, sys
    BLOCKED = {"numba", "dask", "distributed", "pymodbus", "aiohttp", "serial", "pandas", "pyarrow",
               "sympy", "tqdm"}
    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise ModuleNotFoundError(f"No module named {name!r}", name=name)
            return None
    sys.meta_path.insert(0, Block())
""")


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", BLOCK + textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=300, cwd=ROOT)


def test_core_works_without_numba_dask_pymodbus_pandas_sympy():
    res = _run("""
        import numpy as np
        import pendulab as pl
        p = pl.plant("furuta/srv02-high-gear")
        sys_ = p.linearize()
        d = pl.lqr(sys_, [10, 100, 1, 1], 1)
        assert np.max(np.linalg.eigvals(sys_.A - sys_.B @ d.K).real) < 0
        dd = pl.dlqr(sys_, [10, 100, 1, 1], 1, dt=0.005)
        c = dd.controller()
        c.bind(p.state_names)
        u = c.step([0.0, 0.1, 0.0, 0.0])          # the controller kernel runs as plain Python
        assert abs(u - (-dd.K[0, 1] * 0.1)) < 1e-12
        import control
        pt = pl.pidtune(control.tf([1], [1, 3, 3, 1]))
        assert pt.stable
        info = pl.stepinfo(control.tf([1], [1, 2, 1]))
        assert abs(info.SteadyStateValue - 1) < 1e-9
        f = pl.ComplementaryFilter(T=0.5, dt=0.01)
        assert f.update(0.1, 0.0) == 0.1            # so does the filter kernel
        for m in ("numba", "dask", "pymodbus", "pandas", "sympy"):
            assert m not in sys.modules, m
        try:
            pl.simulate(p, c, [0, 0.1, 0, 0], duration=0.1)
        except ImportError as e:
            print("SIMULATE:", e)
    """)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "SIMULATE: simulation needs numba, which is not installed: pip install 'pendulab[sim]'" \
        in res.stdout


def test_missing_extra_is_one_line_exit_2_on_the_cli():
    res = _run("""
        from pendulab.cli import main
        raise SystemExit(main(["simulate", "examples/furuta-lqr.toml"]))
    """)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install 'pendulab[sim]'" in lines[0], res.stderr


def test_one_version_source():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" in meta["project"]["dynamic"] and "version" not in meta["project"]
    assert meta["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "pendulab.__version__"}
    from importlib.metadata import version

    import pendulab

    assert version("pendulab") == pendulab.__version__
    assert meta["project"]["urls"] and len(meta["project"]["classifiers"]) >= 5


def test_import_pendulab_is_light():
    res = subprocess.run([sys.executable, "-c", "import sys, pendulab; pendulab.__version__; "
                          "print(sorted(m for m in ('numpy', 'scipy', 'control', 'numba', 'matplotlib')"
                          " if m in sys.modules))"], capture_output=True, text=True, timeout=120)
    assert res.stdout.strip() == "[]", res.stdout + res.stderr
