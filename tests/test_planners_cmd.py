"""`antbench planners NAME`: one planner's parameters, capabilities, iteration and metrics, read
from its own declarations; a plain dataclass plugin still lists its fields."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import ClassVar

import pytest

from antbench.benchmarks.cli import main
from antbench.planners import registry
from antbench.planners.api import (
    Budget,
    Capabilities,
    MetricSpec,
    Planner,
    Problem,
    Result,
    Status,
)
from antbench.planners.parameters import parameters


@dataclass(frozen=True)
class PlainPlugin(Planner):
    name: ClassVar[str] = "test-plain"
    capabilities: ClassVar[Capabilities] = Capabilities(stochastic=False)

    depth: int = 3
    label_text: str = "x"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return Result(Status.EXHAUSTED)


@dataclass(frozen=True)
class Counting(PlainPlugin):
    """A planner that declares a metric of its own."""

    name: ClassVar[str] = "test-counting"
    iteration: ClassVar[str] = "one probe"
    metrics: ClassVar[tuple[MetricSpec, ...]] = (
        MetricSpec("probes", "probes made", unit="probes", better="lower", role="work"),
    )


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _row(text: str, name: str) -> list[str]:
    line = next(line for line in text.splitlines() if line.split()[:1] == [name])
    return line.split()


def test_aco_modified_lists_alpha_with_its_default_and_range(capsys):
    code, out, err = _run(capsys, "planners", "aco-modified")
    assert code == 0, err
    assert _row(out, "alpha")[:5] == ["alpha", "float", "1.0", ">=", "0"]
    assert "capabilities:   grid, stochastic" in out
    assert f"one iteration:  {registry.load('aco-modified').iteration}" in out
    # the colony's declared metrics, one row each (planners/aco/counters.py)
    assert _row(out, "ant_steps")[1:4] == ["lower", "work", "Ant"]
    assert _row(out, "ants_died")[1:3] == ["neither", "diagnostic"]
    assert out.startswith("aco-modified  antbench.planners.aco.configs:ModifiedACO  (antbench ")
    for spec in parameters(registry.load("aco-modified")):  # every parameter, with its meaning
        assert spec.meaning in out, spec.name


def test_the_json_says_the_same(capsys):
    code, out, _ = _run(capsys, "planners", "aco-modified", "--json")
    assert code == 0
    facts = json.loads(out)
    alpha = next(p for p in facts["parameters"] if p["name"] == "alpha")
    assert (alpha["default"], alpha["allowed"], alpha["minimum"], alpha["type"]) == (
        1.0,
        ">= 0",
        0,
        "float",
    )
    assert facts["capabilities"] == {
        "complete": False,
        "optimal": False,
        "continuous": False,
        "stochastic": True,
    }
    assert facts["iteration"]
    assert facts["metrics"] == [
        dataclasses.asdict(m) for m in registry.load("aco-modified").metrics
    ]
    assert [m["name"] for m in facts["metrics"]][:2] == ["ant_steps", "first_death_rate"]
    operator = next(p for p in facts["parameters"] if p["name"] == "turning_operator")
    assert operator["default"] == [1.0, 0.9, 0.7, 0.5, 0.1] and operator["none"] == "off"
    dead_end = next(p for p in facts["parameters"] if p["name"] == "dead_end")
    assert dead_end["choices"] == ["die", "backtrack"] and dead_end["target"] == "backtrack"


@pytest.mark.parametrize("name", sorted({c.name for c in registry.discover()}))
def test_every_installed_planner_is_shown(capsys, name):
    code, out, err = _run(capsys, "planners", name, "--json")
    assert code == 0, err
    facts = json.loads(out)
    assert facts["name"] == name and facts["iteration"]
    assert [p["name"] for p in facts["parameters"]] == [
        p.name for p in parameters(registry.load(name))
    ]


def test_a_plain_dataclass_plugin_lists_its_fields_with_type_and_default(capsys):
    code, out, err = _run(capsys, "planners", "test_planners_cmd:PlainPlugin")
    assert code == 0, err
    assert _row(out, "depth") == ["depth", "int", "3"]  # no range, no meaning
    assert _row(out, "label_text") == ["label_text", "str", "'x'"]
    assert "one iteration:  not declared" in out
    code, out, _ = _run(capsys, "planners", "test_planners_cmd:PlainPlugin", "--json")
    depth = json.loads(out)["parameters"][0]
    assert depth == {
        "name": "depth",
        "type": "int",
        "default": 3,
        "required": False,
        "allowed": "",
        "meaning": "",
        "declared": False,
    }
    assert json.loads(out)["description"] == ""  # not the dataclass's generated signature


def test_declared_metrics_are_listed(capsys):
    code, out, _ = _run(capsys, "planners", "test_planners_cmd:Counting")
    assert code == 0
    assert _row(out, "probes") == ["probes", "probes", "lower", "work", "probes", "made"]
    code, out, _ = _run(capsys, "planners", "test_planners_cmd:Counting", "--json")
    assert json.loads(out)["metrics"][0]["name"] == "probes"


def test_an_unknown_name_is_one_line_with_the_nearest(capsys):
    code, out, err = _run(capsys, "planners", "aco-modifed")
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1
    # the nearest first ("or 'aco-maaco'" follows with the literature plugins installed)
    assert "unknown planner 'aco-modifed'; did you mean 'aco-modified'" in lines[0]


def test_the_listing_without_a_name_is_as_before(capsys):
    code, out, _ = _run(capsys, "planners", "--json")
    assert code == 0
    rows = json.loads(out)
    assert {"astar", "aco-modified"} <= {row["name"] for row in rows}
    assert set(rows[0]) == {"name", "class", "distribution", "version", "capabilities", "error"}
