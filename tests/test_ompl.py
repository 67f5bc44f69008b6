"""OMPL planners: exact-rule paths on traps and mazes, budgets, seeds across processes, silence.

The conformance checks (tests/test_conformance.py) run over every OMPL planner too; these tests
cover what is particular to the OMPL adapter.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

# ompl is a hard dependency (pyproject.toml): a broken install must fail these tests, never skip
# them (issue 25, case 17: importorskip hid it)
import ompl  # noqa: F401
import pytest

from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.validation import invalid_reason
from antbench.planners.api import Budget, Problem, Status
from antbench.planners.errors import InvalidParameterError
from antbench.planners.ompl_planners import BITStar, InformedRRTStar, PRMStar, RRTConnect, RRTStar

REPO = Path(__file__).resolve().parents[1]
PLANNERS = [RRTStar, InformedRRTStar, RRTConnect, PRMStar, BITStar]
PLANNER_IDS = [cls.name for cls in PLANNERS]
# Iterations mean different things per planner (see docs/ompl.md): budgets of similar work.
ITERATIONS = {"rrtstar": 3000, "informed-rrtstar": 3000, "rrtconnect": 3000, "prmstar": 800,
              "bitstar": 10000}  # fmt: skip
SEEDS = 10  # per map, planner and motion model
MOTIONS = [MotionModel(8, False), MotionModel(8, True)]
MOTION_IDS = ["no-cutting", "cutting"]


def concave_trap(motion: MotionModel) -> Problem:
    """40x40: the start sits deep inside a U whose mouth faces away from the goal."""
    blocked = np.zeros((40, 40), dtype=bool)
    blocked[8:32, 28] = True  # back wall, facing the goal
    blocked[8, 12:29] = True
    blocked[31, 12:29] = True
    blocked[14, 18:28] = True  # a shelf inside the U: more concave pockets
    grid = GridMap(blocked, name="test-concave-trap", motion=motion)
    return Problem(grid, (20, 24), (20, 36), name=grid.name)


def maze(motion: MotionModel, seed: int = 7, cells: int = 7) -> Problem:
    """A perfect maze (depth-first carving on a lattice), corridors one cell wide."""
    rng = np.random.default_rng(seed)
    size = 2 * cells + 1
    blocked = np.ones((size, size), dtype=bool)
    seen = np.zeros((cells, cells), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    blocked[1, 1] = False
    while stack:
        r, c = stack[-1]
        options = [
            (r + dr, c + dc)
            for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0))
            if 0 <= r + dr < cells and 0 <= c + dc < cells and not seen[r + dr, c + dc]
        ]
        if not options:
            stack.pop()
            continue
        nr, nc = options[rng.integers(len(options))]
        seen[nr, nc] = True
        blocked[2 * nr + 1, 2 * nc + 1] = False
        blocked[r + nr + 1, c + nc + 1] = False
        stack.append((nr, nc))
    grid = GridMap(blocked, name=f"test-maze-{cells}-s{seed}", motion=motion)
    return Problem(grid, (1, 1), (size - 2, size - 2), name=grid.name)


def walled_goal() -> Problem:
    blocked = np.zeros((20, 20), dtype=bool)
    blocked[8:13, 8:13] = True
    blocked[10, 10] = False
    return Problem(GridMap(blocked, name="test-walled-goal"), (1, 1), (10, 10))


def length(path: np.ndarray) -> float:
    return float(np.sum(np.hypot(*np.diff(path, axis=0).T))) if len(path) > 1 else 0.0


@pytest.mark.parametrize("motion", MOTIONS, ids=MOTION_IDS)
@pytest.mark.parametrize("cls", PLANNERS, ids=PLANNER_IDS)
def test_every_returned_path_passes_the_harness_check(cls, motion):
    planner = cls()
    budget = Budget(iterations=ITERATIONS[cls.name], seconds=20.0)
    solved = {}
    for problem in (concave_trap(motion), maze(motion)):
        solved[problem.name] = 0
        for seed in range(SEEDS):
            result = planner.solve(problem, budget, seed)
            assert result.status in (Status.SOLVED, Status.EXHAUSTED), result.message
            if result.solved:
                solved[problem.name] += 1
                reason = invalid_reason(
                    problem.map, result.path, problem.start, problem.goal, grid_moves=False
                )
                assert reason is None, f"{cls.name} {problem.name} seed {seed}: {reason}"
                assert math.isclose(length(result.path), result.stats["raw_length"])
            else:
                assert len(result.path) == 0
    # A check that judged nothing would prove nothing: most runs must have produced a path.
    assert min(solved.values()) >= SEEDS // 2, f"{cls.name}: solved runs per map {solved}"


def test_motion_check_is_the_harness_rule():
    """Two blocked cells touching at a corner: a segment through that corner point is valid with
    corner cutting only; a segment grazing a blocked cell's edge likewise; both rules agree
    elsewhere. The validator OMPL calls is `segment_clear` with the motion model's rule."""
    from antbench.planners._ompl_runtime import load_ompl
    from antbench.planners._ompl_space import build_setup

    load_ompl()
    blocked = np.zeros((6, 6), dtype=bool)
    blocked[2, 2] = blocked[3, 3] = True
    # (2, 2) and (3, 3) touch at the point (2.5, 2.5); (closed rule ok, open rule ok) per segment.
    segments = {
        "through the touching corner": ((2.0, 3.0), (3.0, 2.0), False, True),
        "along a blocked edge": ((1.5, 0.0), (1.5, 5.0), False, True),
        "clear of everything": ((0.0, 0.0), (0.0, 5.0), True, True),
        "into a blocked cell": ((0.0, 0.0), (2.0, 2.0), False, False),
    }
    for motion in (MotionModel(8, False), MotionModel(8, True)):
        grid = GridMap(blocked, name="corner", motion=motion)
        setup = build_setup(Problem(grid, (0, 0), (5, 5)))
        for name, (a, b, closed_ok, open_ok) in segments.items():
            s1, s2 = setup.info.allocState(), setup.info.allocState()
            s1[0], s1[1] = a
            s2[0], s2[1] = b
            expected = open_ok if motion.corner_cutting else closed_ok
            assert setup.motion.checkMotion(s1, s2) is expected, (motion, name)
            reason = invalid_reason(grid, np.array([a, b]), a, b, grid_moves=False)
            assert (reason is None) is expected, (motion, name, reason)


