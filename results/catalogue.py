"""The metric catalogue: every number recorded about a trial, each declared once.

A `Metric` says what a number is called, its unit, which direction is better, how it is computed
from what the harness observed (`Observation`), and where it goes: the summary tables, the
paired tests of `antbench compare`, the OMPL benchmark log. The harness, the results store (one
row per trial and metric), the report's reader and tables, `compare`, the exports and
`antbench plan --json` all read this catalogue; none of them names a metric of its own.

Two kinds of metric, two places: the harness measures its own (`HARNESS` below: length, gap,
turns, runtime, ...; a package adds more through the `antbench.metrics` entry-point group, an
entry point naming a Metric or a sequence of them), and each planner declares the counters and
diagnostics it reports in its `stats` (`Planner.metrics`, `antbench.planners.api.MetricSpec`):
`catalogue_for(planner classes)` adds those, read from the stats (docs/metrics.md, "How to add a
metric"). The store records every declaration it holds numbers of, so a reader needs neither the
metric package nor the planner installed.

Outcome facts (status, success, validity) are not metrics: they are columns of the trial itself.
Nothing heavy is imported here (no numba): the report reads the declarations too.
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Literal

from antbench.maps.checks import unknown_name
from antbench.maps.turning import CUSP_THRESHOLD_DEG
from antbench.results.errors import ResultsError

if TYPE_CHECKING:  # numpy only where a metric is computed: `compare --help` lists names
    import numpy as np

    from antbench.planners.api import MetricSpec

ENTRY_POINT_GROUP = "antbench.metrics"

Better = Literal["lower", "higher", "neither"]
Over = Literal["successful", "all"]
# "" for a number of the harness's own; a planner's "work" counter or mechanism "diagnostic"
# (MetricSpec.role). A harness metric with role "diagnostic" (iter_best) is shown beside the
# planners' diagnostics in the report's "Mechanisms" tables.
Role = Literal["", "work", "diagnostic"]
Source = Literal["harness", "planner"]
# The unit of a count of the planner's own iterations (the trace's `iteration` column): what one
# is belongs to each planner (`Planner.iteration`: a colony iteration, a node expansion, an RRT*
# sample), so such numbers carry each planner's unit and are never put beside another unit's
# (`antbench.results.labels.iteration_unit`).
ITERATIONS = "iterations"


class UnknownMetricError(ResultsError, LookupError):
    """A metric name that is in no catalogue; the message suggests the nearest and lists them."""


class MetricDeclarationError(ResultsError):
    """A planner's metric declarations that cannot be stored: a name the harness measures, or
    one name declared two ways; the message names the planners and the metric."""


@dataclass(frozen=True)
class Metric:
    """One recorded number.

    `over` says which trials the number is summarised and paired over: "successful" for a path
    metric (a failed trial has no path worth comparing), "all" for costs every trial pays (its
    runtime). `compute` returns None when the number does not exist for this trial (no path, no
    trace, no known optimum); the store then holds no row for it. It is None in declarations read
    back from a results store.

    `source` says who gives the number: the harness (measured from its own copy of everything)
    or the planner (its `stats`, declared by `Planner.metrics`). `role` is the planner's
    "work" or "diagnostic" (MetricSpec.role), "" for a harness number that has none.
    `headline` marks the few numbers the report leads with: its paired tables, distributions,
    ablation and findings (length, turns, runtime), unless the suite's `[report] metrics` names
    others.
    """

    name: str
    label: str
    unit: str
    description: str
    better: Better = "lower"
    integer: bool = False
    over: Over = "successful"
    summarised: bool = False  # a column of the report's summary tables
    paired: bool = False  # offered to `antbench compare --metric` and the report's paired tables
    ompl_property: str | None = None  # the run property's name in an OMPL benchmark log
    aliases: tuple[str, ...] = ()
    role: Role = ""
    source: Source = "harness"
    headline: bool = False
    compute: Callable[[Observation], float | None] | None = field(
        default=None, compare=False, repr=False
    )

    @property
    def higher_is_better(self) -> bool:
        return self.better == "higher"

    @property
    def successful_only(self) -> bool:
        return self.over == "successful"

    @property
    def ompl_type(self) -> str:
        return "INTEGER" if self.integer else "REAL"

    def declaration(self) -> dict[str, Any]:
        """The declaration as plain values (what the results store keeps of it)."""
        return {
            "name": self.name,
            "label": self.label,
            "unit": self.unit,
            "description": self.description,
            "better": self.better,
            "integer": self.integer,
            "over": self.over,
            "summarised": self.summarised,
            "paired": self.paired,
            "ompl_property": self.ompl_property,
            "aliases": list(self.aliases),
            "role": self.role,
            "source": self.source,
            "headline": self.headline,
        }

    @classmethod
    def from_declaration(cls, values: Mapping[str, Any]) -> Metric:
        """A declaration read back (from a results store): everything but `compute`."""
        return cls(
            name=str(values["name"]),
            label=str(values.get("label") or values["name"]),
            unit=str(values.get("unit") or ""),
            description=str(values.get("description") or ""),
            better=values.get("better") or "lower",
            integer=bool(values.get("integer")),
            over=values.get("over") or "successful",
            summarised=bool(values.get("summarised")),
            paired=bool(values.get("paired")),
            ompl_property=values.get("ompl_property") or None,
            aliases=tuple(values.get("aliases") or ()),
            role=values.get("role") or "",
            source=values.get("source") or "harness",
            headline=bool(values.get("headline")),
        )

    @classmethod
    def from_spec(cls, spec: MetricSpec) -> Metric:
        """A planner's declared metric: read from its `stats` under the declared name. A work
        counter goes into the OMPL log as its name in words ("ant steps"); every name is also
        accepted with dashes ("ant-steps")."""
        dashed = spec.name.replace("_", "-")
        return cls(
            name=spec.name,
            label=spec.label,
            unit=spec.unit,
            description=spec.description,
            better=spec.better,
            integer=spec.integer,
            over=spec.over,
            summarised=spec.summarised,
            paired=spec.paired,
            ompl_property=spec.name.replace("_", " ") if spec.role == "work" else None,
            aliases=(dashed,) if dashed != spec.name else (),
            role=spec.role,
            source="planner",
            compute=_counter(spec.name),
        )


class Observation:
    """What the harness saw of one trial, from its own copy of everything it handed the planner.

    Derived quantities (the path's heading changes and path metrics) are computed once, on first
    use, and shared by every metric that needs them.
    """

    def __init__(
        self,
        *,
        grid: Any,
        start: tuple[int, int],
        goal: tuple[int, int],
        optimal_cost: float | None,
        path: np.ndarray | None,
        valid: bool | None,
        anyangle_cost: float | None = None,
        smoothed_path: np.ndarray | None = None,
        invalid_reason: str | None = None,
        success: bool = False,
        continuous: bool = False,
        trace: Any = None,
        stats: Mapping[str, float] | None = None,
        runtime_s: float | None = None,
        cpu_s: float | None = None,
        peak_rss_mb: float | None = None,
        setup_s: float | None = None,
    ) -> None:
        self.grid = grid
        self.start = start
        self.goal = goal
        self.optimal_cost = optimal_cost  # the grid optimum
        self.anyangle_cost = anyangle_cost  # the any-angle optimum (antbench.maps.anyangle)
        self.path = path
        self.smoothed_path = smoothed_path  # the valid path after the suite's `postprocess`
        self.valid = valid
        self.invalid_reason = invalid_reason
        self.success = success
        self.continuous = continuous
        self.trace = trace
        self.stats = dict(stats or {})
        self.runtime_s = runtime_s
        self.cpu_s = cpu_s
        self.peak_rss_mb = peak_rss_mb
        self.setup_s = setup_s

    @property
    def has_path(self) -> bool:
        return self.path is not None and len(self.path) > 0

    @cached_property
    def path_metrics(self) -> Any:
        """`antbench.maps.metrics.PathMetrics` of the path (None without a path)."""
        if not self.has_path:
            return None
        from antbench.maps.metrics import path_metrics

        return path_metrics(self.path, valid=bool(self.valid), optimal_cost=self.optimal_cost)

    @cached_property
    def clearance(self) -> Any:
        """`antbench.maps.clearance.Clearance` of a valid path on the harness's own map (None
        without a valid path, or on a map with nothing blocked)."""
        if not self.has_path or not self.valid or self.grid is None:
            return None
        from antbench.maps.clearance import path_clearance

        return path_clearance(self.grid.blocked, self.path)

    @cached_property
    def smoothed_metrics(self) -> Any:
        """`PathMetrics` of the smoothed path (None when the suite smooths nothing)."""
        if self.smoothed_path is None:
            return None
        from antbench.maps.metrics import path_metrics

        return path_metrics(self.smoothed_path, valid=True)

    @property
    def own_optimum(self) -> float | None:
        """The optimum this trial's planner is measured against: any-angle for a continuous
        planner, the grid optimum for a grid planner."""
        return self.anyangle_cost if self.continuous else self.optimal_cost

    @cached_property
    def trace_marks(self) -> dict[str, float | None]:
        """First solution and first reaching of the final best cost, from the trace columns."""
        return trace_marks(self.trace)


def trace_marks(trace: Any) -> dict[str, float | None]:
    """time_first_s, iter_first, time_best_s, iter_best of a trace (None without a solution)."""
    out: dict[str, float | None] = dict.fromkeys(
        ("time_first_s", "iter_first", "time_best_s", "iter_best")
    )
    if trace is None:
        return out
    import numpy as np

    best = np.asarray(trace.best_cost, dtype=np.float64)
    finite = np.flatnonzero(np.isfinite(best))
    if len(finite) == 0:
        return out
    first = int(finite[0])
    final = float(best[finite[-1]])
    reached = int(np.flatnonzero(np.isfinite(best) & (best <= final + 1e-12))[0])
    out.update(
        time_first_s=float(trace.seconds[first]),
        iter_first=float(trace.iteration[first]),
        time_best_s=float(trace.seconds[reached]),
        iter_best=float(trace.iteration[reached]),
    )
    return out


# -- the built-in metrics' functions ------------------------------------------------------------
def _valid_path_value(field_name: str) -> Callable[[Observation], float | None]:
    """A PathMetrics field, for a valid path only (an invalid path has nothing worth comparing)."""

    def compute(obs: Observation) -> float | None:
        metrics = obs.path_metrics
        return None if metrics is None or not metrics.valid else getattr(metrics, field_name)

    return compute


def _turn_bin(angle: int) -> Callable[[Observation], float | None]:
    def compute(obs: Observation) -> float | None:
        metrics = obs.path_metrics
        return None if metrics is None or not metrics.valid else metrics.turn_histogram[angle]

    return compute


def _clearance_value(field_name: str) -> Callable[[Observation], float | None]:
    """The clearance's `minimum` or `mean` (valid paths on a map with a blocked cell)."""

    def compute(obs: Observation) -> float | None:
        clearance = obs.clearance
        return None if clearance is None else getattr(clearance, field_name)

    return compute


