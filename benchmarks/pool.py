"""Isolated worker processes: a trial that raises, hangs, runs out of memory or kills its process
becomes a recorded failed row, the worker is replaced, and the suite goes on.

`concurrent.futures.ProcessPoolExecutor` breaks for good when one worker dies, so each
`IsolatedRunner` owns its child processes and watches them itself: the reply pipe and the process
sentinel are waited on together with the trial's timeout. The local pool runs one runner per
thread; the dask backend runs one runner per dask worker thread (`antbench.benchmarks.distributed`).

A planner's code can do anything in its process, so no process runs two labels' trials: a runner
keeps one worker process per planner label (at most `MAX_WORKERS` alive, the least recently used
ended first), a worker whose trial left threads or child processes running is ended after its row,
and ending a worker ends its whole process group (each worker leads its own, and adopts orphaned
descendants as a child subreaper). The row's verdict on validity is checked again in the runner's
own process, against its own copy of the map, which no planner code touched since the suite was
read (`_rejudged`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import faulthandler
import multiprocessing.process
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
    PREPARING,
    RETURNED,
    SOLVING,
    TIMEOUT,
    WARMING,
    failure_row,
    unmeasured_row,
)
from antbench.benchmarks.interrupts import SHUTDOWN_S, deferred
from antbench.benchmarks.trials import Trial
from antbench.results.arrays import decode_path

_STDERR_TAIL = 4000  # characters of a dead worker's stderr kept in the row's error text
STARTUP_S = 120.0  # a new worker process must be ready (imports done) within this
SETUP_S = 120.0  # a trial must reach its warm-up or `solve` (unpickling imports the planner)
MEASURE_S = 300.0  # the harness's own bound on judging and measuring one returned path
POLL_S = 1.0  # while solve runs, the parent looks at the measuring mark this often
MAX_MESSAGE_BYTES = 2**29  # 512 MB: a larger length header is garbage (a row of 10M points: 0.2 GB)
MAX_WORKERS = 12  # worker processes a runner keeps alive, one per label (the shipped suites: <= 11)
_GARBLED = object()
_READY, _PHASE, _NOTE, _UNREADABLE = "ready", "phase", "note", "unreadable"
_SETUP = "setup"
_LEFT_BEHIND = "__left_behind__"  # a row's note from the worker: end me, my trial left things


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
        # what the runner's own check of a row needs to know (antbench.planners.api.Capabilities)
        self.capabilities = type(planner).capabilities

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
        """Mark (or, once the answer is read, complete) what `solve` returned; the time of the
        first mark is when the harness's own bound began."""
        status = answer.get("status")
        if self.values[0] != 1.0:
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
            with contextlib.suppress(OSError):  # this worker's process group, itself included
                if os.getpgrp() == os.getpid():
                    os.killpg(0, signal.SIGKILL)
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
    _lead_own_group()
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


def _lead_own_group() -> None:
    """Make this worker the leader of a process group of its own, so that ending it ends every
    process its planners start (`_end_group`), and a child subreaper (Linux), so that a
    descendant whose parent exits is adopted by the worker, not by init, and stays in view."""
    with contextlib.suppress(OSError):
        os.setpgid(0, 0)
    with contextlib.suppress(OSError, AttributeError, TypeError):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER


def _threads_and_children() -> tuple[int, list[int]]:
    """(threads of this process, its child processes' ids) from /proc (Linux); elsewhere the
    Python threads and no children (not known)."""
    try:
        tasks = os.listdir("/proc/self/task")
    except OSError:
        return threading.active_count(), []
    children: list[int] = []
    for task in tasks:
        listing = f"/proc/self/task/{task}/children"
        with contextlib.suppress(OSError, ValueError), open(listing) as handle:
            children += [int(pid) for pid in handle.read().split()]
    return len(tasks), children


def _left_behind(threads_before: int) -> str | None:
    """What a finished trial left running in this worker (threads beyond those before it, child
    processes; exited children are reaped first), or None."""
    with contextlib.suppress(ChildProcessError):
        while os.waitpid(-1, os.WNOHANG)[0] > 0:
            pass
    threads, children = _threads_and_children()
    extra = threads - threads_before
    if extra <= 0 and not children:
        return None
    return f"{max(extra, 0)} thread(s) and {len(children)} child process(es) still running"


