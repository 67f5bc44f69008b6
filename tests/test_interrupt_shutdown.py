"""Ctrl-C and SIGTERM end a run promptly whatever phase its workers are in (issue 25, case 16).

A run once had not exited 60 s after Ctrl-C: `IsolatedRunner.close()` waited for the lock that
`run()` held while a new worker started (up to STARTUP_S, or for ever while the fork server did
not fork), and a KeyboardInterrupt raised at an arbitrary bytecode of the main thread could leave
a queue's mutex held. Each test here holds a run in the phase it tests by an event the test
controls (a stopped fork server, a worker that never says it is ready, a planner held on a
file), never by a sleep; the bounds below are on a hung run only.
"""

from __future__ import annotations

import contextlib
import os
import platform
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import (
    OPEN_MAP,
    parse_trusted,
    start_interruptible_run,
    use_plugins,
    write_suite,
)

from antbench.benchmarks import pool

HUNG_S = 300.0  # a bound on a run that never gets where the test waits (a hang)
EXIT_S = 60.0  # the run must have exited this long after the signal (it takes a few seconds)
_READ_SYSCALL = {"x86_64": 0, "aarch64": 63}.get(platform.machine())

use_plugins()


def _until(condition, what: str, proc: subprocess.Popen | None = None) -> None:
    """Poll `condition` until it holds; fail naming `what` if the run exits or hangs first."""
    deadline = time.monotonic() + HUNG_S
    while not condition():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the run exited ({proc.returncode}) before {what}")
        if time.monotonic() > deadline:
            raise AssertionError(f"no {what} within {HUNG_S:g} s")
        time.sleep(0.02)


def _children(pid: int) -> list[int]:
    found: list[int] = []
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return found
    for task in tasks:
        with contextlib.suppress(OSError):
            found += [int(p) for p in Path(f"/proc/{pid}/task/{task}/children").read_text().split()]
    return found


def _fork_server(pid: int) -> int | None:
    for child in _children(pid):
        try:
            if b"multiprocessing.forkserver" in Path(f"/proc/{child}/cmdline").read_bytes():
                return child
        except OSError:
            pass
    return None


def _threads_waiting_for_a_fork(pid: int) -> int:
    """Threads of `pid` blocked in read(2) on a pipe: a worker start waiting for the fork
    server to fork and send the new process's id (multiprocessing's popen_forkserver)."""
    count = 0
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return 0
    for task in tasks:
        try:
            fields = Path(f"/proc/{pid}/task/{task}/syscall").read_text().split()
            if int(fields[0]) != _READ_SYSCALL:
                continue
            if os.readlink(f"/proc/{pid}/fd/{int(fields[1], 16)}").startswith("pipe:"):
                count += 1
        except (OSError, ValueError, IndexError):
            pass
    return count


def _gone(pid: int) -> bool:
    """The process has exited (a zombie of a stopped parent counts as gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


def _can_stall_the_fork_server() -> str | None:
    if _READ_SYSCALL is None or not Path("/proc/self/task").is_dir():
        return "needs Linux's /proc on x86_64 or aarch64 to see a thread wait for the fork server"
    if "forkserver" not in __import__("multiprocessing").get_all_start_methods():
        return "no fork server on this system"
    try:
        Path(f"/proc/{os.getpid()}/task/{threading.get_native_id()}/syscall").read_text()
    except OSError:
        return "/proc/PID/task/TID/syscall is not readable here"
    return None


def _held_suite(folder: Path, release: Path, *, replaced: bool) -> Path:
    """Two trials, one at a time: the first held in solve until `release` exists; the second
    needs a new worker process: another label's (`replaced` False) or, its worker having
    crashed, the same label's replacement."""
    held = f'params = {{ release = "{release}", die = {str(replaced).lower()} }}\n'
    planners = '[[planners]]\nplanner = "misbehaving:Held"\nlabel = "a"\n' + held
    if not replaced:
        planners += '[[planners]]\nplanner = "misbehaving:Held"\nlabel = "b"\n' + held
    seeds = 2 if replaced else 1
    return write_suite(folder, f"seeds = {seeds}\ntimeout = 400\n" + OPEN_MAP + planners)


