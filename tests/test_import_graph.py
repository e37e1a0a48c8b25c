"""The import graph of ``masst``: no cycles, no upward imports, no private names across packages.

The graph is read from the source with :mod:`ast` (nothing is imported). Every
``import`` statement counts, also those inside functions: an import deferred to
call time still ties the two modules together. At import time ``import a.b.c``
runs the ``__init__`` of ``a`` and ``a.b`` first, so a module-level import
depends on them too (a deferred one runs when every package is initialized).

Rules:

- **no cycle** between modules;
- **no upward import**: a module never imports the package that contains it
  (``from .. import x``): that package's ``__init__`` imports its children;
- **no private name across packages**: ``_name`` (a module or an attribute)
  is imported only from within its own package;
- **no cycle between packages**: the top-level packages (``masst.io``,
  ``masst.analyses``, ...; a top-level module counts as its own package) follow
  the data flow, parts -> assembly -> sweep -> indices and stability -> analyses
  -> report, with the file primitives of ``masst.io`` below the numerics and the
  assembly-file loader above the analyses. :data:`KNOWN_BACK_ARROWS` lists the
  arrows that still run against it, each with its reason; the test fails on any
  other cycle, and on a listed arrow that no longer exists (so the list only
  shrinks).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "masst"

#: Package-level arrows against the data flow that are still there: (from, to) -> why.
KNOWN_BACK_ARROWS = {
    ("masst.parts", "masst.io"): "the reference airframe reads its shipped modal table, the pilot "
                                 "tables go through the YAML cache, the rotor importer writes "
                                 "atomically (masst.io's file primitives)",
}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def package_of(module: str, path: Path) -> str:
    return module if path.name == "__init__.py" else module.rpartition(".")[0]


def _type_checking(node) -> bool:
    test = getattr(node, "test", None)
    return isinstance(test, ast.Name) and test.id == "TYPE_CHECKING" or \
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"


def imports_of(path: Path, modules: set[str]):
    """(target module, imported name or None, line, deferred) for every import in ``path``."""
    mod = module_name(path)
    pkg = package_of(mod, path)
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _type_checking(node):
            skip.update(id(n) for n in ast.walk(node))
    deferred = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            deferred.update(id(n) for n in ast.walk(node) if n is not node)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        late = id(node) in deferred
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "masst":
                    yield alias.name, None, node.lineno, late
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "masst":
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in modules:
                    yield sub, None, node.lineno, late
                else:
                    yield target, alias.name, node.lineno, late


def graph():
    files = sorted(ROOT.rglob("*.py"))
    modules = {module_name(p) for p in files}
    edges: dict[str, set[str]] = {m: set() for m in modules}
    where: dict[tuple[str, str], int] = {}
    found = []
    for path in files:
        mod = module_name(path)
        for target, name, line, late in imports_of(path, modules):
            found.append((mod, path, target, name, line))
            parts = target.split(".")
            # at import time, importing a.b.c runs a/__init__ and a/b/__init__ first
            for k in range(len(parts) if late else 1, len(parts) + 1):
                dep = ".".join(parts[:k])
                if dep in modules and dep != mod and not mod.startswith(dep + "."):
                    edges[mod].add(dep)
                    where.setdefault((mod, dep), line)
    return modules, edges, where, found


def find_cycle(edges):
    """One cycle as a list of modules, or None (iterative depth-first search)."""
    state: dict[str, int] = {}
    for start in sorted(edges):
        if state.get(start):
            continue
        stack = [(start, iter(sorted(edges[start])))]
        path = [start]
        state[start] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            elif not state.get(nxt):
                state[nxt] = 1
                stack.append((nxt, iter(sorted(edges[nxt]))))
                path.append(nxt)
    return None


def test_the_graph_sees_the_package():
    modules, edges, _, found = graph()
    assert "masst.cli" in modules and "masst.sweep.result" in modules
    assert "masst.core.system" in edges["masst.sweep.api"] or any(
        "masst.core" in d for d in edges["masst.sweep.api"])


def test_find_cycle_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle():
    _, edges, where, _ = graph()
    cycle = find_cycle(edges)
    if cycle:
        steps = [f"{a} -> {b} (line {where[(a, b)]})" for a, b in zip(cycle, cycle[1:], strict=False)]
        pytest.fail("import cycle:\n  " + "\n  ".join(steps))


def test_no_upward_import():
    _, _, _, found = graph()
    bad = [f"{p.relative_to(ROOT.parent)}:{line} imports {target}"
           for mod, p, target, name, line in found
           if mod != target and mod.startswith(target + ".")]
    assert not bad, "a module imports the package that contains it:\n  " + "\n  ".join(bad)


def test_no_private_name_across_packages():
    modules, _, _, found = graph()
    bad = []
    for mod, path, target, name, line in found:
        pkg = package_of(mod, path)
        parts = target.split(".")
        # the package that owns the private name: the parent of a private module,
        # or the module's package for a private attribute
        for k, part in enumerate(parts):
            if part.startswith("_") and not part.startswith("__"):
                owner = ".".join(parts[:k])
                if not (pkg == owner or pkg.startswith(owner + ".")):
                    bad.append(f"{path.relative_to(ROOT.parent)}:{line} imports {target}")
                break
        else:
            if name and name.startswith("_") and not name.startswith("__"):
                owner = target if target in modules and (ROOT.parent / target.replace(".", "/")
                                                          ).is_dir() else target.rpartition(".")[0]
                if not (pkg == owner or pkg.startswith(owner + ".")):
                    bad.append(f"{path.relative_to(ROOT.parent)}:{line} imports {name} from {target}")
    assert not bad, "private names imported across packages:\n  " + "\n  ".join(bad)


def package(module: str) -> str:
    """The top-level package of ``module`` (``masst.io.tables`` -> ``masst.io``)."""
    return ".".join(module.split(".")[:2])


def package_graph(edges):
    """Package-level arrows ``{package: {package}}`` with one module arrow behind each."""
    arrows: dict[str, set[str]] = {}
    behind: dict[tuple[str, str], tuple[str, str]] = {}
    for mod, deps in edges.items():
        for dep in deps:
            a, b = package(mod), package(dep)
            if a != b and b != "masst":
                arrows.setdefault(a, set()).add(b)
                arrows.setdefault(b, set())
                behind.setdefault((a, b), (mod, dep))
    return arrows, behind


def test_package_graph_sees_a_two_way_arrow():
    arrows, _ = package_graph({"masst.a.x": {"masst.b.y"}, "masst.b.y": set(),
                               "masst.b.z": {"masst.a.w"}, "masst.a.w": set()})
    assert arrows == {"masst.a": {"masst.b"}, "masst.b": {"masst.a"}}
    assert find_cycle(arrows) in (["masst.a", "masst.b", "masst.a"],
                                  ["masst.b", "masst.a", "masst.b"])


def test_no_package_cycle():
    _, edges, where, _ = graph()
    arrows, behind = package_graph(edges)
    gone = [f"{a} -> {b}" for a, b in KNOWN_BACK_ARROWS if b not in arrows.get(a, ())]
    assert not gone, "remove from KNOWN_BACK_ARROWS (no longer there): " + ", ".join(gone)
    kept = {a: {b for b in bs if (a, b) not in KNOWN_BACK_ARROWS} for a, bs in arrows.items()}
    cycle = find_cycle(kept)
    if cycle:
        steps = []
        for a, b in zip(cycle, cycle[1:], strict=False):
            mod, dep = behind[(a, b)]
            steps.append(f"{a} -> {b} ({mod} imports {dep}, line {where[(mod, dep)]})")
        pytest.fail("package-level import cycle:\n  " + "\n  ".join(steps))
