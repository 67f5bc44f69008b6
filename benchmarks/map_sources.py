"""A suite's map sources: `[[maps]]` entries (preset, generator, file, scenario, inline grid) to
maps with their queries and exact optima.

`MapSources.read(entry, where, motion)` checks one entry's keys, loads or makes its maps under the
suite's motion model, and computes each problem's optima once: the grid optimum (a `.scen` value
when it holds, otherwise Dijkstra) and the any-angle optimum (`antbench.maps.anyangle`). Every
error is a `SuiteError` naming the file, the key and the value.
The entry formats are documented in docs/suites.md.
"""

from __future__ import annotations

import glob
import itertools
import math
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from antbench.benchmarks.errors import HarnessError
from antbench.benchmarks.map_cache import MapCache
from antbench.benchmarks.suite_values import SuiteChecker
from antbench.benchmarks.trials import problem_key
from antbench.maps.checks import BadValue
from antbench.maps.errors import MapError
from antbench.maps.grid import Cell, GridMap, MotionModel

MAP_KINDS = ("preset", "generator", "file", "scenario", "grid")
COMMON_MAP_KEYS = ("name", "family", "start", "goal")
SELECTION_KEYS = ("buckets", "indices", "sample", "sample_seed")
MAP_KEYS = {
    "preset": (*COMMON_MAP_KEYS,),
    "generator": (*COMMON_MAP_KEYS, "height", "width", "seeds", "params"),
    "file": (*COMMON_MAP_KEYS, *SELECTION_KEYS),
    "scenario": ("family", "map", *SELECTION_KEYS),
    "grid": (*COMMON_MAP_KEYS,),
}


@dataclass(frozen=True)
class SuiteProblem:
    """One query with its exact grid optimum (None when the goal is unreachable) and its any-angle
    optimum (None when unreachable or not computed; `anyangle_note` then says which)."""

    name: str
    start: Cell
    goal: Cell
    optimal_cost: float | None
    optimal_source: str  # "dijkstra" or "scen"
    key: str
    anyangle_cost: float | None = None
    anyangle_note: str | None = None


@dataclass(frozen=True)
class SuiteMap:
    """One map of the suite (under the suite's motion model) and its problems."""

    grid: GridMap
    name: str
    family: str
    spec: dict[str, Any]
    problems: tuple[SuiteProblem, ...]


# the environment variable that names map roots (folders separated by os.pathsep) besides
# `--map-root`: docs/suites.md, "Maps outside the suite's folder"
MAP_ROOT_ENV = "ANTBENCH_MAP_ROOT"


def env_map_roots() -> tuple[Path, ...]:
    """The folders `ANTBENCH_MAP_ROOT` names (none when it is unset or empty); a folder that does
    not exist is an error naming the variable, not a lookup that silently finds nothing."""
    text = os.environ.get(MAP_ROOT_ENV, "")
    roots = tuple(Path(part).expanduser() for part in text.split(os.pathsep) if part)
    for root in roots:
        if not root.is_dir():
            raise HarnessError(f"{MAP_ROOT_ENV}={text}: {root}: no such folder")
    return roots


