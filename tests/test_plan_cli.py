"""`antbench plan`: the JSON it prints, the metrics it re-measures, and one-line errors."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from antbench.benchmarks.cli import main
from antbench.benchmarks.errors import HarnessError
from antbench.benchmarks.settings import parse_settings
from antbench.maps.formats.movingai import write_map, write_scen
from antbench.maps.grid import GridMap
from antbench.maps.scenario import Scenario
from antbench.maps.shortest import optimal_cost
from antbench.planners.api import Budget, Capabilities, Planner, Problem, Result, Status
from antbench.planners.astar import AStar
from antbench.results.catalogue import catalogue_for

REQUIRED = {
    "planner", "status", "success", "valid", "invalid_reason", "metrics", "optimal_length",
    "path", "stats", "map", "start", "goal", "seed", "params", "message",
}  # fmt: skip


# -- planners only these tests load, as 'test_plan_cli:Class' --------------------------------------
@dataclass(frozen=True)
class Raising(Planner):
    """Fails from inside solve, as a buggy plugin would."""

    name: ClassVar[str] = "test-raising"
    capabilities: ClassVar[Capabilities] = Capabilities(stochastic=False)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        raise RuntimeError("the planner broke\nsecond line of detail")


@dataclass(frozen=True)
class Liar(Planner):
    """Claims SOLVED with a straight segment through whatever lies between start and goal."""

    name: ClassVar[str] = "test-liar"
    capabilities: ClassVar[Capabilities] = Capabilities(stochastic=False)
    label: str = "x"
    scale: float = 1.0

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return Result(Status.SOLVED, path=[problem.start, problem.goal])


_CALLS = {"ColdFirst": 0}


@dataclass(frozen=True)
class ColdFirst(Planner):
    """Its first solve in a process is slow (as a first import or numba compile is); it says in
    its stats which call of the process each answer is."""

    name: ClassVar[str] = "test-cold-first"
    capabilities: ClassVar[Capabilities] = Capabilities(continuous=True, stochastic=False)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        _CALLS["ColdFirst"] += 1
        if _CALLS["ColdFirst"] == 1:
            time.sleep(0.3)
        stats = {"call": _CALLS["ColdFirst"]}
        return Result(Status.SOLVED, path=[problem.start, problem.goal], stats=stats)


@dataclass(frozen=True)
class LateClock(Planner):
    """Spends 0.3 s on its own setup before it first asks its budget for the time."""

    name: ClassVar[str] = "test-late-clock"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        time.sleep(0.3)
        deadline = budget.start()
        stats = {"expired_at_first_look": int(deadline(0)), "elapsed": deadline.elapsed()}
        return Result(Status.EXHAUSTED, stats=stats)


# -- helpers ---------------------------------------------------------------------------------------
def plan(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["plan", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def plan_json(capsys, *argv: str) -> dict:
    code, out, err = plan(capsys, *argv, "--json")
    assert code == 0, err
    lines = out.strip().splitlines()
    assert len(lines) == 1  # exactly one JSON object
    return json.loads(lines[0])


def assert_one_line_error(code: int, out: str, err: str, *needles: str) -> None:
    assert code != 0
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0], lines[0]


@pytest.fixture
def wall_map(tmp_path: Path) -> Path:
    """A 12x16 MovingAI map with a wall (gap at the bottom) and a .map.scen of three queries."""
    blocked = np.zeros((12, 16), dtype=bool)
    blocked[:10, 8] = True
    blocked[3, 3] = True
    grid = GridMap(blocked, name="wall")
    path = write_map(tmp_path / "wall.map", grid)
    queries = [((0, 0), (0, 15)), ((11, 0), (11, 15)), ((5, 2), (0, 9))]
    scenarios = [Scenario(i, 0, s, g, optimal_cost(grid, s, g)) for i, (s, g) in enumerate(queries)]
    write_scen(tmp_path / "wall.map.scen", scenarios, map_file="wall.map", width=16, height=12)
    return path


# -- successful runs -------------------------------------------------------------------------------
def test_json_on_a_preset_has_every_field_and_the_harness_measures(capsys):
    data = plan_json(capsys, "paper-style-20a", "--planner", "astar", "--seed", "3")
    assert set(data) >= REQUIRED
    assert data["planner"] == "astar" and data["status"] == "solved"
    assert data["success"] is True and data["valid"] is True
    assert data["map"] == "paper-style-20a" and data["seed"] == 3
    assert data["params"] == {"weight": 1.0}
    assert data["optimal_source"] == "dijkstra"
    metrics = data["metrics"]
    # every number is a declared metric: the harness's or one A* declares (its expansions)
    assert set(metrics) <= set(catalogue_for([AStar])) and "expansions" in metrics
    assert metrics["length"] == pytest.approx(data["optimal_length"], abs=1e-9)
    assert metrics["gap"] == pytest.approx(0.0, abs=1e-12)
    path = np.array(data["path"])
    assert path[0].tolist() == data["start"] and path[-1].tolist() == data["goal"]
    steps = np.diff(path, axis=0)
    assert metrics["length"] == pytest.approx(np.hypot(steps[:, 0], steps[:, 1]).sum())
    histogram = [metrics[f"turns_{a}"] for a in (45, 90, 135, 180)]
    assert all(isinstance(n, int) for n in histogram)
    assert metrics["turns"] >= sum(histogram) > 0
    assert data["stats"]["expansions"] > 0
    assert metrics["runtime_s"] > 0


def test_scenario_takes_the_scen_optimum(capsys, wall_map):
    data = plan_json(capsys, str(wall_map), "--planner", "astar", "--scenario", "2")
    assert (data["start"], data["goal"], data["scenario"]) == ([5, 2], [0, 9], 2)
    assert data["optimal_source"] == "scen"
    length = data["metrics"]["length"]
    assert data["success"] and length == pytest.approx(data["optimal_length"], abs=1e-6)


def test_explicit_query_and_motion_override(capsys, wall_map):
    data = plan_json(
        capsys, str(wall_map), "--planner", "astar", "--start", "0,0", "--goal", "0,15",
        "--connectivity", "4",
    )  # fmt: skip
    assert data["motion"] == {"connectivity": 4, "corner_cutting": False}
    # down the left, through the gap at rows 10-11, and back up: 4-connected, so Manhattan moves
    assert data["metrics"]["length"] == pytest.approx(10 + 15 + 10)
    assert data["optimal_length"] == pytest.approx(35.0)
    assert data["metrics"]["turns_45"] == 0 and data["metrics"]["turns_135"] == 0
    cutting = plan_json(
        capsys, str(wall_map), "--planner", "astar", "--scenario", "0", "--corner-cutting"
    )
    assert cutting["motion"]["corner_cutting"] is True
    assert cutting["optimal_source"] == "dijkstra"  # the .scen optimum holds without cutting only


def test_exhausted_budget_is_an_ordinary_outcome(capsys, wall_map):
    data = plan_json(
        capsys, str(wall_map), "--planner", "astar", "--scenario", "1", "--budget-iterations", "3"
    )
    assert data["status"] == "exhausted" and data["success"] is False
    assert data["stats"]["expansions"] == 3
    assert data["path"] == [] and data["valid"] is None and "length" not in data["metrics"]
    assert data["budget"] == {"iterations": 3, "seconds": None}


def test_readable_summary(capsys):
    code, out, err = plan(capsys, "paper-style-20a", "--planner", "astar")
    assert code == 0 and err == ""
    for label in ("map", "planner", "status", "valid", "  Length", "  Turns", "  Runtime"):
        assert any(line.startswith(label) for line in out.splitlines()), label
    assert re.search(r"Gap to optimum +0 %", out)


def test_plot_writes_a_png(capsys, tmp_path):
    out_file = tmp_path / "plan.png"
    data = plan_json(capsys, "trap-20", "--planner", "astar", "--plot", str(out_file))
    assert data["plot"] == str(out_file)
    assert out_file.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out_file.stat().st_size > 2000


def test_set_values_are_toml_values_and_bare_words_are_text(capsys):
    assert parse_settings(["a=1", "b=2.5", "c=[1, 2]", "d=true", "e=hello", 'f=""', 'g="a=b"']) == {
        "a": 1, "b": 2.5, "c": [1, 2], "d": True, "e": "hello", "f": "", "g": "a=b",
    }  # fmt: skip
    argv = ["--planner", "test_plan_cli:Liar", "--set", "label=7", "--set", "scale=0.5"]
    code, out, _ = plan(capsys, "paper-style-20a", *argv, "--json")
    assert code == 1  # the liar's path is invalid; what matters here is what it was given
    assert json.loads(out)["params"] == {"label": 7, "scale": 0.5}


def test_none_sets_a_parameter_to_none(capsys):
    argv = ["--planner", "aco-modified", "--none", "turning_operator", "--set", "iterations=3"]
    code, out, _ = plan(capsys, "paper-style-20a", *argv, "--json")
    assert code == 0
    params = json.loads(out)["params"]
    assert params["turning_operator"] is None and params["iterations"] == 3
    code, out, err = plan(
        capsys, "paper-style-20a", "--planner", "aco-modified", "--set", "ants=None"
    )
    assert_one_line_error(code, out, err, "--set ants = 'None'", "TOML has no null", "--none KEY")


@pytest.mark.parametrize("item", ["novalue", "=3"])
def test_set_without_a_key_is_rejected(item):
    with pytest.raises(HarnessError, match="KEY=VALUE"):
        parse_settings([item])


# -- failures of the planner -----------------------------------------------------------------------
def test_a_planner_that_raises_is_reported_failed_with_exit_1(capsys):
    code, out, err = plan(capsys, "paper-style-20a", "--planner", "test_plan_cli:Raising", "--json")
    assert code == 1
    assert "Traceback" not in out + err
    data = json.loads(out)
    assert data["status"] == "failed" and data["success"] is False
    assert data["message"] == "RuntimeError: the planner broke"


def test_a_claimed_path_through_walls_is_judged_invalid(capsys, wall_map):
    code, out, _ = plan(
        capsys, str(wall_map), "--planner", "test_plan_cli:Liar", "--scenario", "0", "--json"
    )
    data = json.loads(out)
    assert code == 1
    assert data["status"] == "solved" and data["valid"] is False and data["success"] is False
    assert "blocked" in data["invalid_reason"]
    assert data["metrics"]["measured_length"] == pytest.approx(15.0)
    assert "length" not in data["metrics"] and "gap" not in data["metrics"]


# -- bad input: one line on stderr, exit 2 ---------------------------------------------------------
P20 = ["paper-style-20a", "--planner", "astar"]


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        (["no-such-map", "--planner", "astar"], ["no-such-map", "presets"]),
        (["missing.map", "--planner", "astar"], ["missing.map"]),
        (["paper-style-20a", "--planner", "astr"], ["astr", "astar"]),
        ([*P20, "--start", "1;2", "--goal", "3,3"], ["--start", "R,C"]),
        ([*P20, "--start", "0,0", "--goal", "x,3"], ["--goal"]),
        ([*P20, "--start", "0,0"], ["--goal"]),
        ([*P20, "--start", "1,1", "--goal", "0,0"], ["(1, 1)", "blocked"]),
        ([*P20, "--start", "0,0", "--goal", "20,3"], ["outside"]),
        ([*P20, "--scenario", "7"], ["scenarios 0..0", "7"]),
        ([*P20, "--scenario", "x"], ["--scenario"]),
        ([*P20, "--set", "depth=3"], ["planner 'astar': --set depth = 3: unknown parameter"]),
        ([*P20, "--set", "depth=3", "--set", "depth=4"], ["--set depth is given twice"]),
        ([*P20, "--set", "oops"], ["KEY=VALUE"]),
        ([*P20, "--budget-iterations", "0"], ["--budget-iterations"]),
        ([*P20, "--budget-seconds", "soon"], ["--budget-seconds"]),
        ([*P20, "--connectivity", "6"], ["--connectivity"]),
        ([*P20, "--seed", "1.5"], ["--seed"]),
        ([*P20, "--seed", "-1"], ["--seed", "'-1'", "[0, 4294967294]"]),
        ([*P20, "--seed", "4294967295"], ["--seed", "'4294967295'", "[0, 4294967294]"]),
        ([*P20, "--plot", "out.jpg"], [".jpg"]),
        (["paper-style-20a"], ["--planner"]),
        ([*P20, "--frobnicate"], ["--frobnicate"]),
    ],
)  # fmt: skip
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, monkeypatch, argv, needles):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(["plan", *argv])
    except SystemExit as exit_:  # argparse's own errors
        code = exit_.code
    out, err = capsys.readouterr()
    assert code == 2
    assert_one_line_error(code, out, err, *needles)


def test_scenario_of_a_map_without_scen_file(capsys, tmp_path, wall_map):
    (tmp_path / "wall.map.scen").unlink()
    code, out, err = plan(capsys, str(wall_map), "--planner", "astar", "--scenario", "0")
    assert_one_line_error(code, out, err, "no scenarios")
    code, out, err = plan(capsys, str(wall_map), "--planner", "astar")
    assert_one_line_error(code, out, err, "no default query", "--start")


def test_both_scenario_and_explicit_query_is_rejected(capsys, wall_map):
    code, out, err = plan(
        capsys, str(wall_map), "--planner", "astar", "--scenario", "0", "--start", "0,0",
        "--goal", "1,1",
    )  # fmt: skip
    assert_one_line_error(code, out, err, "either --scenario")


def test_the_installed_command_end_to_end(tmp_path):
    """The real entry point in a fresh process: JSON on success, one line and exit 2 on error."""
    command = [
        sys.executable,
        "-m",
        "antbench.benchmarks.cli",
        "plan",
        "trap-20",
        "--planner",
        "astar",
    ]
    done = subprocess.run([*command, "--json"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    length = data["metrics"]["length"]
    assert data["success"] and math.isclose(length, data["optimal_length"], abs_tol=1e-9)
    bad = subprocess.run(
        [*command, "--start", "0,0", "--goal", "0,99"], capture_output=True, text=True, timeout=300
    )
    assert bad.returncode == 2 and bad.stdout == ""
    assert len(bad.stderr.strip().splitlines()) == 1 and "outside" in bad.stderr


# -- the harness's guarantees, in `plan` too (issue 10) ------------------------------------------
PLUGINS = Path(__file__).parent / "plugins"


@pytest.fixture
def hostile_importable(monkeypatch):
    monkeypatch.syspath_prepend(str(PLUGINS))


def test_the_planner_is_warmed_before_solve_is_timed(capsys, wall_map):
    """runtime_s is the time of a warm planner: the slow first call is the warm-up, recorded apart
    as setup_s."""
    _CALLS["ColdFirst"] = 0
    query = [str(wall_map), "--planner", "test_plan_cli:ColdFirst", "--scenario", "1"]
    data = plan_json(capsys, *query)
    assert data["stats"]["call"] == 2  # the timed solve was not the process's first
    assert data["metrics"]["setup_s"] >= 0.3  # the first one (and its sleep) was the warm-up
    again = plan_json(capsys, *query)
    assert again["stats"]["call"] == 3 and again["metrics"]["setup_s"] == 0.0  # warm already


def test_the_budget_clock_starts_with_solve(capsys):
    """A planner's deadline counts from the start of solve, not from its first look at it."""
    data = plan_json(
        capsys, "paper-style-20a", "--planner", "test_plan_cli:LateClock", "--budget-seconds", "0.2"
    )
    assert data["stats"]["expired_at_first_look"] == 1 and data["stats"]["elapsed"] >= 0.3


