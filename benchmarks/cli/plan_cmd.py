"""`antbench plan`: one planner on one query, judged and measured by the harness's own metrics.

The planner's answer is never taken on trust: the trial runs the harness's own sequence
(`antbench.benchmarks.sequence`: hand over a copy, warm up, timed solve, take back, judge), the
same as a worker of `antbench run`. Exit status: 0 when the planner ran (solved with a valid path,
exhausted or infeasible), 1 when it failed (raised, returned FAILED, or claimed a path that is
invalid), 2 for bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from antbench.benchmarks.cli.options import (
    SEED,
    describe_exit_status,
    positive_seconds,
    whole_number,
)
from antbench.benchmarks.errors import HarnessError, SettingError
from antbench.benchmarks.sequence import SOLVE, TAKE_BACK
from antbench.benchmarks.settings import make_planner, parse_settings
from antbench.maps.checks import unknown_name
from antbench.planners.api import Budget, Problem, Result, Status
from antbench.results.catalogue import ITERATIONS
from antbench.results.labels import iteration_count, iteration_unit

if TYPE_CHECKING:  # `antbench plan --help` stays without numpy
    from antbench.benchmarks.sequence import Outcome
    from antbench.maps.grid import Cell, MotionModel
    from antbench.maps.loaded import LoadedMap


EXIT_STATUS = {
    0: "the planner ran: solved with a valid path, or exhausted, or infeasible",
    1: "the planner failed: it raised, returned failed, or claimed solved with a path the check "
    "finds invalid",
    2: "bad input: unknown map or planner, bad query, --set, --none or budget (one line on stderr)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "map",
        metavar="MAP",
        help="preset name (antbench maps list) or map file: .map, .txt/.grid, .png/.pgm",
    )
    parser.add_argument(
        "--planner",
        required=True,
        metavar="NAME",
        help="registry name (antbench planners) or module:Class (a planner class to import)",
    )
    parser.add_argument("--start", metavar="R,C", help="start cell (row,col); needs --goal")
    parser.add_argument("--goal", metavar="R,C", help="goal cell (row,col); needs --start")
    parser.add_argument(
        "--scenario",
        type=whole_number(minimum=0),
        metavar="N",
        help="query N (from 0) of the .scen file beside the map, instead of the map's default "
        "query",
    )
    parser.add_argument(
        "--seed", type=SEED, default=0, metavar="S", help="random seed (default %(default)s)"
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help='planner parameter (repeatable); VALUE is a TOML value (true, 1.5, "text", [1, 2]); '
        "a bare word is text",
    )
    parser.add_argument(
        "--none",
        action="append",
        default=[],
        metavar="KEY",
        help="set planner parameter KEY to None (repeatable; TOML has no null)",
    )
    parser.add_argument(
        "--postprocess",
        metavar="STEP",
        help="post-process a valid path and measure it too (the *_smoothed metrics); STEP: "
        "shortcut (default: none)",
    )
    parser.add_argument(
        "--budget-iterations",
        type=whole_number(minimum=1),
        metavar="N",
        help="iteration limit, >= 1 (what an iteration is belongs to the planner; default: none)",
    )
    parser.add_argument(
        "--budget-seconds",
        type=positive_seconds,
        metavar="T",
        help="time limit in seconds, > 0 (default: none)",
    )
    parser.add_argument(
        "--plot",
        metavar="OUT.png",
        help="draw the map, the path, start and goal to this file (.png, .svg or .pdf)",
    )
    parser.add_argument(
        "--json", action="store_true", help="print one JSON object (one line) instead of a summary"
    )
    parser.add_argument(
        "--connectivity",
        type=int,
        choices=(4, 8),
        metavar="4|8",
        help="override the map's connectivity (default: the map's own)",
    )
    parser.add_argument(
        "--corner-cutting",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="allow (or forbid) diagonal moves past a blocked corner; default: the map's own",
    )
    describe_exit_status(parser, EXIT_STATUS)


# -- parsing the options ------------------------------------------------------------------------
def parse_cell(text: str, option: str) -> Cell:
    """'R,C' -> (R, C); the error names the option and the text."""
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return int(parts[0]), int(parts[1])
    except ValueError:
        raise HarnessError(
            f"{option} expects R,C (row then column, two integers), got {text!r}"
        ) from None


def parse_postprocess(text: str | None) -> str | None:
    """--postprocess STEP: a name of antbench.maps.smoothing.POSTPROCESSORS."""
    if text is None:
        return None
    from antbench.maps.smoothing import POSTPROCESSORS

    if text not in POSTPROCESSORS:
        raise SettingError(unknown_name("--postprocess step", text, POSTPROCESSORS, "steps"))
    return text


def parse_motion(
    connectivity: int | None, corner_cutting: bool | None, own: MotionModel
) -> MotionModel | None:
    """The motion model asked for, filling what is not given from the map's own."""
    if connectivity is None and corner_cutting is None:
        return None
    from antbench.maps.grid import MotionModel

    conn = own.connectivity if connectivity is None else connectivity
    cut = own.corner_cutting if corner_cutting is None else corner_cutting
    return MotionModel(connectivity=conn, corner_cutting=cut)


