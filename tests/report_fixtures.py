"""A small writer of results stores, row for row per docs/results-schema.md, for the report tests.

It does not use the harness, so the report is tested against the written schema, not against
whatever the harness happens to write (tests on a real `antbench run` store do the latter).
"""

from __future__ import annotations

import hashlib
import json
import math
import sqlite3
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from antbench.planners import registry
from antbench.planners.errors import PlannerError
from antbench.results.arrays import encode_path, encode_trace
from antbench.results.catalogue import ITERATIONS, catalogue, planner_metrics
from antbench.results.fields import encode
from antbench.results.schema import SCHEMA as STORE_SCHEMA
from antbench.results.schema import SCHEMA_VERSION

# The store's own DDL (the schema is shared; the rows below are written by hand, not by the
# harness).
SCHEMA = STORE_SCHEMA


def _hash(*parts: Any) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:16]


@dataclass
class FixtureMap:
    name: str
    family: str
    blocked: np.ndarray
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_cost: float

    @property
    def key(self) -> str:
        return _hash("map", self.name, self.blocked.astype(int).tolist())

    @property
    def problem_key(self) -> str:
        return _hash("problem", self.key, self.start, self.goal)


@dataclass
class FixtureTrial:
    map: FixtureMap
    label: str
    seed: int
    success: bool = True
    length: float | None = None
    turns: int | None = None
    wall_s: float = 0.01
    planner_name: str | None = None
    params: Mapping[str, Any] = field(default_factory=dict)
    path: Sequence[Sequence[float]] | None = None
    trace: Mapping[str, list] | None = None
    histogram: Mapping[str, int] | None = None
    iter_best: int | None = None
    suite_name: str = "fixture"
    ant_steps: int | None = None
    # the suite seeds the trial stands for (a deterministic planner's one run); None: its own
    seeds: Sequence[int] | None = None
    budget_iterations: int | None = 50
    budget_seconds: float | None = None  # set on every trial of a budget sweep
    fields: Mapping[str, np.ndarray] | None = None  # stored arrays (trial_fields), e.g. pheromone
    # more metric rows (a planner's declared counters and diagnostics, e.g. ants_died)
    extra_metrics: Mapping[str, float] | None = None


def _installed(name: str) -> type | None:
    """The installed planner class of a fixture's planner name, if there is one."""
    try:
        return registry.load(name)
    except PlannerError:
        return None


def _declarations(names: Iterable[str], old: bool) -> list[dict[str, Any]]:
    """What a writer declares: the harness's metrics and those of the installed planners among
    `names`; `old`: as a writer did before planners declared their own (no role, source or
    headline)."""
    classes = [cls for cls in map(_installed, dict.fromkeys(names)) if cls is not None]
    metrics = [*catalogue().values(), *planner_metrics(classes)]
    out = [m.declaration() for m in metrics]
    if old:
        for values in out:
            for key in ("role", "source", "headline"):
                values.pop(key)
            if values["unit"] == ITERATIONS:  # declared with no unit before iteration units
                values["unit"] = ""
    return out


