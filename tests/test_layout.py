"""The layout's rules, judged from the code itself (docs/development.md, "Layout"): imports point down the stages
only, no import circle (imports inside functions count too), and no scenario kind compared with a string literal
outside the kind registry."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

from bench.spec.kinds import KINDS
from tests.conftest import ROOT

PACKAGE = ROOT / "bench"

# Stages, bottom-up: a module may import only from its own stage or the stages below it. The longest matching
# prefix gives a module's stage; every module of bench/ must match one.
STAGES = {
    "bench": 1,  # the package itself: its version only
    "bench.util": 1,
    "bench.results.schema": 2,
    "bench.results": 2,  # the package (its __init__ imports nothing)
    "bench.spec": 3,
    "bench.sim": 4,
    "bench.sensors": 5,
    "bench.estimators": 5,
    "bench.learners": 5,
    "bench.skin": 6,
    "bench.controllers": 7,
    "bench.episode": 8,
    "bench.runner": 8,  # kept for compatibility: re-exports bench.episode.run
    "bench.scoring": 9,
    "bench.results.writer": 10,
    "bench.results.keys": 10,
    "bench.results.table": 10,
    "bench.training": 11,
    "bench.execution": 12,
    "bench.executor": 12,  # kept for compatibility: re-exports bench.execution
    "bench.analysis": 13,
    "bench.claims": 13,
    "bench.reporting": 13,
    "bench.render": 13,  # replays read results through bench.reporting.load; the report gets them passed in
    "bench.testing": 13,
    "bench.benchmarking": 13,  # `python -m bench.benchmarking`: the speed report
    "bench.cli": 14,
    "bench.__main__": 14,
}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def stage_of(module: str) -> int | None:
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        stage = STAGES.get(".".join(parts[:n]))
        if stage is not None:
            return stage
    return None


def imports_of(module: str, path: Path) -> list[tuple[str, int]]:
    """(imported bench module, line) for every import in the file, inside functions too. `from a import b`
    counts as importing a.b when that is a module; importing a.b.c also imports its package a.b (its
    __init__ runs), unless that package is one of the importer's own, which Python ran before the importer."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    is_package = path.name == "__init__.py"
    found = []
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base[: len(base) - node.level + (1 if is_package else 0)]
                source = ".".join([*base, node.module] if node.module else base)
            else:
                source = node.module or ""
            targets = [source]
            targets += [f"{source}.{alias.name}" for alias in node.names if f"{source}.{alias.name}" in MODULES]
        for target in targets:
            if not target.startswith("bench"):
                continue
            parts = target.split(".")
            for n in range(2, len(parts) + 1):
                name = ".".join(parts[:n])
                # The importer's own packages ran before it did: importing one of them is no edge.
                if name in MODULES and name != module and not module.startswith(name + "."):
                    found.append((name, node.lineno))
    return found


GRAPH = {module: imports_of(module, path) for module, path in MODULES.items()}


def test_every_module_has_a_stage():
    unplaced = [m for m in MODULES if stage_of(m) is None]
    assert not unplaced, f"modules without a stage in tests/test_layout.py STAGES: {unplaced}"


def test_imports_point_down_the_stages():
    bad = []
    for module, imports in GRAPH.items():
        for target, line in imports:
            if stage_of(target) > stage_of(module):
                where = MODULES[module].relative_to(ROOT)
                bad.append(
                    f"{where}:{line}: {module} (stage {stage_of(module)}) imports {target} (stage {stage_of(target)})"
                )
    assert not bad, "imports to a higher stage:\n" + "\n".join(bad)


