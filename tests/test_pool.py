"""Isolated workers: misbehaving planners become recorded failures; every other run is intact."""

from __future__ import annotations

import dataclasses
import json
import pickle
import re
import sys
import types
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, flat, parse_trusted, use_plugins

from antbench.benchmarks.execute import run_trial
from antbench.benchmarks.pool import IsolatedRunner, run_local
from antbench.results.arrays import decode_path, decode_trace

use_plugins()

MISBEHAVING = (
    'name = "misbehaving"\nseeds = 2\ntimeout = 2\n'
    + WALL_MAP
    + OPEN_MAP
    + "".join(
        f'[[planners]]\nplanner = "misbehaving:{cls}"\nlabel = "{label}"\n'
        for cls, label in [
            ("Good", "good"),
            ("Raiser", "raiser"),
            ("Hanger", "hanger"),
            ("Suicide", "suicide"),
            ("WallWalker", "wallwalker"),
        ]
    )
    + '[[planners]]\nplanner = "misbehaving:MemoryHog"\nlabel = "hog"\nmemory_mb = 700\n'
)


def ends_at(row: dict, goal: tuple[int, int]) -> bool:
    """Whether a stored trial's path ends at `goal`."""
    path = decode_path(row["path"])
    return len(path) > 0 and tuple(path[-1]) == goal


@pytest.fixture(scope="module")
def misbehaving_rows():
    suite = parse_trusted(MISBEHAVING)
    rows: list[dict] = []
    started = run_local(suite.trials(), lambda row: rows.append(flat(row)), workers=2)
    return suite, rows, started


def test_every_trial_gets_exactly_one_row(misbehaving_rows):
    suite, rows, _ = misbehaving_rows
    assert sorted(r["trial_key"] for r in rows) == sorted(t.key for t in suite.trials())


def by_label(rows, label):
    found = [r for r in rows if r["planner_label"] == label]
    # 2 maps x 2 seeds; the deterministic Good runs once per map, standing for both seeds
    assert len(found) == (2 if label == "good" else 4)
    return found


def test_failures_are_recorded_with_reasons(misbehaving_rows):
    _, rows, _ = misbehaving_rows
    for row in by_label(rows, "raiser"):
        assert row["status"] == "error" and row["success"] == 0
        assert "Traceback" in row["error"] and "deliberate failure inside solve" in row["error"]
    for row in by_label(rows, "hanger"):
        # it hangs in its warm-up already (one solve on a 4x4 map, bounded by the same timeout)
        assert row["status"] == "timeout" and "2 s" in row["error"] and "warm-up" in row["error"]
        assert row["setup_s"] == pytest.approx(2.0, abs=1.5) and "runtime_s" not in row
    for row in by_label(rows, "suicide"):
        assert row["status"] == "crashed" and "SIGKILL" in row["error"]
    for row in by_label(rows, "hog"):
        assert row["status"] == "memory" and "MemoryError" in row["error"]


def test_a_path_through_a_wall_is_invalid_not_successful(misbehaving_rows):
    _, rows, _ = misbehaving_rows
    # the wall map's goal is (2, 5); the open map's (3, 7)
    wall = [r for r in by_label(rows, "wallwalker") if ends_at(r, (2, 5))]
    assert len(wall) == 2
    for row in wall:
        assert row["status"] == "solved"  # the planner's word ...
        assert row["valid"] == 0 and row["success"] == 0  # ... and the harness's judgement
        assert "blocked" in row["invalid_reason"]
        assert "length" not in row and "gap" not in row
    open_rows = [r for r in by_label(rows, "wallwalker") if r not in wall]
    assert all(r["valid"] == 1 and r["success"] == 1 for r in open_rows)


