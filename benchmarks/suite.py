"""Suite files (TOML): parse, check every key, load the maps, expand into trials.

The format is documented in docs/suites.md. Every error names the file, the key and the value.
The `[[maps]]` entries are read by `antbench.benchmarks.map_sources` (maps loaded and each
problem's exact optimum computed once, in the parent process); the planners are built here, so a
bad name or value stops the suite before any trial, and each trial carries its planner.
"""

from __future__ import annotations

import itertools
import math
import pickle
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

from antbench.benchmarks.errors import SuiteError
from antbench.benchmarks.map_sources import MapSources, SuiteMap, env_map_roots, short_text
from antbench.benchmarks.suite_report import (
    ReportPlan,
    check_claim_families,
    check_published_maps,
    read_report,
)
from antbench.benchmarks.suite_values import SuiteChecker
from antbench.benchmarks.trace_rows import ALL_ROWS, DEFAULT_TRACE_ROWS, FEWEST_ROWS
from antbench.benchmarks.trials import Trial
from antbench.maps.checks import BadValue
from antbench.maps.grid import MotionModel
from antbench.maps.memory import read_once
from antbench.planners.api import Planner
from antbench.results.fields import DEFAULT_POLICY

DEFAULT_TIMEOUT_S = 60.0
DEFAULT_MEMORY_MB = 4096.0
# A suite of more trials is refused before it is expanded (`antbench run --max-trials` raises it):
# a trial costs about 1.5 KB in memory before it runs, and a typo such as `seeds = 100000000`
# must not fill the machine.
DEFAULT_MAX_TRIALS = 100_000
MODULE_TARGETS_FLAG = "--allow-module-targets"

TOP_KEYS = (
    "name",
    "description",
    "seeds",
    "timeout",
    "memory_mb",
    "motion",
    "budget",
    "postprocess",
    "trace_rows",
    "report",
    "maps",
    "planners",
)
MOTION_KEYS = ("connectivity", "corner_cutting")
BUDGET_KEYS = ("iterations", "seconds")
PLANNER_KEYS = (
    "planner",
    "label",
    "params",
    "none",
    "grid",
    "budget",
    "timeout",
    "memory_mb",
    "postprocess",
)


@dataclass(frozen=True)
class PlannerEntry:
    """One label: a registry name with fixed parameters, its budget, timeout and memory limit.

    `instance` is the planner built (and so checked) from `params` when the suite was read; every
    trial of the label carries it to the worker. `instance.params()` has every field, defaults
    included.
    """

    label: str
    planner: str
    params: dict[str, Any]
    instance: Planner = field(repr=False)
    budget_iterations: int | None = None
    budget_seconds: float | None = None
    timeout_s: float = DEFAULT_TIMEOUT_S
    memory_mb: float | None = None
    provenance: dict[str, Any] | None = None
    postprocess: str | None = None  # the harness's post-processing step for this label's paths
    # a budget sweep (the suite's `[budget] seconds = [...]`): one trial per value, in place of
    # `budget_seconds`
    budget_sweep: tuple[float, ...] = ()

    @property
    def deterministic(self) -> bool:
        """The planner says its results do not depend on the seed: one run per problem."""
        return not type(self.instance).capabilities.stochastic

    def budgets(self) -> tuple[tuple[int | None, float | None], ...]:
        """(iterations, seconds) of each of this label's budgets (several in a sweep)."""
        seconds = self.budget_sweep or (self.budget_seconds,)
        return tuple((self.budget_iterations, s) for s in seconds)


