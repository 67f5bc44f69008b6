"""Nothing a second process or a damaged file does loses or falsifies results: one writer per
store, no silent drops, and a damaged or hand-edited store is one clear line in every command."""

from __future__ import annotations

import contextlib
import os
import shutil
import sqlite3
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, parse_trusted, plugin_env, use_plugins, write_suite

from antbench.benchmarks.cli import main
from antbench.benchmarks.pool import run_local
from antbench.results.errors import StoreError
from antbench.results.lock import lock_path
from antbench.results.store import ResultStore

use_plugins()
ANTBENCH = [sys.executable, "-m", "antbench.benchmarks.cli"]
BODY = (
    "seeds = 3\ntimeout = 10\n"
    + WALL_MAP
    + OPEN_MAP
    + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "good"\n'
    + '[[planners]]\nplanner = "misbehaving:WallWalker"\nlabel = "walker"\n'
)
ENV = {"antbench_version": "0", "host": "h", "cpu": "c"}


@pytest.fixture(scope="module")
def store_file(tmp_path_factory) -> tuple[Path, Path]:
    """(a sound results file of 12 trials, the suite file that made it)."""
    folder = tmp_path_factory.mktemp("sound")
    suite_path = write_suite(folder, BODY, name="s")
    suite = parse_trusted(suite_path.read_text(), path=suite_path)
    db = folder / "sound.db"
    with ResultStore(db) as store:
        run_id = store.begin_run(suite, ENV, backend="local", workers=2, planned=12, skipped=0)
        run_local(suite.trials(), lambda row: store.add_trial(run_id, row), workers=2)
        store.end_run(run_id, "finished")
    return db, suite_path


def copy_of(store_file: tuple[Path, Path], folder: Path, name: str = "results.db") -> Path:
    target = folder / name
    shutil.copy(store_file[0], target)
    return target


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


# -- one writer per store -------------------------------------------------------------------------
def test_a_second_writer_is_refused_naming_the_first(tmp_path):
    db = tmp_path / "r.db"
    (tmp_path / "link.db").symlink_to(db)
    with ResultStore(db):
        assert lock_path(db).is_file()
        with pytest.raises(StoreError, match=rf"r\.db is being written .*pid {os.getpid()}"):
            ResultStore(db)
        with pytest.raises(StoreError, match=r"link\.db is being written"):  # one file, two names
            ResultStore(tmp_path / "link.db")
    assert not lock_path(db).exists()  # released and removed
    ResultStore(db).close()  # and free again


@contextlib.contextmanager
def run_held_open(
    folder: Path, db: Path, name: str = "held", expect: int = 0
) -> Iterator[tuple[Any, list[str]]]:
    """A first `antbench run -o db` held in its first timed trial until the block ends: (its
    process, the command line of the run); at the end it must exit with `expect`. The test
    synchronises on the trial's start and releases it itself (misbehaving:Held), so no timing
    decides who runs first."""
    gate = folder / f"{name}.gate"
    good = 'planner = "misbehaving:SeededGood"\nlabel = "good"\n'
    held = f'planner = "misbehaving:Held"\nlabel = "good"\nparams = {{ release = "{gate}" }}\n'
    body = BODY.replace(good, held).replace("timeout = 10", "timeout = 400")
    assert body != BODY
    suite = write_suite(folder, body, name=name)
    command = [*ANTBENCH, "run", "--allow-module-targets", str(suite)]
    first = subprocess.Popen(
        [*command, "-o", str(db), "--workers", "1"],
        env=plugin_env(),
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        started = Path(f"{gate}.started")
        deadline = time.monotonic() + 300  # a bound on a hung run, not a timing assumption
        while not started.exists():
            assert first.poll() is None, first.stderr.read()
            assert time.monotonic() < deadline, "the first run never began a trial"
            time.sleep(0.05)
        yield first, command
        gate.touch()
        assert first.wait(timeout=300) == expect, first.stderr.read()
    finally:
        gate.touch()
        if first.poll() is None:
            first.kill()
        first.wait()


def test_two_runs_on_one_store_at_once(tmp_path):
    """The second `antbench run -o same.db` is refused in one line naming the file and the first
    run's process; the first one's rows are all there."""
    db = tmp_path / "same.db"
    with run_held_open(tmp_path, db) as (first, command):
        for extra in ([], ["--resume"]):
            second = subprocess.run(
                [*command, "-o", str(db), *extra],
                env=plugin_env(),
                capture_output=True,
                text=True,
                timeout=300,
            )
            assert second.returncode == 2
            line = second.stderr.strip()
            assert len(line.splitlines()) == 1, line
            assert f"{db} is being written by another antbench run (pid {first.pid}" in line
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0] == 12
        assert conn.execute("SELECT COUNT(*) FROM suite_runs").fetchone()[0] == 1
    assert not lock_path(db).exists()