def _end_children() -> None:
    for pid in _threads_and_children()[1]:
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)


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
            if phase in (RETURNED, MEASURING):
                set_memory_limit(None)  # the harness's measuring is not the planner's to pay
                mark.mark(info)
            else:
                send((_PHASE, phase, info))

        threads_before = _threads_and_children()[0]
        set_memory_limit(trial.memory_mb)
        try:
            row = run_trial(trial, on_phase=on_phase)
        except MemoryError:  # even the harness's own work hit the limit (memory_mb = 1, say)
            set_memory_limit(None)
            row = failure_row(trial, MEMORY, memory_text(trial, "the trial"))
        set_memory_limit(None)
        left = _left_behind(threads_before)
        if left is not None:  # threads spinning on, a child working on: not in the next trial
            row[_LEFT_BEHIND] = left
        send(row)
        mark.clear()
        if left is not None:
            _end_children()
            return
        if row["status"] == MEMORY:
            return  # a process that hit its memory limit may be in a bad state: replace it


@dataclasses.dataclass
class _Worker:
    """One worker process of a runner: its pipe, its measuring mark, its stderr log and the one
    planner label it runs trials of."""

    proc: Any
    conn: Any
    mark: MeasuringMark
    log_path: Path
    label: str
    in_use: bool = True  # a thread of the runner starts it or runs a trial in it
    reaped: bool = False

    def alive(self) -> bool:
        return self.proc.is_alive()

    def end(self) -> None:
        """SIGKILL its process group (and it): returns at once, whatever the worker is doing."""
        with contextlib.suppress(OSError, ValueError, AttributeError):  # ValueError: reaped
            _end_group(self.proc)
            if self.proc.is_alive():
                self.proc.kill()


def _end_group(proc: Any) -> None:
    """SIGKILL the worker's process group: the worker and every process its planners started
    that stayed in the group (a grandchild that ignores SIGTERM too). The group's id is the
    worker's pid, which the kernel does not give to a new process while the group has members;
    pids are handed out in turn, so a just-freed one is not reused within the moment this takes."""
    if proc.pid is None:
        return
    with contextlib.suppress(OSError):
        os.killpg(proc.pid, signal.SIGKILL)


