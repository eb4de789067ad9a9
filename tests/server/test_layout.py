"""The server's layering, read from its source: no import circle, workers never
reach a view, no module takes another's private names, the engine never
imports the server."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
WORKERS = ("server.paintings.tasks", "server.paintings.worker", "server.paintings.recovery",
           "server.evolutions.tasks", "server.evolutions.render", "server.salience.tasks",
           "server.salience.worker")


def _module_name(path):
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules(package):
    return {_module_name(p): p for p in sorted((ROOT / package).rglob("*.py"))}


def _imports(name, path):
    """``(module imported, names taken)`` of every import in a module, at any depth."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.extend((alias.name, ()) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            out.append((base, tuple(alias.name for alias in node.names)))
    return out


SERVER = _modules("server")


def _graph():
    """Module -> the server modules it imports, at module level or in a function
    (``from pkg import mod`` imports ``pkg.mod``; ``from mod import name``, ``mod``)."""
    graph = {}
    for name, path in SERVER.items():
        edges = set()
        for module, names in _imports(name, path):
            submodules = {f"{module}.{taken}" for taken in names} & SERVER.keys()
            edges |= submodules
            if module in SERVER and (not names or len(submodules) < len(names)):
                edges.add(module)
        edges.discard(name)
        graph[name] = edges
    return graph


def _reach(graph, start):
    seen, todo = set(), [start]
    while todo:
        for nxt in graph[todo.pop()]:
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def test_no_import_circle_in_the_server():
    graph = _graph()
    circles = sorted(name for name in graph if name in _reach(graph, name))
    assert not circles, f"modules on an import circle: {circles}"


@pytest.mark.parametrize("worker", WORKERS)
def test_workers_never_import_views(worker):
    reached = _reach(_graph(), worker)
    views = sorted(m for m in reached if m.endswith(".views") or m in ("server.api",))
    assert not views, f"{worker} reaches {views}"


def test_no_module_takes_another_modules_private_names():
    modules = {**SERVER, "painter.studio": ROOT / "painter" / "studio.py"}
    taken = [(name, module, private) for name, path in modules.items()
             for module, names in _imports(name, path) for private in names
             if private.startswith("_") and not private.startswith("__")]
    assert not taken, taken


def test_the_engine_never_imports_the_server():
    for name, path in _modules("painter").items():
        for module, _ in _imports(name, path):
            assert module.split(".")[0] != "server", f"{name} imports {module}"


def test_every_feature_reads_views_service_openapi():
    for feature in ("tokens", "images", "presets", "painters", "paintings", "regions", "field",
                    "evolutions", "salience"):
        assert f"server.{feature}.views" in SERVER
        assert f"server.{feature}.openapi" in SERVER
