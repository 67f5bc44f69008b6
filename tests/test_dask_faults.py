"""What a dask run survives: a real `dask scheduler` and two `dask worker` processes on localhost
(subprocesses of the test, started as docs/running.md says for separate machines), one of them
killed mid-run; the store must equal an undisturbed run's.

Every wait is on an event: the gated test planner (`misbehaving:Gated`) lets its first trials
through and holds the rest in solve() until the test opens the gate, so "mid-run" is a state the
test sees (rows stored, both workers holding a trial), never a moment after a sleep.
"""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, plugin_env, rows, write_suite
from misbehaving import FREE_TICKETS, GATE_ENV

from antbench.benchmarks.cli.run_cmd import SCHEDULER_LOST_EXIT
from antbench.results.schema import INFRASTRUCTURE_CRASH
from studies.dask_faults import Cluster

psutil = pytest.importorskip("psutil")
pytest.importorskip("dask.distributed")

MAPS = (
    WALL_MAP
    + OPEN_MAP
    + """
[[maps]]
grid = [".....", ".###.", ".#...", ".#.#.", "...#."]
name = "hook"
start = [0, 0]
goal = [4, 4]

[[maps]]
grid = ["..#....", "..#.##.", "....#..", "##..#.#", "......."]
name = "maze"
start = [0, 0]
goal = [4, 6]
"""
)
GATED = '[[planners]]\nplanner = "misbehaving:Gated"\nlabel = "gated"\n'
SUICIDE = '[[planners]]\nplanner = "misbehaving:Suicide"\nlabel = "suicide"\n'
# a held trial waits for the test, not for a clock: the timeout only bounds a broken test
BODY = "seeds = 3\ntimeout = 300\n" + MAPS
EVENT_S = 300.0  # how long a broken run may take to show an event before the test fails
TIMING_UNITS = ("s", "MB")  # metrics that depend on the machine, not on the trial


def antbench(*argv: str, gate: Path | None = None) -> subprocess.Popen:
    env = plugin_env() | ({GATE_ENV: str(gate)} if gate is not None else {})
    command = [sys.executable, "-m", "antbench.benchmarks.cli", "run", "--allow-module-targets"]
    return subprocess.Popen(
        [*command, *argv], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )


def finished(proc: subprocess.Popen) -> tuple[int, list[str]]:
    _, err = proc.communicate(timeout=EVENT_S)
    return proc.returncode, [line for line in err.splitlines() if line.startswith("antbench:")]


def undisturbed(suite: Path, db: Path) -> dict:
    """The same suite run locally, nothing killed: the store the dask runs must equal."""
    code, lines = finished(antbench(str(suite), "-o", str(db), "--workers", "2"))
    assert code == 0, lines
    return comparable(db)


def comparable(db: Path) -> dict[str, tuple]:
    """Per trial key: status, success, validity, path and every metric but the timings."""
    with sqlite3.connect(db) as conn:
        units = {
            name: json.loads(declaration).get("unit")
            for name, declaration in conn.execute("SELECT name, declaration_json FROM metrics")
        }
        metrics: dict[str, dict[str, float]] = {}
        for key, name, value in conn.execute("SELECT * FROM trial_metrics"):
            if units.get(name) not in TIMING_UNITS:
                metrics.setdefault(key, {})[name] = value
        return {
            key: (status, success, valid, path, metrics.get(key, {}))
            for key, status, success, valid, path in conn.execute(
                "SELECT trial_key, status, success, valid, path FROM trials"
            )
        }


def stored(db: Path, label: str | None = None) -> int:
    if not db.exists():
        return 0
    query = "SELECT COUNT(*) FROM trials" + (" WHERE planner_label = ?" if label else "")
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as conn:
            return int(conn.execute(query, (label,) if label else ()).fetchone()[0])
    except sqlite3.OperationalError:  # the writer has not created its tables yet
        return 0


def holders(gate: Path, cluster: Cluster) -> set[int]:
    """The dask workers (pids) whose trial waits at the gate now."""
    workers = set(cluster.worker_pids())
    held = set()
    for ticket in gate.glob("ticket-*"):
        if int(ticket.name.split("-")[1]) < FREE_TICKETS or not ticket.read_text():
            continue
        try:
            ancestors = {p.pid for p in psutil.Process(int(ticket.read_text())).parents()}
        except psutil.NoSuchProcess:  # a held trial of a worker killed before
            continue
        held |= ancestors & workers
    return held


def wait_for(event: Callable[[], bool], run: subprocess.Popen, what: str) -> None:
    deadline = time.monotonic() + EVENT_S
    while not event():
        assert run.poll() is None, f"the run ended before {what}: {run.communicate()[1]}"
        assert time.monotonic() < deadline, f"no {what} within {EVENT_S:g} s"
        time.sleep(0.05)


def mid_run(db: Path, gate: Path, cluster: Cluster, run: subprocess.Popen) -> None:
    """Wait until the free trials are stored and both workers hold a trial at the gate."""
    wait_for(
        lambda: stored(db, "gated") >= FREE_TICKETS and len(holders(gate, cluster)) == 2,
        run,
        "state with the first trials stored and a held trial on each worker",
    )


@pytest.fixture
def gate(tmp_path: Path) -> Path:
    folder = tmp_path / "gate"
    folder.mkdir()
    return folder