@pytest.mark.skipif(
    _can_stall_the_fork_server() is not None, reason=str(_can_stall_the_fork_server())
)
@pytest.mark.parametrize(
    "replaced, signals",
    [
        (False, [signal.SIGINT]),
        (False, [signal.SIGTERM]),
        (True, [signal.SIGINT]),
        (False, [signal.SIGINT, signal.SIGINT]),
    ],
    ids=["new-label-SIGINT", "new-label-SIGTERM", "replacement-SIGINT", "new-label-SIGINT-twice"],
)
def test_an_interrupt_while_a_worker_starts_ends_the_run(tmp_path, replaced, signals):
    """The fork server is stopped (SIGSTOP) while the first trial is held, so the next worker's
    start cannot finish: the signal comes while a thread waits in that start. The run still
    exits with its code, keeps the finished row, is recorded interrupted, and leaves no worker."""
    release = tmp_path / "release"
    suite = _held_suite(tmp_path, release, replaced=replaced)
    db = tmp_path / "held.db"
    log = tmp_path / "stderr"  # a file: the stopped fork server holds the run's stderr open
    run = start_interruptible_run(suite, db, 1, log.open("w"))
    server = None
    try:
        started = Path(f"{release}.started")
        _until(started.exists, "held trial", run)  # one worker is up, the fork server idle
        server = _fork_server(run.pid)
        assert server is not None, "the run's fork server was not found"
        workers = _children(server)
        assert workers, "the held trial's worker is not the fork server's child"
        os.kill(server, signal.SIGSTOP)
        release.touch()
        _until(lambda: _threads_waiting_for_a_fork(run.pid) > 0, "worker start", run)
        for signum in signals:
            run.send_signal(signum)
        run.wait(timeout=EXIT_S)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
        if server is not None:
            os.kill(server, signal.SIGKILL)
    stderr = log.read_text()
    expected = 130 if signals[0] == signal.SIGINT else 143
    assert run.returncode == expected, stderr
    assert "--resume" in stderr and "Traceback" not in stderr, stderr
    assert all(_gone(pid) for pid in workers), "a worker outlived the run"
    conn = sqlite3.connect(db)
    try:
        assert conn.execute("SELECT status FROM suite_runs").fetchone()[0] == "interrupted"
        kept = conn.execute("SELECT planner_label, seed, status FROM trials").fetchall()
    finally:
        conn.close()
    assert len(kept) == 1, kept  # the first trial's row; the one whose worker started: none
    assert kept[0][2] == ("crashed" if replaced else "solved"), kept


@pytest.mark.parametrize("phase", ["warming", "solving"])
def test_an_interrupt_while_a_worker_warms_up_or_solves_ends_the_run(tmp_path, phase):
    """Both workers held (in the harness's warm-up solve, or in the trial's), one trial each:
    Ctrl-C ends the run with no row and no worker left, recorded interrupted."""
    release = tmp_path / "release"  # never created: the planner holds until the run ends it
    held = f'params = {{ release = "{release}", in_warm_up = {str(phase == "warming").lower()} }}\n'
    suite = write_suite(
        tmp_path,
        "seeds = 1\ntimeout = 400\n"
        + OPEN_MAP
        + "".join(
            f'[[planners]]\nplanner = "misbehaving:Held"\nlabel = "{label}"\n' + held
            for label in ("a", "b")
        ),
    )
    db = tmp_path / "held.db"
    log = tmp_path / "stderr"
    run = start_interruptible_run(suite, db, 2, log.open("w"))
    try:
        started = Path(f"{release}.started")
        _until(started.exists, f"held {phase}", run)
        server = _fork_server(run.pid)
        workers = _children(server) if server is not None else []
        run.send_signal(signal.SIGINT)
        run.wait(timeout=EXIT_S)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    stderr = log.read_text()
    assert run.returncode == 130, stderr
    assert "--resume" in stderr and "Traceback" not in stderr, stderr
    assert workers and all(_gone(pid) for pid in workers), "a worker outlived the run"
    conn = sqlite3.connect(db)
    try:
        assert conn.execute("SELECT status FROM suite_runs").fetchone()[0] == "interrupted"
        assert conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0] == 0
    finally:
        conn.close()


