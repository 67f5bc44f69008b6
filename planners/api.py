"""The planner contract: the types every planner, built-in or plugin, speaks.

Shaped after OMPL's Planner/ProblemDefinition/PlannerTerminationCondition: the world (GridMap) apart
from the query (Problem), one method to write (`solve`), and a status that keeps "ran out of budget"
apart from "no path exists". Importing it is light: numpy and the grid load on first use.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import time
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, ClassVar, Literal

from antbench.maps.checks import BadValue, Checker
from antbench.planners.errors import InvalidProblemError
from antbench.planners.parameters import check_declared

if TYPE_CHECKING:  # numpy and the grid load when a problem or result is made, not on import
    import numpy as np

    from antbench.maps.grid import Cell, GridMap


class Status(enum.Enum):
    """How a run ended. Only SOLVED carries a path the planner claims reaches the goal."""

    SOLVED = "solved"
    EXHAUSTED = "exhausted"  # the budget ran out before a path was found
    INFEASIBLE = "infeasible"  # the planner proved that no path exists
    FAILED = "failed"  # the planner could not run (bad parameters, internal error)


@dataclass(frozen=True)
class Capabilities:
    """What a planner promises; the conformance checks hold it to these promises."""

    complete: bool = False  # finds a path whenever one exists, and proves when none does
    optimal: bool = False  # returns a minimum-cost path under the map's motion model
    continuous: bool = False  # plans in the plane, not along grid moves
    stochastic: bool = True  # results depend on the seed


def _as_cell(value: Any, which: str) -> Cell:
    try:
        row, col = value
        cell = (int(row), int(col))
    except (TypeError, ValueError):
        raise InvalidProblemError(
            f"{which} must be a (row, col) pair of integers, got {value!r}"
        ) from None
    if cell != (row, col):
        raise InvalidProblemError(f"{which} must be integer (row, col), got {value!r}")
    return cell


@dataclass(frozen=True)
class Problem:
    """One query on one map. An invalid query cannot be built: the error says which end and why."""

    map: GridMap
    start: Cell
    goal: Cell
    optimal_cost: float | None = None
    name: str = ""

    def __post_init__(self) -> None:
        from antbench.maps.grid import GridMap

        if not isinstance(self.map, GridMap):
            raise InvalidProblemError(f"map must be a GridMap, got {type(self.map).__name__}")
        for which in ("start", "goal"):
            cell = _as_cell(getattr(self, which), which)
            object.__setattr__(self, which, cell)
            if not self.map.in_bounds(cell):
                raise InvalidProblemError(
                    f"{which} {cell} is outside map {self.map.name!r} "
                    f"({self.map.height} rows x {self.map.width} cols)"
                )
            if self.map.blocked[cell]:
                raise InvalidProblemError(
                    f"{which} {cell} is a blocked cell of map {self.map.name!r}"
                )
        if self.optimal_cost is not None:
            cost = float(self.optimal_cost)
            if not math.isfinite(cost) or cost < 0:
                raise InvalidProblemError(f"optimal_cost must be finite and >= 0, got {cost!r}")
            object.__setattr__(self, "optimal_cost", cost)


class Deadline:
    """A started budget: call it with the iterations done so far; True means stop now."""

    __slots__ = ("_started", "budget")

    def __init__(self, budget: Budget) -> None:
        self.budget = budget
        self._started = budget.origin if budget.origin is not None else time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self._started

    def remaining_seconds(self) -> float:
        """Seconds left (inf without a time limit, never negative)."""
        if self.budget.seconds is None:
            return math.inf
        return max(0.0, self.budget.seconds - self.elapsed())

    def remaining_iterations(self, done: int) -> int | None:
        """Iterations left, or None without an iteration limit."""
        if self.budget.iterations is None:
            return None
        return max(0, self.budget.iterations - done)

    def __call__(self, iterations_done: int = 0) -> bool:
        if self.budget.iterations is not None and iterations_done >= self.budget.iterations:
            return True
        return self.budget.seconds is not None and self.elapsed() >= self.budget.seconds


@dataclass(frozen=True)
class Budget:
    """Limits on one run. None means no limit of that kind; the planner's own caps still apply.

    What an iteration is belongs to the planner (a colony iteration for ACO, a tree extension for
    RRT*, a node expansion for A*) and is written in its docs.

    `origin` is the `time.perf_counter()` moment the clock started, set by the harness with
    `started()` just before it calls `solve`: every deadline of that budget counts from there,
    so a planner's own setup before its first `budget.start()` is inside its time budget.
    """

    iterations: int | None = None
    seconds: float | None = None
    origin: float | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        check = Checker("budget", InvalidProblemError)
        if self.iterations is not None:
            check.integer("iterations", self.iterations, minimum=1)
        if self.seconds is not None:
            check.number("seconds", self.seconds, above=0)

    def start(self) -> Deadline:
        """The clock (from `origin` when the harness started it): a planner calls the returned
        deadline each iteration."""
        return Deadline(self)

    def started(self) -> Budget:
        """This budget with its clock started now (the harness calls it as `solve` begins)."""
        return dataclasses.replace(self, origin=time.perf_counter())


def _readonly(array: Any, dtype: Any) -> np.ndarray:
    import numpy as np

    out = np.array(array, dtype=dtype, copy=True).reshape(-1)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Trace:
    """Columnar progress record: one row per recorded iteration.

    `best_cost` is inf until a first solution. `extra` holds named series of the same length
    (for example an ACO's mean ant cost or the share of ants that reached the goal).
    """

    iteration: np.ndarray = field(default_factory=lambda: _readonly([], "int64"))
    seconds: np.ndarray = field(default_factory=lambda: _readonly([], "float64"))
    best_cost: np.ndarray = field(default_factory=lambda: _readonly([], "float64"))
    extra: Mapping[str, np.ndarray] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        object.__setattr__(self, "iteration", _readonly(self.iteration, "int64"))
        object.__setattr__(self, "seconds", _readonly(self.seconds, "float64"))
        object.__setattr__(self, "best_cost", _readonly(self.best_cost, "float64"))
        object.__setattr__(
            self,
            "extra",
            MappingProxyType({str(k): _readonly(v, "float64") for k, v in self.extra.items()}),
        )

    def __len__(self) -> int:
        return len(self.iteration)

    def __reduce__(self) -> tuple:
        # MappingProxyType does not pickle; rebuild from plain values (workers ship traces back).
        return (Trace, (self.iteration, self.seconds, self.best_cost, dict(self.extra)))

    def columns(self) -> dict[str, np.ndarray]:
        """Every series by its stored name: the three required ones, then the extras."""
        return {
            "iteration": self.iteration,
            "seconds": self.seconds,
            "best_cost": self.best_cost,
            **self.extra,
        }

    def to_dict(self) -> dict[str, list]:
        """Plain lists, for JSON and the results store."""
        return {name: values.tolist() for name, values in self.columns().items()}

    def __eq__(self, other: object) -> bool:
        """Same iterations, costs and extras; wall-clock `seconds` never repeat: not compared."""
        if not isinstance(other, Trace):
            return NotImplemented
        import numpy as np

        return (
            np.array_equal(self.iteration, other.iteration)
            and np.array_equal(self.best_cost, other.best_cost)
            and self.extra.keys() == other.extra.keys()
            and all(
                np.array_equal(v, other.extra[k], equal_nan=True) for k, v in self.extra.items()
            )
        )

    __hash__ = None  # type: ignore[assignment]


def _frozen(array: Any) -> np.ndarray:
    """A read-only copy of an array, shape and dtype kept."""
    import numpy as np

    out = np.array(array, copy=True)
    out.setflags(write=False)
    return out


def _empty_path() -> np.ndarray:
    return _readonly_path(())


def _readonly_path(path: Any) -> np.ndarray:
    import numpy as np

    arr = np.array(path, dtype=np.float64, copy=True)
    if arr.size == 0:
        arr = arr.reshape(0, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(
            f"path must be an (N, 2) array of (row, col) points, got shape {arr.shape}"
        )
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Result:
    """What `solve` returns. `path` is an (N, 2) polyline of (row, col) points in cell units.

    Grid planners give cell centres (integers); continuous planners any points. The harness, not the
    planner, decides whether the path is valid and what it costs.

    `extras` are named arrays a planner can show besides its path, kept read-only: the ACO
    planners give their final pheromone per cell as "pheromone" (docs/aco.md). The harness
    stores them compressed when the suite asks for it (docs/results-schema.md, `trial_fields`).
    """

    status: Status
    path: np.ndarray = field(default_factory=_empty_path)
    trace: Trace = field(default_factory=Trace)
    stats: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    message: str = ""
    extras: Mapping[str, np.ndarray] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        if not isinstance(self.status, Status):
            raise TypeError(f"status must be a Status, got {self.status!r}")
        object.__setattr__(self, "path", _readonly_path(self.path))
        object.__setattr__(self, "stats", MappingProxyType(dict(self.stats)))
        object.__setattr__(
            self, "extras", MappingProxyType({str(k): _frozen(v) for k, v in self.extras.items()})
        )

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED

    def __reduce__(self) -> tuple:
        # MappingProxyType does not pickle; rebuild from plain values (workers ship results back).
        return (
            Result,
            (self.status, self.path, self.trace, dict(self.stats), self.message, dict(self.extras)),
        )

    __hash__ = None  # type: ignore[assignment]


METRIC_BETTER = ("lower", "higher", "neither")
METRIC_OVER = ("successful", "all")
METRIC_ROLES = ("work", "diagnostic")
# where a planner stands in the default report's comparisons (docs/report.md, "Comparisons")
STANDINGS = ("", "candidate", "reference", "standard")


@dataclass(frozen=True)
class MetricSpec:
    """A number a planner reports in `Result.stats` under `name`, declared once by its class.

    The harness stores it as a metric of the trial, beside the ones it measures itself, and the
    report and the exports show it by its declaration, with no change to antbench: a plugin's
    own counter appears in the report's tables and in the CSV. `role` says what it is: "work"
    (what a run did: ant steps, expansions, samples; every run reports it, and it is comparable
    between runs of one planner) or "diagnostic" (what a mechanism did: ants that died, marks
    placed; the report's "Mechanisms" table shows them). `over` says which trials it is
    summarised over; `summarised` puts it in the summary tables, `paired` offers it to
    `antbench compare` and the report's paired tests. A bad declaration fails where the class is
    defined, naming the metric.
    """

    name: str
    label: str
    unit: str = ""
    description: str = ""
    better: Literal["lower", "higher", "neither"] = "neither"
    integer: bool = False
    over: Literal["successful", "all"] = "all"
    summarised: bool = False
    paired: bool = False
    role: Literal["work", "diagnostic"] = "diagnostic"

    def __post_init__(self) -> None:
        check = Checker(f"metric {self.name!r}", BadValue)
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise check.fail("name", self.name, "must be a Python identifier (its stats key)")
        check.text("label", self.label)
        for key in ("unit", "description"):
            if not isinstance(getattr(self, key), str):
                raise check.fail(key, getattr(self, key), "must be a string")
        check.choice("better", self.better, METRIC_BETTER)
        check.choice("over", self.over, METRIC_OVER)
        check.choice("role", self.role, METRIC_ROLES)
        for key in ("integer", "summarised", "paired"):
            check.flag(key, getattr(self, key))


class Planner(ABC):
    """Base of every planner: a frozen dataclass of hyperparameters and one method.

    Rules (checked by `antbench.planners.testing`): no logic in `__init__` beyond storing fields
    (validate in `__post_init__`); all randomness from `seed`; no state survives a call; the
    problem is not mutated; the budget is honoured.

    A field declared with `antbench.planners.parameters.param` is checked here and kept in its
    declared type; a subclass with rules across fields calls `super().__post_init__()` first.
    """

    name: ClassVar[str] = ""
    capabilities: ClassVar[Capabilities] = Capabilities()
    # the kind of planner, for grouping labels in reports ("ant colony", "graph search", ...)
    family: ClassVar[str] = ""
    # what one iteration of `Budget.iterations` is for this planner, in a few words
    # (`antbench planners NAME` and docs/contract.md show it)
    iteration: ClassVar[str] = ""
    # the counters and diagnostics this planner reports in `Result.stats`, stored and reported
    # as metrics of its trials (docs/plugins.md, "Adding a metric")
    metrics: ClassVar[tuple[MetricSpec, ...]] = ()
    # where the planner stands in the default report's comparisons, when the suite's `[report]`
    # names none (docs/report.md, "Comparisons"): "candidate" (the method a report tests: each
    # label of it is paired with every "reference" and "standard" planner of its family),
    # "reference" (the standard method the candidate's claims are judged against), "standard"
    # (another standard method of the family) or "" (none of these)
    standing: ClassVar[Literal["", "candidate", "reference", "standard"]] = ""

    def __post_init__(self) -> None:
        check_declared(self)

    @abstractmethod
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        """Plan one query within the budget, drawing every random choice from `seed`."""

    def prepare(self, problem: Problem) -> None:  # noqa: B027 (optional, not abstract)
        """Build what solves of this query's map (and goal) share and a process keeps in a cache
        keyed by content (A*'s graph, the colonies' move and heuristic tables), untimed.

        The harness calls it before every timed `solve` (docs/contract.md, "Preparation"), so a
        trial's `runtime_s` is the same search whichever trials its worker ran before; its
        seconds go to the trial's `setup_s`. It must not change any answer, and `solve` still
        works without it. Here: nothing to prepare.
        """

    def params(self) -> dict[str, Any]:
        """Hyperparameters as plain values (dataclass fields), for provenance and reports."""
        from dataclasses import asdict, is_dataclass

        return asdict(self) if is_dataclass(self) else {}