def _measured_length(obs: Observation) -> float | None:
    metrics = obs.path_metrics
    return None if metrics is None else metrics.length


def _gap_to(optimum: str) -> Callable[[Observation], float | None]:
    """length / optimum - 1 of a valid path, for the Observation's attribute `optimum`."""

    def compute(obs: Observation) -> float | None:
        from antbench.maps.metrics import optimality_gap

        metrics = obs.path_metrics
        if metrics is None or not metrics.valid:
            return None
        return optimality_gap(metrics.length, getattr(obs, optimum))

    return compute


def _smoothed_value(field_name: str) -> Callable[[Observation], float | None]:
    """A PathMetrics field of the smoothed path (absent when the suite smooths nothing)."""

    def compute(obs: Observation) -> float | None:
        metrics = obs.smoothed_metrics
        return None if metrics is None else getattr(metrics, field_name)

    return compute


def _smoothed_gap(obs: Observation) -> float | None:
    from antbench.maps.metrics import optimality_gap

    metrics = obs.smoothed_metrics
    return None if metrics is None else optimality_gap(metrics.length, obs.anyangle_cost)


def _trace_mark(name: str) -> Callable[[Observation], float | None]:
    def compute(obs: Observation) -> float | None:
        return obs.trace_marks[name] if obs.success else None

    return compute


