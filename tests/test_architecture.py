"""The import graph: discrete and continuum stand alone, and nothing imports in a circle."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("discrete", "continuum", "comparisons")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every project module ``path`` imports, at any depth (function-level imports too)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
    return {m for m in out if m.split(".")[0] in PACKAGES}


def graph() -> dict[str, set[str]]:
    files = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]
    modules = {_module_name(p): p for p in files}
    g = {}
    for name, path in modules.items():
        g[name] = {m for m in _imports(path) if m in modules and m != name}
    return g


def test_discrete_and_continuum_import_neither_each_other_nor_comparisons():
    for name, deps in graph().items():
        top = name.split(".")[0]
        others = {d.split(".")[0] for d in deps} - {top}
        if top == "discrete":
            assert not others, (name, others)
        if top == "continuum":
            assert not others, (name, others)


def _cycle(g: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(g.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m) :] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(g):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_no_module_imports_in_a_circle():
    """A package's __init__ re-exporting its modules is not a circle; module to module is."""
    g = graph()
    # a module importing its own package's __init__ (for a re-exported name) goes through
    # the package: count only module -> module edges, packages resolved to what they import
    modules_only = {
        n: {d for d in deps if not (n.startswith(d + ".") and d in g)} for n, deps in g.items()
    }
    assert _cycle(modules_only) is None, _cycle(modules_only)


def test_no_module_exceeds_700_lines_but_the_kernel():
    long = {
        str(p.relative_to(ROOT)): n
        for pkg in PACKAGES
        for p in (ROOT / pkg).rglob("*.py")
        if (n := len(p.read_text().splitlines())) > 700
    }
    assert not long, long
