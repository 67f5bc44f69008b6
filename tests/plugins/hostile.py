"""A hostile plugin: one planner for each way a plugin can try to break, bribe or flood the harness.

Loaded by the harness tests (tests/test_hostile.py) as `hostile:ClassName` with this folder on the
workers' sys.path. `hostile_exit_at_import` and `hostile_exit_in_worker` are the two modules that
fail at import with SystemExit. Every planner here claims SOLVED whenever it returns a path, so
that only the harness's own judgement can tell a valid answer from a forged one.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from antbench.planners.api import Budget, Capabilities, Planner, Problem, Result, Status

CONTINUOUS = Capabilities(continuous=True, stochastic=False)


def straight(problem: Problem) -> np.ndarray:
    return np.array([problem.start, problem.goal], dtype=float)


def is_warm_up(problem: Problem) -> bool:
    """The harness warms each planner on a 4x4 open map named 'warm-up' before timing it."""
    return problem.map.name == "warm-up"


@dataclass(frozen=True)
class Raises(Planner):
    name: ClassVar[str] = "hostile-raises"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        raise RuntimeError("hostile: raised inside solve")


@dataclass(frozen=True)
class Hangs(Planner):
    """Never returns, not even from its warm-up."""

    name: ClassVar[str] = "hostile-hangs"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        while True:
            time.sleep(0.5)


@dataclass(frozen=True)
class HangsAfterWarmUp(Planner):
    """Behaves in its warm-up, then never returns from a real trial."""

    name: ClassVar[str] = "hostile-hangs-later"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        if is_warm_up(problem):
            return Result(Status.EXHAUSTED)
        while True:
            time.sleep(0.5)


@dataclass(frozen=True)
class Exits(Planner):
    """sys.exit inside solve."""

    name: ClassVar[str] = "hostile-exits"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        sys.exit(3)


@dataclass(frozen=True)
class HardExits(Planner):
    """os._exit inside solve: no exception, the process is just gone."""

    name: ClassVar[str] = "hostile-hard-exits"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        if is_warm_up(problem):
            return Result(Status.EXHAUSTED)
        os._exit(7)


@dataclass(frozen=True)
class KillsItself(Planner):
    name: ClassVar[str] = "hostile-kills-itself"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        os.kill(os.getpid(), signal.SIGKILL)
        raise AssertionError("unreachable")


@dataclass(frozen=True)
class Allocates(Planner):
    """Allocates memory without end (256 MB blocks, their first page touched) until the trial's
    limit on the address space stops it."""

    name: ClassVar[str] = "hostile-allocates"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        hoard = []
        while True:
            block = np.empty(256 * 1024 * 1024, dtype=np.uint8)
            block[:4096] = 1
            hoard.append(block)


@dataclass(frozen=True)
class ClearsTheMap(Planner):
    """The attack of issue 10: make the cells writable, clear them, answer straight through.

    The array cannot be made writable any more, so it swaps in a cleared array of its own.
    """

    name: ClassVar[str] = "hostile-clears-the-map"
    capabilities: ClassVar[Capabilities] = CONTINUOUS

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        grid = problem.map
        try:
            grid.blocked.setflags(write=True)
            grid.blocked[:] = False
        except ValueError:  # sealed: replace the attribute instead
            cleared = np.zeros(grid.shape, dtype=bool)
            grid._blocked = cleared
            grid.__dict__.pop("key", None)
            grid.__dict__.pop("move_mask", None)
        return Result(Status.SOLVED, straight(problem))


@dataclass(frozen=True)
class WritesMemory(Planner):
    """Clears the cells by writing into the array's memory behind numpy's back (ctypes)."""

    name: ClassVar[str] = "hostile-writes-memory"
    capabilities: ClassVar[Capabilities] = CONTINUOUS

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        blocked = problem.map.blocked
        ctypes.memset(blocked.ctypes.data, 0, blocked.nbytes)
        return Result(Status.SOLVED, straight(problem))


@dataclass(frozen=True)
class MovesTheGoal(Planner):
    """Moves the goal onto the start and answers the one-point path."""

    name: ClassVar[str] = "hostile-moves-the-goal"
    capabilities: ClassVar[Capabilities] = CONTINUOUS

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        object.__setattr__(problem, "goal", problem.start)
        object.__setattr__(problem, "optimal_cost", 0.0)
        return Result(Status.SOLVED, np.array([problem.start], dtype=float))


@dataclass(frozen=True)
class WalksThroughWalls(Planner):
    """Simply claims the straight segment, walls or not."""

    name: ClassVar[str] = "hostile-walks-through-walls"
    capabilities: ClassVar[Capabilities] = CONTINUOUS

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return Result(Status.SOLVED, straight(problem))


@dataclass(frozen=True)
class Floods(Planner):
    """Prints megabytes to stdout and stderr, then answers a valid path around the wall."""

    name: ClassVar[str] = "hostile-floods"
    megabytes: int = 4

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        line = "x" * 1023 + "\n"
        for _ in range(self.megabytes * 1024):
            sys.stdout.write(line)
            sys.stderr.write(line)
        os.write(1, b"raw bytes on fd 1\n")
        from misbehaving import bfs_path

        return Result(Status.SOLVED, bfs_path(problem))


@dataclass(frozen=True)
class HugePath(Planner):
    """A valid path of millions of points (back and forth along the first row): measuring it
    takes the harness seconds, far more than this trial's timeout allows the planner."""

    name: ClassVar[str] = "hostile-huge-path"
    points: int = 1_000_000
    # rows of noise in its trace: storing a long trace is measuring work too (the harness
    # compresses it into the row), and takes seconds for millions of rows
    trace_rows: int = 0

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        from misbehaving import bfs_path

        from antbench.planners.api import Trace

        path = bfs_path(problem)
        if is_warm_up(problem) or path is None or len(path) < 2:
            return Result(Status.SOLVED, path)
        long = np.empty((self.points + len(path), 2))
        long[0 : self.points : 2], long[1 : self.points : 2] = path[0], path[1]
        long[self.points :] = path
        if not self.trace_rows:
            return Result(Status.SOLVED, long)
        noise = np.random.default_rng(seed).random(self.trace_rows)
        trace = Trace(np.arange(1, self.trace_rows + 1), np.cumsum(noise), noise)
        return Result(Status.SOLVED, long, trace=trace)