@dataclass(frozen=True)
class Suite:
    name: str
    path: Path | None
    text: str
    description: str
    seeds: Sequence[int]
    motion: MotionModel
    maps: tuple[SuiteMap, ...]
    planners: tuple[PlannerEntry, ...]
    # which trials keep their planner's fields, such as the ACO pheromone (`[report] pheromone`)
    pheromone: str = DEFAULT_POLICY
    # the rest of `[report]`: what the report compares (stored with the run)
    report: ReportPlan = field(default_factory=ReportPlan)
    # the most rows the harness stores of a trial's trace (0: every row; benchmarks.trace_rows)
    trace_rows: int = DEFAULT_TRACE_ROWS

    @property
    def problem_count(self) -> int:
        return sum(len(m.problems) for m in self.maps)

    @property
    def trial_count(self) -> int:
        """Problems x runs per problem, known without expanding a single trial."""
        return self.problem_count * trials_per_problem(self.planners, len(self.seeds))

    def describe_count(self) -> str:
        """'12 trials (2 problems x 3 seeds x 2 labels)', or with deterministic labels or budget
        sweeps '403 trials (13 problems x 31 runs each: ...)'."""
        per_problem = trials_per_problem(self.planners, len(self.seeds))
        seeds, labels = len(self.seeds), len(self.planners)
        if per_problem == seeds * labels:
            shape = f"{self.problem_count} problems x {seeds} seeds x {labels} labels"
            return f"{self.trial_count} trials ({shape})"
        return (
            f"{self.trial_count} trials ({self.problem_count} problems x {per_problem} runs each: "
            f"{labels} labels, {seeds} seeds, a deterministic label once per budget)"
        )

    def trials(self) -> list[Trial]:
        """Every trial in a fixed order: map, problem, budget, seed, then planner (so a partial
        run is balanced across planners). A deterministic planner's label has one trial per
        problem and budget, listed with the first seed, standing for every seed."""
        return list(self._trials)

    @cached_property
    def _trials(self) -> tuple[Trial, ...]:
        """Made once per suite; a cached property keeps the frozen suite free of mutable fields."""
        sweep = sorted({b for e in self.planners for b in e.budgets()}, key=_budget_order)
        return tuple(
            self._trial(suite_map, problem, entry, seed, budget)
            for suite_map in self.maps
            for problem in suite_map.problems
            for budget in sweep
            for seed in self.seeds
            for entry in self.planners
            if budget in entry.budgets() and not (entry.deterministic and seed != self.seeds[0])
        )

    def _trial(
        self,
        suite_map: SuiteMap,
        problem: Any,
        entry: PlannerEntry,
        seed: int,
        budget: tuple[int | None, float | None],
    ) -> Trial:
        return Trial(
            suite_name=self.name,
            map=suite_map.grid,
            map_name=suite_map.name,
            problem_name=problem.name,
            start=problem.start,
            goal=problem.goal,
            optimal_cost=problem.optimal_cost,
            anyangle_cost=problem.anyangle_cost,
            planner_label=entry.label,
            planner_name=entry.planner,
            params=entry.params,
            planner=entry.instance,
            seed=seed,
            budget_iterations=budget[0],
            budget_seconds=budget[1],
            timeout_s=entry.timeout_s,
            memory_mb=entry.memory_mb,
            provenance=entry.provenance,
            postprocess=entry.postprocess,
            deterministic=entry.deterministic,
            seeds=self.seeds if entry.deterministic else (seed,),
            trace_rows=self.trace_rows,
        )

    def with_budget(self, seconds: float) -> Suite:
        """The same suite with every label's budget replaced by `seconds` (no iteration limit):
        `antbench run --budget-seconds`. A label whose timeout is not longer is an error."""
        entries = []
        for i, entry in enumerate(self.planners):
            if seconds >= entry.timeout_s:
                raise SuiteError.of(
                    str(self.path or "<suite>"),
                    f"planners[{i}].timeout (label {entry.label!r})",
                    entry.timeout_s,
                    f"must be longer than the budget of {seconds:g} s (--budget-seconds)",
                )
            entries.append(
                replace(entry, budget_iterations=None, budget_seconds=seconds, budget_sweep=())
            )
        return replace(self, planners=tuple(entries))


def trials_per_problem(planners: Sequence[PlannerEntry], seeds: int) -> int:
    """Trials one problem costs: each label once per budget of its sweep, and once per seed
    unless it is deterministic."""
    return sum(len(e.budgets()) * (1 if e.deterministic else seeds) for e in planners)


