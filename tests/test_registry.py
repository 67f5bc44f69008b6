"""The planner registry: discovery from entry points, errors that help, provenance.

Failure cases replace the registry's view of installed distributions with fakes built from real
`importlib.metadata.Distribution` objects (so entry-point parsing is the library's own).
"""

from __future__ import annotations

import functools
import importlib.metadata
import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from antbench.planners import registry
from antbench.planners.api import Planner
from antbench.planners.errors import (
    DuplicatePlannerError,
    InvalidParameterError,
    PluginImportError,
    UnknownPlannerError,
)

PLUGIN_SOURCE = Path(__file__).parent / "plugins" / "antbench_example_plugin"
BFS = "antbench_example_plugin.bfs:BreadthFirst"
BUILT_IN = {
    "astar",
    "aco-classic",
    "aco-modified",
    "aco-mmas",
    "aco-acs",
    "rrtstar",
    "rrtconnect",
    "informed-rrtstar",
}


class FakeDistribution(importlib.metadata.Distribution):
    """An installed distribution as importlib.metadata sees one: METADATA and entry_points.txt."""

    def __init__(self, name: str, version: str, planners: dict[str, str]) -> None:
        lines = "".join(f"{key} = {target}\n" for key, target in planners.items())
        self._files = {
            "METADATA": f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n",
            "entry_points.txt": f"[console_scripts]\nnot-a-planner = x:y\n\n[{registry.GROUP}]\n"
            + lines,
        }

    def read_text(self, filename: str) -> str | None:
        return self._files.get(filename)

    def locate_file(self, path):  # pragma: no cover - not used by these tests
        return Path(path)


@pytest.fixture
def plugin_importable(monkeypatch):
    monkeypatch.syspath_prepend(str(PLUGIN_SOURCE))


@pytest.fixture
def installed(monkeypatch, plugin_importable):
    """Replace the installed distributions with the given fakes for one test."""

    def install(*dists: FakeDistribution) -> None:
        monkeypatch.setattr(registry, "_distributions", lambda: list(dists))
        # no module belongs to a real distribution either (the example plugin may be installed
        # beside the tests: its module is then no "unpackaged" planner)
        monkeypatch.setattr(registry, "_packages_distributions", functools.cache(lambda: {}))
        registry.refresh()

    yield install
    registry.refresh()  # the real distributions come back with monkeypatch's undo


# -- the real environment -------------------------------------------------------------------------
def test_built_in_planners_come_from_antbench_metadata():
    found = registry.available()
    assert set(found) >= BUILT_IN
    assert {found[name].distribution for name in BUILT_IN} == {"antbench"}
    assert found["astar"].target == "antbench.planners.astar:AStar"
    assert found["astar"].version == importlib.metadata.version("antbench")


def test_listing_imports_no_planner_module():
    code = (
        "import sys, json\nfrom antbench.planners import registry\nregistry.available()\n"
        "print(json.dumps(sorted(m for m in sys.modules if m.startswith('planners'))))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    assert set(json.loads(out.stdout)) <= {
        "planners",
        "antbench.planners.api",
        "antbench.planners.errors",
        "antbench.planners.registry",
    }


def test_same_distribution_seen_twice_is_not_a_duplicate(installed):
    # e.g. an editable install: the project's own *.egg-info and the venv's dist-info
    installed(
        FakeDistribution("Example_Plugin", "1.0", {"example-bfs": BFS}),
        FakeDistribution("example-plugin", "1.0", {"example-bfs": BFS}),
    )
    assert list(registry.available()) == ["example-bfs"]
    assert registry.available()["example-bfs"].distribution == "Example_Plugin"


# -- unknown names --------------------------------------------------------------------------------
def test_unknown_name_suggests_and_lists(installed):
    installed(FakeDistribution("example-plugin", "1.0", {"example-bfs": BFS, "dfs": BFS}))
    with pytest.raises(UnknownPlannerError) as caught:
        registry.load("example-bsf")
    message = str(caught.value)
    assert "did you mean 'example-bfs'?" in message
    assert "installed planners: dfs, example-bfs" in message


def test_unknown_name_without_a_close_match_still_lists(installed):
    installed(FakeDistribution("example-plugin", "1.0", {"example-bfs": BFS}))
    with pytest.raises(UnknownPlannerError, match="installed planners: example-bfs") as caught:
        registry.make("zzz")
    assert "did you mean" not in str(caught.value)