# -- the query ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Query:
    problem: Problem
    scenario: int | None
    optimal_source: str | None  # "scen", "dijkstra", or None when the goal is unreachable
    anyangle_cost: float | None = None  # the any-angle optimum (antbench.maps.anyangle)
    anyangle_note: str | None = None  # why it is None


def build_query(args: argparse.Namespace) -> tuple[LoadedMap, Query]:
    """Load the map and make the Problem with its optimum (from the .scen or exact Dijkstra)."""
    from antbench.maps.loading import load

    # a query given on the command line needs no .scen (a broken one must not block it)
    loaded = load(args.map, scenarios=args.start is None or args.goal is None)
    motion = parse_motion(args.connectivity, args.corner_cutting, loaded.map.motion)
    loaded = loaded.with_motion(motion)
    scenario_index = args.scenario
    if (args.start is None) != (args.goal is None):
        raise HarnessError("give both --start R,C and --goal R,C, or neither")
    if scenario_index is not None and args.start is not None:
        raise HarnessError("give either --scenario N or --start/--goal, not both")
    optimal = None
    source = None
    if scenario_index is not None:
        scen = loaded.scenario(scenario_index)
        start, goal, optimal = scen.start, scen.goal, scen.optimal_cost
        source = "scen" if optimal is not None else None
        name = f"{loaded.name}#{scenario_index}"
    elif args.start is not None:
        start, goal = parse_cell(args.start, "--start"), parse_cell(args.goal, "--goal")
        name = f"{loaded.name}:{start[0]},{start[1]}->{goal[0]},{goal[1]}"
    elif loaded.default_start is not None:
        start, goal = loaded.default_start, loaded.default_goal
        name = loaded.name
    else:  # a loaded file with scenarios has scenario 0 as its default query
        raise HarnessError(
            f"map {loaded.name!r} has no default query (no start/goal comments, no .scen beside "
            "it); give --start R,C --goal R,C"
        )
    problem = Problem(loaded.map, start, goal, name=name)  # checks both ends: free, inside
    from antbench.maps.shortest import disagrees, optimal_cost

    exact = optimal_cost(loaded.map, problem.start, problem.goal)
    # a .scen optimum is MovingAI's motion model's, and is used only when it is the exact one
    from antbench.maps.grid import MotionModel

    movingai = loaded.map.motion == MotionModel(8, False)
    if optimal is not None and movingai and disagrees(optimal, exact):
        shown = "unreachable" if exact is None else f"{exact:.6g}"
        print(
            f"antbench: warning: {loaded.source}: scenario {scenario_index} states optimum "
            f"{optimal:.6g}, the exact optimum on this map is {shown}; the exact one is used",
            file=sys.stderr,
        )
    if optimal is None or not movingai or disagrees(optimal, exact):
        optimal, source = exact, "dijkstra" if exact is not None else None
    problem = Problem(loaded.map, problem.start, problem.goal, optimal_cost=optimal, name=name)
    from antbench.maps.anyangle import anyangle_optimum

    anyangle = anyangle_optimum(loaded.map, problem.start, problem.goal, grid_optimum=optimal)
    query = Query(problem, scenario_index, source, anyangle.cost, anyangle.note)
    return loaded, query