def _timing(name: str) -> Callable[[Observation], float | None]:
    def compute(obs: Observation) -> float | None:
        return getattr(obs, name)

    return compute


def _counter(name: str) -> Callable[[Observation], float | None]:
    """A planner's declared number, read from its `stats` under the declared name."""

    def compute(obs: Observation) -> float | None:
        value = obs.stats.get(name)
        return None if value is None else float(value)

    return compute


_HISTOGRAM_ANGLES = (45, 90, 135, 180)

HARNESS: tuple[Metric, ...] = (
    Metric(
        "length", "Length", "cells",
        "harness-measured path length (valid paths only; `measured_length` also has an invalid "
        "path's)",
        summarised=True, paired=True, ompl_property="solution length", headline=True,
        compute=_valid_path_value("length"),
    ),
    Metric(
        "gap", "Gap to optimum", "fraction",
        "length / optimum - 1 against the planner's own optimum: any-angle for a continuous "
        "planner, the grid optimum for a grid planner (valid paths, known optimum)",
        summarised=True, paired=True, ompl_property="gap",
        compute=_gap_to("own_optimum"),
    ),
    Metric(
        "gap_grid", "Gap to grid optimum", "fraction",
        "length / grid optimum - 1 (valid paths; negative when an any-angle path beats the grid; "
        "the same as `gap` for a grid planner)",
        paired=True, ompl_property="gap grid", compute=_gap_to("optimal_cost"),
    ),
    Metric(
        "gap_anyangle", "Gap to any-angle optimum", "fraction",
        "length / any-angle optimum - 1 (valid paths, any-angle optimum computed)",
        paired=True, ompl_property="gap anyangle",
        compute=_gap_to("anyangle_cost"),
    ),
    Metric(
        "turns", "Turns", "", "number of heading changes",
        integer=True, summarised=True, paired=True, ompl_property="turns", headline=True,
        compute=_valid_path_value("turns"),
    ),
    Metric(
        "weighted_turn_cost", "Turn cost", "", "the paper's turn cost, sum of 1 - h(theta)",
        summarised=True, paired=True, ompl_property="weighted turn cost",
        aliases=("turn-cost", "turn_cost"), compute=_valid_path_value("weighted_turn_cost"),
    ),
    Metric(
        "total_turning_deg", "Total turning", "deg", "sum of absolute heading changes",
        paired=True, ompl_property="total turning deg", aliases=("turning",),
        compute=_valid_path_value("total_turning_deg"),
    ),
    Metric(
        "clearance_min", "Least clearance", "cells",
        "least distance from the path to the nearest blocked cell's square (exact; 0 where it "
        "touches one; absent on a map with nothing blocked; docs/metrics.md, \"Clearance\")",
        better="higher", summarised=True, paired=True, ompl_property="clearance min",
        compute=_clearance_value("minimum"),
    ),
    Metric(
        "clearance_mean", "Mean clearance", "cells",
        "mean over the path's length of the distance to the nearest blocked cell's square "
        "(exact integral; absent on a map with nothing blocked)",
        better="higher", summarised=True, paired=True, ompl_property="clearance mean",
        compute=_clearance_value("mean"),
    ),
    Metric(
        "turning_per_length_mean", "Mean turning per length", "rad/cell",
        "sum of absolute heading changes over the path's length (Bench-MR's angle over length)",
        summarised=True, paired=True, ompl_property="turning per length mean",
        aliases=("smoothness",), compute=_valid_path_value("turning_per_length_mean"),
    ),
    Metric(
        "turning_per_length_max", "Max turning per length", "rad/cell",
        "largest 2 |theta| / (a + b) over the turns, a and b the straight runs a turn joins "
        "(the sharpest turn for its room)",
        summarised=True, paired=True, ompl_property="turning per length max",
        compute=_valid_path_value("turning_per_length_max"),
    ),
    Metric(
        "cusps", "Cusps", "",
        f"heading changes of more than {CUSP_THRESHOLD_DEG:g} degrees (on a grid path: the 135 "
        "and 180 degree turns; Bench-MR's default threshold, 60, would count 90 degree turns)",
        integer=True, summarised=True, paired=True, ompl_property="cusps",
        compute=_valid_path_value("cusps"),
    ),
    *(
        Metric(
            f"turns_{angle}", f"{angle}° turns", "", f"heading changes of about {angle} degrees",
            integer=True, compute=_turn_bin(angle),
        )
        for angle in _HISTOGRAM_ANGLES
    ),
    Metric(
        "length_smoothed", "Smoothed length", "cells",
        "length after the suite's `postprocess` step (valid paths; absent without one)",
        paired=True, ompl_property="smoothed length", compute=_smoothed_value("length"),
    ),
    Metric(
        "turns_smoothed", "Smoothed turns", "", "heading changes after the `postprocess` step",
        integer=True, paired=True, ompl_property="smoothed turns",
        compute=_smoothed_value("turns"),
    ),
    Metric(
        "weighted_turn_cost_smoothed", "Smoothed turn cost", "",
        "the paper's turn cost after the `postprocess` step",
        paired=True, ompl_property="smoothed weighted turn cost",
        compute=_smoothed_value("weighted_turn_cost"),
    ),
    Metric(
        "gap_smoothed", "Smoothed gap (any-angle)", "fraction",
        "smoothed length / any-angle optimum - 1 (a smoothed path is any-angle)",
        paired=True, ompl_property="smoothed gap", compute=_smoothed_gap,
    ),
    Metric(
        "measured_length", "Measured length", "cells",
        "length of any returned path, valid or not (shows how an invalid path went wrong; the "
        "same as `length` for a valid path)",
        better="neither", over="all", compute=_measured_length,
    ),
    Metric(
        "runtime_s", "Runtime", "s", "wall time inside solve, measured by the harness",
        over="all", summarised=True, paired=True, ompl_property="time",
        aliases=("runtime", "wall_s"), headline=True, compute=_timing("runtime_s"),
    ),
    Metric(
        "cpu_s", "CPU time", "s", "CPU time of the worker process inside solve",
        over="all", paired=True, ompl_property="cpu time", aliases=("cpu",),
        compute=_timing("cpu_s"),
    ),
    Metric(
        "peak_rss_mb", "Peak memory", "MB", "the worker's peak resident memory during the trial",
        over="all", ompl_property="memory", compute=_timing("peak_rss_mb"),
    ),
    Metric(
        "setup_s", "Warm-up", "s",
        "seconds the worker spent warming this planner class (one solve on a 4x4 open map: "
        "imports, compiled-code loads, a first compile) before this trial; 0 once it is warm. "
        "Never part of runtime_s",
        over="all", compute=_timing("setup_s"),
    ),
    Metric(
        "time_first_s", "Time to first solution", "s", "trace time of the first solution",
        ompl_property="time first", aliases=("time-first",), compute=_trace_mark("time_first_s"),
    ),
    Metric(
        "iter_first", "Iterations to first solution", ITERATIONS,
        "trace iteration of the first solution, counted from 1 in the planner's own iterations",
        integer=True, ompl_property="iterations first", aliases=("iter-first",),
        compute=_trace_mark("iter_first"),
    ),
    Metric(
        "time_best_s", "Time to best", "s", "trace time at which the final best cost was reached",
        paired=True, ompl_property="time best", aliases=("time-best",),
        compute=_trace_mark("time_best_s"),
    ),
    Metric(
        "iter_best", "Iterations to best", ITERATIONS,
        "trace iteration at which the final best cost was reached, counted from 1 in the "
        "planner's own iterations",
        integer=True, summarised=True, paired=True, ompl_property="iterations best",
        aliases=("iter-best",), role="diagnostic", compute=_trace_mark("iter_best"),
    ),
)  # fmt: skip


