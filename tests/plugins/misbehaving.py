"""Test planners for the harness: one well-behaved, and one for each way a plugin can misbehave.

Loaded by the harness as `misbehaving:ClassName` with this folder on the worker's sys.path.
"""

from __future__ import annotations

import os
import signal
import time
from collections import deque
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from antbench.planners.api import Budget, Capabilities, Planner, Problem, Result, Status, Trace


def bfs_path(problem: Problem, rng: np.random.Generator | None = None) -> np.ndarray | None:
    """Fewest-moves grid path: neighbours in motion-model order, or shuffled by `rng`."""
    grid, start, goal = problem.map, problem.start, problem.goal
    parent = {start: None}
    frontier = deque([start])
    while frontier:
        cell = frontier.popleft()
        if cell == goal:
            cells = []
            while cell is not None:
                cells.append(cell)
                cell = parent[cell]
            return np.array(cells[::-1], dtype=float)
        moves = grid.neighbours(cell)
        if rng is not None:
            moves = [moves[i] for i in rng.permutation(len(moves))]
        for nxt, _ in moves:
            if nxt not in parent:
                parent[nxt] = cell
                frontier.append(nxt)
    return None


@dataclass(frozen=True)
class Good(Planner):
    """Deterministic BFS; `delay` seconds of sleep first (to make runs last for interrupt tests)."""

    name: ClassVar[str] = "test-good"
    capabilities: ClassVar[Capabilities] = Capabilities(complete=True, stochastic=False)
    delay: float = 0.0

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        if self.delay:
            time.sleep(self.delay)
        path = bfs_path(problem)
        if path is None:
            return Result(Status.INFEASIBLE)
        cost = problem.map.path_cost(path)
        trace = Trace(iteration=[1], seconds=[0.0], best_cost=[cost])
        return Result(Status.SOLVED, path, trace, stats={"expanded": len(path), "seed": seed})


@dataclass(frozen=True)
class SeededGood(Good):
    """BFS whose ties between equally short paths are broken by the seed: a stochastic planner
    (one trial per seed), for harness tests that need several trials per problem."""

    name: ClassVar[str] = "test-seeded-good"
    capabilities: ClassVar[Capabilities] = Capabilities(complete=True, stochastic=True)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        if self.delay:
            time.sleep(self.delay)
        path = bfs_path(problem, np.random.default_rng(seed))
        if path is None:
            return Result(Status.INFEASIBLE)
        cost = problem.map.path_cost(path)
        trace = Trace(iteration=[1], seconds=[0.0], best_cost=[cost])
        return Result(Status.SOLVED, path, trace, stats={"expanded": len(path), "seed": seed})


RELEASE_WAIT_S = 300.0


@dataclass(frozen=True)
class Held(SeededGood):
    """SeededGood that first waits until the file `release` exists (at most RELEASE_WAIT_S), so
    that a test can hold a run in progress until it has done what it must. A held trial (not the
    warm-up) creates `RELEASE.started` as it begins: the test's event that the run is under way
    (its store open, its lock taken). `from_seed`: only trials of that seed or later wait.
    `die`: once released, a held trial kills its own process (a crash: the worker is replaced).
    `in_warm_up`: hold the harness's warm-up solve (on its 4x4 map) instead of the trials."""

    release: str = ""
    from_seed: int = 0
    die: bool = False
    in_warm_up: bool = False

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        warm_up = problem.map.name == "warm-up"
        if self.release and warm_up == self.in_warm_up and seed >= self.from_seed:
            with open(self.release + ".started", "a"):
                pass
            waited = time.monotonic() + RELEASE_WAIT_S
            while not os.path.exists(self.release) and time.monotonic() < waited:
                time.sleep(0.02)
            if self.die:
                os.kill(os.getpid(), signal.SIGKILL)
        return super().solve(problem, budget, seed)


GATE_ENV = "ANTBENCH_TEST_GATE"  # a folder: Gated's tickets and its `open` file
FREE_TICKETS = 3  # the first trials to reach solve() pass the gate; the later ones wait


def take_ticket(gate: str) -> int:
    """The lowest ticket number no trial holds yet (an exclusive create: one per trial, across
    processes); the ticket file names the process that runs the trial."""
    number = 0
    while True:
        try:
            fd = os.open(
                os.path.join(gate, f"ticket-{number}"), os.O_CREAT | os.O_EXCL | os.O_WRONLY
            )
        except FileExistsError:
            number += 1
            continue
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        return number