@pytest.mark.parametrize("cls", PLANNERS, ids=PLANNER_IDS)
def test_unreachable_goal_is_exhausted_never_solved(cls):
    problem = walled_goal()
    for seed in range(3):
        result = cls().solve(problem, Budget(iterations=400), seed)
        assert result.status is Status.EXHAUSTED, (seed, result.status, result.message)
        assert len(result.path) == 0
        assert result.trace.iteration[-1] <= 400
        assert np.all(np.isinf(result.trace.best_cost))


def test_approximate_solution_is_not_reported_as_solved():
    """OMPL's own view of the unreachable query: an approximate path exists, yet not SOLVED."""
    from antbench.planners import _ompl_run, _ompl_space
    from antbench.planners._ompl_runtime import load_ompl, seed_ompl

    _, og, ou = load_ompl()
    seed_ompl(ou, 1)
    problem = walled_goal()
    setup = _ompl_space.build_setup(problem)
    planner = og.RRTstar(setup.info)
    setup.simple.setPlanner(planner)
    setup.simple.setup()
    schedule = _ompl_run.make_schedule(300, None, 5)
    outcome = _ompl_run.run_tree(
        setup, planner, Budget(iterations=300).start(), schedule,
        counts_iterations=True, optimizing=True,
    )  # fmt: skip
    assert setup.simple.haveSolutionPath() and not setup.simple.haveExactSolutionPath()
    assert not outcome.exact and outcome.points is None
    assert RRTStar().solve(problem, Budget(iterations=300), 1).status is Status.EXHAUSTED


def _wall_problem() -> Problem:
    blocked = np.zeros((60, 60), dtype=bool)
    blocked[5:55, 30] = True
    blocked[30, 5:30] = True
    return Problem(GridMap(blocked, name="test-wall-60"), (40, 10), (20, 50))


