"""`antbench.benchmarks.run_suite`: a suite run from Python, with the CLI's checks and run row."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, parse_trusted, use_plugins, write_suite

from antbench.benchmarks import RunInterrupted, RunSummary, run_suite
from antbench.benchmarks.errors import HarnessError
from antbench.results.errors import StoreError

use_plugins()

# 2 problems x 3 seeds of a seeded planner, and A* once per problem: 8 trials
BODY = (
    "seeds = 3\n"
    + WALL_MAP
    + OPEN_MAP
    + '[[planners]]\nplanner = "aco-classic"\nbudget = { iterations = 3 }\n'
    + '[[planners]]\nplanner = "astar"\n'
)
TRIALS = 2 * 3 + 2


def suite_runs(db: Path) -> list[tuple]:
    with sqlite3.connect(db) as conn:
        return conn.execute(
            "SELECT status, backend, workers, trials_planned, trials_skipped, argv_json "
            "FROM suite_runs ORDER BY run_id"
        ).fetchall()


def test_a_suite_file_runs_into_a_store_and_says_what_it_did(tmp_path, capsys):
    suite = write_suite(tmp_path, BODY)
    db = tmp_path / "r.db"
    seen: list[dict] = []
    summary = run_suite(suite, db, workers=2, progress=seen.append)
    assert isinstance(summary, RunSummary)
    assert (summary.trials_run, summary.failed, summary.invalid) == (TRIALS, 0, 0)
    assert (summary.already_stored, summary.not_run, summary.status) == (0, 0, "finished")
    assert summary.store == db and summary.suite_name == "t" and summary.seconds > 0
    assert len(seen) == TRIALS
    assert {row["planner_label"] for row in seen} == {"aco-classic", "astar"}
    assert suite_runs(db) == [("finished", "local", 2, TRIALS, 0, None)]
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0] == TRIALS
        assert conn.execute("SELECT MAX(run_id) FROM trials").fetchone()[0] == summary.run_id
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith(f"antbench: suite 't': {TRIALS} trials (2 problems x 4 runs each")
    assert err[0].endswith(f"; running {TRIALS}")
    assert err[-1] == summary.describe() and f"{TRIALS} trials run in" in err[-1]


def test_a_store_with_trials_needs_resume_which_runs_only_the_rest(tmp_path):
    suite = write_suite(tmp_path, BODY)
    db = tmp_path / "r.db"
    first = run_suite(suite, db, only=["astar"], progress=False, log=None)
    assert first.trials_run == 2
    with pytest.raises(StoreError, match="already holds 2 trials: pass --resume"):
        run_suite(suite, db, progress=False, log=None)
    rest = run_suite(suite, db, resume=True, progress=False, log=None, argv=["run", "x"])
    assert (rest.trials_run, rest.already_stored) == (TRIALS - 2, 2)
    again = run_suite(suite, db, resume=True, progress=False, log=None)
    assert (again.trials_run, again.already_stored) == (0, TRIALS)
    runs = suite_runs(db)
    assert [r[0] for r in runs] == ["finished"] * 3
    assert json.loads(runs[1][5]) == ["run", "x"]


def test_resume_refuses_a_label_whose_configuration_changed(tmp_path, capsys):
    """Changing a parameter and resuming under the same label stored two configurations under
    one label, with no word (issue 25, case 5): it is one line naming the label and the change,
    saying how to start a new store or force it; adding seeds or labels still resumes."""
    suite = write_suite(tmp_path, BODY)
    db = tmp_path / "r.db"
    assert run_suite(suite, db, progress=False, log=None).trials_run == TRIALS
    changed = BODY.replace(
        "budget = { iterations = 3 }", "budget = { iterations = 3 }\nparams = { alpha = 2.0 }"
    )
    write_suite(tmp_path, changed.replace("seeds = 3", "seeds = 4"))
    with pytest.raises(StoreError) as refused:
        run_suite(suite, db, resume=True, progress=False, log=None)
    message = str(refused.value)
    assert "r.db: label 'aco-classic' of suite 't' ran with alpha = 1.0 (now 2.0)" in message
    assert "write to a new store with -o" in message and "--force" in message
    assert "\n" not in message
    with sqlite3.connect(db) as conn:  # nothing run, no run row added
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0] == TRIALS
        assert conn.execute("SELECT COUNT(*) FROM suite_runs").fetchone()[0] == 1
    # through the CLI: one line, exit 2; --force resumes anyway
    command = [sys.executable, "-m", "antbench.benchmarks.cli", "run", str(suite), "-o", str(db)]
    done = subprocess.run([*command, "--resume"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "label 'aco-classic' of suite 't' ran with alpha = 1.0 (now 2.0)" in done.stderr
    forced = run_suite(suite, db, resume=True, force=True, progress=False, log=None)
    assert forced.trials_run == 2 * 4  # the new configuration's trials (A*'s are stored)
    # an unchanged label with a seed more resumes as before
    other = tmp_path / "o.db"
    run_suite(write_suite(tmp_path, BODY, name="u"), other, progress=False, log=None)
    more = run_suite(
        write_suite(tmp_path, BODY.replace("seeds = 3", "seeds = 4"), name="u"),
        other,
        resume=True,
        progress=False,
        log=None,
    )
    assert (more.trials_run, more.already_stored) == (2, TRIALS)


def test_a_suite_object_a_shipped_name_and_chosen_trials(tmp_path):
    from antbench.benchmarks.running import read_suite

    assert read_suite("regression").name == "regression"
    suite = parse_trusted(BODY.replace("seeds = 3", 'name = "obj"\nseeds = 3'))
    assert read_suite(suite) is suite
    chosen = [t for t in suite.trials() if t.seed == 0]
    summary = run_suite(suite, tmp_path / "r.db", trials=chosen, progress=False, log=None)
    assert summary.trials_run == len(chosen) == 4 and summary.suite_name == "obj"
    with pytest.raises(HarnessError, match="--only nothing-like-it: no trial of suite 'obj'"):
        run_suite(suite, tmp_path / "o.db", only=["nothing-like-it"], log=None)
    assert not (tmp_path / "o.db").exists()


def test_an_interrupt_keeps_the_finished_trials_and_says_how_many(tmp_path):
    """Ctrl-C arriving while the run stores its rows (raised here by the progress callback at
    the second row, so the test waits on an event, not on time)."""
    suite = write_suite(tmp_path, BODY)
    db = tmp_path / "r.db"
    count = {"rows": 0}

    def interrupt_at_second_row(row: dict) -> None:
        count["rows"] += 1
        if count["rows"] == 2:
            raise KeyboardInterrupt

    with pytest.raises(RunInterrupted) as caught:
        run_suite(suite, db, workers=1, progress=interrupt_at_second_row, log=None)
    summary = caught.value.summary
    assert not caught.value.terminated and summary.status == "interrupted"
    assert 2 <= summary.trials_run < TRIALS
    assert summary.trials_run + summary.not_run == TRIALS
    assert "run again with --resume to finish" in str(caught.value)
    assert isinstance(caught.value, KeyboardInterrupt)  # a notebook's cell stops as on Ctrl-C
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0] == summary.trials_run
    assert [r[0] for r in suite_runs(db)] == ["interrupted"]
    rest = run_suite(suite, db, resume=True, progress=False, log=None)
    assert rest.trials_run == summary.not_run


def test_importing_the_harness_stays_light():
    """`run_suite` is found on `antbench.benchmarks` without importing the run (or numpy)."""
    probe = (
        "import sys, antbench.benchmarks as b\n"
        "before = sorted(m for m in ('numpy', 'antbench.benchmarks.running') if m in sys.modules)\n"
        "b.run_suite\n"
        "print(before, 'antbench.benchmarks.running' in sys.modules)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True
    )
    assert done.stdout.split() == ["[]", "True"]
