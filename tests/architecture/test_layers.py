"""The folder tree is the architecture: every import points down the pipeline.

The layers and what each may import are drawn in docs/architecture.md; this test holds the
code to it. It reads every module's imports (also those inside functions) with ``ast``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import recla

PACKAGE = Path(recla.__file__).parent

LAYERS = (
    ("errors", "tolerances", "values", "version", "checks", "progress"),
    ("fe",),
    ("dynamics",),
    ("cms",),
    ("cla",),
    ("results",),
    ("reanalysis",),
    ("studies",),
    ("io",),
    ("nastran",),
    ("report",),
    ("sweep",),
    ("demos",),
    ("cli",),
)
"""From the bottom up. A room may import its own layer's core modules and any lower layer."""

RANK = {room: rank for rank, rooms in enumerate(LAYERS) for room in rooms}


def _room(module: str) -> str | None:
    """``recla.cla.package`` -> ``cla``; ``recla`` itself -> None."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "recla" else None


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
    return {name for name in found if name == "recla" or name.startswith("recla.")}


def _modules() -> list[tuple[str, Path]]:
    out = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out.append((name, path))
    return out


def test_every_room_is_a_known_layer():
    rooms = {_room(name) for name, _ in _modules()} - {None, "__main__"}
    assert rooms <= set(RANK), rooms - set(RANK)


def test_every_import_points_down():
    upward = []
    for name, path in _modules():
        room = _room(name)
        if room is None or room == "__main__":
            continue  # recla/__init__.py gathers the public API from every layer
        for target in _imports(path):
            other = _room(target)
            if other is None:
                upward.append(f"{name} imports the top-level package")
            elif other != room and RANK[other] >= RANK[room] and RANK[room] > 0:
                upward.append(f"{name} ({room}) imports {target} ({other})")
            elif RANK[room] == 0 and RANK[other] > 0:
                upward.append(f"{name} (core) imports {target}")
    assert not upward, "\n".join(upward)


def test_no_import_cycles_between_modules():
    graph = {name: {t for t in _imports(path) if t != name} for name, path in _modules()}
    graph.pop("recla", None)
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for target in graph.get(node, ()):
            if target not in graph:
                continue
            if state.get(target) == 1:
                cycles.append(" -> ".join([*trail[trail.index(target):], target]))
            elif target not in state:
                visit(target, [*trail, target])
        state[node] = 2

    for node in graph:
        if node not in state:
            visit(node, [node])
    assert not cycles, "\n".join(cycles)


def test_modules_hold_one_concept_each():
    """Small modules: none above 500 lines."""
    long = {name: n for name, path in _modules()
            if (n := len(path.read_text(encoding="utf-8").splitlines())) > 500}
    assert not long, long


def _defined_twice(path: Path) -> list[str]:
    """Module-level names bound more than once (``@overload`` stubs aside)."""
    seen: dict[str, int] = {}
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Assign):
            names = [t.id for t in node.targets if isinstance(t, ast.Name)]
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names = [node.target.id]
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            overload = any(getattr(d, "id", getattr(d, "attr", "")) == "overload"
                           for d in node.decorator_list)
            names = [] if overload else [node.name]
        else:
            names = []
        for name in names:
            seen[name] = seen.get(name, 0) + 1
    return sorted(name for name, count in seen.items() if count > 1)


def test_no_module_binds_a_name_twice():
    """A second ``NOISE_FACTOR = ...`` in tolerances.py silently changed the rigid-body rule
    of every CLA (a merge appended it); each constant and function is defined once."""
    twice = {name: _defined_twice(path) for name, path in _modules()}
    assert {name: names for name, names in twice.items() if names} == {}