def _budget_order(budget: tuple[int | None, float | None]) -> tuple[float, float]:
    """Budgets from the smallest: seconds, then iterations; no limit last."""
    iterations, seconds = budget
    return (
        seconds if seconds is not None else float("inf"),
        iterations if iterations is not None else float("inf"),
    )


# -- reading ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ReadOptions:
    """What a suite may do, given on the command line (never by the suite itself).

    `allow_module_targets`: a `module:Class` planner imports (runs) that module while the suite is
    read. `map_roots`: folders besides the suite's own that its map files may lie in; a relative
    name is looked up in them after the suite's folder, in order, and then in those that
    `ANTBENCH_MAP_ROOT` names (`antbench.benchmarks.map_sources.env_map_roots`).
    `max_trials`: the largest suite that is expanded.
    """

    allow_module_targets: bool = False
    map_roots: tuple[Path, ...] = ()
    max_trials: int = DEFAULT_MAX_TRIALS


def load_suite(path: str | Path, options: ReadOptions | None = None) -> Suite:
    """Read and check a suite file; maps are loaded and optima computed."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise SuiteError.of(str(path), "suite", str(path), "no such file") from None
    except OSError as error:
        problem = f"cannot read: {error.strerror}"
        raise SuiteError.of(str(path), "suite", str(path), problem) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        byte = data[error.start]
        problem = f"not UTF-8 text (byte {byte:#04x} at offset {error.start}, line {line})"
        raise SuiteError.of(str(path), "suite", str(path), problem) from None
    return parse_suite(text, path=path, options=options)


def parse_suite(
    text: str, *, path: str | Path | None = None, options: ReadOptions | None = None
) -> Suite:
    """Parse suite text; relative map paths are resolved against the suite file's folder."""
    where = Path(path) if path is not None else None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        origin = str(where) if where is not None else "<suite>"
        raise SuiteError.of(origin, "toml", "", f"not valid TOML ({error})") from None
    return _Parser(where, data, options or ReadOptions()).suite(text)


def _package_root() -> Path:
    """The folder that holds antbench's own `benchmarks/` and `maps/` (shipped suites read the
    shipped maps from there)."""
    return Path(__file__).resolve().parents[1]