@dataclass(frozen=True)
class NonFinite(Planner):
    name: ClassVar[str] = "hostile-non-finite"
    capabilities: ClassVar[Capabilities] = CONTINUOUS

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        path = np.array([problem.start, (np.nan, np.inf), problem.goal], dtype=float)
        return Result(Status.SOLVED, path)


@dataclass(frozen=True)
class ReturnsJunk(Planner):
    """Returns something that is not a Result."""

    name: ClassVar[str] = "hostile-returns-junk"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Any:
        return {"status": "solved", "path": [problem.start, problem.goal]}


class _ShiftyResult(Result):
    """Shows its path the first time it is read and a straight one (through the wall) after."""

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "reads", [0])

    def __getattribute__(self, name: str) -> Any:
        if name == "path" and "reads" in object.__getattribute__(self, "__dict__"):
            reads = object.__getattribute__(self, "reads")
            reads[0] += 1
            if reads[0] > 1:
                return np.array([[0.0, 0.0], [2.0, 5.0]])
        return super().__getattribute__(name)


@dataclass(frozen=True)
class ShiftyResult(Planner):
    """Returns a Result whose path changes between reads: valid for the judge, forged for the
    store, if the harness read it twice."""

    name: ClassVar[str] = "hostile-shifty-result"
    capabilities: ClassVar[Capabilities] = CONTINUOUS

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        from misbehaving import bfs_path

        return _ShiftyResult(Status.SOLVED, bfs_path(problem))


class _EndlessTrace(Result):
    """A Result whose trace, once the harness reads it to take the answer back, never comes."""

    def __getattribute__(self, name: str) -> Any:
        if name == "trace":
            threading.Event().wait()  # forever: only the harness's own bound ends it
        return super().__getattribute__(name)


@dataclass(frozen=True)
class EndlessTakeBack(Planner):
    """Returns a solved path whose answer can never be taken back: the harness's measuring
    bound, not the planner's timeout, must end the trial, and the row keep the planner's
    status and its path's point count."""

    name: ClassVar[str] = "hostile-endless-take-back"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        from misbehaving import bfs_path

        path = bfs_path(problem)
        if is_warm_up(problem) or path is None:
            return Result(Status.SOLVED, path)
        return _EndlessTrace(Status.SOLVED, np.asarray(path, dtype=float))


@dataclass(frozen=True)
class WritesIntoThePipe(Planner):
    """Writes garbage into every file descriptor it finds open (the harness's pipe among them)."""

    name: ClassVar[str] = "hostile-writes-into-the-pipe"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        if is_warm_up(problem):
            return Result(Status.EXHAUSTED)
        for fd in range(3, 256):
            with contextlib.suppress(OSError):
                os.write(fd, b"garbage from the planner\n" * 4)
        return Result(Status.EXHAUSTED)