def never_ready(conn, sys_path, log_path, parent_pid, mark) -> None:
    """A worker process that never says it is ready (it leads its group, as real ones do): it
    writes its pid beside its log, then waits for ever."""
    pool._lead_own_group()
    threading.Thread(target=pool._watch_parent, args=(parent_pid,), daemon=True).start()
    Path(f"{log_path}.started").write_text(str(os.getpid()))
    while True:
        time.sleep(60)


def test_close_ends_a_worker_that_is_not_ready_yet(tmp_path, monkeypatch):
    """A worker process that started but is not ready: close() (the interrupt's shutdown) ends
    it at once, and the thread that started it raises Cancelled; it used to wait for the lock
    `run()` held for the whole of STARTUP_S."""
    monkeypatch.setattr(pool, "_worker_main", never_ready)
    monkeypatch.setattr(pool, "STARTUP_S", 3600.0)
    suite = parse_trusted(
        'name = "t"\nseeds = 1\n' + OPEN_MAP + '[[planners]]\nplanner = "misbehaving:Good"\n'
    )
    runner = pool.IsolatedRunner(log_dir=tmp_path)
    outcome: list[BaseException | dict] = []

    def run() -> None:
        try:
            outcome.append(runner.run(suite.trials()[0]))
        except BaseException as error:
            outcome.append(error)

    starter = threading.Thread(target=run, daemon=True)
    starter.start()

    def started_pid() -> int | None:
        marks = [m.read_text() for m in tmp_path.glob("*.started")]
        return int(marks[0]) if marks and marks[0] else None

    _until(lambda: started_pid() is not None, "started worker")
    pid = started_pid()
    closer = threading.Thread(target=runner.close, daemon=True)
    closer.start()
    closer.join(EXIT_S)
    assert not closer.is_alive(), "close() waited for the worker's start"
    starter.join(EXIT_S)
    assert not starter.is_alive(), "the starting thread did not stop"
    assert len(outcome) == 1 and isinstance(outcome[0], pool.Cancelled), outcome
    _until(lambda: _gone(pid), "end of the unready worker")


def test_a_signal_is_taken_between_rows_not_inside_storing_one():
    """Ctrl-C arriving while a row is being stored (`on_row`) is raised after that row, at the
    run's own next look: the row is stored and counted whole, and no lock the main thread took
    stays held. It used to be raised inside `on_row`, at its next bytecode."""
    suite = parse_trusted(
        'name = "t"\nseeds = 3\n' + OPEN_MAP + '[[planners]]\nplanner = "misbehaving:SeededGood"\n'
    )
    begun: list[str] = []
    finished: list[str] = []

    def on_row(row: dict) -> None:
        begun.append(row["trial_key"])
        if len(begun) == 1:
            os.kill(os.getpid(), signal.SIGINT)
        sum(len(str(i)) for i in range(2000))  # Python calls: where a KeyboardInterrupt lands
        finished.append(row["trial_key"])

    # Ctrl-C's handler as a terminal's Python has it: this process may have inherited SIGINT
    # ignored (see harness_support.INTERRUPTIBLE_ANTBENCH), and then no signal would come.
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            pool.run_local(suite.trials(), on_row, workers=1)
        assert begun and begun == finished
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, inherited)