def wall_map(name: str = "wall-12", family: str = "trap", size: int = 12) -> FixtureMap:
    """A square map with a vertical wall and a gap at the bottom; start top-left, goal top-right."""
    blocked = np.zeros((size, size), dtype=bool)
    blocked[: size - 3, size // 2] = True
    # the shortest path goes down to row size-3 and back up: roughly 2*(size-3) + size
    optimum = 2 * (size - 3) - 2 + (size - 1) - 2 + 2 * math.sqrt(2)
    return FixtureMap(name, family, blocked, (0, 0), (0, size - 1), optimum)


def open_map(name: str = "open-10", family: str = "random", size: int = 10) -> FixtureMap:
    blocked = np.zeros((size, size), dtype=bool)
    blocked[3:6, 3:6] = True
    return FixtureMap(
        name, family, blocked, (0, 0), (size - 1, size - 1), (size - 1) * math.sqrt(2) + 2
    )


def detour_path(m: FixtureMap, wiggle: int) -> list[list[float]]:
    """A start-to-goal polyline (drawn, not validated): down the left, across, up to the goal."""
    h, _ = m.blocked.shape
    low = min(h - 1, h - 2 + wiggle % 2)
    return [
        list(map(float, m.start)),
        [float(low), float(m.start[1])],
        [float(low), float(m.goal[1])],
        list(map(float, m.goal)),
    ]


def _trace(final: float, iterations: int, rng: np.random.Generator) -> dict[str, list]:
    first = int(rng.integers(0, 5))
    best = [math.inf] * first + list(final * (1 + 0.5 * np.exp(-np.arange(iterations - first) / 8)))
    return {
        "iteration": list(range(iterations)),
        "seconds": [0.001 * (i + 1) for i in range(iterations)],
        "best_cost": [None if math.isinf(b) else float(b) for b in best],
        "mean_ant_cost": [float(final * 1.5)] * iterations,
    }


def end_of_run_trace(cost: float, expansions: int = 300, seconds: float = 0.004) -> dict[str, list]:
    """The single trace row A* records when its search ends: expansions, time and cost."""
    return {"iteration": [expansions], "seconds": [seconds], "best_cost": [cost]}


def sliced_trace(cost: float, iterations: int, slices: int = 12) -> dict[str, list]:
    """One row per slice at geometric iteration ends, as the OMPL planners record; no path in the
    first two slices, then a best cost that falls towards `cost`."""
    ends = np.unique(np.round(np.geomspace(max(1.0, iterations / 1000), iterations, slices)))
    best = [math.inf, math.inf, *(cost * (1 + 0.3 / np.arange(1, ends.size - 1)))]
    return {
        "iteration": [int(e) for e in ends],
        "seconds": [float(e) * 1e-5 for e in ends],
        "best_cost": [None if math.isinf(b) else float(b) for b in best],
    }


def trace_columns(trace: Mapping[str, Sequence[Any]]) -> dict[str, np.ndarray]:
    """A trace given as lists (None for no path yet) as the arrays a store holds: the iteration
    as int64, every other series float64 with None as inf."""
    return {
        name: np.array(values, dtype=np.int64)
        if name == "iteration"
        else np.array([math.inf if v is None else v for v in values], dtype=np.float64)
        for name, values in trace.items()
    }


def write_store(
    path: Path,
    trials: Iterable[FixtureTrial],
    *,
    schema_version: str = str(SCHEMA_VERSION),
    suite_text: str = 'name = "fixture"\nseeds = 20\n',
    old: bool = False,
    report: Mapping[str, Any] | None = None,
    label_order: Sequence[str] | None = None,
) -> Path:
    """Write a complete store with one suite run per suite name holding `trials` (and their maps
    and problems), each run's labels (`run_labels`, in the order of their first trial) and the
    declarations of the harness's metrics and of the installed planners the trials name.
    `old` writes a store as a writer before `run_labels` did (no label rows, no `[report]`, no
    role, source or headline in the declarations); `report` is the suites' stored `[report]`;
    `label_order` the suite's order of its labels (default: the order of their first trials)."""
    path = Path(path)
    conn = sqlite3.connect(path)
    conn.executescript(SCHEMA)
    conn.execute("INSERT INTO meta VALUES ('schema_version', ?)", (schema_version,))
    conn.execute("INSERT INTO meta VALUES ('created_at', '2026-12-14T12:00:00Z')")
    trials = list(trials)
    for values in _declarations((t.planner_name or t.label for t in trials), old):
        conn.execute(
            "INSERT INTO metrics VALUES (?, ?)",
            (values["name"], json.dumps(values, sort_keys=True)),
        )
    suites = sorted({t.suite_name for t in trials}) or ["fixture"]
    for run_id, suite in enumerate(suites, start=1):
        conn.execute(
            "INSERT INTO suite_runs (run_id, suite_name, suite_path, suite_text, suite_hash, "
            "antbench_version, versions_json, python, host, cpu, git_commit, started_at, "
            "ended_at, status) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            (
                run_id,
                suite,
                f"/suites/{suite}.toml",
                suite_text,
                hashlib.sha256(suite_text.encode()).hexdigest(),
                "0.1.0",
                json.dumps({"numpy": np.__version__, "scipy": "1.x"}),
                "3.11.0 (fixture)",
                "fixture-host",
                "Fixture CPU x2",
                None,
                "2026-12-14T12:00:00Z",
                "2026-12-14T12:05:00Z",
                "finished",
            ),
        )
    run_of = {suite: i for i, suite in enumerate(suites, start=1)}
    for run_id, suite in enumerate(suites, start=1):
        if old:
            continue
        conn.execute(
            "UPDATE suite_runs SET report_json = ? WHERE run_id = ?",
            (json.dumps({"pheromone": "median", **(report or {})}), run_id),
        )
        firsts = {t.label: t for t in reversed([t for t in trials if t.suite_name == suite])}
        order = list(dict.fromkeys(t.label for t in trials if t.suite_name == suite))
        if label_order is not None:
            order = [label for label in label_order if label in order]
        for position, label in enumerate(order):
            first = firsts[label]
            name = first.planner_name or label
            cls = _installed(name)
            conn.execute(
                "INSERT INTO run_labels VALUES (?,?,?,?,?,?,?,?,?,?)",
                (
                    run_id, position, label, name,
                    getattr(cls, "family", ""), getattr(cls, "standing", ""),
                    json.dumps(dict(first.params), sort_keys=True), int(not first.params),
                    json.dumps([m.name for m in getattr(cls, "metrics", ())]),
                    getattr(cls, "iteration", ""),
                ),
            )  # fmt: skip
    seen_maps: set[str] = set()
    rng = np.random.default_rng(0)
    for t in trials:
        m = t.map
        if m.key not in seen_maps:
            seen_maps.add(m.key)
            h, w = m.blocked.shape
            conn.execute(
                "INSERT INTO maps VALUES (?,?,?,?,?,?,?,?,?)",
                (
                    m.key,
                    m.name,
                    m.family,
                    h,
                    w,
                    8,
                    0,
                    np.packbits(m.blocked.ravel()).tobytes(),
                    json.dumps({"preset": m.name}),
                ),
            )
            conn.execute(
                "INSERT INTO problems (problem_key, map_key, name, start_row, start_col, "
                "goal_row, goal_col, optimal_cost, optimal_source) VALUES (?,?,?,?,?,?,?,?,?)",
                (m.problem_key, m.key, m.name, *m.start, *m.goal, m.optimal_cost, "dijkstra"),
            )
        name = t.planner_name or t.label
        length = (t.length if t.length is not None else m.optimal_cost * 1.1) if t.success else None
        turns = (t.turns if t.turns is not None else 4) if t.success else None
        histogram = dict(t.histogram or {"45": turns or 0, "90": 0, "135": 0, "180": 0})
        total_deg = sum(float(k) * v for k, v in histogram.items()) if t.success else None
        iterations = 40
        trace = (
            t.trace
            if t.trace is not None
            else (
                _trace(length, iterations, rng)
                if t.success
                else {
                    "iteration": list(range(iterations)),
                    "seconds": [0.001 * i for i in range(iterations)],
                    "best_cost": [None] * iterations,
                }
            )
        )
        path_points = (
            (t.path if t.path is not None else detour_path(m, t.seed)) if t.success else []
        )
        budget = () if t.budget_seconds is None else (t.budget_seconds,)
        key = _hash(t.suite_name, m.key, t.label, dict(t.params), t.seed, *budget)
        conn.executemany(
            "INSERT INTO trial_seeds VALUES (?, ?)",
            [(key, seed) for seed in (t.seeds if t.seeds is not None else [t.seed])],
        )
        conn.execute(
            "INSERT INTO trials (trial_key, run_id, suite_name, problem_key, map_key, "
            "planner_label, planner_name, params_json, seed, budget_iterations, budget_seconds, "
            "timeout_s, status, success, valid, invalid_reason, error, path, trace, "
            f"stats_json, provenance_json, worker, finished_at) VALUES ({','.join('?' * 23)})",
            (
                key,
                run_of[t.suite_name],
                t.suite_name,
                m.problem_key,
                m.key,
                t.label,
                name,
                json.dumps({"ants": 20, **t.params}),
                t.seed,
                t.budget_iterations,
                t.budget_seconds,
                60.0,
                "solved" if t.success else "exhausted",
                int(t.success),
                1 if t.success else None,
                None,
                None,
                encode_path(np.asarray(path_points, dtype=float).reshape(-1, 2)),
                encode_trace(trace_columns(trace)),
                json.dumps({"ant_steps": 1000}),
                json.dumps({"planner": name, "class": "fixture:Planner", "version": "0"}),
                "fixture-host:1",
                "2026-12-14T12:01:00Z",
            ),
        )
        conn.executemany(
            "INSERT INTO trial_fields VALUES (?, ?, ?, ?, ?)",
            [(key, name, *encode(array)) for name, array in (t.fields or {}).items()],
        )
        values = {
            "runtime_s": t.wall_s,
            "cpu_s": t.wall_s * 0.95,
            "peak_rss_mb": 80.0,
            "ant_steps": t.ant_steps,
            **(t.extra_metrics or {}),
        }
        if t.success:
            values |= {
                "length": length,
                "measured_length": length,
                "turns": turns,
                "total_turning_deg": total_deg,
                "weighted_turn_cost": 0.1 * turns,
                "gap": length / m.optimal_cost - 1,
                "time_first_s": 0.002,
                "iter_first": 3,
                "time_best_s": 0.02,
                "iter_best": t.iter_best if t.iter_best is not None else 20,
                **{f"turns_{angle}": count for angle, count in histogram.items()},
            }
        conn.executemany(
            "INSERT INTO trial_metrics VALUES (?, ?, ?)",
            [(key, name, float(value)) for name, value in values.items() if value is not None],
        )
    conn.commit()
    conn.close()
    return path


