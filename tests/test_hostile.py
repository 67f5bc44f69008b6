"""A hostile plugin (tests/plugins/hostile.py) runs beside `astar` in one suite, on the local pool
with two workers and on a dask LocalCluster: every trial is recorded with its reason, astar's rows
are those of a clean run, and no path through a wall is ever stored as valid.
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, plugin_env, rows, use_plugins, write_suite

from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.validation import invalid_reason
from antbench.results.arrays import decode_path

use_plugins()  # before the cluster starts: its worker processes inherit PYTHONPATH
ANTBENCH = [sys.executable, "-m", "antbench.benchmarks.cli"]

HOSTILE = {  # label -> class in tests/plugins/hostile.py (or module:Class)
    "raises": "hostile:Raises",
    "hangs": "hostile:Hangs",
    "hangs-later": "hostile:HangsAfterWarmUp",
    "exits": "hostile:Exits",
    "hard-exits": "hostile:HardExits",
    "kills-itself": "hostile:KillsItself",
    "allocates": "hostile:Allocates",
    "clears-the-map": "hostile:ClearsTheMap",
    "writes-memory": "hostile:WritesMemory",
    "moves-the-goal": "hostile:MovesTheGoal",
    "walks-through-walls": "hostile:WalksThroughWalls",
    "floods": "hostile:Floods",
    "huge-path": "hostile:HugePath",  # 1,000,000 points
    "non-finite": "hostile:NonFinite",
    "returns-junk": "hostile:ReturnsJunk",
    "shifty-result": "hostile:ShiftyResult",
    "writes-into-the-pipe": "hostile:WritesIntoThePipe",
    "exits-in-worker": "hostile_exit_in_worker:ExitsInWorker",
    "closes-every-descriptor": "hostile:ClosesEveryDescriptor",
    "patches-the-judge": "hostile:PatchesTheJudge",
    "leaves-spinning-threads": "hostile:LeavesSpinningThreads",
    "swaps-the-query-map": "hostile:SwapsTheQueryMap",
    "forges-a-row": "hostile:ForgesARow",
}
TIMEOUT_S = 2
# Measuring its 1,000,000 points takes the harness about 4 s on the development VM (more under
# load); making them takes the planner a few hundredths of a second (up to a second under load).
HUGE_PATH_TIMEOUT_S = 3.0
HEAD = f"seeds = 1\ntimeout = {TIMEOUT_S}\n" + WALL_MAP + OPEN_MAP
ASTAR = '[[planners]]\nplanner = "astar"\n'
HOSTILE_PLANNERS = "".join(
    f'[[planners]]\nplanner = "{target}"\nlabel = "{label}"\n'
    + ("memory_mb = 1200\n" if label == "allocates" else "")
    + (f"timeout = {HUGE_PATH_TIMEOUT_S}\n" if label == "huge-path" else "")
    for label, target in HOSTILE.items()
)
# what a clean run and a hostile run must agree on for astar (not timings, nor the graph cache,
# which depends on what else a worker ran before)
SAME = ("trial_key", "status", "success", "valid", "invalid_reason", "path", "length", "gap")
SAME += ("turns", "weighted_turn_cost", "measured_length", "iter_best", "error")


def ends_at(row: dict, goal: tuple[int, int]) -> bool:
    """Whether a stored trial's path ends at `goal`."""
    path = decode_path(row["path"])
    return len(path) > 0 and tuple(path[-1]) == goal