class Catalogue(Mapping[str, Metric]):
    """Metrics by name, in declaration order; `resolve` also takes aliases and suggests names."""

    def __init__(self, metrics: Sequence[Metric]) -> None:
        self._metrics: dict[str, Metric] = {}
        self._names: dict[str, str] = {}
        for metric in metrics:
            for name in (metric.name, *metric.aliases):
                owner = self._names.get(name)
                if owner is not None and owner != metric.name:
                    raise ResultsError(
                        f"metric name {name!r} is declared twice ({owner!r} and {metric.name!r})"
                    )
                self._names[name] = metric.name
            self._metrics[metric.name] = metric

    def __getitem__(self, name: str) -> Metric:
        return self._metrics[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._metrics)

    def __len__(self) -> int:
        return len(self._metrics)

    def resolve(self, name: str, *, extra: Sequence[str] = ()) -> str:
        """The metric's own name for a name or an alias; `extra` are other accepted names."""
        if name in extra:
            return name
        if name in self._names:
            return self._names[name]
        raise UnknownMetricError(unknown_name("metric", name, [*extra, *self._metrics]))

    def where(self, **flags: Any) -> list[Metric]:
        """Metrics whose declaration has all of these values (e.g. `paired=True`)."""
        return [
            m for m in self._metrics.values() if all(getattr(m, k) == v for k, v in flags.items())
        ]


