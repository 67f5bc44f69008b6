"""Isolated worker processes: a trial that raises, hangs, runs out of memory or kills its process
becomes a recorded failed row, the worker is replaced, and the suite goes on.

`concurrent.futures.ProcessPoolExecutor` breaks for good when one worker dies, so each
`IsolatedRunner` owns one child process and watches it itself: the reply pipe and the process
sentinel are waited on together with the trial's timeout. The local pool runs one runner per
thread; the dask backend runs one runner per dask worker thread (`antbench.benchmarks.distributed`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import faulthandler
import os
import pickle
import queue
import signal
import socket
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Iterable
from multiprocessing.connection import wait
from pathlib import Path
from typing import Any

from antbench.benchmarks import fork_server
from antbench.benchmarks.execute import (
    CRASHED,
    ERROR,
    MEASURING,
    MEMORY,
    SOLVING,
    TIMEOUT,
    WARMING,
    failure_row,
    unmeasured_row,
)
from antbench.benchmarks.trials import Trial

_STDERR_TAIL = 4000  # characters of a dead worker's stderr kept in the row's error text
STARTUP_S = 120.0  # a new worker process must be ready (imports done) within this
SETUP_S = 120.0  # a trial must reach its warm-up or `solve` (unpickling imports the planner)
MEASURE_S = 300.0  # the harness's own bound on judging and measuring one returned path
POLL_S = 1.0  # while solve runs, the parent looks at the measuring mark this often
MAX_MESSAGE_BYTES = 2**29  # 512 MB: a larger length header is garbage (a row of 10M points: 0.2 GB)
_GARBLED = object()
_READY, _PHASE, _NOTE, _UNREADABLE = "ready", "phase", "note", "unreadable"
_SETUP = "setup"


class SealedPlanner:
    """A trial's planner as pickled bytes: whoever forwards the trial (a dask worker) never
    imports the planner's module; only the isolated worker process that runs it does.

    `params()` answers from the values taken when it was sealed, so a forwarder can still write
    a failure row (an unpicklable planner is the trial's error, not the forwarder's crash).
    """

    def __init__(self, planner: Any) -> None:
        from antbench.benchmarks.execute import _plain

        self.data = pickle.dumps(planner)
        self._params = _plain(planner.params())  # plain values: unpickling imports nothing

    def params(self) -> dict[str, Any]:
        return self._params

    def unseal(self) -> Any:
        return pickle.loads(self.data)


def sealed(trial: Trial) -> Trial:
    """The trial with its planner sealed (see SealedPlanner); the key is unchanged."""
    if isinstance(trial.planner, SealedPlanner):
        return trial
    return dataclasses.replace(trial, planner=SealedPlanner(trial.planner))


def unsealed(trial: Trial) -> Trial:
    if not isinstance(trial.planner, SealedPlanner):
        return trial
    return dataclasses.replace(trial, planner=trial.planner.unseal())


_STATUSES = ("solved", "exhausted", "infeasible", "failed")


class MeasuringMark:
    """Shared memory in which the worker marks that `solve` returned and the harness measures.

    The parent reads it only when the trial's timeout fires or the worker dies, so the switch from
    the planner's timeout to the harness's own bound costs no message (and no wake-up of the
    parent) per trial. Layout: measuring flag, since (time.monotonic), status index, runtime_s,
    cpu_s, peak_rss_mb, points.
    """

    def __init__(self, context: Any) -> None:
        self.values = context.RawArray("d", 7)

    def clear(self) -> None:
        self.values[0] = 0.0

    def mark(self, answer: dict[str, Any]) -> None:
        status = answer.get("status")
        self.values[1] = time.monotonic()
        self.values[2] = _STATUSES.index(status) if status in _STATUSES else -1
        for i, key in enumerate(("runtime_s", "cpu_s", "peak_rss_mb", "points"), start=3):
            self.values[i] = float(answer.get(key) or 0.0)
        self.values[0] = 1.0  # last: the parent reads the rest only once this is set

    @property
    def measuring(self) -> bool:
        return self.values[0] == 1.0

    def since(self) -> float:
        return self.values[1]

    def answer(self) -> dict[str, Any]:
        index = int(self.values[2])
        return {
            "status": _STATUSES[index] if index >= 0 else None,
            "runtime_s": self.values[3],
            "cpu_s": self.values[4],
            "peak_rss_mb": self.values[5],
            "points": int(self.values[6]),
        }


class WorkerStartError(RuntimeError):
    """A new worker process died or hung before it was ready: a harness problem, not a trial's."""


class Cancelled(Exception):
    """The runner was closed while its trial ran (an interrupt): the trial has no result."""