@pytest.mark.parametrize("cls", [RRTStar, InformedRRTStar, BITStar], ids=lambda c: c.name)
def test_slicing_does_not_change_the_run(cls):
    """The trace is read between `solve` slices that continue the same tree: the path after N
    iterations is the same whether the run was cut into 2 slices or 40."""
    budget = Budget(iterations=ITERATIONS[cls.name])
    coarse = cls(trace_points=2).solve(_wall_problem(), budget, 4)
    fine = cls(trace_points=40).solve(_wall_problem(), budget, 4)
    assert coarse.solved and fine.solved
    assert np.array_equal(coarse.path, fine.path)
    assert len(fine.trace) > len(coarse.trace)


def test_trace_catches_the_first_solution_exactly():
    """The trace's first finite row is the iteration where RRT* first reached the goal: one
    iteration less and the same seed gives no solution, that many gives one."""
    problem = _wall_problem()
    result = RRTStar().solve(problem, Budget(iterations=1500), 2)
    assert result.solved
    costs, iterations = result.trace.best_cost, result.trace.iteration
    first = int(iterations[np.argmax(np.isfinite(costs))])
    assert np.all(np.diff(costs[np.isfinite(costs)]) <= 0)
    assert RRTStar().solve(problem, Budget(iterations=first), 2).solved
    assert not RRTStar().solve(problem, Budget(iterations=first - 1), 2).solved


@pytest.mark.parametrize("cls", PLANNERS, ids=PLANNER_IDS)
def test_time_budget_alone_is_honoured_in_iterations_and_trace(cls):
    result = cls().solve(_wall_problem(), Budget(seconds=0.2), 0)
    assert result.status in (Status.SOLVED, Status.EXHAUSTED)
    assert len(result.trace) >= 1
    assert np.all(np.diff(result.trace.seconds) >= 0)


_SUBPROCESS_RUN = textwrap.dedent(
    """
    import hashlib, json, sys
    import numpy as np
    from antbench.maps.grid import GridMap
    from antbench.planners.api import Budget, Problem
    from antbench.planners import ompl_planners

    blocked = np.zeros((60, 60), dtype=bool)
    blocked[5:55, 30] = True
    blocked[30, 5:30] = True
    problem = Problem(GridMap(blocked, name="wall"), (40, 10), (20, 50))
    out = {}
    for name, iterations in json.loads(sys.argv[1]).items():
        cls = getattr(ompl_planners, name)
        result = cls(simplify=True).solve(problem, Budget(iterations=iterations), int(sys.argv[2]))
        out[name] = [result.status.value, hashlib.sha1(result.path.tobytes()).hexdigest(),
                     result.trace.best_cost.tolist(), result.trace.iteration.tolist()]
    print(json.dumps(out))
    """
)


def _run_in_subprocess(code: str, *args: str, env: dict | None = None):
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, **(env or {})},
        timeout=300,
    )


def test_same_seed_same_path_in_two_processes():
    plan = {"RRTStar": 600, "RRTConnect": 2000, "PRMStar": 400, "BITStar": 4000}
    runs = [_run_in_subprocess(_SUBPROCESS_RUN, json.dumps(plan), "11") for _ in range(2)]
    for run in runs:
        assert run.returncode == 0, run.stderr
    first, second = (json.loads(run.stdout) for run in runs)
    assert first == second
    assert all(status == "solved" for status, *_ in first.values()), first
    other = json.loads(_run_in_subprocess(_SUBPROCESS_RUN, json.dumps(plan), "12").stdout)
    assert any(other[name][1] != first[name][1] for name in plan)


def test_quiet_by_default_and_no_binding_report_at_exit():
    """A solve of every planner prints nothing: no OMPL log, no nanobind leak report at exit."""
    plan = {"RRTStar": 200, "InformedRRTStar": 200, "RRTConnect": 500, "PRMStar": 200,
            "BITStar": 1000}  # fmt: skip
    run = _run_in_subprocess(
        _SUBPROCESS_RUN.replace("print(json.dumps(out))", ""), json.dumps(plan), "3"
    )
    assert run.returncode == 0
    assert run.stdout == "" and run.stderr == "", run.stdout + run.stderr