def _plugin_metrics() -> list[Metric]:
    """Metrics declared by installed packages; one that fails to load is reported, not fatal."""
    from importlib.metadata import entry_points

    found: list[Metric] = []
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        try:
            value = entry.load()
        except Exception as error:
            print(
                f"antbench: metric plugin {entry.name!r} ({entry.value}) failed to load: "
                f"{type(error).__name__}: {error}",
                file=sys.stderr,
            )
            continue
        items = [value] if isinstance(value, Metric) else list(value)
        for item in items:
            if not isinstance(item, Metric) or item.compute is None:
                print(
                    f"antbench: metric plugin {entry.name!r} ({entry.value}) is not a Metric "
                    "with a compute function; ignored",
                    file=sys.stderr,
                )
                continue
            found.append(item)
    return found


@functools.cache
def catalogue() -> Catalogue:
    """The harness's metrics, then those of installed metric packages (read once per process).

    A planner's own metrics are not in it: `catalogue_for` adds those of the planners at hand.
    """
    harness = {m.name for m in HARNESS}
    extra = [m for m in _plugin_metrics() if m.name not in harness]
    return Catalogue([*HARNESS, *extra])


def refresh() -> None:
    """Forget the catalogue (after installing a metric plugin in this process, or in tests)."""
    catalogue.cache_clear()
    _catalogue_for.cache_clear()