def _watch_parent(parent_pid: int) -> None:
    """Exit when the process that owns this worker is gone (killed machine, `kill -9`), even in
    the middle of a hanging trial; otherwise a hung planner would outlive the run."""
    while True:
        time.sleep(1.0)
        try:
            os.kill(parent_pid, 0)
        except ProcessLookupError:
            os._exit(3)
        except PermissionError:
            pass


def _close_shared_channels() -> None:
    """Close what the worker inherits but never uses and a planner could garble: the fork
    server's liveness pipe and the resource tracker's pipe (one write of garbage into either
    ended the fork server, and with it every later worker start). A planner that needs a
    resource tracker gets a new one."""
    from multiprocessing import forkserver, resource_tracker

    for holder, attribute in (
        (forkserver._forkserver, "_forkserver_alive_fd"),
        (resource_tracker._resource_tracker, "_fd"),
    ):
        fd = getattr(holder, attribute, None)
        if isinstance(fd, int):
            with contextlib.suppress(OSError):
                os.close(fd)
            setattr(holder, attribute, None)


def _worker_main(
    conn: Any, sys_path: list[str], log_path: str, parent_pid: int, mark: MeasuringMark
) -> None:
    """Child process: run trials sent on `conn` until the pipe closes or None arrives."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True).start()
    sys.path[:] = list(dict.fromkeys([*sys_path, *sys.path]))
    # Planners' own output (OMPL logs at DEBUG) must not garble the parent's terminal; stderr goes
    # to a file whose tail explains a crash (faulthandler writes the Python stack there).
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    log = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    os.dup2(log, 2)
    faulthandler.enable(file=sys.stderr)

    import importlib

    for module in fork_server.PRELOAD:  # already imported when forked from a preloaded server
        importlib.import_module(module)
    _close_shared_channels()
    from antbench.benchmarks import warmup

    guard = threading.Lock()  # a compile notice comes from a timer thread

    def send(message: Any) -> None:
        with guard:
            conn.send(message)

    send(_READY)
    with warmup.announcing_compiles(lambda text: send((_NOTE, text))):
        _serve(conn, send, mark)


def _serve(conn: Any, send: Callable[[Any], None], mark: MeasuringMark) -> None:
    """The worker's loop: one trial at a time until the pipe closes or None arrives."""
    from antbench.benchmarks.execute import memory_text, run_trial, set_memory_limit

    while True:
        try:
            data = conn.recv_bytes()
        except (EOFError, OSError):
            return
        mark.clear()
        try:
            # unpickling imports the planner's module: its failure is the trial's, not the worker's
            trial = pickle.loads(data)
            if trial is not None:
                trial = unsealed(trial)
        except BaseException:  # SystemExit at import too
            send((_UNREADABLE, traceback.format_exc()))
            continue
        if trial is None:
            return
        os.ftruncate(2, 0)
        os.lseek(2, 0, os.SEEK_SET)

        def on_phase(phase: str, info: Any) -> None:
            if phase == MEASURING:
                set_memory_limit(None)  # the harness's measuring is not the planner's to pay
                mark.mark(info)
            else:
                send((_PHASE, phase, info))

        set_memory_limit(trial.memory_mb)
        try:
            row = run_trial(trial, on_phase=on_phase)
        except MemoryError:  # even the harness's own work hit the limit (memory_mb = 1, say)
            set_memory_limit(None)
            row = failure_row(trial, MEMORY, memory_text(trial, "the trial"))
        set_memory_limit(None)
        send(row)
        mark.clear()
        if row["status"] == MEMORY:
            return  # a process that hit its memory limit may be in a bad state: replace it