def test_log_on_when_asked():
    run = _run_in_subprocess(_SUBPROCESS_RUN, json.dumps({"RRTStar": 100}), "3",
                             env={"ANTBENCH_OMPL_LOG": "info"})  # fmt: skip
    assert run.returncode == 0
    assert "RRTstar" in run.stdout + run.stderr  # OMPL's own INFO lines name the planner


def test_bad_log_level_is_a_clear_error(monkeypatch):
    monkeypatch.setenv("ANTBENCH_OMPL_LOG", "loud")
    with pytest.raises(InvalidParameterError, match="ANTBENCH_OMPL_LOG"):
        RRTStar().solve(_wall_problem(), Budget(iterations=10), 0)


def test_import_is_light_and_missing_ompl_fails_clearly():
    code = textwrap.dedent(
        """
        import sys
        import antbench.planners.ompl_planners as op
        assert "ompl" not in sys.modules, "importing the planners imported ompl"
        sys.modules["ompl"] = None  # as if the wheel were not installed
        import numpy as np
        from antbench.maps.grid import GridMap
        from antbench.planners.api import Budget, Problem
        from antbench.planners.astar import AStar
        problem = Problem(GridMap(np.zeros((5, 5), dtype=bool)), (0, 0), (4, 4))
        result = op.RRTStar().solve(problem, Budget(iterations=10), 0)
        print(result.status.value, "|", result.message)
        print(AStar().solve(problem, Budget(iterations=100), 0).status.value)
        """
    )
    run = _run_in_subprocess(code)
    assert run.returncode == 0, run.stderr
    first, second = run.stdout.strip().splitlines()
    assert first.startswith("failed |") and "pip install ompl" in first
    assert second == "solved"


def test_simplify_is_off_by_default_and_recorded():
    problem = _wall_problem()
    plain = RRTStar().solve(problem, Budget(iterations=800), 5)
    assert RRTStar().params()["simplify"] is False
    assert "simplified_length" not in plain.stats
    simple = RRTStar(simplify=True).solve(problem, Budget(iterations=800), 5)
    assert RRTStar(simplify=True).params()["simplify"] is True
    assert simple.solved and plain.solved
    assert simple.stats["raw_length"] == plain.stats["raw_length"]
    assert simple.stats["simplified_length"] <= simple.stats["raw_length"] + 1e-9
    assert math.isclose(length(simple.path), simple.stats["simplified_length"])
    assert (
        invalid_reason(problem.map, simple.path, problem.start, problem.goal, grid_moves=False)
        is None
    )


def test_dataclass_fields_reach_ompl_setters():
    from antbench.planners._ompl_runtime import load_ompl
    from antbench.planners._ompl_space import build_setup

    _, og, _ = load_ompl()
    problem = _wall_problem()
    setup = build_setup(problem)
    rrt = og.RRTstar(setup.info)
    RRTStar(range=3.5, goal_bias=0.2, rewire_factor=2.0, k_nearest=False)._configure(rrt, problem)
    assert (rrt.getRange(), rrt.getGoalBias(), rrt.getRewireFactor(), rrt.getKNearest()) == (
        3.5, 0.2, 2.0, False,
    )  # fmt: skip
    bit = og.BITstar(setup.info)
    BITStar(samples_per_batch=37, pruning=False, rewire_factor=1.5)._configure(bit, problem)
    assert (bit.getSamplesPerBatch(), bit.getPruning(), bit.getRewireFactor()) == (37, False, 1.5)
    connect = og.RRTConnect(setup.info)
    RRTConnect(range=2.5)._configure(connect, problem)
    assert connect.getRange() == 2.5