class MapSources:
    """Reads the `[[maps]]` entries of one suite; remembers each problem's optimum.

    Files are read only from inside `roots` (the suite's folder and the folders the command line
    adds), after symlinks are resolved, so a suite cannot make antbench read any other file.
    A relative file name is looked up in the suite's folder, then in each of `map_roots` in turn
    (`--map-root`, `ANTBENCH_MAP_ROOT`), the first that has it winning.
    `limit` bounds the number of problems before any map is made.
    """

    def __init__(
        self,
        check: SuiteChecker,
        base: Path,
        roots: list[Path] | None = None,
        map_roots: tuple[Path, ...] = (),
    ) -> None:
        self.check = check
        self.base = base  # relative paths and globs are relative to the suite file's folder
        self.roots = [r.resolve() for r in (roots if roots is not None else [base])]
        self.map_roots = tuple(map_roots)  # where a relative name is looked up after `base`
        self.optima: dict[str, tuple[float | None, str]] = {}
        self.anyangle: dict[str, tuple[float | None, str | None]] = {}
        self.cache = MapCache.default()  # generated maps and optima kept across runs
        self.problem_count = 0
        self._max_problems: int | None = None
        self._per_problem = 1
        self._limit_hint = ""
        self.warned: set[str] = set()

    def limit(self, max_trials: int, trials_per_problem: int, hint: str) -> None:
        """Refuse (before making them) problems beyond `max_trials` trials in all."""
        self._per_problem = max(1, trials_per_problem)
        self._max_problems = max_trials // self._per_problem
        self._max_trials = max_trials
        self._limit_hint = hint

    def _room_for(self, key: str, value: Any, count: int) -> None:
        """Fail unless `count` more problems stay within the trial limit."""
        if self._max_problems is None or self.problem_count + count <= self._max_problems:
            return
        trials = (self.problem_count + count) * self._per_problem
        raise self.check.fail(
            key,
            value,
            f"brings the suite to at least {trials} trials ({self.problem_count + count} problems "
            f"x {self._per_problem} trials each), above the limit of {self._max_trials}; "
            f"{self._limit_hint}",
        )

    def inside(self, key: str, value: Any, path: Path) -> Path:
        """`path` if it lies (symlinks resolved) inside one of the roots; refused otherwise."""
        resolved = path.resolve()
        if any(resolved.is_relative_to(root) for root in self.roots):
            return path
        shown = f"{path} (-> {resolved})" if resolved != path.absolute() else str(path)
        raise self.check.fail(
            key,
            value,
            f"{shown} is outside the suite's folder {self.roots[0]}: a suite reads map files "
            "from its own folder only (pass --map-root DIR to allow another folder)",
        )

    def allowed(self, key: str, value: Any) -> Callable[[Path], Path]:
        """The check `antbench.maps.loading.load` calls on every file before it opens one (the
        `.scen` beside a map too): inside the roots, or refused naming `key`'s `value`."""
        return lambda path: self.inside(key, value, path)

    def read(self, entry: dict[str, Any], where: str, motion: MotionModel) -> list[SuiteMap]:
        """The maps of one entry `where` (e.g. "maps[2]"), read by the method named as its kind."""
        kinds = [k for k in MAP_KINDS if k in entry]
        if len(kinds) != 1:
            raise self.check.fail(
                where, entry, f"needs exactly one of {', '.join(MAP_KINDS)} (got {kinds or 'none'})"
            )
        kind = kinds[0]
        self.check.known_keys(entry, (kind, *MAP_KEYS[kind]), f"{where}.")
        return getattr(self, kind)(entry, where, motion)

    def preset(self, entry: dict[str, Any], where: str, motion: MotionModel) -> list[SuiteMap]:
        from antbench.maps import presets

        name = self.check.text(f"{where}.preset", entry["preset"])
        try:
            loaded = presets.load(name)
        except (MapError, KeyError, LookupError) as error:
            raise self.check.fail(f"{where}.preset", name, _message(error)) from None
        name = presets.canonical(name)  # an old alias runs under the preset's current name
        return [self.one_query_map(loaded, entry, where, motion, name, {"preset": name})]

    def generator(self, entry: dict[str, Any], where: str, motion: MotionModel) -> list[SuiteMap]:

        gen = self.check.text(f"{where}.generator", entry["generator"])
        params = dict(self.check.table(f"{where}.params", entry.get("params", {})))
        for key in ("height", "width"):
            if key in entry:
                params[key] = entry[key]
            if key not in params:
                raise self.check.fail(f"{where}.{key}", None, "is required for a generator")
        seeds = self.check.seeds(f"{where}.seeds", entry.get("seeds", [0]))
        varying = {k: v for k, v in params.items() if isinstance(v, list)}
        fixed = {k: v for k, v in params.items() if not isinstance(v, list)}
        count = len(seeds) * math.prod(len(v) for v in varying.values())
        self._room_for(f"{where}.seeds", entry.get("seeds", [0]), count)
        out: list[SuiteMap] = []
        for combo in itertools.product(*varying.values()) if varying else [()]:
            chosen = dict(zip(varying.keys(), combo, strict=True))
            call = {**fixed, **chosen}
            extra = {k: v for k, v in call.items() if k not in ("height", "width")}
            shown = ",".join(f"{k}={short_text(v)}" for k, v in sorted(extra.items()))
            base = f"{gen}-{call['height']}x{call['width']}" + (f"[{shown}]" if shown else "")
            for seed in seeds:
                try:
                    loaded = self.cache.generated(gen, call, seed)
                except MapError as error:
                    raise self.generator_error(where, entry, gen, call, error) from None
                except (TypeError, KeyError, LookupError, ValueError) as error:
                    raise self.check.fail(
                        f"{where}.generator", {gen: call}, _message(error)
                    ) from None
                spec = {"generator": gen, "params": call, "seed": seed}
                name = f"{base}-s{seed}"
                if "name" in entry:
                    name = f"{self.check.text(f'{where}.name', entry['name'])}-{name}"
                out.append(self.one_query_map(loaded, entry, where, motion, name, spec))
        return out

    def generator_error(
        self, where: str, entry: dict[str, Any], gen: str, call: dict[str, Any], error: MapError
    ) -> BadValue:
        """A generator's complaint about one parameter, named where the suite set it."""
        key = error.key
        if key == "seed":
            return self.check.fail(f"{where}.seeds", error.value, error.problem)
        if key is None or key not in call:
            return self.check.fail(f"{where}.generator", {gen: call}, _message(error))
        place = f"{where}.{key}" if key in entry else f"{where}.params.{key}"
        return self.check.fail(place, error.value, error.problem)

    def paths(self, key: str, value: Any) -> list[Path]:
        """The files a path or glob names: an absolute one as it is, a relative one in the
        suite's folder, else in the first map root that has it; at least one, each inside the
        allowed roots (checked before anything is read)."""
        pattern = self.check.text(key, value)
        given = Path(pattern).expanduser()
        if given.is_absolute():
            return self._found(key, value, pattern, given, None)
        for folder in (self.base, *self.map_roots):
            found = self._found(key, value, pattern, folder / given, folder, missing_ok=True)
            if found:
                return found
        elsewhere = (
            f" nor in a map root ({', '.join(str(root) for root in self.map_roots)})"
            if self.map_roots
            else ""
        )
        missing = "no file matches" if glob.has_magic(pattern) else "no such file:"
        raise self.check.fail(
            key,
            value,
            f"{missing} {self.base / given}{elsewhere}; a map outside the suite's folder is "
            f"found with --map-root DIR or {MAP_ROOT_ENV}=DIR (docs/suites.md)",
        )

    def _found(
        self,
        key: str,
        value: Any,
        pattern: str,
        full: Path,
        folder: Path | None,
        *,
        missing_ok: bool = False,
    ) -> list[Path]:
        """The files `full` names (`pattern` joined to `folder`; None: it is absolute), each
        inside the roots; [] when none and `missing_ok`."""
        # the exact name first, then the pattern; only the suite's own text is a pattern, never
        # the folder it is looked up in (a suite in `s[1]/` must find its own `m.txt`, not
        # `s1/m.txt`)
        if glob.has_magic(pattern) and not full.is_file():
            where = str(full) if folder is None else str(Path(glob.escape(str(folder))) / pattern)
            found = sorted(Path(p) for p in glob.glob(where))
            if not found and not missing_ok:
                raise self.check.fail(key, value, f"no file matches {full}")
            return [self.inside(key, value, p) for p in found]
        if not full.is_file() and missing_ok and not full.is_symlink():
            return []
        self.inside(key, value, full)
        if not full.is_file():
            if missing_ok:
                return []
            raise self.check.fail(key, value, f"no such file: {full}")
        return [full]

    def file(self, entry: dict[str, Any], where: str, motion: MotionModel) -> list[SuiteMap]:
        from antbench.maps import loading

        out: list[SuiteMap] = []
        files = self.paths(f"{where}.file", entry["file"])
        if len(files) > 1 and "name" in entry:
            raise self.check.fail(
                f"{where}.name", entry["name"], "cannot name a glob of several files"
            )
        # a query given in the entry needs no .scen: one beside the file is then not read
        given = ("start" in entry and "goal" in entry) and not any(
            k in entry for k in SELECTION_KEYS
        )
        for file in files:
            try:
                loaded = loading.load(
                    file, allowed=self.allowed(f"{where}.file", str(file)), scenarios=not given
                )
            except MapError as error:
                raise self.check.fail(f"{where}.file", str(file), _message(error)) from None
            spec = {"file": str(file)}
            name = entry.get("name", file.name)
            if any(k in entry for k in SELECTION_KEYS):
                if "start" in entry or "goal" in entry:
                    raise self.check.fail(
                        f"{where}.start",
                        entry.get("start"),
                        "give start/goal or a scenario "
                        "selection (buckets, indices, sample), not both",
                    )
                grid = loaded.map.with_motion(motion)
                scenarios = list(loaded.scenarios)
                if not scenarios:
                    raise self.check.fail(f"{where}.file", str(file), "has no .scen beside it")
                out.append(
                    self.scenario_map(grid, name, loaded.family, spec, scenarios, entry, where)
                )
            else:
                out.append(self.one_query_map(loaded, entry, where, motion, name, spec))
        return out

    def scenario(self, entry: dict[str, Any], where: str, motion: MotionModel) -> list[SuiteMap]:
        from antbench.maps import loading
        from antbench.maps.formats import movingai

        out: list[SuiteMap] = []
        for scen in self.paths(f"{where}.scenario", entry["scenario"]):
            if "map" in entry:
                map_files = self.paths(f"{where}.map", entry["map"])
                if len(map_files) != 1:
                    raise self.check.fail(f"{where}.map", entry["map"], "must name one file")
                map_file = map_files[0]
            else:
                map_file = (
                    scen.with_suffix("")
                    if scen.name.endswith(".map.scen")
                    else (scen.with_suffix(".map"))
                )
                self.inside(f"{where}.scenario", str(scen), map_file)
                if not map_file.is_file():
                    raise self.check.fail(
                        f"{where}.scenario", str(scen), f"its map {map_file} is missing; set `map`"
                    )
            try:
                allowed = self.allowed(f"{where}.scenario", str(scen))
                loaded = loading.load(map_file, allowed=allowed, scenarios=False)
                scenarios = list(movingai.read_scen(scen, grid=loaded.map))
            except MapError as error:
                raise self.check.fail(f"{where}.scenario", str(scen), _message(error)) from None
            spec = {"scenario": str(scen), "map": str(map_file)}
            family = loaded.family
            grid = loaded.map.with_motion(motion)
            out.append(
                self.scenario_map(grid, map_file.name, family, spec, scenarios, entry, where)
            )
        return out

    def grid(self, entry: dict[str, Any], where: str, motion: MotionModel) -> list[SuiteMap]:
        rows = entry["grid"]
        if (
            not isinstance(rows, list)
            or not rows
            or not all(isinstance(r, str) for r in rows)
            or len({len(r) for r in rows}) != 1
        ):
            raise self.check.fail(f"{where}.grid", rows, "must be a list of equal-length strings")
        bad = sorted(set("".join(rows)) - set(".#@"))
        if bad:
            raise self.check.fail(f"{where}.grid", rows, f"unknown characters {bad}; use . # @")
        blocked = np.array([[ch != "." for ch in row] for row in rows], dtype=bool)
        for key in ("name", "start", "goal"):
            if key not in entry:
                raise self.check.fail(f"{where}.{key}", None, "is required for an inline grid")
        name = self.check.text(f"{where}.name", entry["name"])
        grid = GridMap(blocked, name=name, motion=motion)
        start = self.check.cell(f"{where}.start", entry["start"])
        goal = self.check.cell(f"{where}.goal", entry["goal"])
        family = self.check.text(f"{where}.family", entry.get("family", "inline"))
        spec = {"grid": rows}
        problem = self.problem(grid, name, start, goal, where)
        return [SuiteMap(grid, name, family, spec, (problem,))]

    # -- problems --------------------------------------------------------------------------------
    def one_query_map(
        self,
        loaded: Any,
        entry: dict[str, Any],
        where: str,
        motion: MotionModel,
        name: str,
        spec: dict[str, Any],
    ) -> SuiteMap:
        """A map with one query: `start`/`goal` from the entry, else the map's defaults."""
        name = entry.get("name", name) if "preset" in entry or "file" in entry else name
        name = self.check.text(f"{where}.name", name)
        grid = GridMap(loaded.map.blocked, name=name, motion=motion)
        start = (
            self.check.cell(f"{where}.start", entry["start"])
            if "start" in entry
            else loaded.default_start
        )
        goal = (
            self.check.cell(f"{where}.goal", entry["goal"])
            if "goal" in entry
            else loaded.default_goal
        )
        if start is None or goal is None:
            raise self.check.fail(
                where, spec, "this map has no default start/goal; set start and goal"
            )
        family = self.check.text(f"{where}.family", entry.get("family", loaded.family))
        problem = self.problem(grid, name, tuple(start), tuple(goal), where)
        return SuiteMap(grid, name, family, spec, (problem,))

    def scenario_map(
        self,
        grid: GridMap,
        name: str,
        family: str,
        spec: dict[str, Any],
        scenarios: list[Any],
        entry: dict[str, Any],
        where: str,
    ) -> SuiteMap:
        chosen = self.select(scenarios, entry, where)
        self._room_for(where, spec, len(chosen))
        spec = {**spec, **{k: entry[k] for k in SELECTION_KEYS if k in entry}}
        family = self.check.text(f"{where}.family", entry.get("family", family))
        for s in chosen:  # before the (costly) optima: a blocked end is named at once
            self.free_ends(grid, tuple(s.start), tuple(s.goal), where)
        from antbench.maps.shortest import disagrees, optimal_costs

        try:
            exact = optimal_costs(grid, [(tuple(s.start), tuple(s.goal)) for s in chosen])
        except MapError as error:  # a map too large for this machine's memory
            raise self.check.fail(where, spec, _message(error)) from None
        # a .scen optimum holds for 8-connected moves without corner cutting only, and only when
        # it is the exact optimum of this map: it is checked, and a wrong one is said once
        scen_ok = grid.motion == MotionModel(8, False)
        wrong = [
            (s, cost)
            for s, cost in zip(chosen, exact, strict=True)
            if scen_ok and s.optimal_cost is not None and disagrees(s.optimal_cost, cost)
        ]
        if wrong:
            source = spec.get("scenario") or f"the .scen beside {spec.get('file', name)}"
            self.warn_optima(source, wrong, len(chosen))
        problems = tuple(
            self.problem(
                grid,
                f"{name}#{s.index}",
                tuple(s.start),
                tuple(s.goal),
                where,
                optimum=(cost, "scen")
                if scen_ok and s.optimal_cost is not None and not disagrees(s.optimal_cost, cost)
                else (cost, "dijkstra"),
            )
            for s, cost in zip(chosen, exact, strict=True)
        )
        grid = GridMap(grid.blocked, name=name, motion=grid.motion)
        return SuiteMap(grid, name, family, spec, problems)

    def warn_optima(self, source: str, wrong: list[tuple[Any, float | None]], total: int) -> None:
        """One line per scenario file whose stored optima are not the exact ones."""
        if source in self.warned:
            return
        self.warned.add(source)
        first, exact = wrong[0]
        shown = "unreachable" if exact is None else f"{exact:.6g}"
        print(
            f"antbench: warning: {source}: {len(wrong)} of {total} selected scenarios state an "
            f"optimum that is not the exact one on this map (e.g. #{first.index}: "
            f"{first.optimal_cost:.6g} stated, {shown} exact); the exact optima are used",
            file=sys.stderr,
        )

    def select(self, scenarios: list[Any], entry: dict[str, Any], where: str) -> list[Any]:
        chosen = scenarios
        if "buckets" in entry:
            raw = entry["buckets"]
            if isinstance(raw, int) and not isinstance(raw, bool):
                low = high = raw
            elif (
                isinstance(raw, list)
                and len(raw) == 2
                and all(isinstance(v, int) and not isinstance(v, bool) for v in raw)
            ):
                low, high = raw
            else:
                raise self.check.fail(f"{where}.buckets", raw, "must be a bucket or [first, last]")
            chosen = [s for s in chosen if low <= s.bucket <= high]
        if "indices" in entry:
            raw = entry["indices"]
            if not isinstance(raw, list) or not raw:
                raise self.check.fail(
                    f"{where}.indices", raw, "must be a non-empty list of indices"
                )
            by_index = {s.index: s for s in chosen}
            picked = []
            for i, index in enumerate(raw):
                self.check.integer(f"{where}.indices[{i}]", index, minimum=0)
                if index not in by_index:
                    raise self.check.fail(f"{where}.indices[{i}]", index, "no such scenario")
                picked.append(by_index[index])
            chosen = picked
        if "sample" in entry:
            count = self.check.integer(f"{where}.sample", entry["sample"], minimum=1)
            seed = self.check.integer(
                f"{where}.sample_seed", entry.get("sample_seed", 0), minimum=0
            )
            if count < len(chosen):
                rng = np.random.default_rng(seed)
                picks = sorted(rng.choice(len(chosen), size=count, replace=False).tolist())
                chosen = [chosen[i] for i in picks]
        elif "sample_seed" in entry:
            raise self.check.fail(f"{where}.sample_seed", entry["sample_seed"], "needs `sample`")
        if not chosen:
            raise self.check.fail(
                where, {k: entry[k] for k in SELECTION_KEYS if k in entry}, "selects no scenario"
            )
        return chosen

    def free_ends(self, grid: GridMap, start: Cell, goal: Cell, where: str) -> None:
        for which, cell in (("start", start), ("goal", goal)):
            if not grid.is_free(cell):
                raise self.check.fail(
                    f"{where}.{which}",
                    list(cell),
                    f"is blocked or outside map {grid.name!r} ({grid.height}x{grid.width})",
                )

    def problem(
        self,
        grid: GridMap,
        name: str,
        start: Cell,
        goal: Cell,
        where: str,
        *,
        optimum: tuple[float | None, str] | None = None,
    ) -> SuiteProblem:
        """One problem; its optimum is `optimum` when given (cost, source), else Dijkstra's."""
        self.free_ends(grid, start, goal, where)
        self._room_for(where, name, 1)
        self.problem_count += 1
        key = problem_key(grid.key, start, goal)
        cached = None if key in self.anyangle else self.cache.optima(key)
        if key not in self.optima:
            if optimum is not None:
                self.optima[key] = (None if optimum[0] is None else float(optimum[0]), optimum[1])
            elif cached is not None and cached.get("grid") is not None:
                self.optima[key] = _cost(cached["grid"][0]), "dijkstra"
            else:
                from antbench.maps.shortest import optimal_cost

                try:
                    self.optima[key] = (optimal_cost(grid, start, goal), "dijkstra")
                except MapError as error:  # a map too large for this machine's memory
                    raise self.check.fail(where, name, _message(error)) from None
        cost, source = self.optima[key]
        if key not in self.anyangle:
            if cached is not None and cached.get("anyangle") is not None:
                found_cost, found_note = cached["anyangle"]
                self.anyangle[key] = (_cost(found_cost), found_note)
            else:
                from antbench.maps.anyangle import anyangle_optimum

                found = anyangle_optimum(grid, start, goal, grid_optimum=cost)
                self.anyangle[key] = (found.cost, found.note)
            mine = list(self.optima[key]) if source == "dijkstra" else None
            known = {"grid": mine or (cached or {}).get("grid"), "anyangle": [*self.anyangle[key]]}
            if cached is None or any(cached.get(k) != v for k, v in known.items()):
                self.cache.keep_optima(key, known["grid"], known["anyangle"])
        anyangle_cost, note = self.anyangle[key]
        return SuiteProblem(name, start, goal, cost, source, key, anyangle_cost, note)


def _cost(value: Any) -> float | None:
    """A cached optimum: a number, or None for an unreachable goal."""
    return None if value is None else float(value)


def short_text(value: Any) -> str:
    """A parameter value as labels and map names show it: 0.1, true, [1, 2]."""
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _message(error: BaseException) -> str:
    text = str(error)
    if isinstance(error, KeyError) and text.startswith(("'", '"')):
        text = text[1:-1]
    return text or type(error).__name__