class IsolatedRunner:
    """One worker process running one trial at a time, with a timeout; replaced after a failure."""

    def __init__(self, log_dir: str | Path | None = None) -> None:
        self._ctx = fork_server.context()
        self._own_dir = None if log_dir is not None else tempfile.mkdtemp(prefix="antbench-")
        self._log_dir = Path(log_dir if log_dir is not None else self._own_dir)
        self._proc: Any = None
        self._conn: Any = None
        self._lock = threading.Lock()
        self.closing = False
        self.started = 0  # worker processes started (1 + replacements)

    def _start(self) -> None:
        parent_conn, child_conn = self._ctx.Pipe(duplex=True)
        log_path = self._log_dir / f"worker-{os.getpid()}-{id(self)}-{self.started}.stderr"
        self._log_path = log_path
        self._mark = MeasuringMark(self._ctx)
        proc = self._ctx.Process(
            target=_worker_main,
            args=(child_conn, list(sys.path), str(log_path), os.getpid(), self._mark),
            daemon=True,
        )
        proc.start()
        child_conn.close()
        self._proc, self._conn = proc, parent_conn
        self.started += 1
        ready = wait([parent_conn, proc.sentinel], timeout=STARTUP_S)
        message = None
        if parent_conn in ready:
            with contextlib.suppress(EOFError, OSError):
                message = parent_conn.recv()
        if message != _READY:
            tail = self._stderr_tail()
            self._discard()
            raise WorkerStartError(
                f"a worker process did not start within {STARTUP_S:g} s"
                + (f":\n{tail}" if tail else "")
            )

    def _discard(self) -> None:
        """Kill and reap the current worker (if any)."""
        proc, conn = self._proc, self._conn
        self._proc = self._conn = None
        if conn is not None:
            with contextlib.suppress(OSError):
                conn.close()
        if proc is not None:
            if proc.is_alive():
                proc.kill()
            proc.join(timeout=5)
            with contextlib.suppress(ValueError, AttributeError):
                proc.close()

    def _stderr_tail(self) -> str:
        try:
            text = Path(self._log_path).read_text(errors="replace")
        except OSError:
            return ""
        return text[-_STDERR_TAIL:].strip()

    def run(self, trial: Trial) -> dict[str, Any]:
        """Run one trial in the worker and return its row; never raises for the trial's faults.

        Each phase has its own bound: reaching the warm-up or `solve` (SETUP_S: unpickling
        imports the planner), the warm-up and `solve` (each the trial's timeout), measuring the
        answer (MEASURE_S, the harness's own; a slow measurement is never the planner's timeout).
        """
        with self._lock:
            if self.closing:
                raise Cancelled(trial.key)
            if self._proc is None or not self._proc.is_alive():
                self._discard()
                self._start()
            proc, conn, mark = self._proc, self._conn, self._mark
        worker = f"{socket.gethostname()}:{proc.pid}"
        mark.clear()
        started = time.perf_counter()
        # if the worker died before reading, its exit code says so below
        with contextlib.suppress(OSError, ValueError):
            conn.send(trial)
        phase, deadline = _SETUP, started + SETUP_S
        answer: dict[str, Any] = {}
        warm_started: float | None = None
        setup_s = 0.0
        while True:
            wait_for = max(0.0, deadline - time.perf_counter())
            if phase == SOLVING:  # look at the measuring mark now and then (see MeasuringMark)
                wait_for = min(wait_for, POLL_S)
            try:
                ready = wait([conn, proc.sentinel], timeout=wait_for)
            except (OSError, ValueError):
                if self.closing:
                    raise Cancelled(trial.key) from None
                raise
            message = None
            if conn in ready:
                try:
                    message = pickle.loads(conn.recv_bytes(maxlength=MAX_MESSAGE_BYTES))
                except EOFError:  # the worker is gone
                    message = None
                except Exception as error:
                    if self.closing:  # the pipe was closed under us: an interrupt
                        raise Cancelled(trial.key) from None
                    if isinstance(error, OSError) and not proc.is_alive():
                        message = None  # the worker died while it wrote
                    else:  # not a message of the worker's: the planner wrote into the pipe
                        message = _GARBLED
                        break
            if isinstance(message, tuple) and message and message[0] == _NOTE:
                _note(message[1])
                continue
            if isinstance(message, tuple) and message and message[0] == _PHASE:
                phase = message[1]
                now = time.perf_counter()
                if phase == WARMING:
                    warm_started = now
                elif warm_started is not None and phase == SOLVING:
                    setup_s = now - warm_started
                started, deadline = now, now + trial.timeout_s
                continue
            if not ready:
                if phase == SOLVING and mark.measuring:
                    # solve returned in time; the rest is the harness's measuring, on its bound
                    phase, answer = MEASURING, mark.answer()
                    left = MEASURE_S - (time.monotonic() - mark.since())
                    deadline = time.perf_counter() + max(0.0, left)
                    continue
                if time.perf_counter() < deadline:
                    continue  # only a look at the mark
            break
        elapsed = time.perf_counter() - started
        if message is _GARBLED:
            with self._lock:
                self._discard()
            text = (
                "the worker's reply could not be read: something in the worker process (the "
                "planner?) wrote into the harness's pipe"
            )
            return _with_worker(failure_row(trial, CRASHED, text, None, setup_s), worker)
        if isinstance(message, dict):
            if message.get("status") == MEMORY:
                proc.join(timeout=5)
            return message
        if isinstance(message, tuple) and message and message[0] == _UNREADABLE:
            text = "the worker could not unpickle the trial (its planner):\n" + message[1]
            return _with_worker(failure_row(trial, ERROR, text), worker)
        if self.closing:
            raise Cancelled(trial.key)
        if not ready:
            with self._lock:
                self._discard()
            if phase == MEASURING:
                reason = (
                    f"the harness could not measure the returned path ({answer.get('points', 0)} "
                    f"points) within {MEASURE_S:g} s (its own bound, not the planner's timeout)"
                )
                return _with_worker(unmeasured_row(trial, answer, reason, setup_s), worker)
            text = {
                _SETUP: f"timeout: the trial did not reach solve() within {SETUP_S:g} s",
                WARMING: f"timeout: the planner's warm-up (one solve on a 4x4 open map, before "
                f"the timed trial) did not finish within {trial.timeout_s:g} s (the trial's "
                "timeout)",
                SOLVING: f"timeout: killed after {trial.timeout_s:g} s (the trial's timeout)",
            }[phase]
            wall = elapsed if phase == SOLVING else None
            if phase == WARMING:
                setup_s = elapsed
            return _with_worker(failure_row(trial, TIMEOUT, text, wall, setup_s), worker)
        proc.join(timeout=5)
        reason = _death_reason(proc.exitcode)
        tail = self._stderr_tail()
        if phase == SOLVING and mark.measuring:
            phase, answer = MEASURING, mark.answer()
        with self._lock:
            self._discard()
        if phase == MEASURING:
            text = f"the worker died while the harness measured the returned path: {reason}"
            return _with_worker(unmeasured_row(trial, answer, text, setup_s), worker)
        during = {WARMING: " during the planner's warm-up", _SETUP: " before solve"}.get(phase, "")
        text = reason + during + (f"\n--- worker stderr ---\n{tail}" if tail else "")
        wall = elapsed if phase == SOLVING else None
        return _with_worker(failure_row(trial, CRASHED, text, wall, setup_s), worker)

    def close(self) -> None:
        """Stop the worker (a running trial is cancelled) and remove the runner's files."""
        self.closing = True
        with self._lock:
            if self._conn is not None and self._proc is not None and self._proc.is_alive():
                with contextlib.suppress(OSError, ValueError):
                    self._conn.send(None)
            self._discard()
        if self._own_dir is not None:
            for file in Path(self._own_dir).glob("*"):
                with contextlib.suppress(OSError):
                    file.unlink()
            with contextlib.suppress(OSError):
                os.rmdir(self._own_dir)