@dataclass(frozen=True)
class Gated(SeededGood):
    """SeededGood that, when the environment names a gate folder (GATE_ENV), lets the first
    FREE_TICKETS trials through and holds every later one in solve() until the file `open`
    appears there. The fault tests kill a dask worker or the scheduler while trials are held, on
    that event rather than after a sleep. Without GATE_ENV it is SeededGood (same rows)."""

    name: ClassVar[str] = "test-gated"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        gate = os.environ.get(GATE_ENV)
        if gate and problem.map.name != "warm-up" and take_ticket(gate) >= FREE_TICKETS:
            while not os.path.exists(os.path.join(gate, "open")):
                time.sleep(0.01)
        return super().solve(problem, budget, seed)


@dataclass(frozen=True)
class Straight(Planner):
    """A continuous planner that answers the straight segment start -> goal (valid on open maps)."""

    name: ClassVar[str] = "test-straight"
    capabilities: ClassVar[Capabilities] = Capabilities(continuous=True, stochastic=False)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return Result(Status.SOLVED, np.array([problem.start, problem.goal], dtype=float))


@dataclass(frozen=True)
class SeededStraight(Straight):
    """Straight, declared stochastic: one trial per seed, so a suite of N seeds runs N trivial
    trials (the harness's own cost per trial, benchmarks/speed/test_harness_speed.py)."""

    name: ClassVar[str] = "test-seeded-straight"
    capabilities: ClassVar[Capabilities] = Capabilities(continuous=True, stochastic=True)


@dataclass(frozen=True)
class Raiser(Planner):
    name: ClassVar[str] = "test-raiser"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        raise RuntimeError("deliberate failure inside solve")


@dataclass(frozen=True)
class Hanger(Planner):
    name: ClassVar[str] = "test-hanger"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        while True:
            time.sleep(1.0)


@dataclass(frozen=True)
class Suicide(Planner):
    name: ClassVar[str] = "test-suicide"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        os.kill(os.getpid(), signal.SIGKILL)
        raise AssertionError("unreachable")


@dataclass(frozen=True)
class WallWalker(Planner):
    """Claims SOLVED with the straight segment start -> goal, through whatever is in between."""

    name: ClassVar[str] = "test-wallwalker"
    capabilities: ClassVar[Capabilities] = Capabilities(continuous=True)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return Result(Status.SOLVED, np.array([problem.start, problem.goal], dtype=float))


@dataclass(frozen=True)
class MemoryHog(Planner):
    """Allocates memory without bound (64 MB blocks, each touched on its first page: the limit
    is on the address space, and touching every page would make the test as slow as the VM's
    page faults)."""

    name: ClassVar[str] = "test-memoryhog"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        hoard = []
        while True:
            block = np.empty(64 * 1024 * 1024, dtype=np.uint8)
            block[:4096] = 1
            hoard.append(block)


@dataclass(frozen=True)
class Chatty(Planner):
    """Answers with a message of `size` characters (`raises`: raises an exception that long)."""

    name: ClassVar[str] = "test-chatty"
    size: int = 1000
    raises: bool = False

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        text = "blah " * (self.size // 5)
        if self.raises and problem.map.name != "warm-up":
            raise RuntimeError(text)
        return Result(Status.FAILED, message=text)


_prepared: list[str] = []  # the maps `Preparing.prepare` saw in this process, in order


@dataclass(frozen=True)
class Preparing(Good):
    """Good, with a `prepare` that sleeps `prepare_s` and is counted: `solve` reports how many
    prepares of its own map this process has seen (the harness calls one before each solve)."""

    name: ClassVar[str] = "test-preparing"
    prepare_s: float = 0.2

    def prepare(self, problem: Problem) -> None:
        time.sleep(self.prepare_s)
        _prepared.append(problem.map.key)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        prepared = sum(key == problem.map.key for key in _prepared)
        return Result(result.status, result.path, result.trace, stats={"prepared": prepared})


@dataclass(frozen=True)
class PrepareRaiser(Good):
    name: ClassVar[str] = "test-prepare-raiser"

    def prepare(self, problem: Problem) -> None:
        raise RuntimeError("deliberate failure inside prepare")


@dataclass(frozen=True)
class PrepareHanger(Good):
    name: ClassVar[str] = "test-prepare-hanger"

    def prepare(self, problem: Problem) -> None:
        while True:
            time.sleep(1.0)


@dataclass(frozen=True)
class PrepareSuicide(Good):
    name: ClassVar[str] = "test-prepare-suicide"

    def prepare(self, problem: Problem) -> None:
        os.kill(os.getpid(), signal.SIGKILL)
