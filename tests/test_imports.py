"""The import graph: no cycle between modules, packages depend only on the layers below them,
and every module imports on its own (in a fresh interpreter)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).parents[1] / "src" / "pendulab"

#: the layers, lowest first; a package may import its own modules and those of lower layers only
LAYERS: list[set[str]] = [
    {"errors"},
    {"layout", "_jit", "_arrays", "lti", "sampling"},
    {"records"},
    {"plants"},
    {"analysis"},
    {"controllers", "estimation"},
    {"design", "identify"},
    {"sim"},
    {"envs"},
    {"codegen"},
    {"live"},
    {"reproduction"},
    {"report"},
    {"api", "commands", "cli", "__init__", "__main__"},
]
#: the top layer's modules may import each other (the CLI and the facade are one face)
TOP = LAYERS[-1]
#: downward exceptions: a leaf data module another layer documents (no further imports)
ALLOWED = {("codegen", "pendulab.live.registers")}
def _modules() -> dict[str, Path]:
    out = {}
    for f in SRC.rglob("*.py"):
        rel = f.relative_to(SRC.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(name: str, path: Path) -> tuple[set[str], set[str]]:
    """(module-level imports, all imports incl. those inside functions) of pendulab modules."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    top: set[str] = set()
    every: set[str] = set()

    def resolve(mod: str | None, level: int, names: list[str]) -> list[str]:
        if level:
            base = pkg.split(".")
            base = base[: len(base) - (level - 1)]
            mod = ".".join(base + ([mod] if mod else []))
        if not mod or not mod.startswith("pendulab"):
            return []
        out = []
        for n in names:  # `from pkg import submodule` is an import of the submodule
            out.append(f"{mod}.{n}" if f"{mod}.{n}" in MODULES else mod)
        return out or [mod]

    def visit(node: ast.AST, at_top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                continue
            found: list[str] = []
            if isinstance(child, ast.Import):
                found = [a.name for a in child.names if a.name.startswith("pendulab")]
            elif isinstance(child, ast.ImportFrom):
                found = resolve(child.module, child.level, [a.name for a in child.names])
            for m in found:
                every.add(m)
                if at_top:
                    top.add(m)
            inner = at_top and not isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)
            visit(child, inner)

    visit(tree, True)
    return top - {name}, every - {name}


GRAPH = {m: _imports(m, p) for m, p in MODULES.items()}


def _package(mod: str) -> str:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _layer(pkg: str) -> int:
    for i, layer in enumerate(LAYERS):
        if pkg in layer:
            return i
    raise AssertionError(f"package {pkg!r} is in no layer of tests/test_imports.py")


def test_no_import_cycle_between_modules():
    """Module-level imports form a DAG (Tarjan's strongly connected components)."""
    graph = {m: {d for d in deps[0] if d in MODULES} for m, deps in GRAPH.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    cycles: list[list[str]] = []
    counter = [0]
    sys.setrecursionlimit(10_000)

    def strong(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in graph:
        if v not in index:
            strong(v)
    assert not cycles, f"import cycles: {cycles}"


def test_packages_import_only_lower_layers():
    """Including lazy imports inside functions: sim imports controllers, never the reverse;
    argparse-level code (commands) is imported by nothing below it."""
    bad = []
    for mod, (_, every) in GRAPH.items():
        p = _package(mod)
        for dep in every:
            q = _package(dep)
            if q == p or dep == "pendulab" or (p, dep) in ALLOWED:
                continue
            if p in TOP and q in TOP:
                continue
            if _layer(q) >= _layer(p):
                bad.append(f"{mod} -> {dep}")
    assert not bad, "imports against the layering:\n" + "\n".join(sorted(bad))


def test_argparse_stays_in_the_command_layer():
    offenders = [m for m, p in MODULES.items()
                 if _package(m) not in ("commands", "cli") and "import argparse" in p.read_text()
                 and not m.endswith("__main__")]
    assert not offenders, f"argparse outside pendulab.commands: {offenders}"


def test_every_module_imports_in_isolation():
    """Each module imported first, on its own: a fresh interpreter whose pendulab modules are
    purged before every import (third-party modules stay loaded: they cannot form our cycles)."""
    mods = sorted(m for m in MODULES if "_generated" not in m and not m.endswith("__main__"))
    code = (
        "import importlib, sys, traceback\n"
        f"mods = {mods!r}\n"
        "bad = []\n"
        "for m in mods:\n"
        "    for k in [k for k in sys.modules if k == 'pendulab' or k.startswith('pendulab.')]:\n"
        "        del sys.modules[k]\n"
        "    try:\n"
        "        importlib.import_module(m)\n"
        "    except ImportError as e:\n"
        "        if getattr(e, 'name', '') in ('pymodbus', 'aiohttp', 'serial', 'dask', 'distributed'):\n"
        "            continue  # an optional extra that is not installed\n"
        "        bad.append(m + ': ' + traceback.format_exc(limit=3))\n"
        "    except Exception:\n"
        "        bad.append(m + ': ' + traceback.format_exc(limit=3))\n"
        "print('\\n'.join(bad))\n"
        "sys.exit(1 if bad else 0)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, (res.stdout + res.stderr)[-4000:]