def paired_trials(
    maps: Sequence[FixtureMap],
    seeds: Iterable[int],
    *,
    baseline: str = "aco-classic",
    candidate: str = "aco-modified",
    length_shift: float = 0.0,
    turns_shift: int = 0,
    candidate_fails: Iterable[int] = (),
    extra_labels: Mapping[str, Mapping[str, Any]] | None = None,
    suite_name: str = "fixture",
    work_ratio: float | None = None,
) -> list[FixtureTrial]:
    """Baseline and candidate trials on every map and seed. The candidate equals the baseline
    plus the given shifts (so equal shifts of 0 give identical results) and fails on the listed
    seeds. `extra_labels` adds aco-modified labels: label -> {"params": ..., "length": shift}.
    `work_ratio`: the baseline's iterations to best and ant steps vary by seed, the candidate's
    are that many times as large (else the candidate's iterations to best are 25)."""
    out: list[FixtureTrial] = []
    fails = set(candidate_fails)
    for m in maps:
        for seed in seeds:
            rng = np.random.default_rng(seed)
            length = m.optimal_cost * (1.05 + 0.1 * rng.random())
            turns = int(rng.integers(3, 9))
            wall = 0.01 + 0.005 * rng.random()
            work = {}
            if work_ratio is not None:
                iterations, steps = int(rng.integers(10, 40)), int(rng.integers(5000, 9000))
                work = dict(iter_best=iterations, ant_steps=steps)
            common = dict(map=m, seed=seed, wall_s=wall, suite_name=suite_name)
            out.append(FixtureTrial(label=baseline, length=length, turns=turns, **work, **common))
            candidate_work = (
                {k: round(v * work_ratio) for k, v in work.items()} if work else {"iter_best": 25}
            )
            out.append(
                FixtureTrial(
                    label=candidate,
                    success=seed not in fails,
                    length=length + length_shift,
                    turns=turns + turns_shift,
                    **candidate_work,
                    **common,
                )
            )
            for label, spec in (extra_labels or {}).items():
                out.append(
                    FixtureTrial(
                        label=label,
                        planner_name="aco-modified",
                        params=spec.get("params", {}),
                        length=length + spec.get("length", 0.0),
                        turns=turns,
                        **common,
                    )
                )
    return out