def test_two_names_of_one_file_are_one_store(tmp_path):
    """A hard link (in the same folder or another) is the same file: a writer through one name
    refuses a second through the other, naming the first run's process (issue 25, case 1)."""
    db = tmp_path / "hl.db"
    db.touch()
    os.link(db, tmp_path / "hl2.db")
    (tmp_path / "elsewhere").mkdir()
    os.link(db, tmp_path / "elsewhere" / "hl3.db")
    with ResultStore(db):
        for name in (tmp_path / "hl2.db", tmp_path / "elsewhere" / "hl3.db"):
            with pytest.raises(
                StoreError,
                match=rf"{name.name} is being written by another antbench run "
                rf"\(pid {os.getpid()}, through another name of the same file",
            ):
                ResultStore(name)
    ResultStore(tmp_path / "hl2.db").close()  # free again once the first is closed


def test_two_runs_through_a_hard_link_at_once(tmp_path):
    """`antbench run A -o hl.db` and `antbench run B -o hl2.db` (a hard link) at once: B is
    refused in one line; the file holds A's rows, all of them, and nothing of B."""
    db = tmp_path / "hl.db"
    db.touch()
    os.link(db, tmp_path / "hl2.db")
    with run_held_open(tmp_path, db) as (first, _):
        other = write_suite(tmp_path, BODY, name="other")
        link = str(tmp_path / "hl2.db")
        second = subprocess.run(
            [*ANTBENCH, "run", "--allow-module-targets", str(other), "-o", link],
            env=plugin_env(),
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert second.returncode == 2, second.stderr
        line = second.stderr.strip()
        assert len(line.splitlines()) == 1, line
        assert "hl2.db is being written by another antbench run" in line
        assert f"pid {first.pid}, through another name of the same file" in line
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0] == 12
        assert {r[0] for r in conn.execute("SELECT suite_name FROM suite_runs")} == {"held"}


def test_a_store_removed_during_a_run_fails_the_run_and_keeps_its_rows(tmp_path):
    """`rm results.db` while a run writes into it: the run notices at its next row and fails in
    one line (exit 2), and the rows stored so far are in a new file beside it (issue 25, case
    15)."""
    db = tmp_path / "rm.db"
    with run_held_open(tmp_path, db, expect=2) as (first, _):
        for name in (db, Path(f"{db}-wal"), Path(f"{db}-shm")):
            name.unlink(missing_ok=True)
    err = first.stderr.read().strip().splitlines()
    assert "rm.db was removed while this run wrote into it; the run stops" in err[-1], err
    assert "the 1 trial stored so far is saved in" in err[-1], err
    assert not db.exists()
    with sqlite3.connect(tmp_path / "rm.db.recovered.db") as conn:
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0] == 1


def test_a_trial_stored_twice_is_an_error_naming_it(store_file, tmp_path):
    db = copy_of(store_file, tmp_path)
    with sqlite3.connect(db) as conn:
        row = dict(zip(("trial_key", "planner_label", "problem_key", "seed"),
                       conn.execute("SELECT trial_key, planner_label, problem_key, seed "
                                    "FROM trials LIMIT 1").fetchone(), strict=True))  # fmt: skip
    with ResultStore(db) as store, pytest.raises(StoreError) as raised:
        store.add_trial(1, {**row, "status": "solved", "metrics": {}})
    assert f"trial {row['trial_key'][:12]}" in str(raised.value)
    assert "stored already" in str(raised.value)