def test_a_planner_that_changes_its_map_is_judged_invalid(capsys, wall_map, hostile_importable):
    code, out, _ = plan(
        capsys, str(wall_map), "--planner", "hostile:ClearsTheMap", "--scenario", "0", "--json"
    )
    data = json.loads(out)
    assert code == 1 and data["status"] == "solved"
    assert data["valid"] is False and data["success"] is False
    assert "changed what it was handed: the map's cells" in data["invalid_reason"]
    assert "length" not in data["metrics"]


def test_json_stays_one_object_when_the_planner_prints(tmp_path):
    """Planner output (Python's print, a raw write to fd 1) goes to stderr, never into the JSON."""
    command = [sys.executable, "-m", "antbench.benchmarks.cli", "plan", "paper-style-20a"]
    command += ["--planner", "hostile:Floods", "--set", "megabytes=1", "--json"]
    env = {**os.environ, "PYTHONPATH": str(PLUGINS)}
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    data = json.loads(done.stdout)  # the whole of stdout is one JSON object
    assert data["success"] is True
    assert "raw bytes on fd 1" in done.stderr and len(done.stderr) > 1_000_000


def test_a_wrong_scen_optimum_is_said_and_the_exact_one_used(capsys, tmp_path, wall_map):
    scen = tmp_path / "wall.map.scen"
    wrong = [Scenario(0, 0, (0, 0), (0, 15), 100.0)]
    write_scen(scen, wrong, map_file="wall.map", width=16, height=12)
    code, out, err = plan(capsys, str(wall_map), "--planner", "astar", "--scenario", "0", "--json")
    data = json.loads(out)
    assert code == 0 and data["optimal_source"] == "dijkstra"
    assert data["optimal_length"] != 100.0 and data["metrics"]["gap"] == pytest.approx(0.0)
    (line,) = err.strip().splitlines()
    assert "states optimum 100" in line and "the exact one is used" in line


def test_a_broken_scen_beside_a_map_does_not_block_an_explicit_query(tmp_path, capsys):
    """With --start/--goal the .scen beside the map is not needed: a broken one used to stop
    `plan` (issue 25, case 14); without them it is still read, and its error named."""
    grid = tmp_path / "m.map"
    grid.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n...\n")
    (tmp_path / "m.map.scen").write_text("version 1\nnot a scenario line\n")
    report = plan_json(capsys, str(grid), "--planner", "astar", "--start", "0,0", "--goal", "1,2")
    assert report["valid"] is True and report["status"] == "solved"
    code, out, err = plan(capsys, str(grid), "--planner", "astar")
    assert_one_line_error(code, out, err, "m.map.scen:2", "expected 9 columns")