def test_good_runs_are_intact_and_measured_by_the_harness(misbehaving_rows):
    suite, rows, _ = misbehaving_rows
    optima = {p.key: p.optimal_cost for m in suite.maps for p in m.problems}
    for row in by_label(rows, "good"):
        assert row["status"] == "solved" and row["valid"] == 1 and row["success"] == 1
        assert row["error"] is None
        # BFS takes fewest moves; on these maps that is also the optimum
        assert row["length"] == pytest.approx(optima[row["problem_key"]])
        assert row["gap"] == pytest.approx(0.0, abs=1e-12)
        assert row["runtime_s"] >= 0 and row["cpu_s"] >= 0 and row["peak_rss_mb"] > 0
        assert json.loads(row["stats_json"])["seed"] == row["seed"] == 0
        assert row["seeds"] == [0, 1]  # the one run stands for both seeds of the suite
        assert json.loads(row["provenance_json"])["class"] == "misbehaving:Good"
        assert decode_trace(row["trace"])["best_cost"].tolist() == [row["length"]]
        assert row["time_best_s"] == 0.0 and row["iter_best"] == 1


def test_dead_workers_are_replaced(misbehaving_rows):
    _, rows, started = misbehaving_rows
    # 4 hangs + 4 kills + 4 memory exits each cost a worker process (replaced when next needed)
    assert started >= 12  # at least 10 replacements, the last deaths need none
    assert len({r["worker"] for r in rows}) >= 8


def test_runner_runs_again_after_a_crash():
    suite = parse_trusted(
        'name = "x"\nseeds = 1\n'
        + OPEN_MAP
        + '[[planners]]\nplanner = "misbehaving:Suicide"\n'
        + '[[planners]]\nplanner = "misbehaving:Good"\n'
    )
    crash, good = suite.trials()
    runner = IsolatedRunner()
    try:
        assert runner.run(crash)["status"] == "crashed"
        assert runner.run(good)["status"] == "solved"
        first = runner.run(good)["worker"]
        assert runner.run(good)["worker"] == first  # a healthy worker is reused
        assert runner.started == 2
    finally:
        runner.close()


def test_in_process_rows_match_isolated_rows():
    suite = parse_trusted(
        'name = "x"\nseeds = [4]\n' + WALL_MAP + '[[planners]]\nplanner = "misbehaving:Good"\n'
    )
    (trial,) = suite.trials()
    runner = IsolatedRunner()
    try:
        isolated = flat(runner.run(trial))
    finally:
        runner.close()
    local = flat(run_trial(trial))
    for key in (
        "status",
        "valid",
        "success",
        "length",
        "turns",
        "path",
        "gap",
        "weighted_turn_cost",
        "turns_45",
        "trial_key",
    ):
        assert isolated[key] == local[key], key


# -- the planner travels with the trial ------------------------------------------------------------
def _good_trials(seeds: str = "[0, 1]") -> list:
    return parse_trusted(
        f'name = "x"\nseeds = {seeds}\n'
        + WALL_MAP
        + '[[planners]]\nplanner = "misbehaving:SeededGood"\n'
    ).trials()


def test_the_worker_runs_the_pickled_planner_and_imports_no_class_target():
    """The provenance's class target names nothing importable; the worker never looks at it."""
    nowhere = "no_such_module_anywhere:Nowhere"
    trials = [
        dataclasses.replace(t, provenance={**t.provenance, "class": nowhere})
        for t in _good_trials()
    ]
    assert [t.key for t in trials] == [t.key for t in _good_trials()]  # provenance is no key
    rows: list[dict] = []
    run_local(trials, rows.append, workers=1)
    assert sorted(r["trial_key"] for r in rows) == sorted(t.key for t in trials)
    for row in rows:
        assert row["status"] == "solved" and row["success"] == 1, row["error"]
        assert json.loads(row["provenance_json"])["class"] == nowhere  # as the parent had it


def test_the_trial_carries_the_instance_the_suite_built():
    suite = parse_trusted(
        'name = "x"\nseeds = 1\n' + WALL_MAP + '[[planners]]\nplanner = "misbehaving:Good"\n'
        "grid = { delay = [0.0, 0.01] }\n"
    )
    for entry, trial in zip(suite.planners, suite.trials(), strict=True):
        assert trial.planner is entry.instance
        assert trial.planner.params() == {"delay": trial.params["delay"]}
        copy = pickle.loads(pickle.dumps(trial))
        assert copy.planner == trial.planner and copy.key == trial.key