def _planner_name(planner: Any) -> str:
    return getattr(planner, "name", "") or getattr(planner, "__name__", repr(planner))


def planner_metrics(planners: Iterable[Any], known: Catalogue | None = None) -> list[Metric]:
    """The metrics the given planner classes declare (`Planner.metrics`), each name once, in the
    planners' order. A name the harness measures (in `known`, default the installed catalogue),
    one name declared two ways, or a declaration that is not a MetricSpec is a
    MetricDeclarationError naming the planner and the metric."""
    from antbench.planners.api import MetricSpec

    known = catalogue() if known is None else known
    taken = {alias: name for name, m in known.items() for alias in (name, *m.aliases)}
    found: dict[str, tuple[str, MetricSpec]] = {}
    for planner in dict.fromkeys(planners):
        who = _planner_name(planner)
        declared = getattr(planner, "metrics", ())
        if not isinstance(declared, tuple | list):
            raise MetricDeclarationError(
                f"planner {who!r}: `metrics` must be a tuple of MetricSpec, got {declared!r}"
            )
        own: set[str] = set()
        for spec in declared:
            if not isinstance(spec, MetricSpec):
                raise MetricDeclarationError(
                    f"planner {who!r}: `metrics` must hold MetricSpec declarations, got {spec!r}"
                )
            if spec.name in own:
                raise MetricDeclarationError(f"planner {who!r} declares metric {spec.name!r} twice")
            own.add(spec.name)
            clash = taken.get(spec.name) or taken.get(spec.name.replace("_", "-"))
            if clash is not None:
                raise MetricDeclarationError(
                    f"planner {who!r} declares metric {spec.name!r}, a name of the harness's "
                    f"metric {clash!r} (docs/metrics.md); rename it"
                )
            first = found.get(spec.name)
            if first is not None and first[1] != spec:
                raise MetricDeclarationError(
                    f"metric {spec.name!r} is declared one way by planner {first[0]!r} and "
                    f"another by planner {who!r}: a store keeps one declaration per metric; "
                    f"declare it alike (import the other's MetricSpec) or rename one"
                )
            found.setdefault(spec.name, (who, spec))
    return [Metric.from_spec(spec) for _, spec in found.values()]


def catalogue_for(planners: Iterable[Any]) -> Catalogue:
    """The installed catalogue and the metrics these planner classes declare: what the harness
    records for their trials (MetricDeclarationError as `planner_metrics` says). Kept per set
    of classes: the worker asks once per trial."""
    return _catalogue_for(tuple(dict.fromkeys(planners)))


@functools.lru_cache(maxsize=64)
def _catalogue_for(planners: tuple[Any, ...]) -> Catalogue:
    known = catalogue()
    return Catalogue([*known.values(), *planner_metrics(planners, known)])


class MetricComputeError(ResultsError):
    """A metric's function raised; the message names the metric."""


def evaluate(
    observation: Observation, metrics: Sequence[Metric] | None = None, *, strict: bool = True
) -> dict[str, float]:
    """Every metric that exists for this observation: finite floats, ints for integer metrics.

    A metric whose function returns None or a non-finite value is left out: absent means unknown.
    A function that raises is a MetricComputeError naming it (`strict`), or is left out.
    """
    out: dict[str, float] = {}
    for metric in metrics if metrics is not None else catalogue().values():
        assert metric.compute is not None, f"metric {metric.name!r} has no compute function"
        try:
            value = metric.compute(observation)
            number = None if value is None else float(value)
        except Exception as error:
            if not strict:
                continue
            raise MetricComputeError(
                f"metric {metric.name!r} failed: {type(error).__name__}: {error}"
            ) from error
        if number is not None and math.isfinite(number):
            out[metric.name] = round(number) if metric.integer else number
    return out
