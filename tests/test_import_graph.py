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
- **no cycle between packages** and **no package importing a higher layer**:
  the top-level packages (``masst.io``, ``masst.analyses``, ...; a top-level
  module counts as its own package) sit in the layers of :data:`LAYERS`, from
  the foundations up to the command line, and import only their own layer or
  the layers below. There is no list of exceptions: an arrow against the layers
  is fixed by moving code down (or, when the design changes, by changing
  :data:`LAYERS` and ``docs/architecture.md`` together).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "masst"

#: The layers of the package graph, from the bottom: a package imports only packages of
#: its own layer (without a cycle) or of the layers below.
LAYERS = (
    ("foundations", {"masst.errors", "masst._version", "masst.data_paths", "masst.yaml_cache",
                     "masst.harmonic_numbers", "masst.mode_labels"}),
    ("core types and their primitives (System, Structure, couple, interconnect)", {"masst.core"}),
    ("component models, frequency-sweep kernels", {"masst.parts", "masst.sweep"}),
    ("file formats and the persistence layer", {"masst.io"}),
    ("assembly domain model, shipped library, numerics on models",
     {"masst.assembly", "masst.library", "masst.trim", "masst.timedomain", "masst.indices",
      "masst.stability", "masst.identify", "masst.describe"}),
    ("report rendering", {"masst.report"}),
    ("analyses", {"masst.analyses"}),
    ("assembly-file loader", {"masst.loader"}),
    ("batch execution and the command line",
     {"masst.batch", "masst.time_cli", "masst.commands", "masst.cli", "masst"}),
)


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


def upward_imports(found):
    """``where`` of each import of a package by a module inside it; rows (module, where, target)."""
    return [where for mod, where, target in found if mod != target and mod.startswith(target + ".")]


def test_upward_imports_are_seen():
    rows = [("masst.io.store", "a", "masst.io"), ("masst.io", "b", "masst.io.store"),
            ("masst.io.store", "c", "masst.core"), ("masst.parts.rotor.mbc", "d", "masst.parts")]
    assert upward_imports(rows) == ["a", "d"]


def test_no_upward_import():
    _, _, _, found = graph()
    bad = upward_imports([(mod, f"{p.relative_to(ROOT.parent)}:{line} imports {target}", target)
                          for mod, p, target, name, line in found])
    assert not bad, "a module imports the package that contains it:\n  " + "\n  ".join(bad)


def _private(part: str) -> bool:
    return part.startswith("_") and not part.startswith("__")


def private_name_imports(rows, packages):
    """``where`` of each import of a private name from another package.

    ``rows`` are (importer's package, where, target module, imported name or None);
    ``packages`` the modules that are packages. The package that owns a private name
    is the parent of a private module, or, for a private attribute, the target itself
    when it is a package, else the target's package; the owner and its subpackages
    may import it.
    """
    bad = []
    for pkg, where, target, name in rows:
        parts = target.split(".")
        owner = next((".".join(parts[:k]) for k, part in enumerate(parts) if _private(part)), None)
        if owner is None and name and _private(name):
            owner = target if target in packages else target.rpartition(".")[0]
        if owner is not None and not (pkg == owner or pkg.startswith(owner + ".")):
            bad.append(where)
    return bad


def test_private_names_across_packages_are_seen():
    packages = {"masst.core", "masst.assembly", "masst.parts", "masst.parts.rotor"}
    rows = [
        ("masst.report", "a", "masst.indices._export", None),           # private module
        ("masst.loader", "b", "masst.core.interconnect", "_jsonable"),  # private attribute
        ("masst.batch", "c", "masst.assembly", "_source"),              # from a package
        ("masst.core", "ok1", "masst.core._blocks", None),              # its own package
        ("masst.parts.rotor", "ok2", "masst.parts._vector_fitting", None),  # a subpackage
        ("masst.core", "ok3", "masst.core.interconnect", "_jsonable"),
        ("masst.io", "ok4", "masst._version", "__version__"),           # dunder, public module
    ]
    assert private_name_imports(rows, packages) == ["a", "b", "c"]
    # a private module at the top (masst._version) belongs to the root package
    assert private_name_imports([("masst.io", "d", "masst._version", None)], packages) == []


def test_no_private_name_across_packages():
    modules, _, _, found = graph()
    packages = {m for m in modules if (ROOT.parent / m.replace(".", "/")).is_dir()}
    rows = [(package_of(mod, path), f"{path.relative_to(ROOT.parent)}:{line} imports "
             f"{target if name is None else f'{name} from {target}'}", target, name)
            for mod, path, target, name, line in found]
    bad = private_name_imports(rows, packages)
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
    cycle = find_cycle(arrows)
    if cycle:
        steps = []
        for a, b in zip(cycle, cycle[1:], strict=False):
            mod, dep = behind[(a, b)]
            steps.append(f"{a} -> {b} ({mod} imports {dep}, line {where[(mod, dep)]})")
        pytest.fail("package-level import cycle:\n  " + "\n  ".join(steps))


def against_layers(arrows, layers):
    """Packages in no layer, and the arrows ``(a, b)`` from a package to a higher layer."""
    rank = {pkg: k for k, (_, members) in enumerate(layers) for pkg in members}
    unplaced = sorted(p for p in arrows if p not in rank)
    up = sorted((a, b) for a, bs in arrows.items() for b in bs
                if a in rank and b in rank and rank[b] > rank[a])
    return unplaced, up


def test_against_layers_sees_an_upward_arrow_and_a_new_package():
    layers = (("low", {"masst.a", "masst.b"}), ("high", {"masst.c"}))
    arrows = {"masst.a": {"masst.b", "masst.c"}, "masst.b": set(), "masst.c": {"masst.a"},
              "masst.new": set()}
    assert against_layers(arrows, layers) == (["masst.new"], [("masst.a", "masst.c")])


def test_layers_name_each_package_once():
    members = [p for _, ps in LAYERS for p in ps]
    assert len(members) == len(set(members))


def test_packages_import_only_their_layer_or_below():
    _, edges, where, _ = graph()
    arrows, behind = package_graph(edges)
    unplaced, up = against_layers(arrows, LAYERS)
    assert not unplaced, f"packages in no layer of LAYERS (place them): {unplaced}"
    layer = {pkg: name for name, members in LAYERS for pkg in members}
    steps = [f"{a} ({layer[a]}) -> {b} ({layer[b]}): {behind[(a, b)][0]} imports "
             f"{behind[(a, b)][1]}, line {where[behind[(a, b)]]}" for a, b in up]
    assert not up, "imports of a higher layer:\n  " + "\n  ".join(steps)


def test_the_architecture_figure_draws_these_layers():
    """``tools/draw_architecture.py`` (the figure of docs/architecture.md) shows LAYERS."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "draw_architecture", ROOT.parent / "tools" / "draw_architecture.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    drawn = [{n.strip() for n in names.replace("\n", ",").split(",")} - {""} for names in tool.LAYERS]
    ours = [{p.removeprefix("masst.") for p in members if p != "masst"}
            for _, members in reversed(LAYERS)]
    assert drawn == ours