PARENT_ONLY = '''
from dataclasses import dataclass
from misbehaving import Good


@dataclass(frozen=True)
class ParentOnly(Good):
    """Exists in the parent process only: a worker cannot unpickle it."""
'''


def test_a_planner_the_worker_cannot_unpickle_is_an_error_row(monkeypatch):
    module = types.ModuleType("antbench_parent_only")
    monkeypatch.setitem(sys.modules, module.__name__, module)
    exec(PARENT_ONLY, module.__dict__)
    (trial,) = _good_trials("1")
    orphan = dataclasses.replace(trial, planner=module.ParentOnly())
    runner = IsolatedRunner()
    try:
        row = runner.run(orphan)
        assert row["status"] == "error" and row["trial_key"] == orphan.key
        assert "could not unpickle" in row["error"] and "antbench_parent_only" in row["error"]
        assert runner.run(trial)["status"] == "solved"
        assert runner.started == 1  # the worker survived the bad trial
    finally:
        runner.close()


# -- the harness's own work is not the planner's (issue 10) ---------------------------------------
def _one_trial(planner: str, extra: str = "", grid: str = WALL_MAP):
    (trial,) = parse_trusted(
        f'name = "x"\nseeds = 1\ntimeout = 5\n{extra}'
        + grid
        + f'[[planners]]\nplanner = "{planner}"\n'
    ).trials()
    return trial


def test_the_warm_up_runs_once_per_class_and_worker_and_is_recorded_apart():
    trials = _good_trials("[0, 1, 2]")
    runner = IsolatedRunner()
    try:
        rows = [flat(runner.run(t)) for t in trials]
    finally:
        runner.close()
    assert [r["setup_s"] > 0 for r in rows] == [True, False, False]
    assert all(r["setup_s"] == 0.0 for r in rows[1:])
    assert len({r["worker"] for r in rows}) == 1


def test_a_memory_limit_below_what_the_worker_maps_is_a_memory_row(monkeypatch):
    """memory_mb = 1 was recorded as `error`: a MemoryError anywhere in a trial, the harness's
    own work included, is `memory`, with the limit and what the worker maps already."""
    row = flat(run_isolated(_one_trial("hostile:HugePath", "memory_mb = 1\n")))
    assert row["status"] == "memory", row["error"]
    assert "limit is 1 MB" in row["error"] and "MemoryError" in row["error"]
    import antbench.benchmarks.handover as handover

    def no_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(handover.Handover, "of", no_memory)
    row = run_trial(_one_trial("misbehaving:Good", "memory_mb = 1\n"))
    assert row["status"] == "memory" and "MemoryError in building the problem" in row["error"]


def run_isolated(trial):
    runner = IsolatedRunner()
    try:
        return runner.run(trial)
    finally:
        runner.close()


def test_measuring_has_its_own_bound_and_reason(monkeypatch):
    """A path the harness cannot measure in time is not the planner's timeout: the row keeps the
    planner's status and runtime and says why it was not judged."""
    import antbench.benchmarks.pool as pool

    monkeypatch.setattr(pool, "MEASURE_S", 0.01)  # far less than 1,000,000 points take
    # and a trace of 2,000,000 rows of noise: compressing it into the row takes seconds, longer
    # than the parent's look at the measuring mark (`POLL_S`, once a second), while reading the
    # answer back stays short (without it, with paths stored as binary arrays, measuring the
    # path alone could end before the parent looked)
    trial = _one_trial("hostile:HugePath")
    huge = dataclasses.replace(trial, planner=type(trial.planner)(trace_rows=2_000_000))
    row = flat(run_isolated(huge))
    assert row["status"] == "solved" and row["valid"] == 0 and row["success"] == 0
    reason = row["invalid_reason"]
    pattern = r"could not measure the returned path \(100\d{4} points\) within 0.01 s"
    assert re.search(pattern, reason)
    assert "not the planner's timeout" in reason
    assert row["runtime_s"] < 5 and "length" not in row


