"""The packages' layers, read from the source: which package may import which, and no circles.

    maps  <-  planners  <-  results  <-  benchmarks (the harness)
                                     <-  report
                                         benchmarks.cli (the command: the only importer of report)

Every import statement of every installed module counts, those inside functions included (a lazy
import is still a dependency); only imports under `if TYPE_CHECKING:` are left out, because they
never run. The speed suite (`benchmarks/speed`) is a test folder, not part of the package. The
studies (`studies/`, run from a checkout) sit above everything: they may import antbench, antbench
never imports them.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import networkx as nx

REPO = Path(__file__).resolve().parents[1]
ROOTS = ("maps", "planners", "results", "benchmarks", "report")
NOT_PACKAGE = ("benchmarks/speed",)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(["antbench", *parts])


def _modules() -> dict[str, Path]:
    found = {}
    for root in ROOTS:
        for path in (REPO / root).rglob("*.py"):
            relative = path.relative_to(REPO).as_posix()
            if "__pycache__" in relative or relative.startswith(NOT_PACKAGE):
                continue
            found[_module_name(path)] = path
    return found


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST, typing: bool = False) -> Iterator[tuple[str, list[str]]]:
    """(module, names imported from it) of every import that can run (`typing`: and of those
    under `if TYPE_CHECKING:` too)."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and _is_type_checking(node.test) and not typing:
            yield from (item for child in node.orelse for item in _imports_of(child, typing))
            continue
        yield from _imports_of(node, typing)


def _imports_of(node: ast.AST, typing: bool = False) -> Iterator[tuple[str, list[str]]]:
    if isinstance(node, ast.Import):
        for alias in node.names:
            yield alias.name, []
    elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
        yield node.module, [alias.name for alias in node.names]
    else:
        yield from _imports(node, typing)


def import_graph(typing: bool = False) -> nx.DiGraph:
    """Module -> the antbench modules it imports (`typing`: for type hints too)."""
    modules = _modules()
    graph = nx.DiGraph()
    graph.add_nodes_from(modules)
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for target, names in _imports(tree, typing):
            if not target.startswith("antbench."):
                continue
            submodules = [f"{target}.{n}" for n in names if f"{target}.{n}" in modules]
            for imported in submodules or [target]:
                if imported in modules and imported != name:
                    graph.add_edge(name, imported)
    return graph


def _package(module: str) -> str:
    parts = module.split(".")
    return ".".join(parts[:3]) if parts[1:3] == ["benchmarks", "cli"] else ".".join(parts[:2])


def _offenders(graph: nx.DiGraph, importer: str, imported: str) -> list[str]:
    return sorted(
        f"{a} -> {b}" for a, b in graph.edges if _package(a) == importer and _package(b) == imported
    )


def test_the_graph_is_read() -> None:
    """The walk sees the imports it is meant to judge (a walker that finds nothing passes all)."""
    graph = import_graph()
    assert len(graph) > 100
    assert graph.has_edge("antbench.benchmarks.execute", "antbench.benchmarks.judge")
    assert graph.has_edge("antbench.report.build", "antbench.results.reader")


def test_no_import_circle() -> None:
    circles = [" -> ".join([*c, c[0]]) for c in nx.simple_cycles(import_graph())]
    assert circles == []


def test_no_circle_in_the_colony_package_even_for_types() -> None:
    """configs builds the colony's settings and calls the engine; the engine knows the settings,
    never the planner classes (not even as a type hint)."""
    graph = import_graph(typing=True)
    aco = graph.subgraph(n for n in graph if n.startswith("antbench.planners.aco."))
    assert graph.has_edge("antbench.planners.aco.configs", "antbench.planners.aco.engine")
    circles = [" -> ".join([*c, c[0]]) for c in nx.simple_cycles(aco)]
    assert circles == []


def test_the_report_reads_the_store_through_results_only() -> None:
    graph = import_graph()
    assert _offenders(graph, "antbench.report", "antbench.benchmarks") == []
    assert _offenders(graph, "antbench.report", "antbench.benchmarks.cli") == []


def test_only_the_command_imports_the_report() -> None:
    graph = import_graph()
    importers = {_package(a) for a, b in graph.edges if _package(b) == "antbench.report"}
    assert importers <= {"antbench.report", "antbench.benchmarks.cli"}


def test_lower_layers_import_no_higher_one() -> None:
    graph = import_graph()
    below = {
        "antbench.maps": ("planners", "results", "benchmarks", "report"),
        "antbench.planners": ("results", "benchmarks", "report"),
        "antbench.results": ("benchmarks", "report"),
    }
    found = [
        offender
        for importer, higher in below.items()
        for package in higher
        for offender in _offenders(graph, importer, f"antbench.{package}")
        + _offenders(graph, importer, f"antbench.{package}.cli")
    ]
    assert found == []


def _imported_names(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    return [target for target, _ in _imports(tree)]


def test_the_package_never_imports_the_studies() -> None:
    offenders = [
        f"{module} -> {target}"
        for module, path in _modules().items()
        for target in _imported_names(path)
        if target == "studies" or target.startswith("studies.")
    ]
    assert offenders == []


def test_the_studies_import_antbench_by_its_installed_names() -> None:
    """A study reads antbench as a user's script would: `antbench.*` modules that exist."""
    modules = _modules()
    studies = sorted((REPO / "studies").glob("*.py"))
    assert len(studies) >= 5
    imported = {t for path in studies for t in _imported_names(path) if t.startswith("antbench")}
    assert imported and all(
        t in modules or any(m.startswith(t + ".") for m in modules) for t in imported
    ), sorted(imported)


def test_the_report_never_imports_a_planner() -> None:
    """The report draws from the store: what it shows of a planner (a colony's frames, its
    pheromone, its declarations) was stored by the run, never rebuilt or replayed."""
    graph = import_graph()
    assert _offenders(graph, "antbench.report", "antbench.planners") == []