# -- running and reporting ------------------------------------------------------------------------
def _jsonable(value: Any) -> Any:
    """Plain JSON: non-finite floats become None, numpy scalars and tuples plain values."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str | bytes):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return str(value)


def planners_answer(outcome: Outcome) -> Result:
    """The answer `plan` reports: the one taken back, or for a planner that raised (sys.exit
    included) or answered something that is not a readable Result, FAILED with one line."""
    if outcome.result is not None:
        return outcome.result
    error = outcome.error
    if outcome.failed_at == SOLVE and error is not None:
        detail = f"exit({error.code!r})" if isinstance(error, SystemExit) else str(error)
        return Result(Status.FAILED, message=f"{type(error).__name__}: {detail}".splitlines()[0])
    return Result(Status.FAILED, message=str(error).splitlines()[0] if str(error) else "")


def run(args: argparse.Namespace) -> int:
    from antbench.benchmarks.cli.output import planner_output_to_stderr
    from antbench.benchmarks.sequence import Query as Asked
    from antbench.benchmarks.sequence import run_sequence
    from antbench.results.catalogue import catalogue_for

    seed = args.seed
    params = parse_settings(args.set, nones=args.none, none_option="--none")
    budget = Budget(iterations=args.budget_iterations, seconds=args.budget_seconds)
    with planner_output_to_stderr():  # a plugin may print when it is imported
        planner = make_planner(args.planner, params, args.none)
    postprocess = parse_postprocess(args.postprocess)
    loaded, query = build_query(args)
    problem = query.problem

    # the harness's own steps, as in a worker of `antbench run` (antbench.benchmarks.sequence):
    # the planner gets its own copy, warmed apart, timed, read once, judged against `problem`
    asked = Asked(
        problem.map,
        problem.start,
        problem.goal,
        optimal_cost=problem.optimal_cost,
        anyangle_cost=query.anyangle_cost,
        name=problem.name,
        postprocess=postprocess,
    )
    with planner_output_to_stderr():
        outcome = run_sequence(planner, asked, budget, seed)
    if isinstance(outcome.error, KeyboardInterrupt):
        raise outcome.error
    if outcome.failed_at not in (None, SOLVE, TAKE_BACK) and outcome.error is not None:
        raise outcome.error  # the harness's own step failed: not the planner's answer
    result, verdict = planners_answer(outcome), outcome.verdict
    report: dict[str, Any] = {
        "planner": args.planner,
        "status": result.status.value,
        "success": verdict.success,
        "message": result.message,
        "map": loaded.name,
        "map_source": loaded.source,
        "motion": {
            "connectivity": problem.map.motion.connectivity,
            "corner_cutting": problem.map.motion.corner_cutting,
        },
        "scenario": query.scenario,
        "start": list(problem.start),
        "goal": list(problem.goal),
        "seed": seed,
        "params": planner.params(),
        # the unit of every iteration count below (the budget's, iter_best, iteration_of_best)
        "iteration_unit": iteration_unit(type(planner).iteration),
        "budget": {"iterations": budget.iterations, "seconds": budget.seconds},
        "optimal_length": problem.optimal_cost,
        "optimal_source": query.optimal_source,
        "anyangle_length": query.anyangle_cost,
        "anyangle_note": query.anyangle_note,
        "postprocess": postprocess,
        "valid": verdict.valid,
        "invalid_reason": verdict.invalid_reason,
        "metrics": verdict.metrics,
        "path": result.path.tolist(),
        "stats": dict(result.stats),
    }
    if args.plot:
        report["plot"] = str(_plot(args.plot, loaded.map, problem, result, args.planner))
    if args.json:
        print(json.dumps(_jsonable(report), allow_nan=False))
    else:
        print(_summary(report, catalogue_for([type(planner)])))
    failed = result.status is Status.FAILED or (
        result.status is Status.SOLVED and not verdict.success
    )
    return 1 if failed else 0


def _plot(out: str, grid: Any, problem: Problem, result: Result, label: str) -> Any:
    from antbench.report.mapplot import save_map_figure

    paths = {label: result.path} if len(result.path) else {}
    title = f"{problem.name}: {label} ({result.status.value})"
    try:
        return save_map_figure(
            out, grid, paths=paths, start=problem.start, goal=problem.goal, title=title
        )
    except OSError as exc:
        raise HarnessError(f"cannot write the plot {out}: {exc.strerror or exc}") from None


def _fmt(value: Any, digits: int = 4) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}f}" if math.isfinite(value) else str(value)
    return str(value)


def _stat(value: Any) -> str:
    if isinstance(value, float) and math.isfinite(value):
        return str(int(value)) if value.is_integer() else f"{value:.6g}"
    return str(value)


def _summary(r: dict[str, Any], known: Any) -> str:
    """The text report; `known` is the catalogue the metrics were measured with."""
    from antbench.maps.grid import MotionModel

    motion = MotionModel(r["motion"]["connectivity"], r["motion"]["corner_cutting"]).describe()
    scen = f" (scenario {r['scenario']})" if r["scenario"] is not None else ""
    lines = [
        f"map        {r['map']}{scen}: {motion}",
        f"query      start {tuple(r['start'])} -> goal {tuple(r['goal'])}",
        f"planner    {r['planner']} (seed {r['seed']}){_params_text(r['params'])}",
        f"status     {r['status']}" + (f": {r['message']}" if r["message"] else ""),
        f"success    {'yes' if r['success'] else 'no'}",
        f"optimum    {_fmt(r['optimal_length'])}"
        + (f" ({r['optimal_source']})" if r["optimal_source"] else "")
        + f"; any-angle {_fmt(r['anyangle_length'])}"
        + (f" ({r['anyangle_note']})" if r["anyangle_note"] else ""),
    ]
    if r["valid"] is not None:
        valid = "yes" if r["valid"] else f"no: {r['invalid_reason']}"
        lines += [f"valid      {valid}", f"points     {len(r['path'])}"]
    else:
        lines.append("path       none")
    lines.append("metrics")
    for name, metric in known.items():
        if name in r["metrics"]:
            text = _metric_text(r["metrics"][name], metric, r["iteration_unit"])
            lines.append(f"  {metric.label:<30} {text}")
    if r["stats"]:
        stats = ", ".join(f"{k}={_stat(v)}" for k, v in r["stats"].items())
        lines.append(f"stats      {stats}")
    if "plot" in r:
        lines.append(f"plot       {r['plot']}")
    return "\n".join(lines)


def _metric_text(value: float, metric: Any, iterations: str) -> str:
    """A metric's value with its unit; a count of the planner's iterations in `iterations`."""
    if metric.unit == "fraction":
        return _percent(value)
    if metric.unit == ITERATIONS:
        return iteration_count(value, iterations)
    if metric.integer:
        return str(int(value))
    return f"{value:.4f}" + (f" {metric.unit}" if metric.unit else "")


def _percent(gap: float | None) -> str:
    if gap is None or not math.isfinite(gap):
        return "-"
    return f"{100 * gap:.2f} %" if abs(gap) >= 5e-5 else "0 %"


def _params_text(params: dict[str, Any]) -> str:
    if not params:
        return ""
    return " {" + ", ".join(f"{k}={v}" for k, v in params.items()) + "}"
