"""The library's import structure: no cycle, and no group importing from one above it.

Every import counts, also those inside functions or under ``TYPE_CHECKING``: a
deferred import hides a dependency from the interpreter, not from the reader.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "devrl"
#: The shared groups, lowest first: each may import only from itself and those before it.
GROUPS = ("runs", "learning", "verdicts", "book", "commands")
CHAPTER_PACKAGES = ("gaze", "abcl", "clic")


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path, known: set[str]) -> set[str]:
    """The devrl modules ``path`` imports (``from devrl.x import y`` counts as
    ``devrl.x.y`` where that is a module, else ``devrl.x``)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("devrl"))
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("devrl"):
            for alias in node.names:
                child = f"{node.module}.{alias.name}"
                found.add(child if child in known else node.module)
    return {name for name in found if name in known} - {module_name(path)}


def graph() -> dict[str, set[str]]:
    paths = sorted(PACKAGE.rglob("*.py"))
    known = {module_name(p) for p in paths}
    return {module_name(p): imports(p, known) for p in paths}


def group(module: str) -> str:
    """``runs`` … ``commands``, a chapter package's name, or ``root``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in GROUPS + CHAPTER_PACKAGES else "root"


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """One cycle through each strongly connected set of more than one module
    (Tarjan's algorithm)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def upward(edges: dict[str, set[str]]) -> list[str]:
    """Each import from a shared group into a later group, from the registry into
    anything but ``runs``, and from a chapter package into ``commands``."""
    rank = {g: i for i, g in enumerate(GROUPS)}
    wrong = []
    for source, targets in edges.items():
        here = group(source)
        for target in targets:
            there = group(target)
            if here in rank and (there in CHAPTER_PACKAGES or rank.get(there, -1) > rank[here]):
                wrong.append(f"{source} → {target}")
            elif here == "root" and source != "devrl.__main__" and there not in ("runs", "root"):
                wrong.append(f"{source} → {target}")
            elif here in CHAPTER_PACKAGES and there == "commands":
                wrong.append(f"{source} → {target}")
    return sorted(wrong)


def test_no_module_imports_in_a_cycle():
    assert cycles(graph()) == []


def test_no_group_imports_from_a_group_above_it():
    assert upward(graph()) == []


def test_every_shared_module_sits_in_a_group():
    flat = [m for m in graph() if group(m) == "root"]
    assert sorted(flat) == ["devrl", "devrl.__main__", "devrl.chapters"]


@pytest.mark.parametrize("edges, expected", [
    ({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}, [["a", "b", "c"]]),
    ({"a": {"b"}, "b": {"c"}, "c": set()}, []),
])
def test_cycles_are_found_on_hand_made_graphs(edges, expected):
    assert cycles(edges) == expected


def test_an_upward_import_is_named():
    edges = {"devrl.runs.store": {"devrl.verdicts.claims"}, "devrl.book.page": {"devrl.runs.store"},
             "devrl.gaze.claims": {"devrl.commands.cli"}, "devrl.chapters": {"devrl.book.page"}}
    assert upward(edges) == ["devrl.chapters → devrl.book.page",
                             "devrl.gaze.claims → devrl.commands.cli",
                             "devrl.runs.store → devrl.verdicts.claims"]