_noted: set[str] = set()


def _note(text: Any) -> None:
    """A worker's notice for the user (a numba compile): once per text, on this stderr."""
    text = str(text)
    if text not in _noted:
        _noted.add(text)
        print(text, file=sys.stderr, flush=True)


def _with_worker(row: dict[str, Any], worker: str) -> dict[str, Any]:
    row["worker"] = worker
    return row


def _death_reason(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        hint = (
            " (by the trial itself, or the kernel's out-of-memory killer)"
            if name == ("SIGKILL")
            else ""
        )
        return f"worker process killed by {name}{hint}"
    return f"worker process exited with status {exitcode} before returning a result"


def run_local(
    trials: Iterable[Trial],
    on_row: Callable[[dict[str, Any]], None],
    *,
    workers: int = 1,
) -> int:
    """Run trials on `workers` isolated local processes; `on_row` is called in this thread for
    each finished row (the single writer). Returns the number of worker processes started.

    KeyboardInterrupt (or any exception from `on_row`) stops the run: running trials are killed
    and get no row; rows that had finished are still handed to `on_row` before re-raising.
    """
    pending: queue.Queue[Trial | None] = queue.Queue()
    items = list(trials)
    for trial in items:
        pending.put(trial)
    workers = max(1, min(workers, len(items))) if items else 0
    for _ in range(workers):
        pending.put(None)
    results: queue.Queue[dict[str, Any]] = queue.Queue()
    runners = [IsolatedRunner() for _ in range(workers)]
    errors: list[BaseException] = []

    def serve(runner: IsolatedRunner) -> None:
        try:
            while not runner.closing:
                trial = pending.get()
                if trial is None:
                    return
                results.put(runner.run(trial))
        except Cancelled:
            return
        except BaseException as error:  # a harness bug: stop the run and say so
            errors.append(error)
            results.put({"__harness_error__": True})

    threads = [threading.Thread(target=serve, args=(r,), daemon=True) for r in runners]
    for thread in threads:
        thread.start()
    received = 0
    try:
        while received < len(items):
            try:
                row = results.get(timeout=0.2)
            except queue.Empty:
                continue
            if "__harness_error__" in row:
                raise errors[0]
            received += 1
            on_row(row)
    except BaseException:
        for runner in runners:
            runner.closing = True
        for runner in runners:
            runner.close()
        for thread in threads:
            thread.join(timeout=10)
        while True:  # rows that finished before the stop are kept
            try:
                row = results.get_nowait()
            except queue.Empty:
                break
            if "__harness_error__" not in row:
                with contextlib.suppress(Exception):
                    on_row(row)
        raise
    for runner in runners:
        runner.close()
    for thread in threads:
        thread.join(timeout=10)
    return sum(r.started for r in runners)