def test_a_stored_query_with_another_optimum_is_a_conflict(store_file, tmp_path):
    db = copy_of(store_file, tmp_path)
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE problems SET optimal_cost = optimal_cost + 1")
    suite = parse_trusted(store_file[1].read_text(), path=store_file[1])
    with ResultStore(db) as store, pytest.raises(StoreError, match="is stored with optimum"):
        store.begin_run(suite, ENV, backend="local", workers=1, planned=12, skipped=0)


# -- a damaged store ----------------------------------------------------------------------
def _zero_pages(data: bytearray) -> None:
    page = 4096
    data[page : 4 * page] = bytes(3 * page)


def _garbage(data: bytearray) -> None:
    rng = np.random.default_rng(10)
    start, end = int(len(data) * 0.4), int(len(data) * 0.7)
    data[start:end] = rng.integers(0, 256, end - start, dtype=np.uint8).tobytes()


def _truncate(data: bytearray) -> None:
    del data[int(len(data) * 0.6) :]


def _header(data: bytearray) -> None:
    data[:100] = np.random.default_rng(3).integers(0, 256, 100, dtype=np.uint8).tobytes()


DAMAGE = {"zeroed pages": _zero_pages, "garbage": _garbage, "truncated": _truncate}
DAMAGE["header"] = _header


@pytest.mark.parametrize("how", DAMAGE)
def test_every_command_on_a_damaged_store_says_so_in_one_line(store_file, tmp_path, capsys, how):
    db = copy_of(store_file, tmp_path)
    data = bytearray(db.read_bytes())
    DAMAGE[how](data)
    db.write_bytes(bytes(data))
    expected = "not an SQLite results file" if how == "header" else f"{db} is damaged: "
    csv_out, logs, report = tmp_path / "out.csv", tmp_path / "logs", tmp_path / "report"
    commands = {
        "report": ["report", str(db), "-o", str(report)],
        "export csv": ["export", str(db), "--format", "csv", "-o", str(csv_out)],
        "export ompl-log": ["export", str(db), "--format", "ompl-log", "-o", str(logs)],
        "compare": ["compare", str(db), "--baseline", "good", "--candidate", "walker"],
        "run --resume": [
            "run", "--allow-module-targets", str(store_file[1]), "-o", str(db), "--resume",
        ],
    }  # fmt: skip
    for name, argv in commands.items():
        assert main(argv) == 2, name
        line = one_line(capsys)
        assert line.startswith("antbench: error: ") and expected in line, (name, line)
    assert db.read_bytes() == bytes(data)  # --resume wrote nothing into it
    assert not csv_out.exists() and not logs.exists()
    assert not (report / "index.html").exists() and not (report / "report.md").exists()
    assert not lock_path(db).exists()


def test_an_export_that_fails_leaves_the_previous_file(store_file, tmp_path, capsys):
    db = copy_of(store_file, tmp_path)
    out = tmp_path / "out.csv"
    assert main(["export", str(db), "-o", str(out)]) == 0
    before = out.read_bytes()
    capsys.readouterr()
    data = bytearray(db.read_bytes())
    _zero_pages(data)
    db.write_bytes(bytes(data))
    assert main(["export", str(db), "-o", str(out)]) == 2
    assert out.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_ompl_log_export_onto_an_existing_file_is_one_line(store_file, tmp_path, capsys):
    db = copy_of(store_file, tmp_path)
    existing = tmp_path / "taken"
    existing.write_text("mine")
    assert main(["export", str(db), "--format", "ompl-log", "-o", str(existing)]) == 2
    assert "exists and is not a folder" in one_line(capsys)
    assert existing.read_text() == "mine"