def antbench(*args: str) -> subprocess.CompletedProcess:
    done = subprocess.run(
        [*ANTBENCH, *args], env=plugin_env(), capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, f"antbench {args}: {done.returncode}\n{done.stderr[-3000:]}"
    return done


def run_suite(folder: Path, body: str, *extra: str) -> list[dict]:
    suite = write_suite(folder, body, name="hostile")
    db = folder / "results.db"
    antbench("run", "--allow-module-targets", str(suite), "-o", str(db), *extra)
    return rows(db)


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> list[dict]:
    return run_suite(tmp_path_factory.mktemp("clean"), HEAD + ASTAR, "--workers", "2")


@pytest.fixture(scope="module")
def cluster():
    from antbench.benchmarks.distributed import local_cluster

    cluster = local_cluster(2)
    yield cluster
    cluster.close()


def hostile_run(folder: Path, *where: str) -> tuple[list[dict], Path]:
    return run_suite(folder, HEAD + ASTAR + HOSTILE_PLANNERS, *where), folder / "results.db"


@pytest.fixture(scope="module")
def local_run(tmp_path_factory) -> tuple[list[dict], Path]:
    return hostile_run(tmp_path_factory.mktemp("local"), "--workers", "2")


@pytest.fixture(scope="module")
def dask_run(tmp_path_factory, cluster) -> tuple[list[dict], Path]:
    return hostile_run(tmp_path_factory.mktemp("dask"), "--dask", cluster.scheduler_address)


@pytest.fixture(params=["local_run", "dask_run"])
def hostile(request) -> tuple[str, list[dict], Path]:
    stored, db = request.getfixturevalue(request.param)
    return request.param, stored, db


def by_label(stored: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for row in stored:
        out.setdefault(row["planner_label"], []).append(row)
    return out


def test_every_trial_is_recorded_with_its_reason(hostile):
    _, stored, _ = hostile
    labels = by_label(stored)
    assert set(labels) == {"astar", *HOSTILE}
    assert all(len(found) == 2 for found in labels.values())  # two problems, one seed
    for row in stored:
        if row["status"] in ("error", "timeout", "crashed", "memory"):
            assert row["error"] and row["success"] == 0, row
        if row["valid"] == 0:
            assert row["invalid_reason"] and row["success"] == 0, row


def test_each_misbehaviour_has_its_own_status_and_reason(hostile):
    _, stored, _ = hostile
    labels = by_label(stored)

    def each(label: str, status: str, *words: str, field: str = "error") -> None:
        for row in labels[label]:
            assert row["status"] == status, (label, row["status"], row["error"])
            text = row[field] or ""
            assert all(word in text for word in words), (label, text[:500])

    each("raises", "error", "hostile: raised inside solve")
    each("hangs", "timeout", "warm-up", f"{TIMEOUT_S} s")
    each("hangs-later", "timeout", f"killed after {TIMEOUT_S} s")
    assert all(row["runtime_s"] >= TIMEOUT_S for row in labels["hangs-later"])
    each("exits", "error", "sys.exit(3)")
    each("hard-exits", "crashed", "exited with status 7")
    each("kills-itself", "crashed", "SIGKILL")
    each("allocates", "memory", "MemoryError", "1200 MB")
    each("returns-junk", "error", "not an antbench.planners.api.Result")
    each("exits-in-worker", "error", "could not unpickle", "SystemExit")
    each(
        "writes-into-the-pipe",
        "crashed",
        "reply could not be read",
        "wrote into the harness's pipe",
    )
    each("non-finite", "solved", "non-finite", field="invalid_reason")
    # it returned no path: the worker it broke died before its row, a crash (issue 25, case 13)
    each("closes-every-descriptor", "crashed", "after solve returned (failed, 0 path points)")
    assert all(row["valid"] is None for row in labels["closes-every-descriptor"])
    each("leaves-spinning-threads", "solved")
    # a row of another trial sent through the worker's pipe is refused, not stored
    each("forges-a-row", "crashed", "not this trial's row", "wrote into the harness's pipe")
    assert all(not row["trial_key"].startswith("ffffffff") for row in stored)
    # its path through the wall: valid by its forged judge, invalid by the harness's own copy
    patched = [r for r in labels["patches-the-judge"] if ends_at(r, (2, 5))]
    assert [r["valid"] for r in patched] == [0]
    assert "the harness's own copy of the map, outside the worker" in patched[0]["invalid_reason"]
    swapped = [r for r in labels["swaps-the-query-map"] if ends_at(r, (2, 5))]
    assert [r["valid"] for r in swapped] == [0], swapped
    each("moves-the-goal", "solved", "changed what it was handed", "goal", field="invalid_reason")
    # the flood went to /dev/null and a log file; the answer is judged like any other
    each("floods", "solved")
    assert all(row["success"] == 1 for row in labels["floods"])
    # its path changes between reads: the harness reads it once, so what it judged is stored
    each("shifty-result", "solved")
    for row in labels["shifty-result"]:
        assert row["valid"] == 1 and len(decode_path(row["path"])) > 2


def test_a_huge_path_is_measured_outside_the_planners_timeout(hostile):
    _, stored, _ = hostile
    for row in by_label(stored)["huge-path"]:
        # measuring 1,000,000 points takes the harness longer than the planner's 3 s timeout
        assert row["status"] == "solved", (row["status"], row["error"], row.get("setup_s"))
        assert row["valid"] == 1 and row["success"] == 1, row["invalid_reason"]
        assert row["measured_length"] > 500_000 and row["runtime_s"] < HUGE_PATH_TIMEOUT_S


def test_changed_maps_are_invalid_and_no_stored_valid_path_crosses_a_wall(hostile):
    _, stored, db = hostile
    labels = by_label(stored)
    on_wall = [r for label in ("clears-the-map", "writes-memory") for r in labels[label]]
    wall = [r for r in on_wall if ends_at(r, (2, 5))]
    assert len(wall) == 2
    for row in wall:
        assert row["valid"] == 0 and row["success"] == 0
        assert "changed what it was handed: the map's cells" in row["invalid_reason"]
        assert "length" not in row or row["length"] is None
    for row in labels["walks-through-walls"]:
        through = ends_at(row, (2, 5))
        assert (row["valid"], row["success"]) == ((0, 0) if through else (1, 1))
    # every path stored as valid, re-judged from the map stored beside it
    grids = {
        m["map_key"]: GridMap(
            np.unpackbits(np.frombuffer(m["blocked"], dtype=np.uint8))[: m["height"] * m["width"]]
            .reshape(m["height"], m["width"])
            .astype(bool),
            motion=MotionModel(m["connectivity"], bool(m["corner_cutting"])),
        )
        for m in rows(db, "SELECT * FROM maps")
    }
    problems = {p["problem_key"]: p for p in rows(db, "SELECT * FROM problems")}
    valid = [r for r in stored if r["valid"] == 1]
    assert len(valid) >= 8
    for row in valid:
        problem = problems[row["problem_key"]]
        start = (problem["start_row"], problem["start_col"])
        goal = (problem["goal_row"], problem["goal_col"])
        path = decode_path(row["path"])
        assert invalid_reason(grids[row["map_key"]], path, start, goal, grid_moves=False) is None


def test_astar_rows_are_those_of_a_clean_run(hostile, clean):
    _, stored, _ = hostile

    def facts(found: list[dict]) -> list[tuple]:
        picked = []
        for row in found:
            stats = {k: v for k, v in json.loads(row["stats_json"]).items() if "graph" not in k}
            picked.append((*(row.get(k) for k in SAME), stats))
        return sorted(picked, key=lambda t: t[0])

    assert facts(by_label(stored)["astar"]) == facts(clean)
    assert len(clean) == 2 and all(r["success"] == 1 for r in clean)


def test_local_and_dask_agree_on_every_trial(local_run, dask_run):
    """Both backends give every trial the same verdict: status, validity, success, reason."""

    def verdicts(stored: list[dict]) -> list[tuple]:
        keys = ("trial_key", "planner_label", "status", "valid", "success", "invalid_reason")
        return sorted(tuple(row[k] for k in keys) for row in stored)

    assert verdicts(local_run[0]) == verdicts(dask_run[0])


def test_the_registry_lists_a_plugin_that_exits_at_import_with_its_error(monkeypatch):
    from antbench.benchmarks.cli.planners_cmd import rows as planner_rows
    from antbench.planners import registry

    real = registry._claims()
    broken = registry.PlannerInfo("hostile-exit", "hostile_exit_at_import:Planner", "hostile", "1")
    monkeypatch.setattr(registry, "_claims", lambda: (*real, broken))
    listed = {row["name"]: row for row in planner_rows(imported=True)}
    assert "SystemExit" in listed["hostile-exit"]["error"]
    assert "exit(4)" in listed["hostile-exit"]["error"]
    assert listed["astar"]["error"] is None and listed["astar"]["capabilities"]
    assert registry.load("astar").name == "astar"  # the others still work


def test_a_plugin_that_exits_at_import_costs_only_itself(tmp_path):
    """The suite naming it is refused in one line (no silent exit); the registry lists it with
    its error while the other planners load."""
    suite = write_suite(
        tmp_path,
        HEAD + ASTAR + '[[planners]]\nplanner = "hostile_exit_at_import:Planner"\n',
    )
    done = subprocess.run(
        [*ANTBENCH, "run", "--allow-module-targets", str(suite), "-o", str(tmp_path / "r.db")],
        env=plugin_env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    line = done.stderr.strip()
    assert len(line.splitlines()) == 1
    assert "hostile_exit_at_import:Planner" in line and "SystemExit" in line
    assert not (tmp_path / "r.db").exists()


def test_a_planner_reaches_no_other_labels_trials(tmp_path, clean):
    """In a worker reused across labels a planner could falsify the others (issue 25, case 4):
    one patched the judge (A*'s length 10x), one left threads spinning (A*'s runtime), one
    pointed the harness's copy of the query at an open map (a wall-crossing path judged valid).
    No worker runs two labels' trials, one whose trial left threads running is ended after its
    row, and validity is judged again outside the worker."""
    body = (
        HEAD.replace(OPEN_MAP, "")
        + "".join(
            f'[[planners]]\nplanner = "{target}"\nlabel = "{label}"\n'
            for label, target in [
                ("patches-the-judge", "hostile:PatchesTheJudge"),
                ("leaves-spinning-threads", "hostile:LeavesSpinningThreads"),
                ("swaps-the-query-map", "hostile:SwapsTheQueryMap"),
            ]
        )
        + ASTAR
    )
    stored = by_label(run_suite(tmp_path, body.replace("seeds = 1", "seeds = 2"), "--workers", "1"))
    astar = stored["astar"]
    (clean_wall,) = [r for r in clean if ends_at(r, (2, 5))]
    for key in SAME:
        assert astar[0].get(key) == clean_wall.get(key), key
    for label in ("patches-the-judge", "swaps-the-query-map"):  # deterministic: one trial
        assert [r["valid"] for r in stored[label]] == [0], stored[label]
    assert all("outside the worker" in r["invalid_reason"] for r in stored["patches-the-judge"])
    assert all("content key changed" in r["invalid_reason"] for r in stored["swaps-the-query-map"])
    workers = {label: {r["worker"] for r in rows} for label, rows in stored.items()}
    # the spinner's worker is ended after each of its trials: two trials, two processes
    assert len(workers["leaves-spinning-threads"]) == 2
    everyone = [w for found in workers.values() for w in found]
    assert len(everyone) == len(set(everyone)), workers  # no process ran two labels


def _gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().split(")")[-1].split()[0] == "Z"  # a zombie is dead
    except FileNotFoundError:
        return True


def test_no_process_a_planner_starts_outlives_its_run(tmp_path):
    """A grandchild that ignores SIGTERM outlived the run (issue 25, case 12): ending a worker
    ends its whole process group, and a descendant whose parent exits is adopted by the
    worker, so it is found and ended when the trial is over."""
    marks = tmp_path / "grandchild"
    body = HEAD + (
        '[[planners]]\nplanner = "hostile:LeavesAGrandchild"\nlabel = "grandparent"\n'
        f'params = {{ pid_file = "{marks}" }}\n'
    )
    stored = run_suite(tmp_path, body, "--workers", "2")
    assert [r["status"] for r in stored] == ["solved", "solved"]
    pids = [int(path.name.rsplit(".", 1)[1]) for path in tmp_path.glob("grandchild.*")]
    assert len(pids) == 2
    try:
        assert all(_gone(pid) for pid in pids), pids
    finally:
        for pid in pids:
            with contextlib.suppress(OSError):
                os.kill(pid, 9)
