"""The package's layout: no import circle between its modules (issue 12).

Every import a module makes (at its top or inside a function; not those under ``if TYPE_CHECKING``) is an edge of
the graph; importing ``a.b.c`` also runs ``a/__init__.py`` and ``a/b/__init__.py``, so those are edges too. A circle
in this graph is an order in which some import would meet a half-initialised module, or a design loop the next
change would trip over."""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "tvblf_cli"


def _modules() -> dict[str, Path]:
    out = {}
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(tree: ast.AST):
    """Import nodes, skipping the bodies of ``if TYPE_CHECKING:``."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        yield from _imports(node)


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}

    def with_parents(name: str) -> list[str]:
        parts = name.split(".")
        return [".".join(parts[:i]) for i in range(1, len(parts) + 1) if ".".join(parts[:i]) in modules]

    for name, path in modules.items():
        for node in _imports(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif node.module and node.level == 0:
                targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            for t in targets:
                for m in with_parents(t):
                    if m != name and not name.startswith(m + "."):  # a module's own packages are already running
                        graph[name].add(m)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_the_graph_sees_the_package():
    graph = _graph()
    assert "tvblf_cli.scenario.schema" in graph
    assert "tvblf_cli.laws" in graph["tvblf_cli.scenario.schema"]  # the schema assembles the laws' configs


def test_no_import_circle():
    cycle = _cycle(_graph())
    assert cycle is None, " -> ".join(cycle or [])


def test_a_circle_would_be_found():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def test_ruff_finds_nothing():
    """`ruff check` (pyproject.toml's rules) is clean, so .ci/run's lint step passes. Run here too because every
    landing runs this file: a lint error is found by whoever adds it. Skipped where ruff is not installed (the
    `[test]` extra alone; .ci/run installs `[lint]` and runs it after the tests)."""
    import shutil
    import subprocess
    import sys

    import pytest

    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent))  # this environment's, the pinned one
    if ruff is None:
        pytest.skip("ruff is not installed (pip install '.[lint]')")
    root = PKG.parent
    res = subprocess.run([ruff, "check", "--no-cache", "."], cwd=root, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-1000:]


def test_mypy_finds_nothing():
    """`mypy` (pyproject.toml's [tool.mypy]) is clean, so .ci/run's type check passes; here for the same reason as
    ruff. Its cache is shared between checkouts of this machine (a warm run takes about a second, a cold one half a
    minute). Skipped where mypy is not installed."""
    import os
    import shutil
    import subprocess
    import sys
    import tempfile

    import pytest

    mypy = shutil.which("mypy", path=str(Path(sys.executable).parent))  # this environment's, the pinned one
    if mypy is None:
        pytest.skip("mypy is not installed (pip install '.[lint]')")
    cache = os.environ.get("TVBLF_MYPY_CACHE", os.path.join(tempfile.gettempdir(), "tvblf-mypy-cache"))
    res = subprocess.run([mypy, "--cache-dir", cache], cwd=PKG.parent, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-1000:]