def test_an_answer_that_cannot_be_taken_back_keeps_the_planners_status(monkeypatch):
    """The answer's status and point count are told to the parent as `solve` returns, before
    the answer is taken back: a row the harness could not measure within its bound kept no
    status (recorded `error`) when taking the answer back was what took too long. The trace
    here never comes, so the harness's bound ends the trial whenever the parent looks."""
    import antbench.benchmarks.pool as pool

    monkeypatch.setattr(pool, "MEASURE_S", 0.01)
    row = flat(run_isolated(_one_trial("hostile:EndlessTakeBack")))
    assert row["status"] == "solved" and row["valid"] == 0 and row["success"] == 0
    assert re.search(r"could not measure the returned path \(\d+ points\)", row["invalid_reason"])
    assert "(0 points)" not in row["invalid_reason"]


def test_a_path_beyond_the_measured_size_is_invalid_and_not_stored(monkeypatch):
    import antbench.benchmarks.sequence as sequence

    monkeypatch.setattr(sequence, "MAX_PATH_POINTS", 1000)
    trial = _one_trial("hostile:HugePath")
    row = flat(run_trial(dataclasses.replace(trial, planner=type(trial.planner)(points=2000))))
    assert row["status"] == "solved" and row["valid"] == 0 and row["success"] == 0
    reason = row["invalid_reason"]
    assert re.search(r"the path has 20\d\d points, more than the harness measures \(1000\)", reason)
    assert row.get("path") is None and "measured_length" not in row


def test_the_planner_gets_a_copy_and_the_keys_come_from_the_harness():
    """The map the planner is handed is not the trial's own; changing it changes no key."""
    trial = _one_trial("hostile:ClearsTheMap")
    key, map_key = trial.key, trial.map_key
    row = flat(run_trial(trial))
    assert row["trial_key"] == key and row["map_key"] == map_key
    assert trial.map.blocked[1, 1]  # the trial's own copy still has its wall
    assert row["valid"] == 0 and "the map's cells" in row["invalid_reason"]


def test_a_huge_message_is_cut_and_says_so(tmp_path):
    """A planner's 200 MB message was stored as is, and one of 600 MB read as garbage in the
    harness's pipe (issue 25, case 11): messages and error texts keep their first 20,000
    characters and say how long they were; the row is stored like any other."""
    from antbench.results.store import ResultStore
    from antbench.results.values import MAX_MESSAGE_CHARS

    size = 30_000_000
    suite = parse_trusted(
        'name = "chatty"\nseeds = 1\ntimeout = 60\n'
        + WALL_MAP
        + f'[[planners]]\nplanner = "misbehaving:Chatty"\nparams = {{ size = {size} }}\n'
        + '[[planners]]\nplanner = "misbehaving:Chatty"\nlabel = "raises"\n'
        + f"params = {{ size = {size}, raises = true }}\n"
    )
    db = tmp_path / "r.db"
    rows: list[dict] = []
    with ResultStore(db) as store:
        run_id = store.begin_run(suite, {}, backend="local", workers=1, planned=2, skipped=0)
        run_local(suite.trials(), lambda row: (rows.append(row), store.add_trial(run_id, row)))
    assert len(rows) == 2
    for row in rows:
        text = row["error"]
        assert len(text) < MAX_MESSAGE_CHARS + 200 and "blah blah" in text
        assert text.endswith("characters, of which the first 20,000 are kept]")
    (message,) = (r for r in rows if r["planner_label"] == "misbehaving:Chatty")
    assert message["status"] == "failed"
    assert message["error"].endswith(f"[cut by the harness: {size:,} characters, of which the "
                                     "first 20,000 are kept]")  # fmt: skip
    (raised,) = (r for r in rows if r["planner_label"] == "raises")
    assert raised["status"] == "error" and raised["error"].startswith("Traceback")
    assert db.stat().st_size < 5_000_000