class IsolatedRunner:
    """Worker processes, one per planner label, each running one trial at a time with a timeout;
    a worker is replaced after a failure, and ended when its trial left threads or processes
    running or when `MAX_WORKERS` others are more recently used."""

    def __init__(self, log_dir: str | Path | None = None) -> None:
        self._ctx = fork_server.context()
        self._own_dir = None if log_dir is not None else tempfile.mkdtemp(prefix="antbench-")
        self._log_dir = Path(log_dir if log_dir is not None else self._own_dir)
        self._workers: dict[str, _Worker] = {}  # idle ones by label, least recently used first
        # every worker process started and not reaped yet, a starting or busy one too: what
        # close() ends. The lock guards these two dicts only and is never held while waiting
        # (close() after an interrupt must not wait for a worker that starts or is ended).
        self._owned: dict[int, _Worker] = {}
        self._lock = threading.Lock()
        self.closing = False
        self.started = 0  # worker processes started (1 + replacements)

    def _start(self, label: str) -> _Worker:
        parent_conn, child_conn = self._ctx.Pipe(duplex=True)
        log_path = self._log_dir / f"worker-{os.getpid()}-{id(self)}-{self.started}.stderr"
        mark = MeasuringMark(self._ctx)
        proc = self._ctx.Process(
            target=_worker_main,
            args=(child_conn, list(sys.path), str(log_path), os.getpid(), mark),
            daemon=True,
        )
        proc.start()  # waits for the fork server, which may be slow: close() does not wait
        child_conn.close()
        worker = _Worker(proc, parent_conn, mark, log_path, label)
        with self._lock:
            self._owned[id(worker)] = worker
            self.started += 1
            closing = self.closing  # read under the lock: either close() saw it, or it is seen
        if closing:
            self._discard(worker)
            raise Cancelled(label)
        ready = wait([parent_conn, proc.sentinel], timeout=STARTUP_S)
        message = None
        if parent_conn in ready:
            with contextlib.suppress(EOFError, OSError):
                message = parent_conn.recv()
        if message != _READY:
            tail = _stderr_tail(log_path)
            self._discard(worker)
            if self.closing:  # close() ended it while it started
                raise Cancelled(label)
            raise WorkerStartError(
                f"a worker process did not start within {STARTUP_S:g} s"
                + (f":\n{tail}" if tail else "")
            )
        return worker

    def _worker_for(self, label: str) -> _Worker:
        """The live worker of `label` (started if there is none), taken for a trial; the worker
        is started, and the others ended, without the lock held."""
        stale: list[_Worker] = []
        with self._lock:
            if self.closing:
                raise Cancelled(label)
            worker = self._workers.pop(label, None)
            if worker is not None:
                worker.in_use = True
                if not worker.alive():
                    stale.append(worker)
                    worker = None
            while worker is None and len(self._workers) >= MAX_WORKERS:
                oldest = self._workers.pop(next(iter(self._workers)))
                oldest.in_use = True
                stale.append(oldest)
        for old in stale:
            self._discard(old)
        return worker if worker is not None else self._start(label)

    def _put_back(self, worker: _Worker) -> None:
        """The worker's trial is done: it waits for its label's next one (most recently used)."""
        with self._lock:
            if worker.reaped:
                return
            worker.in_use = False
            self._workers[worker.label] = worker
            closing = self.closing
        if closing:
            self._discard(worker)

    def _discard(self, worker: _Worker, wait_s: float = 5.0) -> None:
        """End a worker and its process group, and reap it (once, whoever else tries too)."""
        with self._lock:
            if self._workers.get(worker.label) is worker:
                del self._workers[worker.label]
            if worker.reaped:
                return
            worker.reaped = True
            self._owned.pop(id(worker), None)
        worker.end()
        with contextlib.suppress(OSError):
            worker.conn.close()
        with contextlib.suppress(ValueError, AttributeError, AssertionError):
            worker.proc.join(timeout=wait_s)
            if _forgotten(worker.proc):
                return
            worker.proc.close()

    def run(self, trial: Trial) -> dict[str, Any]:
        """Run one trial in its label's worker and return its row; never raises for the trial's
        faults.

        Each phase has its own bound: reaching the warm-up, prepare or `solve` (SETUP_S:
        unpickling imports the planner), the warm-up, the planner's prepare and `solve` (each the
        trial's timeout), measuring the
        answer (MEASURE_S, the harness's own; a slow measurement is never the planner's timeout).
        """
        worker = self._worker_for(trial.planner_label)
        try:
            row = self._run_in(worker, trial)
        except BaseException:  # Cancelled by close(), or a harness bug: the worker goes
            self._discard(worker)
            raise
        if row.get("trial_key") != trial.key:  # written into the pipe by the planner
            name = f"{socket.gethostname()}:{worker.proc.pid}"
            self._discard(worker)  # the pipe is out of step: the worker's own row may follow
            text = (
                f"the worker's reply is not this trial's row (it names trial "
                f"{str(row.get('trial_key'))[:12]!r}): something in the worker process (the "
                "planner?) wrote into the harness's pipe"
            )
            return _with_worker(failure_row(trial, CRASHED, text), name)
        left = row.pop(_LEFT_BEHIND, None)
        if left is not None or row.get("status") == MEMORY:
            self._discard(worker)  # it ends itself; its group goes with it now, not later
        else:
            self._put_back(worker)  # a no-op for a worker `_run_in` discarded
        return _rejudged(trial, row)

    def _run_in(self, worker: _Worker, trial: Trial) -> dict[str, Any]:
        proc, conn, mark = worker.proc, worker.conn, worker.mark
        name = f"{socket.gethostname()}:{proc.pid}"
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
                if phase in (WARMING, PREPARING) and warm_started is None:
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
            self._discard(worker)
            text = (
                "the worker's reply could not be read: something in the worker process (the "
                "planner?) wrote into the harness's pipe"
            )
            return _with_worker(failure_row(trial, CRASHED, text, None, setup_s), name)
        if isinstance(message, dict):
            if message.get("status") == MEMORY:
                proc.join(timeout=5)
            return message
        if isinstance(message, tuple) and message and message[0] == _UNREADABLE:
            text = "the worker could not unpickle the trial (its planner):\n" + message[1]
            return _with_worker(failure_row(trial, ERROR, text), name)
        if self.closing:
            raise Cancelled(trial.key)
        if not ready:
            self._discard(worker)
            if phase == MEASURING:
                reason = (
                    f"the harness could not measure the returned path ({answer.get('points', 0)} "
                    f"points) within {MEASURE_S:g} s (its own bound, not the planner's timeout)"
                )
                return _with_worker(unmeasured_row(trial, answer, reason, setup_s), name)
            text = {
                _SETUP: f"timeout: the trial did not reach solve() within {SETUP_S:g} s",
                WARMING: f"timeout: the planner's warm-up (one solve on a 4x4 open map, before "
                f"the timed trial) did not finish within {trial.timeout_s:g} s (the trial's "
                "timeout)",
                PREPARING: f"timeout: the planner's prepare() (its per-map tables, before the "
                f"timed trial) did not finish within {trial.timeout_s:g} s (the trial's timeout)",
                SOLVING: f"timeout: killed after {trial.timeout_s:g} s (the trial's timeout)",
            }[phase]
            wall = elapsed if phase == SOLVING else None
            if phase in (WARMING, PREPARING):
                setup_s = elapsed + (started - warm_started if warm_started is not None else 0.0)
            return _with_worker(failure_row(trial, TIMEOUT, text, wall, setup_s), name)
        proc.join(timeout=5)
        reason = _death_reason(proc.exitcode)
        tail = _stderr_tail(worker.log_path)
        if phase == SOLVING and mark.measuring:
            phase, answer = MEASURING, mark.answer()
        self._discard(worker)
        if phase == MEASURING:
            return _with_worker(_died_after_solve_row(trial, answer, reason, tail, setup_s), name)
        during = {
            WARMING: " during the planner's warm-up",
            PREPARING: " during the planner's prepare()",
            _SETUP: " before solve",
        }.get(phase, "")
        text = reason + during + (f"\n--- worker stderr ---\n{tail}" if tail else "")
        wall = elapsed if phase == SOLVING else None
        return _with_worker(failure_row(trial, CRASHED, text, wall, setup_s), name)

    def close(self, deadline: float | None = None, hurry: threading.Event | None = None) -> None:
        """End every worker at once (a running trial is cancelled, a starting worker too) and
        reap them until `deadline` (time.monotonic(); default SHUTDOWN_S from now) or until
        `hurry` is set; then remove the runner's files. A worker in a thread's hands is reaped
        by that thread, which its end wakes (it raises Cancelled); a thread that waits for the
        fork server to fork (a worker with no process yet) ends its worker when the fork comes.
        """
        self.closing = True
        if deadline is None:
            deadline = time.monotonic() + SHUTDOWN_S
        with self._lock:
            workers = list(self._owned.values())
        for worker in workers:
            worker.end()
        _wait_gone(workers, deadline, hurry)
        for worker in workers:
            if not worker.in_use:  # an idle one; no thread takes it now (closing is set)
                self._discard(worker, wait_s=_left(deadline, hurry))
            else:
                _forgotten(worker.proc)
        if self._own_dir is not None:
            for file in Path(self._own_dir).glob("*"):
                with contextlib.suppress(OSError):
                    file.unlink()
            with contextlib.suppress(OSError):
                os.rmdir(self._own_dir)