@pytest.mark.parametrize(
    ("store_name", "argv"),
    [
        ("victim.db", ["export", "{db}", "-o", "{db}"]),
        ("victim.db", ["export", "{db}", "--format", "parquet", "-o", "{db}"]),
        ("store.csv", ["export", "{db}"]),  # the default output's name is the input's
        ("store.parquet", ["export", "{db}", "--format", "parquet"]),
        ("victim.db", ["export", "{db}", "-o", "{folder}/alias.csv"]),  # a hard link of it
        ("x.columns.csv", ["export", "{db}", "-o", "{folder}/x.csv"]),  # its data dictionary
        ("victim.db", ["export", "{db}", "-o", "{db}-wal"]),  # its journal
        (
            "victim.db",
            ["compare", "{db}", "--baseline", "good", "--candidate", "walker", "--csv", "{db}"],
        ),
    ],
    ids=[
        "csv",
        "parquet",
        "default-csv",
        "default-parquet",
        "hard-link",
        "dictionary",
        "wal",
        "compare",
    ],
)
def test_no_output_is_written_over_its_store(store_file, tmp_path, capsys, store_name, argv):
    """`antbench export victim.db -o victim.db` made the store a CSV (issue 25, case 2): an
    output that is the store (or its journal, under any name) is one line, exit 2, and the
    store is left as it was."""
    db = copy_of(store_file, tmp_path, store_name)
    Path(f"{db}-wal").write_bytes(b"")
    os.link(db, tmp_path / "alias.csv")
    before = db.read_bytes()
    capsys.readouterr()
    assert main([a.format(db=db, folder=tmp_path) for a in argv]) == 2
    line = one_line(capsys)
    assert "itself: writing it would destroy the results; give another output file" in line
    assert db.read_bytes() == before
    assert sqlite3.connect(db).execute("SELECT COUNT(*) FROM trials").fetchone()[0] == 12


# -- hand-edited rows ---------------------------------------------------------------------
@pytest.mark.parametrize(
    ("edit", "words"),
    [
        ("UPDATE trials SET seed = NULL WHERE trial_id = 1", "has no seed (NULL)"),
        ("UPDATE trials SET planner_label = NULL WHERE trial_id = 1", "has no planner_label"),
        (
            "UPDATE trials SET seed = 'seven' WHERE trial_id = 1",
            "seed = 'seven', not a whole number",
        ),
        ("UPDATE problems SET start_row = NULL", "has no start_row (NULL)"),
    ],
)
def test_hand_edited_rows_are_named_in_one_line(store_file, tmp_path, capsys, edit, words):
    db = copy_of(store_file, tmp_path)
    with sqlite3.connect(db) as conn:
        conn.execute(edit)
    for argv in (
        ["report", str(db), "-o", str(tmp_path / "report")],
        ["export", str(db), "-o", str(tmp_path / "out.csv")],
        ["export", str(db), "--format", "ompl-log", "-o", str(tmp_path / "logs")],
        ["compare", str(db), "--baseline", "good", "--candidate", "walker"],
    ):
        assert main(argv) == 2, argv
        line = one_line(capsys)
        assert words in line and "edited by hand" in line, (argv, line)


def test_a_run_ended_by_a_store_error_is_marked_failed(tmp_path, monkeypatch, capsys):
    """The key of a planner that changed its map used to be read after solve: the run died on a
    FOREIGN KEY error and left its suite_runs row 'running'. Keys come first now; and whatever
    error ends a run, its row says so."""
    suite = write_suite(tmp_path, "seeds = 1\n" + WALL_MAP + '[[planners]]\nplanner = "astar"\n')
    db = tmp_path / "r.db"

    def refuse(self, run_id, row):
        raise StoreError("refused for the test")

    monkeypatch.setattr(ResultStore, "add_trial", refuse)
    assert main(["run", str(suite), "-o", str(db), "--workers", "1"]) == 2
    assert "refused for the test" in capsys.readouterr().err
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT status FROM suite_runs").fetchall() == [("failed",)]
    assert not lock_path(db).exists()
