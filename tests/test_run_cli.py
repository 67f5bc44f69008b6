"""`antbench run` end to end in subprocesses: resume, refusal to mix, --only, and interrupts."""

from __future__ import annotations

import io
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import (
    OPEN_MAP,
    WALL_MAP,
    plugin_env,
    rows,
    start_interruptible_run,
    write_suite,
)

ANTBENCH = [sys.executable, "-m", "antbench.benchmarks.cli"]
RESULT_COLUMNS = (
    "trial_key",
    "planner_label",
    "seed",
    "params_json",
    "status",
    "success",
    "valid",
    "invalid_reason",
    "length",
    "turns",
    "turns_90",
    "total_turning_deg",
    "weighted_turn_cost",
    "gap",
    "path",
    "stats_json",
    "problem_key",
    "map_key",
)


def antbench(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """`antbench ARGS`; `run` gets --allow-module-targets (the test planners are module:Class)."""
    if args and args[0] == "run":
        args = ("run", "--allow-module-targets", *args[1:])
    done = subprocess.run(
        [*ANTBENCH, *args], env=plugin_env(), capture_output=True, text=True, timeout=300
    )
    if check and done.returncode != 0:
        raise AssertionError(f"antbench {args} exited {done.returncode}:\n{done.stderr}")
    return done


def results(db: Path) -> list[tuple]:
    query = f"SELECT {', '.join(RESULT_COLUMNS)} FROM trials_wide ORDER BY trial_key"
    return [tuple(r.values()) for r in rows(db, query)]


GOOD_PLANNER = '[[planners]]\nplanner = "misbehaving:Good"\nlabel = "good"\n'


def small_suite(folder: Path, *, delay: float = 0.0, seeds: int = 3) -> Path:
    return write_suite(
        folder,
        f"seeds = {seeds}\n"
        + WALL_MAP
        + OPEN_MAP
        + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "good"\n'
        + f"params = {{ delay = {delay} }}\n"
        + '[[planners]]\nplanner = "misbehaving:WallWalker"\nlabel = "walker"\n',
    )


def test_run_resume_and_refusal(tmp_path):
    suite = small_suite(tmp_path)
    db = tmp_path / "r.db"
    done = antbench("run", str(suite), "-o", str(db), "--workers", "2")
    assert "12 trials run" in done.stderr
    first = results(db)
    assert len(first) == 12
    again = antbench("run", str(suite), "-o", str(db), check=False)
    assert again.returncode == 2
    assert "--resume" in again.stderr and "Traceback" not in again.stderr
    assert len(again.stderr.strip().splitlines()) == 1
    resumed = antbench("run", str(suite), "-o", str(db), "--resume")
    assert "0 trials run" in resumed.stderr and "12 already stored" in resumed.stderr
    assert results(db) == first  # nothing run twice, nothing duplicated
    runs = rows(db, "SELECT status, trials_planned, trials_skipped FROM suite_runs ORDER BY run_id")
    assert [(r["status"], r["trials_skipped"]) for r in runs] == [("finished", 0), ("finished", 12)]


def test_only_keeps_matching_trials_and_resume_fills_in(tmp_path):
    suite = small_suite(tmp_path)
    db = tmp_path / "r.db"
    antbench("run", str(suite), "-o", str(db), "--only", "walker", "--workers", "1")
    assert {r["planner_label"] for r in rows(db)} == {"walker"}
    assert len(rows(db)) == 6
    antbench("run", str(suite), "-o", str(db), "--only", "wall", "--resume", "--workers", "1")
    assert len(rows(db)) == 9  # the 3 good trials on map "wall" were missing
    missing = antbench("run", str(suite), "-o", str(db), "--only", "nothing*", check=False)
    assert missing.returncode == 2 and "no trial" in missing.stderr


def test_a_deterministic_planner_runs_once_per_problem_and_stands_for_every_seed(tmp_path):
    def suite(seeds: int) -> Path:
        return write_suite(
            tmp_path,
            f"seeds = {seeds}\n"
            + WALL_MAP
            + OPEN_MAP
            + '[[planners]]\nplanner = "misbehaving:Good"\nlabel = "bfs"\n'
            + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "seeded"\n',
        )

    db = tmp_path / "r.db"
    done = antbench("run", str(suite(2)), "-o", str(db), "--workers", "2")
    assert "6 trials run" in done.stderr  # bfs: 2 problems once each; seeded: 2 x 2 seeds
    stood = "SELECT planner_label, for_seed, reused, seed FROM trials_by_seed ORDER BY 1, 2"
    bfs = [r for r in rows(db, stood) if r["planner_label"] == "bfs"]
    assert [(r["for_seed"], r["reused"], r["seed"]) for r in bfs] == [
        (0, 0, 0), (0, 0, 0), (1, 1, 0), (1, 1, 0)
    ]  # fmt: skip
    first = rows(db, "SELECT trial_key FROM trials WHERE planner_label = 'bfs'")

    # one more seed: the stored deterministic runs are not run again, they stand for it too
    resumed = antbench("run", str(suite(3)), "-o", str(db), "--resume", "--workers", "2")
    assert "2 trials run" in resumed.stderr and "6 already stored" in resumed.stderr
    assert rows(db, "SELECT trial_key FROM trials WHERE planner_label = 'bfs'") == first
    counts = "SELECT COUNT(*) AS n FROM trial_seeds JOIN trials USING (trial_key) WHERE "
    assert rows(db, counts + "planner_label = 'bfs'")[0]["n"] == 2 * 3

    from antbench.report.compare import SUCCESS, compare_labels
    from antbench.results.reader import load_results

    comparison = compare_labels(load_results(db), "bfs", "seeded", [SUCCESS])
    assert comparison.n_pairs == 2 * 3  # each seeded trial has the bfs run of its problem


def test_bad_suite_is_one_line_exit_2(tmp_path):
    bad = write_suite(tmp_path, "seeds = 2\n" + WALL_MAP + '[[planners]]\nplanner = "astr"\n')
    done = antbench("run", str(bad), "-o", str(tmp_path / "x.db"), check=False)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "astar" in done.stderr and str(bad) in done.stderr


def test_a_suite_states_its_size_and_module_targets_need_the_flag(tmp_path):
    suite = small_suite(tmp_path)
    for extra in ([], ["--list"]):
        done = subprocess.run(
            [*ANTBENCH, "run", str(suite), "-o", str(tmp_path / "x.db"), *extra],
            env=plugin_env(), capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert done.returncode == 2 and done.stdout == ""
        (line,) = done.stderr.strip().splitlines()
        assert "planners[0].planner = 'misbehaving:SeededGood'" in line
        assert "--allow-module-targets" in line
    listed = antbench("run", str(suite), "--list")
    assert (
        listed.stderr.strip() == "antbench: suite 't': 12 trials (2 problems x 3 seeds x 2 labels)"
    )
    assert len(listed.stdout.splitlines()) == 12
    big = write_suite(tmp_path, "seeds = 100000000\n" + WALL_MAP + GOOD_PLANNER, name="big")
    refused = antbench("run", str(big), "--list", check=False)
    assert refused.returncode == 2 and refused.stdout == ""
    assert "above the limit of 100000" in refused.stderr and "--max-trials" in refused.stderr
    lowered = antbench("run", str(suite), "--list", "--max-trials", "11", check=False)
    assert lowered.returncode == 2 and "above the limit of 11" in lowered.stderr
    assert antbench("run", str(suite), "--list", "--max-trials", "12").returncode == 0


@pytest.fixture(scope="module")
def slow_suite(tmp_path_factory):
    """A suite whose good trials from seed 3 on wait for a release file (misbehaving:Held), its
    release file (present: the reference run is not held), and the table of its run."""
    folder = tmp_path_factory.mktemp("slow")
    release = folder / "release"
    suite = write_suite(
        folder,
        "seeds = 8\ntimeout = 400\n"
        + WALL_MAP
        + OPEN_MAP
        + '[[planners]]\nplanner = "misbehaving:Held"\nlabel = "good"\n'
        + f'params = {{ release = "{release}", from_seed = 3 }}\n'
        + '[[planners]]\nplanner = "misbehaving:WallWalker"\nlabel = "walker"\n',
    )
    release.touch()
    reference = folder / "reference.db"
    antbench("run", str(suite), "-o", str(reference), "--workers", "2")
    release.unlink()
    return suite, results(reference), release


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupt_keeps_finished_trials_and_resume_completes(tmp_path, slow_suite, signum):
    """The run is held (its good trials from seed 3 on wait for a release file that comes only
    after the interrupt), so it is under way, with finished rows, whatever the machine's speed:
    the test waits for those events, not for a time (issue 25, case 16)."""
    suite, reference, release = slow_suite
    total = 2 * 8 * 2
    assert len(reference) == total
    assert not release.exists()

    db = tmp_path / "interrupted.db"
    proc = start_interruptible_run(suite, db, 2, subprocess.PIPE)
    held = Path(f"{release}.started")
    held.unlink(missing_ok=True)
    deadline = time.monotonic() + 300  # a bound on a hung run, not a timing assumption
    count = 0
    while time.monotonic() < deadline and proc.poll() is None:
        if db.exists() and held.exists():
            try:
                conn = sqlite3.connect(db, timeout=5)
                count = conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
                conn.close()
            except sqlite3.OperationalError:
                count = 0
            if count >= 6:
                break
        time.sleep(0.05)
    assert proc.poll() is None, "the run finished before it could be interrupted"
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == (130 if signum == signal.SIGINT else 143), stderr
    assert "--resume" in stderr and "Traceback" not in stderr

    conn = sqlite3.connect(db)
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    kept = conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    assert 6 <= kept < total
    assert conn.execute("SELECT status FROM suite_runs").fetchone()[0] == "interrupted"
    bad = conn.execute("SELECT COUNT(*) FROM trials WHERE status NOT IN ('solved')").fetchone()[0]
    odd = conn.execute("SELECT status, error FROM trials WHERE status != 'solved'").fetchall()
    assert bad == 0, odd  # trials cut short by the interrupt leave no row, not a failure row
    conn.close()

    release.touch()
    try:
        done = antbench("run", str(suite), "-o", str(db), "--resume", "--workers", "2")
    finally:
        release.unlink()
    assert f"{total - kept} trials run" in done.stderr
    assert results(db) == reference


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _pending(count: int) -> list:
    """Stand-ins for trials to run: the bar reads their label and budgets only."""
    from types import SimpleNamespace

    return [SimpleNamespace(planner_label="x", budget_seconds=1.0, budget_iterations=None)] * count


def test_progress_bar_counts_and_is_quiet_off_a_terminal():
    from antbench.benchmarks.progress import Progress

    piped = io.StringIO()
    quiet = Progress(_pending(3), stream=piped)
    for status in ("solved", "error", "solved"):
        quiet.update({"status": status, "valid": 1})
    quiet.close()
    assert piped.getvalue() == ""
    assert (quiet.done, quiet.failed) == (3, 1)

    terminal = _Terminal()
    bar = Progress(_pending(4), stream=terminal)
    for status, valid in (("solved", 1), ("timeout", None), ("solved", 0)):
        bar.update({"status": status, "valid": valid})
    bar._bar.refresh()
    text = terminal.getvalue()
    bar.close()
    assert "done=3 failed=1 invalid=1 left=1" in text
    assert "3/4" in text


def test_dask_without_the_extra_names_the_extra(tmp_path, monkeypatch, capsys):
    """`--dask-local` where dask is not installed: one line naming the extra, no store written."""
    import sys as _sys

    from antbench.benchmarks.cli import main

    for name in [m for m in _sys.modules if m == "dask" or m.startswith("dask.")]:
        monkeypatch.delitem(_sys.modules, name)
    monkeypatch.setitem(_sys.modules, "dask", None)  # `import dask` raises ImportError
    out = tmp_path / "r.db"
    code = main(["run", "regression", "-o", str(out), "--dask-local", "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2
    assert "pip install 'antbench[distributed]'" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
