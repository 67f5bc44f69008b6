"""One trial = one planner label on one problem with one seed, and its stable key.

A trial carries everything a worker needs (the map itself, not a reference to a file; the planner
instance built and checked when the suite was read, not its name), so it runs the same in a local
worker process and on a dask worker on another machine: the worker imports nothing of its own.

A planner whose capabilities say `stochastic=False` gives the same answer for every seed, so it
runs once per problem: its one trial stands for every seed of the suite (`seeds`), and its key
does not depend on the seed (docs/suites.md, "Deterministic planners").
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from antbench.benchmarks.trace_rows import DEFAULT_TRACE_ROWS
from antbench.maps.grid import Cell, GridMap
from antbench.results.values import canonical_json

if TYPE_CHECKING:
    from antbench.planners.api import Planner


def digest(value: Any) -> str:
    """sha256 hex of the canonical JSON of `value`."""
    return hashlib.sha256(canonical_json(value).encode()).hexdigest()


def problem_key(map_key: str, start: Cell, goal: Cell) -> str:
    """Identity of a query: the map's content hash (cells and motion model), start and goal."""
    return digest({"map": map_key, "start": list(start), "goal": list(goal)})


@dataclass(frozen=True)
class Trial:
    """Everything one run needs; `key` is derived, never given."""

    suite_name: str
    map: GridMap
    map_name: str
    problem_name: str
    start: Cell
    goal: Cell
    optimal_cost: float | None
    planner_label: str
    planner_name: str
    params: dict[str, Any]
    # the instance of `planner_name` with `params`; it travels pickled (planners must pickle, the
    # conformance checks say so), so a worker runs `trial.planner.solve(...)`. Not part of the key:
    # `params` is.
    planner: Planner = field(compare=False, repr=False)
    seed: int
    budget_iterations: int | None = None
    budget_seconds: float | None = None
    timeout_s: float = 60.0
    memory_mb: float | None = None
    # where the planner comes from (registry.provenance, looked up once by the parent); not part
    # of the key
    provenance: dict[str, Any] | None = field(default=None, compare=False)
    # the any-angle optimum (antbench.maps.anyangle), computed with the grid optimum when the
    # suite was read; None when unreachable or not computed. Derived from the problem: not part
    # of the key
    anyangle_cost: float | None = field(default=None, compare=False)
    # the harness's post-processing step for the path (antbench.maps.smoothing), or None; part of
    # the key when set (it adds metrics), so suites without it keep their keys
    postprocess: str | None = None
    # A deterministic planner's one run per problem: `seed` is the one it ran with, `seeds` every
    # seed of the suite it stands for (paired with each of them); the key has no seed.
    deterministic: bool = False
    seeds: tuple[int, ...] = ()
    # the most rows of the trace the harness stores (the suite's `trace_rows`; 0: every row);
    # how the result is kept, not what ran: not part of the key
    trace_rows: int = field(default=DEFAULT_TRACE_ROWS, compare=False)
    key: str = field(init=False)
    problem_key: str = field(init=False)

    def __post_init__(self) -> None:
        pkey = problem_key(self.map.key, self.start, self.goal)
        object.__setattr__(self, "problem_key", pkey)
        object.__setattr__(self, "seeds", tuple(self.seeds) or (self.seed,))
        identity = {
            "suite": self.suite_name,
            "map": self.map.key,
            "problem": pkey,
            "label": self.planner_label,
            "planner": self.planner_name,
            "params": self.params,
            "seed": None if self.deterministic else self.seed,
            "budget": [self.budget_iterations, self.budget_seconds],
        }
        if self.postprocess is not None:
            identity["postprocess"] = self.postprocess
        object.__setattr__(self, "key", digest(identity))

    @property
    def map_key(self) -> str:
        return self.map.key

    @property
    def display(self) -> str:
        """A short human name, for progress lines and error messages."""
        runs = f"once (for {len(self.seeds)} seeds)" if self.deterministic else f"seed={self.seed}"
        budget = f"/{self.budget_seconds:g}s" if self.budget_seconds is not None else ""
        return f"{self.problem_name}/{self.planner_label}/{runs}{budget}"