def test_a_killed_worker_loses_no_trial(tmp_path, gate):
    """kill -9 of a dask worker (no nanny: it stays dead) while it runs a trial and holds maps
    no other worker has: its trials run on the other worker; no `crashed` row but the planner's
    own crashes; the store equals an undisturbed run's."""
    suite = write_suite(tmp_path, BODY + GATED + SUICIDE)
    reference = undisturbed(suite, tmp_path / "reference.db")
    db = tmp_path / "dask.db"
    cluster = Cluster(tmp_path, nanny=False, env=plugin_env() | {GATE_ENV: str(gate)})
    try:
        run = antbench(str(suite), "-o", str(db), "--dask", cluster.address, gate=gate)
        mid_run(db, gate, cluster, run)
        victim, _ = cluster.victim()  # the worker whose death loses the most data
        os.kill(victim, signal.SIGKILL)
        (gate / "open").touch()
        code, lines = finished(run)
        assert code == 0, lines
        assert len(cluster.worker_pids()) == 1
    finally:
        (gate / "open").touch()
        cluster.close(kill=True)
    assert comparable(db) == reference
    crashed = rows(db, "SELECT planner_label, error FROM trials WHERE status = 'crashed'")
    assert {r["planner_label"] for r in crashed} == {"suicide"}
    assert not any(r["error"].startswith(INFRASTRUCTURE_CRASH) for r in crashed)
    assert rows(db, "SELECT status FROM suite_runs") == [{"status": "finished"}]


def test_a_lost_scheduler_interrupts_the_run_and_resume_finishes_it(tmp_path, gate):
    """kill -9 of the scheduler mid-run: the run exits SCHEDULER_LOST_EXIT with one line that
    says so and names --resume, is recorded `interrupted`, keeps the rows it stored and writes no
    `crashed` row; `--resume` on a new scheduler makes the store equal an undisturbed run's."""
    suite = write_suite(tmp_path, BODY + GATED)
    reference = undisturbed(suite, tmp_path / "reference.db")
    db = tmp_path / "dask.db"
    env = plugin_env() | {GATE_ENV: str(gate)}
    cluster = Cluster(tmp_path, env=env)
    try:
        run = antbench(str(suite), "-o", str(db), "--dask", cluster.address, gate=gate)
        mid_run(db, gate, cluster, run)
        before = comparable(db)  # both workers are held: no row can come now
        os.kill(cluster.scheduler.pid, signal.SIGKILL)
        code, lines = finished(run)
    finally:
        (gate / "open").touch()
        cluster.close(kill=True)
    assert code == SCHEDULER_LOST_EXIT, lines
    assert len(lines) == 2, lines  # what it will run, then what happened
    assert "lost the dask scheduler" in lines[-1] and "--resume" in lines[-1]
    assert f"{FREE_TICKETS} trials finished and kept" in lines[-1]
    assert comparable(db) == before
    assert rows(db, "SELECT status FROM suite_runs") == [{"status": "interrupted"}]
    cluster = Cluster(tmp_path, env=env)
    try:
        code, lines = finished(
            antbench(str(suite), "-o", str(db), "--dask", cluster.address, "--resume", gate=gate)
        )
    finally:
        cluster.close(kill=True)
    assert code == 0, lines
    left = len(reference) - FREE_TICKETS
    assert f"running {left}, {FREE_TICKETS} already stored" in lines[0]
    assert comparable(db) == reference


def test_resume_runs_again_the_trials_the_cluster_crashed(tmp_path):
    """A store where the cluster lost trials (the rows antbench wrote before it survived a lost
    worker: `crashed`, "dask task failed: FutureCancelledError()"): `--resume` runs them again,
    says how many, keeps each old row in `superseded_trials`, and leaves the planner's own
    crashes as they are."""
    suite = write_suite(tmp_path, BODY + GATED + SUICIDE)
    reference = undisturbed(suite, tmp_path / "reference.db")
    db = tmp_path / "r.db"
    assert undisturbed(suite, db) == reference
    with sqlite3.connect(db) as conn:
        lost = [k for (k,) in conn.execute("SELECT trial_key FROM trials WHERE seed = 1")]
        lost = [k for k in lost if reference[k][0] == "solved"]
        marks = ", ".join("?" * len(lost))
        conn.execute(f"DELETE FROM trial_metrics WHERE trial_key IN ({marks})", lost)
        conn.execute(
            "UPDATE trials SET status = 'crashed', success = 0, valid = NULL, path = NULL, "
            f"error = ? WHERE trial_key IN ({marks})",
            [f"{INFRASTRUCTURE_CRASH}FutureCancelledError()", *lost],
        )
    assert len(lost) == 4  # one seed of the gated label on each of the four maps
    code, lines = finished(antbench(str(suite), "-o", str(db), "--resume", "--workers", "2"))
    assert code == 0, lines
    assert f"running {len(lost)} ({len(lost)} of them again" in lines[0]
    assert comparable(db) == reference
    superseded = rows(db, "SELECT * FROM superseded_trials ORDER BY trial_key")
    assert sorted(r["trial_key"] for r in superseded) == sorted(lost)
    for record in superseded:
        old = json.loads(record["row_json"])
        assert old["status"] == "crashed" and old["error"].startswith(INFRASTRUCTURE_CRASH)
        assert record["superseded_by_run"] == 2 and old["run_id"] == 1
    again = rows(db, "SELECT planner_label, run_id FROM trials WHERE run_id = 2")
    assert {r["planner_label"] for r in again} == {"gated"}  # the suicides were not re-run
    code, lines = finished(antbench(str(suite), "-o", str(db), "--resume", "--workers", "2"))
    assert code == 0 and "running 0," in lines[0], lines