def _forgotten(proc: Any) -> bool:
    """Whether `proc`, sent SIGKILL, has not been reported gone (its fork server, which reaps
    it, is slow or stopped): then multiprocessing's exit handler, which joins every child
    without a bound, is told to forget it (it is ended already, and its own watcher ends it
    when this process goes; `_watch_parent`)."""
    with contextlib.suppress(ValueError, AttributeError, OSError):
        if proc.exitcode is None:
            multiprocessing.process._children.discard(proc)  # type: ignore[attr-defined]
            return True
    return False


def _left(deadline: float, hurry: threading.Event | None) -> float:
    """Seconds until `deadline` (time.monotonic()); none once `hurry` is set."""
    if hurry is not None and hurry.is_set():
        return 0.0
    return max(0.0, deadline - time.monotonic())


def _wait_gone(workers: list[_Worker], deadline: float, hurry: threading.Event | None) -> None:
    """Wait until every worker process has exited, `deadline` passed or `hurry` is set; looks
    at the processes' sentinels only (a thread that uses a worker may read its exit code)."""
    sentinels = []
    for worker in workers:
        with contextlib.suppress(ValueError, AttributeError):
            sentinels.append(worker.proc.sentinel)
    while sentinels and _left(deadline, hurry) > 0:
        try:
            done = wait(sentinels, timeout=min(_left(deadline, hurry), 0.1))
        except (OSError, ValueError):  # a sentinel closed meanwhile by the thread that reaped it
            return
        sentinels = [s for s in sentinels if s not in done]


def _stderr_tail(log_path: Path) -> str:
    try:
        text = Path(log_path).read_text(errors="replace")
    except OSError:
        return ""
    return text[-_STDERR_TAIL:].strip()