@pytest.mark.parametrize("cls", [RRTStar, InformedRRTStar, RRTConnect], ids=lambda c: c.name)
def test_range_comes_from_the_grid_and_ompls_own_is_one_parameter_away(cls):
    from antbench.planners._ompl_range import grid_range

    problem = _wall_problem()
    budget = Budget(iterations=300)
    chosen = cls().solve(problem, budget, 0)
    assert chosen.stats["range"] == pytest.approx(grid_range(problem.map))
    own = cls(range_source="ompl").solve(problem, budget, 0)
    # OMPL's default: a fifth of the space's diagonal, the map being [-0.5, H - 0.5] x [...]
    assert own.stats["range"] == pytest.approx(0.2 * math.hypot(*problem.map.shape))
    assert cls(range=2.5, range_source="ompl").solve(problem, budget, 0).stats["range"] == 2.5
    assert chosen.stats["samples"] == chosen.stats["iterations"] > 0


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: RRTStar(range=-1.0), "range"),
        (lambda: RRTStar(range_source="diagonal"), "range_source"),
        (lambda: RRTConnect(range_source=""), "range_source"),
        (lambda: RRTStar(goal_bias=1.5), "goal_bias"),
        (lambda: InformedRRTStar(rewire_factor=0.0), "rewire_factor"),
        (lambda: BITStar(samples_per_batch=0), "samples_per_batch"),
        (lambda: PRMStar(trace_points=0), "trace_points"),
        (lambda: RRTConnect(simplify="yes"), "simplify"),
    ],
)
def test_bad_parameters_name_the_field(make, field):
    with pytest.raises(InvalidParameterError, match=field):
        make()


def test_default_cap_applies_without_limits():
    result = PRMStar(default_iterations=150).solve(_wall_problem(), Budget(), 0)
    assert result.stats["iterations"] == 150
    assert result.trace.iteration[-1] == 150


@pytest.mark.parametrize("cls", [RRTStar, InformedRRTStar, BITStar], ids=lambda c: c.name)
def test_time_budget_run_replays_from_its_iteration_count(cls):
    """Under a time budget the iteration count varies, but the run is the seeded run cut there:
    the same seed with an iteration budget of that count gives the same path."""
    timed = cls().solve(_wall_problem(), Budget(seconds=0.2), 9)
    replay = cls().solve(_wall_problem(), Budget(iterations=int(timed.stats["iterations"])), 9)
    assert timed.status is replay.status
    assert np.array_equal(timed.path, replay.path)


def test_rrtconnect_path_does_not_depend_on_the_budget():
    """RRTConnect stops at its first path, so any budget that reaches it gives the same one."""
    for seed in range(3):
        timed = RRTConnect().solve(_wall_problem(), Budget(seconds=0.3), seed)
        counted = RRTConnect(trace_points=2).solve(_wall_problem(), Budget(iterations=10**5), seed)
        assert timed.solved and counted.solved
        assert np.array_equal(timed.path, counted.path)


@pytest.mark.parametrize("points", [1, 2, 40])
def test_slice_schedule_ends_at_the_budget(points):
    from antbench.planners._ompl_run import make_schedule

    by_iterations = make_schedule(1234, None, points).iteration_ends
    assert by_iterations[-1] == 1234 and len(by_iterations) <= points
    assert list(by_iterations) == sorted(set(by_iterations))
    by_seconds = make_schedule(None, 0.7, points).second_ends
    assert by_seconds[-1] == 0.7 and len(by_seconds) == points
    assert (
        RRTStar(trace_points=points)
        .solve(_wall_problem(), Budget(iterations=300), 0)
        .stats["iterations"]
        == 300
    )


def test_distinct_seeds_stay_distinct_and_seeds_beyond_the_rule_are_refused():
    """OMPL takes a nonzero 32-bit seed: the seed rule's range maps onto it one to one, and a seed
    outside it (which would wrap onto another) is a FAILED result saying so."""
    from antbench.maps.checks import SEED_MAX
    from antbench.planners._ompl_runtime import ompl_seed

    assert ompl_seed(0) == 1 and ompl_seed(SEED_MAX) == 2**32 - 1
    assert len({ompl_seed(s) for s in (0, 1, SEED_MAX - 1, SEED_MAX)}) == 4
    problem = maze(MotionModel())
    for seed in (-1, SEED_MAX + 1):
        result = RRTStar().solve(problem, Budget(iterations=50), seed)
        assert result.status is Status.FAILED and "[0, 4294967294]" in result.message
    assert RRTStar().solve(problem, Budget(iterations=50), SEED_MAX).status is not Status.FAILED