class _Parser:
    def __init__(self, path: Path | None, data: dict[str, Any], options: ReadOptions) -> None:
        self.path = path
        self.data = data
        self.options = options
        self.check = SuiteChecker(path)
        base = path.parent if path is not None else Path.cwd()
        map_roots = (*options.map_roots, *env_map_roots())
        roots = [base, *map_roots]
        if path is not None and path.resolve().parent == _shipped_folder():
            roots.append(_package_root())
        self.sources = MapSources(self.check, base, roots=roots, map_roots=map_roots)

    # -- sections --------------------------------------------------------------------------------
    def suite(self, text: str) -> Suite:
        data = self.data
        self.check.known_keys(data, TOP_KEYS, "")
        default_name = self.path.stem if self.path is not None else "suite"
        name = self.check.text("name", data.get("name", default_name))
        description = data.get("description", "")
        if not isinstance(description, str):
            raise self.check.fail("description", description, "must be a string")
        seeds = self.check.seeds("seeds", data.get("seeds", 10))
        timeout = self.check.number("timeout", data.get("timeout", DEFAULT_TIMEOUT_S), above=0)
        memory = self.memory("memory_mb", data.get("memory_mb", DEFAULT_MEMORY_MB))
        motion = self.motion(data.get("motion", {}))
        budget = self.budget("budget", data.get("budget", {}), (None, None), sweep=True)
        postprocess = self.postprocess("postprocess", data.get("postprocess", False))
        trace_rows = self.trace_rows(data.get("trace_rows", DEFAULT_TRACE_ROWS))
        report_table = self.check.table("report", data.get("report", {}))
        maps_value = data.get("maps")
        if not isinstance(maps_value, list) or not maps_value:
            raise self.check.fail(
                "maps", maps_value, "must be a non-empty array of tables ([[maps]])"
            )
        planners_value = data.get("planners")
        if not isinstance(planners_value, list) or not planners_value:
            raise self.check.fail(
                "planners", planners_value, "must be a non-empty array of tables ([[planners]])"
            )
        planners = self.planners(planners_value, budget, timeout, memory, postprocess, len(seeds))
        classes = [type(e.instance) for e in planners]
        report = read_report(self.check, report_table, [e.label for e in planners], classes)
        # every problem costs this many trials: the map sources stop before the limit is passed
        per_problem = trials_per_problem(planners, len(seeds))
        self.sources.limit(self.options.max_trials, per_problem, _LIMIT_HINT)
        maps: list[SuiteMap] = []
        with read_once():  # the memory a map may take is asked once per suite, not per map
            for i, entry in enumerate(maps_value):
                where = f"maps[{i}]"
                table = dict(self.check.table(where, entry))
                # a map's own motion model (a published map under its source's rule) or the suite's
                own = (
                    self.motion(table.pop("motion"), f"{where}.motion")
                    if "motion" in table
                    else motion
                )
                maps.extend(self.sources.read(table, where, own))
        seen: dict[str, str] = {}
        for suite_map in maps:
            if suite_map.name in seen and seen[suite_map.name] != suite_map.grid.key:
                raise self.check.fail(
                    "maps", suite_map.name, "two different maps have this name; set `name`"
                )
            seen[suite_map.name] = suite_map.grid.key
        check_claim_families(self.check, report, [suite_map.family for suite_map in maps])
        check_published_maps(self.check, report, [suite_map.name for suite_map in maps])
        problems: dict[str, str] = {}
        for suite_map in maps:
            for problem in suite_map.problems:
                if problem.key in problems:
                    raise self.check.fail(
                        "maps",
                        problem.name,
                        f"is the same map and query as {problems[problem.key]!r}"
                        " (its trials would have the same keys)",
                    )
                problems[problem.key] = problem.name
        return Suite(
            name=name,
            path=self.path,
            text=text,
            description=description,
            seeds=seeds,
            motion=motion,
            maps=tuple(maps),
            planners=tuple(planners),
            pheromone=report.pheromone,
            report=report,
            trace_rows=trace_rows,
        )

    def trace_rows(self, value: Any) -> int:
        """The bound on a trial's stored trace: 0 (every row) or at least the first and last."""
        rows = self.check.integer("trace_rows", value, minimum=ALL_ROWS)
        if ALL_ROWS < rows < FEWEST_ROWS:
            raise self.check.fail(
                "trace_rows", value, f"must be {ALL_ROWS} (every row) or at least {FEWEST_ROWS} "
                "(the first row and the last)"
            )  # fmt: skip
        return rows

    def memory(self, key: str, value: Any) -> float | None:
        if value is False or value == 0:
            return None
        return self.check.number(key, value, above=0)

    def motion(self, value: Any, key: str = "motion") -> MotionModel:
        table = self.check.table(key, value)
        self.check.known_keys(table, MOTION_KEYS, f"{key}.")
        connectivity = self.check.choice(
            f"{key}.connectivity", table.get("connectivity", 8), (4, 8)
        )
        cutting = self.check.flag(f"{key}.corner_cutting", table.get("corner_cutting", False))
        return MotionModel(connectivity=connectivity, corner_cutting=cutting)

    def postprocess(self, key: str, value: Any) -> str | None:
        """A post-processing step's name (antbench.maps.smoothing), or `false` for none."""
        from antbench.maps.smoothing import POSTPROCESSORS

        return self.check.choice(key, value, (False, *POSTPROCESSORS)) or None

    def budget(
        self, key: str, value: Any, inherited: tuple[int | None, Any], *, sweep: bool = False
    ) -> tuple[int | None, Any]:
        """(iterations, seconds); with `sweep` (the suite's own table) `seconds` may be a list of
        distinct values, returned as a tuple: one trial per value (a budget sweep)."""
        table = self.check.table(key, value)
        self.check.known_keys(table, BUDGET_KEYS, f"{key}.")
        iterations, seconds = inherited
        if "iterations" in table:
            raw = table["iterations"]
            iterations = (
                None if raw is False else self.check.integer(f"{key}.iterations", raw, minimum=1)
            )
        if "seconds" in table:
            raw = table["seconds"]
            if sweep and isinstance(raw, list):
                if not raw:
                    raise self.check.fail(f"{key}.seconds", raw, "must list at least one budget")
                values = tuple(
                    self.check.number(f"{key}.seconds[{i}]", v, above=0) for i, v in enumerate(raw)
                )
                if len(set(values)) != len(values):
                    raise self.check.fail(f"{key}.seconds", raw, "lists a budget twice")
                seconds = values
            else:
                seconds = (
                    None if raw is False else self.check.number(f"{key}.seconds", raw, above=0)
                )
        return iterations, seconds

    # -- planners --------------------------------------------------------------------------------
    def planners(
        self,
        entries: list[Any],
        budget: tuple[int | None, Any],
        timeout: float,
        memory: float | None,
        postprocess: str | None,
        seeds: int,
    ) -> list[PlannerEntry]:
        from antbench.planners import registry
        from antbench.planners.parameters import typed_values

        out: list[PlannerEntry] = []
        labels = 0
        for i, raw in enumerate(entries):
            where = f"planners[{i}]"
            entry = self.check.table(where, raw)
            self.check.known_keys(entry, PLANNER_KEYS, f"{where}.")
            if "planner" not in entry:
                raise self.check.fail(f"{where}.planner", None, "is required (a registry name)")
            name = self.check.text(f"{where}.planner", entry["planner"])
            if ":" in name and not self.options.allow_module_targets:
                raise self.check.fail(
                    f"{where}.planner",
                    name,
                    "is a module:Class target: reading the suite would import that module and "
                    "run its code. Suites name installed planners (`antbench planners` lists "
                    f"them); pass {MODULE_TARGETS_FLAG} to run this suite anyway",
                )
            grid_sizes = entry.get("grid", {})
            if isinstance(grid_sizes, dict):
                sizes = [len(v) if isinstance(v, list) else 1 for v in grid_sizes.values()]
                labels += math.prod(sizes)
            else:
                labels += 1
            if labels * seeds > self.options.max_trials:  # every label has a problem at least
                key, value = (f"{where}.grid", grid_sizes) if grid_sizes else ("seeds", seeds)
                raise self.check.fail(
                    key,
                    value,
                    f"makes at least {labels * seeds} trials ({labels} labels x {seeds} seeds x "
                    f">= 1 problem), above the limit of {self.options.max_trials}; {_LIMIT_HINT}",
                )
            try:
                cls = registry.load(name)
                provenance = registry.provenance(name)
            except Exception as error:  # unknown name, failed plugin import: the registry says why
                raise self.check.fail(f"{where}.planner", name, str(error)) from None
            label = self.check.text(f"{where}.label", entry.get("label", name))
            params = dict(self.check.table(f"{where}.params", entry.get("params", {})))
            unset = entry.get("none", [])
            if not isinstance(unset, list) or not all(isinstance(k, str) for k in unset):
                raise self.check.fail(f"{where}.none", unset, "must be a list of parameter names")
            for key in unset:  # TOML has no null: these parameters are set to None
                if key in params:
                    raise self.check.fail(f"{where}.none", key, "is also set in params")
                params[key] = None
            grid = self.check.table(f"{where}.grid", entry.get("grid", {}))
            for key, values in grid.items():
                if not isinstance(values, list) or not values:
                    raise self.check.fail(f"{where}.grid.{key}", values, "must be a non-empty list")
                if key in params:
                    raise self.check.fail(f"{where}.grid.{key}", values, "is also set in params")
            own_budget = self.budget(f"{where}.budget", entry.get("budget", {}), budget)
            own_timeout = self.check.number(
                f"{where}.timeout", entry.get("timeout", timeout), above=0
            )
            longest = max(own_budget[1]) if isinstance(own_budget[1], tuple) else own_budget[1]
            if longest is not None and longest >= own_timeout:
                key = f"{where}.timeout" if "timeout" in entry else "timeout"
                problem = f"must be longer than the budget of {longest:g} s ({where})"
                raise self.check.fail(key, own_timeout, problem)
            own_memory = (
                self.memory(f"{where}.memory_mb", entry["memory_mb"])
                if "memory_mb" in entry
                else memory
            )
            own_postprocess = (
                self.postprocess(f"{where}.postprocess", entry["postprocess"])
                if "postprocess" in entry
                else postprocess
            )
            first = next(itertools.product(*grid.values())) if grid else ()
            for combo in itertools.product(*grid.values()) if grid else [()]:
                chosen = dict(zip(grid.keys(), combo, strict=True))
                full = {**params, **chosen}
                shown = ",".join(f"{k}={short_text(v)}" for k, v in chosen.items())
                full_label = f"{label}[{shown}]" if chosen else label
                try:
                    # the registry names unknown parameters; later combinations only change values
                    planner = (
                        registry.make(name, **full) if not combo or combo == first else cls(**full)
                    )
                except BadValue as error:  # the planner's check names the field and the value
                    raise self.parameter_error(where, error, full, unset, grid) from None
                except Exception as error:  # any other failure to build: the planner's message
                    raise self.check.fail(f"{where}.params", full, str(error)) from None
                full = typed_values(cls, full)  # recorded as the planner holds them: alpha 1.0
                try:  # the instance travels to the workers with each trial
                    pickle.dumps(planner)
                except Exception as error:
                    problem = f"the planner does not pickle ({type(error).__name__}: {error})"
                    raise self.check.fail(f"{where}.planner", name, problem) from None
                seconds = own_budget[1]
                swept = seconds if isinstance(seconds, tuple) else ()
                out.append(
                    PlannerEntry(
                        label=full_label,
                        planner=name,
                        params=full,
                        instance=planner,
                        budget_iterations=own_budget[0],
                        budget_seconds=None if swept else seconds,
                        timeout_s=own_timeout,
                        memory_mb=own_memory,
                        provenance=provenance,
                        postprocess=own_postprocess,
                        budget_sweep=swept,
                    )
                )
        labels = [e.label for e in out]
        for label in labels:
            if labels.count(label) > 1:
                raise self.check.fail("planners", label, "this label appears twice; set `label`")
        return out

    def parameter_error(
        self,
        where: str,
        error: BadValue,
        params: dict[str, Any],
        unset: list[str],
        grid: dict[str, Any],
    ) -> BadValue:
        """A planner's complaint about one parameter, named where the suite set it."""
        if error.key is None or error.key not in params:
            return self.check.fail(f"{where}.params", params, str(error))
        section = "none" if error.key in unset else "grid" if error.key in grid else "params"
        return self.check.fail(f"{where}.{section}.{error.key}", error.value, error.problem)


_LIMIT_HINT = "raise the limit with --max-trials N"


def _shipped_folder() -> Path:
    return Path(__file__).resolve().parent / "suites"


def packaged_suites() -> dict[str, Path]:
    """The suites shipped in benchmarks/suites, by name (file stem)."""
    return {p.stem: p for p in sorted(_shipped_folder().glob("*.toml"))}


def resolve_suite_path(spec: str | None) -> Path:
    """A suite file path, or the name of a packaged suite; None is the default suite."""
    if spec is None:
        return packaged_suites()["default"]
    path = Path(spec)
    if path.is_file():
        return path
    shipped = packaged_suites()
    if spec in shipped:
        return shipped[spec]
    raise SuiteError.of(
        spec, "suite", spec, f"no such file, nor a shipped suite ({', '.join(shipped) or 'none'})"
    )