def test_dotted_name_hints_at_module_colon_class(installed):
    installed()
    with pytest.raises(UnknownPlannerError, match="write 'module:Class'"):
        registry.load("antbench_example_plugin.bfs.BreadthFirst")


# -- import failures ------------------------------------------------------------------------------
def test_missing_module_is_reported_with_package_and_version(installed):
    installed(
        FakeDistribution("ghost-plugin", "2.3.4", {"ghost": "ghost_module_absent:Ghost"}),
        FakeDistribution("example-plugin", "1.0", {"example-bfs": BFS}),
    )
    assert set(registry.available()) == {"ghost", "example-bfs"}  # listing is unaffected
    with pytest.raises(PluginImportError) as caught:
        registry.load("ghost")
    message = str(caught.value)
    assert "'ghost' from ghost-plugin 2.3.4" in message
    assert "ModuleNotFoundError" in message and "ghost_module_absent" in message
    assert isinstance(caught.value.__cause__, ModuleNotFoundError)
    assert registry.load("example-bfs").__name__ == "BreadthFirst"  # the others still load


def test_module_raising_on_import_keeps_the_original_error(installed, tmp_path, monkeypatch):
    (tmp_path / "exploding_plugin.py").write_text("raise RuntimeError('boom at import')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    installed(FakeDistribution("exploding", "0.1", {"boom": "exploding_plugin:Planner"}))
    with pytest.raises(PluginImportError, match="RuntimeError: boom at import") as caught:
        registry.load("boom")
    assert "exploding 0.1" in str(caught.value)


def test_missing_class_in_module(installed):
    installed(FakeDistribution("example-plugin", "1.0", {"typo": BFS + "Typo"}))
    with pytest.raises(PluginImportError, match="AttributeError"):
        registry.load("typo")


def test_object_that_is_not_a_planner(installed):
    installed(FakeDistribution("p", "1", {"not-planner": "collections:OrderedDict"}))
    with pytest.raises(
        PluginImportError, match=r"not a subclass of antbench\.planners\.api\.Planner"
    ):
        registry.load("not-planner")


def test_planner_that_is_not_a_frozen_dataclass(installed, tmp_path, monkeypatch):
    (tmp_path / "loose_plugin.py").write_text(
        "from dataclasses import dataclass\nfrom antbench.planners.api import Planner\n"
        "@dataclass\nclass Loose(Planner):\n    x: int = 1\n"
        "    def solve(self, problem, budget, seed):\n        raise NotImplementedError\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    installed(FakeDistribution("loose", "1", {"loose": "loose_plugin:Loose"}))
    with pytest.raises(PluginImportError, match="must be a frozen dataclass"):
        registry.load("loose")


def test_malformed_target(installed):
    installed(FakeDistribution("p", "1", {"bad": "no_colon_here"}))
    with pytest.raises(PluginImportError, match="not of the form 'module:Class'"):
        registry.load("bad")


# -- duplicates -----------------------------------------------------------------------------------
def test_two_distributions_claiming_one_name(installed):
    installed(
        FakeDistribution("first-plugin", "1.0", {"bfs": BFS, "only-first": BFS}),
        FakeDistribution("second-plugin", "2.0", {"bfs": "other_module:Other"}),
    )
    for call in (registry.available, lambda: registry.load("bfs"), lambda: registry.make("bfs")):
        with pytest.raises(DuplicatePlannerError) as caught:
            call()
        message = str(caught.value)
        assert "first-plugin 1.0" in message and "second-plugin 2.0" in message
        assert BFS in message and "other_module:Other" in message
    assert registry.load("only-first").__name__ == "BreadthFirst"
    assert [(i.name, i.distribution) for i in registry.discover()] == [
        ("bfs", "first-plugin"),
        ("bfs", "second-plugin"),
        ("only-first", "first-plugin"),
    ]


# -- module:Class, make, provenance ---------------------------------------------------------------
def test_module_colon_class_loads_an_unpackaged_planner(installed):
    installed()
    cls = registry.load(BFS)
    assert cls.__name__ == "BreadthFirst"
    assert registry.provenance(BFS) == {
        "planner": BFS,
        "class": BFS,
        "distribution": None,
        "version": None,
    }
    with pytest.raises(PluginImportError, match="ModuleNotFoundError"):
        registry.load("no_such_module_anywhere:Thing")


def test_make_checks_parameter_names(installed):
    installed(FakeDistribution("example-plugin", "1.0", {"example-bfs": BFS}))
    assert registry.make("example-bfs", prefer_diagonals=True).prefer_diagonals is True
    with pytest.raises(InvalidParameterError) as caught:
        registry.make("example-bfs", prefer_diagonal=True)
    message = str(caught.value)
    assert "prefer_diagonal = True: unknown parameter" in message
    assert "did you mean 'prefer_diagonals'?" in message
    assert "(allowed: prefer_diagonals)" in message
    assert (caught.value.key, caught.value.value) == ("prefer_diagonal", True)


def test_make_turns_validation_errors_into_parameter_errors(installed, tmp_path, monkeypatch):
    (tmp_path / "picky_plugin.py").write_text(
        "from dataclasses import dataclass\nfrom antbench.planners.api import Planner\n"
        "@dataclass(frozen=True)\nclass Picky(Planner):\n    ants: int = 10\n"
        "    def __post_init__(self):\n"
        "        if self.ants < 1:\n"
        "            raise ValueError(f'ants must be >= 1, got {self.ants}')\n"
        "    def solve(self, problem, budget, seed):\n        raise NotImplementedError\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    installed(FakeDistribution("picky", "1", {"picky": "picky_plugin:Picky"}))
    with pytest.raises(InvalidParameterError, match="'picky': ants must be >= 1, got 0"):
        registry.make("picky", ants=0)


def test_provenance_of_name_class_and_instance(installed):
    installed(FakeDistribution("example-plugin", "1.5", {"example-bfs": BFS}))
    expected = {
        "planner": "example-bfs",
        "class": BFS,
        "distribution": "example-plugin",
        "version": "1.5",
    }
    assert registry.provenance("example-bfs") == expected
    cls = registry.load("example-bfs")
    assert registry.provenance(cls) == expected
    assert registry.provenance(cls(prefer_diagonals=True)) == expected


def test_provenance_of_an_undeclared_class(installed):
    installed()

    @dataclass(frozen=True)
    class Local(Planner):
        def solve(self, problem, budget, seed):
            raise NotImplementedError

    found = registry.provenance(Local)
    assert found["class"].endswith(":test_provenance_of_an_undeclared_class.<locals>.Local")
    assert found["distribution"] is None and found["version"] is None


def test_provenance_of_a_built_in_class_names_antbench():
    from antbench.planners.astar import AStar

    found = registry.provenance(AStar)
    assert found["planner"] == "astar"
    assert found["distribution"] == "antbench"


# -- antbench planners -----------------------------------------------------------------------------
def test_planners_command_lists_errors_on_their_row(installed, capsys):
    from antbench.benchmarks.cli import main

    installed(
        FakeDistribution("example-plugin", "1.0", {"example-bfs": BFS}),
        FakeDistribution("ghost-plugin", "2.0", {"ghost": "ghost_module_absent:Ghost"}),
    )
    assert main(["planners"]) == 0  # the metadata only: nothing imported, no import error
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["NAME", "CLASS", "FROM"]
    ghost = next(line for line in lines if line.startswith("ghost "))
    assert "ghost-plugin 2.0" in ghost and "ERROR" not in ghost
    assert main(["planners", "--strict"]) == 1  # each imported, to check it
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["NAME", "CLASS", "FROM", "CAPABILITIES"]
    bfs = next(line for line in lines if line.startswith("example-bfs "))
    assert BFS in bfs and "example-plugin 1.0" in bfs
    assert bfs.endswith("complete, grid, deterministic")
    ghost = next(line for line in lines if line.startswith("ghost "))
    assert "ghost-plugin 2.0" in ghost and "ERROR:" in ghost and "ModuleNotFoundError" in ghost


def test_planners_command_json_shows_duplicates(installed, capsys):
    from antbench.benchmarks.cli import main

    installed(
        FakeDistribution("first-plugin", "1.0", {"bfs": BFS}),
        FakeDistribution("second-plugin", "2.0", {"bfs": BFS}),
    )
    assert main(["planners", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(row["name"], row["distribution"]) for row in rows] == [
        ("bfs", "first-plugin"),
        ("bfs", "second-plugin"),
    ]
    assert "also registered by second-plugin 2.0" in rows[0]["error"]
    assert rows[0]["capabilities"] is None  # the metadata only
    assert main(["planners", "--strict", "--json"]) == 1
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["capabilities"]["complete"] is True
