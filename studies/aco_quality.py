"""The ACO quality table: classic against modified on the 20x20 presets, 30 seeds each.

    python -m studies.aco_quality                       # the table in docs/aco.md
    python -m studies.aco_quality --seeds 10 --maps trap-20 \
        --planner "no-marks=aco-modified:mark_dead_ends=false;staged=false" --planner aco-classic

Parameter values are TOML values, read by `antbench.benchmarks.settings` as `antbench plan --set`
reads them (`staged=false`, `rho=0.2`, `mark_rule=stuck`, `stage_bounds=[0.1, 0.9]`).

Each row: one planner on one map under one motion model (8-connected, corner cutting on or off),
over the seeds; path metrics come from `antbench.maps.metrics.measure` (the harness's judgement),
the optimum from `antbench.maps.shortest`. Output is a Markdown table on stdout.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import dataclass

from antbench.benchmarks.settings import parse_settings
from antbench.maps.checks import BadValue, unknown_name
from antbench.maps.grid import MotionModel
from antbench.maps.metrics import measure
from antbench.maps.shortest import optimal_cost
from antbench.planners.aco.configs import ClassicACO, ColonyPlanner, ModifiedACO
from antbench.planners.api import Budget, Problem

PLANNERS = {"aco-classic": ClassicACO, "aco-modified": ModifiedACO}
DEFAULT_MAPS = ("paper-style-20a", "paper-style-20b", "trap-20")


@dataclass(frozen=True)
class Row:
    map: str
    corner_cutting: bool
    label: str
    optimum: float
    solved: int
    seeds: int
    median_length: float
    median_gap: float
    median_turns: float
    median_turn_cost: float
    median_iteration_of_best: float
    median_ms: float


def parse_planner(spec: str) -> tuple[str, ColonyPlanner]:
    """'label=aco-modified:staged=false;turn_weight=0' or just 'aco-classic'."""
    label, _, rest = spec.partition("=") if "=" in spec.split(":")[0] else ("", "", spec)
    name, _, params = rest.partition(":")
    if name not in PLANNERS:
        raise SystemExit(unknown_name("planner", name, list(PLANNERS)))
    try:  # a bad KEY=VALUE or parameter value: one line, not a traceback
        kwargs = parse_settings(filter(None, params.split(";")), option="--planner")
        return label or spec, PLANNERS[name](**kwargs)
    except BadValue as error:
        raise SystemExit(f"aco_quality: error: {error}") from None


def _median(values: list[float]) -> float:
    return statistics.median(values) if values else float("nan")


def evaluate(
    map_name: str, corner_cutting: bool, label: str, planner: ColonyPlanner, seeds: int
) -> Row:
    from antbench.maps.presets import load

    loaded = load(map_name)
    grid = loaded.map.with_motion(MotionModel(8, corner_cutting))
    start, goal = loaded.default_start, loaded.default_goal
    optimum = optimal_cost(grid, start, goal)
    problem = Problem(grid, start, goal, optimal_cost=optimum, name=map_name)
    lengths, gaps, turns, turn_costs, best_at, ms = [], [], [], [], [], []
    for seed in range(seeds):
        began = time.perf_counter()
        result = planner.solve(problem, Budget(), seed)
        ms.append(1000 * (time.perf_counter() - began))
        if not result.solved:
            continue
        metrics = measure(grid, result.path, start, goal, grid_moves=True, optimal_cost=optimum)
        if not metrics.valid:
            raise AssertionError(f"{label} seed {seed}: invalid path: {metrics.invalid_reason}")
        lengths.append(metrics.length)
        gaps.append(100 * metrics.gap)
        turns.append(metrics.turns)
        turn_costs.append(metrics.weighted_turn_cost)
        best_at.append(result.stats["iteration_of_best"])
    return Row(
        map_name, corner_cutting, label, optimum, len(lengths), seeds, _median(lengths),
        _median(gaps), _median(turns), _median(turn_costs), _median(best_at), _median(ms),
    )  # fmt: skip


def _no_minus_zero(value: float) -> float:
    return 0.0 if abs(value) < 0.05 else value  # an optimal median prints as 0.0, not -0.0


def markdown(rows: list[Row]) -> str:
    head = (
        "| map | corner cutting | planner | optimum | success | median length | median gap % "
        "| median turns | median turn cost | median iteration of best | median ms |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
    )
    body = "".join(
        f"| {r.map} | {'on' if r.corner_cutting else 'off'} | {r.label} | {r.optimum:.4f} "
        f"| {r.solved}/{r.seeds} | {r.median_length:.4f} | {_no_minus_zero(r.median_gap):.1f} "
        f"| {r.median_turns:g} | {r.median_turn_cost:.2f} | {r.median_iteration_of_best:g} "
        f"| {r.median_ms:.1f} |\n"
        for r in rows
    )
    return head + body


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m studies.aco_quality",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--maps", default=",".join(DEFAULT_MAPS))
    parser.add_argument("--cut", choices=("both", "on", "off"), default="both")
    parser.add_argument(
        "--planner", action="append", help="label=name:key=value;key=value (repeatable)"
    )
    args = parser.parse_args(argv)
    planners = [parse_planner(s) for s in (args.planner or list(PLANNERS))]
    cuts = {"both": (True, False), "on": (True,), "off": (False,)}[args.cut]
    rows = []
    for map_name in args.maps.split(","):
        for cut in cuts:
            for label, planner in planners:
                rows.append(evaluate(map_name, cut, label, planner, args.seeds))
                print(markdown(rows[-1:]).splitlines()[-1], file=sys.stderr, flush=True)
    print(markdown(rows), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