DEFAULT_LIKE_SUITE = """
name = "default-like"
seeds = 10

[[planners]]
planner = "astar"

[[planners]]
planner = "aco-classic"

[[planners]]
planner = "aco-modified"

[[planners]]
planner = "rrtstar"
"""


def default_like_trials(seeds: int = 10) -> list[FixtureTrial]:
    """A store shaped like the default suite's: `astar` once per problem (standing for every
    seed), `aco-classic`, `aco-modified` and `rrtstar` per seed, on maps of three families, each
    planner with the counters and diagnostics its class declares. The classic colony fails some
    trap runs; the modified one is shorter with fewer turns and converges later."""
    maps = [
        wall_map("wall-12", "trap", 12),
        wall_map("wall-14", "trap", 14),
        open_map("open-10", "random", 10),
        open_map("open-12", "random", 12),
        open_map("paper-20", "paper", 20),
    ]
    out: list[FixtureTrial] = []
    every = list(range(seeds))
    for m in maps:
        out.append(
            FixtureTrial(
                map=m, label="astar", seed=0, seeds=every, length=m.optimal_cost, turns=3,
                wall_s=0.004, trace=end_of_run_trace(m.optimal_cost), iter_best=None,
                extra_metrics={"expansions": 40 + int(m.optimal_cost)},
            )
        )  # fmt: skip
        for seed in every:
            rng = np.random.default_rng([seed, len(m.name)])
            base = m.optimal_cost * (1.04 + 0.08 * rng.random())
            trapped = m.family == "trap" and seed % 3 == 0
            died = int(rng.integers(20, 60))
            colony = {
                "first_death_rate": 0.05 + 0.1 * rng.random(),
                "death_rate": 0.01 + 0.02 * rng.random(),
                "ants_died": died,
                "backtracks": 0,
                "marks_placed": 0,
                "cells_marked": 0,
            }
            out.append(
                FixtureTrial(
                    map=m, label="aco-classic", seed=seed, success=not trapped, length=base,
                    turns=int(rng.integers(8, 14)), wall_s=0.05 + 0.01 * rng.random(),
                    iter_best=int(rng.integers(3, 12)), ant_steps=int(rng.integers(9000, 12000)),
                    extra_metrics=colony | {"stagnation_iteration": int(rng.integers(30, 90))},
                )
            )  # fmt: skip
            modified = colony | {
                "first_death_rate": 0.0,
                "death_rate": 0.0,
                "ants_died": 0,
                "backtracks": int(rng.integers(100, 400)),
                "marks_placed": int(rng.integers(5, 30)),
                "cells_marked": int(rng.integers(5, 30)),
            }
            out.append(
                FixtureTrial(
                    map=m, label="aco-modified", seed=seed, length=base - 0.4 - 0.2 * rng.random(),
                    turns=int(rng.integers(4, 8)), wall_s=0.09 + 0.02 * rng.random(),
                    iter_best=int(rng.integers(20, 60)), ant_steps=int(rng.integers(18000, 24000)),
                    extra_metrics=modified,
                )
            )  # fmt: skip
            out.append(
                FixtureTrial(
                    map=m, label="rrtstar", seed=seed, length=m.optimal_cost * 0.97,
                    turns=int(rng.integers(5, 10)), wall_s=1.0 + 0.001 * rng.random(),
                    trace=sliced_trace(m.optimal_cost * 0.97, 2000), iter_best=None,
                    extra_metrics={"samples": 2000, "motion_checks": int(rng.integers(3000, 5000))},
                )
            )  # fmt: skip
    return out