def strongly_connected(graph: dict[str, list[str]]) -> list[list[str]]:
    """Tarjan's algorithm: the graph's strongly connected components."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            components.append(component)

    for v in graph:
        if v not in index:
            visit(v)
    return components


def test_no_import_circle():
    graph = {m: sorted({t for t, _ in imports}) for m, imports in GRAPH.items()}
    circles = [sorted(c) for c in strongly_connected(graph) if len(c) > 1]
    lines = []
    for circle in circles:
        for module in circle:
            for target, line in GRAPH[module]:
                if target in circle:
                    lines.append(f"{MODULES[module].relative_to(ROOT)}:{line}: {module} -> {target}")
    assert not circles, "import circles:\n" + "\n".join(lines)


def test_the_checker_finds_a_planted_circle_and_an_upward_import():
    graph = {"a": ["b"], "b": ["c"], "c": ["a"], "d": []}
    assert [sorted(c) for c in strongly_connected(graph) if len(c) > 1] == [["a", "b", "c"]]
    assert stage_of("bench.spec.scenario") == 3 and stage_of("bench.controllers.skin") == 7
    assert stage_of("bench.results.schema") == 2 and stage_of("bench.results.writer") == 10


def _mentions_kind(node: ast.AST) -> bool:
    if isinstance(node, ast.Name):
        return "kind" in node.id and "command_kind" not in node.id
    if isinstance(node, ast.Attribute):
        return node.attr == "kind"
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "get":
        return any(isinstance(a, ast.Constant) and a.value == "kind" for a in node.args)
    return False


def kind_literal_tests(path: Path) -> list[int]:
    """Lines where a scenario kind is compared (==, !=, in) with a string literal that names a registered kind
    (a command kind or a pydantic error type is no scenario kind)."""
    lines = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.Compare):
            continue
        sides = [node.left, *node.comparators]
        literal = any(isinstance(s, ast.Constant) and s.value in KINDS for s in sides)
        if literal and any(_mentions_kind(s) for s in sides):
            lines.append(node.lineno)
    return lines


def test_no_kind_compared_with_a_string_outside_the_registry():
    registry = PACKAGE / "spec" / "kinds.py"
    found = [
        f"{path.relative_to(ROOT)}:{line}"
        for path in MODULES.values()
        if path != registry
        for line in kind_literal_tests(path)
    ]
    assert not found, "kind tested against a string literal: " + ", ".join(found)


def test_the_kind_check_sees_a_planted_test(tmp_path):
    planted = tmp_path / "planted.py"
    planted.write_text('if run.kind == "contact":\n    pass\nif record.get("kind", "push") != "push":\n    pass\n')
    assert kind_literal_tests(planted) == [1, 3]


@pytest.mark.parametrize("module", ["bench.controllers", "bench.controllers.base", "bench.spec.scenario"])
def test_controllers_and_spec_never_import_training_episodes_or_results(module):
    reach: set[str] = set()
    todo = [module]
    while todo:
        current = todo.pop()
        for target, _ in GRAPH.get(current, []):
            if target not in reach:
                reach.add(target)
                todo.append(target)
    forbidden = [m for m in reach if m.startswith(("bench.training", "bench.episode", "bench.results.writer"))]
    assert not forbidden, f"{module} reaches {forbidden}"


def test_no_private_name_is_used_outside_its_module():
    """`from bench.x import _name` and `bench.x._name` across modules are what the layout forbids."""
    bad = []
    for path in MODULES.values():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        imported_modules: dict[str, str] = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("bench"):
                for alias in node.names:
                    if (
                        alias.name.startswith("_")
                        and not alias.name.startswith("__")
                        and f"{node.module}.{alias.name}" not in MODULES
                    ):
                        bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: imports {node.module}.{alias.name}")
                    if f"{node.module}.{alias.name}" in MODULES:
                        imported_modules[alias.asname or alias.name] = f"{node.module}.{alias.name}"
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("bench"):
                        imported_modules[alias.asname or alias.name] = alias.name
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and node.attr.startswith("_")
                and not node.attr.startswith("__")
                and isinstance(node.value, ast.Name)
                and node.value.id in imported_modules
            ):
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: uses {node.value.id}.{node.attr}")
    assert not bad, "\n".join(bad)


def test_stage_table_covers_no_stale_prefix():
    stale = [prefix for prefix in STAGES if not any(m == prefix or m.startswith(prefix + ".") for m in MODULES)]
    assert not stale, f"STAGES names no module: {stale}"


def test_graph_is_built_from_real_imports():
    targets = {t for t, _ in GRAPH["bench.cli"]}
    assert "bench.controllers" in targets and "bench.spec.scenario" in targets
    reverse: dict[str, set[str]] = defaultdict(set)
    for module, imports in GRAPH.items():
        for target, _ in imports:
            reverse[target].add(module)
    assert "bench.episode.loop" in reverse["bench.sim.world"] or "bench.episode.push" in reverse["bench.sim.world"]