def _died_after_solve_row(
    trial: Trial, answer: dict[str, Any], reason: str, tail: str, setup_s: float
) -> dict[str, Any]:
    """The row of a worker that died after `solve` returned, before it sent the row (a planner
    that closed or broke the worker's pipe, or its memory): a crash, with what the planner had
    answered and the costs it paid; nothing was judged."""
    from antbench.benchmarks.judge import unmeasured

    status = answer.get("status") or "no answer"
    text = (
        f"{reason} after solve returned ({status}, {answer.get('points', 0)} path points), "
        "before the worker sent its row: the planner may have closed or broken what the worker "
        "needs to answer (its pipe, its memory)"
        + (f"\n--- worker stderr ---\n{tail}" if tail else "")
    )
    row = failure_row(trial, CRASHED, text)
    row["metrics"] = unmeasured(
        runtime_s=answer.get("runtime_s"),
        cpu_s=answer.get("cpu_s"),
        peak_rss_mb=answer.get("peak_rss_mb"),
        setup_s=setup_s,
    )
    return row


def _capabilities(planner: Any) -> Any:
    return (
        planner.capabilities if isinstance(planner, SealedPlanner) else type(planner).capabilities
    )


def _rejudged(trial: Trial, row: dict[str, Any]) -> dict[str, Any]:
    """The row, unless its worker called a path valid that the runner's own copy of the map (in a
    process no planner code ran in since the suite was read) finds invalid: then the row is
    invalid, says why, and keeps only its costs (a worker whose judge lied told nothing true)."""
    if row.get("valid") != 1:
        return row
    from antbench.benchmarks.judge import unmeasured
    from antbench.maps.validation import invalid_reason

    try:
        points = decode_path(row["path"])
        grid_moves = not _capabilities(trial.planner).continuous
        reason = invalid_reason(trial.map, points, trial.start, trial.goal, grid_moves=grid_moves)
    except (KeyError, TypeError, ValueError) as error:
        reason = f"its stored path cannot be read ({type(error).__name__}: {error})"
    if reason is None:
        return row
    metrics = dict(row.get("metrics") or {})
    costs = {k: metrics.get(k) for k in ("runtime_s", "cpu_s", "peak_rss_mb", "setup_s")}
    row.update(
        valid=0,
        success=0,
        invalid_reason=(
            f"the worker judged the path valid, but the harness's own copy of the map, outside "
            f"the worker, finds: {reason}"
        ),
        metrics=unmeasured(**costs),
    )
    return row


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

    KeyboardInterrupt (or any exception from `on_row`) stops the run: every worker is ended at
    once, whatever it is doing (starting, warming up, solving, being measured, idle); running
    trials get no row; rows that had finished are still handed to `on_row` before re-raising.
    Ctrl-C and SIGTERM are taken between rows (`antbench.benchmarks.interrupts`), and the stop
    waits at most SHUTDOWN_S for the workers and their threads, whatever they wait for.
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
            if not runner.closing:
                errors.append(error)
                results.put({"__harness_error__": True})

    threads = [threading.Thread(target=serve, args=(r,), daemon=True) for r in runners]
    with deferred() as interrupts:
        for thread in threads:
            thread.start()
        received = 0
        try:
            while received < len(items):
                interrupts.check()
                try:
                    row = results.get(timeout=0.2)
                except queue.Empty:
                    continue
                if "__harness_error__" in row:
                    raise errors[0]
                received += 1
                on_row(row)
            interrupts.check()
        except BaseException:
            _stop(runners, threads, interrupts.hurry)
            while True:  # rows that finished before the stop are kept
                try:
                    row = results.get_nowait()
                except queue.Empty:
                    break
                if "__harness_error__" not in row:
                    with contextlib.suppress(Exception):
                        on_row(row)
            raise
        _stop(runners, threads, interrupts.hurry)
    return sum(r.started for r in runners)


def _stop(
    runners: list[IsolatedRunner], threads: list[threading.Thread], hurry: threading.Event
) -> None:
    """End every runner's workers and wait for them and the threads, SHUTDOWN_S in all at most
    (less once `hurry` is set): a thread still waiting then (for a fork server that does not
    fork) is a daemon and ends its worker itself when the fork comes."""
    deadline = time.monotonic() + SHUTDOWN_S
    for runner in runners:
        runner.closing = True
    for runner in runners:
        runner.close(deadline, hurry)
    for thread in threads:
        while thread.is_alive() and _left(deadline, hurry) > 0:
            thread.join(timeout=min(_left(deadline, hurry), 0.1))