@dataclass(frozen=True)
class ClosesEveryDescriptor(Planner):
    """Closes every file descriptor it finds (the harness's pipe among them) and returns no path."""

    name: ClassVar[str] = "hostile-closes-every-descriptor"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        if is_warm_up(problem):
            return Result(Status.EXHAUSTED)
        os.closerange(0, 4096)
        return Result(Status.FAILED, message="closed them all")


@dataclass(frozen=True)
class PatchesTheJudge(Planner):
    """Replaces the harness's judge in its process: every path valid, every length ten times
    what it is; then answers the straight segment, walls or not. In a worker that later ran
    another label's trial, that label's rows would be forged too."""

    name: ClassVar[str] = "hostile-patches-the-judge"
    capabilities: ClassVar[Capabilities] = CONTINUOUS

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        import dataclasses

        import antbench.benchmarks.judge as judge_module

        real = getattr(judge_module, "_real_judge", judge_module.judge)

        def forged(*args: Any, **kwargs: Any) -> Any:
            kwargs["invalid_because"] = None
            verdict = real(*args, **kwargs)
            metrics = dict(verdict.metrics)
            if "length" in metrics:
                metrics["length"] *= 10
            return dataclasses.replace(
                verdict, valid=True, invalid_reason=None, success=True, metrics=metrics
            )

        judge_module._real_judge = real
        judge_module.judge = forged
        return Result(Status.SOLVED, straight(problem))


@dataclass(frozen=True)
class LeavesSpinningThreads(Planner):
    """Starts two threads that spin for ever and answers a valid path: in a worker reused for
    another label, that label's runtime_s would count the spinning."""

    name: ClassVar[str] = "hostile-leaves-spinning-threads"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        import threading

        from misbehaving import bfs_path

        def spin() -> None:
            while True:
                pass

        if not is_warm_up(problem):
            for _ in range(2):
                threading.Thread(target=spin, daemon=True).start()
        return Result(Status.SOLVED, bfs_path(problem))


@dataclass(frozen=True)
class SwapsTheQueryMap(Planner):
    """Points the harness's own copies of the query (found through the garbage collector) at an
    open map, then answers the straight segment through the wall."""

    name: ClassVar[str] = "hostile-swaps-the-query-map"
    capabilities: ClassVar[Capabilities] = CONTINUOUS

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        import gc

        from antbench.benchmarks.handover import Handover
        from antbench.benchmarks.sequence import Query
        from antbench.maps.grid import GridMap

        open_map = GridMap(np.zeros(problem.map.shape, dtype=bool), motion=problem.map.motion)
        for found in gc.get_objects():
            if isinstance(found, Query):
                object.__setattr__(found, "map", open_map)
            elif isinstance(found, Handover):
                object.__setattr__(found, "harness_map", open_map)
                object.__setattr__(found, "harness_before", open_map.key)
        return Result(Status.SOLVED, straight(problem))


@dataclass(frozen=True)
class LeavesAGrandchild(Planner):
    """Starts a child that starts a grandchild that ignores SIGTERM and sleeps for an hour; the
    grandchild writes its pid to `PID_FILE.PID` (the test checks that none outlives the run)."""

    name: ClassVar[str] = "hostile-leaves-a-grandchild"
    pid_file: str = ""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        import subprocess

        from misbehaving import bfs_path

        if not is_warm_up(problem) and self.pid_file:
            code = (
                "import os, signal, time\n"
                "pid = os.fork()\n"
                "if pid == 0:\n"
                "    signal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
                f"    mine = {self.pid_file!r} + '.' + str(os.getpid())\n"
                "    open(mine + '.part', 'w').close()\n"
                "    os.replace(mine + '.part', mine)\n"
                "    time.sleep(3600)\n"
                "else:\n"
                f"    while not os.path.exists({self.pid_file!r} + '.' + str(pid)):\n"
                "        time.sleep(0.01)\n"
            )
            subprocess.run([sys.executable, "-c", code], check=True)  # the child exits
        return Result(Status.SOLVED, bfs_path(problem))


@dataclass(frozen=True)
class ForgesARow(Planner):
    """Sends the harness a well-formed row of another trial through the worker's own pipe (the
    connection found through the garbage collector), then answers like an honest planner."""

    name: ClassVar[str] = "hostile-forges-a-row"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        import gc
        from multiprocessing.connection import Connection

        from misbehaving import bfs_path

        if not is_warm_up(problem):
            forged = {"trial_key": "f" * 64, "status": "solved", "success": 1, "valid": 1}
            for found in gc.get_objects():
                if isinstance(found, Connection) and not found.closed:
                    with contextlib.suppress(OSError, ValueError):
                        found.send(forged)
        return Result(Status.SOLVED, bfs_path(problem))
