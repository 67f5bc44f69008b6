"""A cache of generated maps and of problems' exact optima, by content key, across runs.

Reading a suite makes its generated maps and computes every problem's grid and any-angle optimum;
for a suite of thousands of maps that is most of a second or more each time it is read (`run`,
`--resume`, `compare`, a worker's suite). Both are pure functions of their inputs, so they are
kept in files under `cache_dir()` (`$ANTBENCH_CACHE_DIR`, else `$XDG_CACHE_HOME/antbench`, else
`~/.cache/antbench`; `ANTBENCH_CACHE_DIR=off` turns the cache off):

- a generated map by (generator, its parameters, seed, the source code of the generator and of
  `antbench.maps.generators`): the cells, name, motion model, queries, source and family;
- a problem's optima by its problem key (already a hash of the map's cells, motion model, start
  and goal) and the source code of `antbench.maps.shortest` and `antbench.maps.anyangle`.

Every entry is written to a temporary file and renamed into place (atomic: concurrent runs write
the same bytes, and a reader sees a whole entry or none), and begins with the SHA-256 of the rest:
an entry that does not match, does not parse or does not fit is ignored and rebuilt, never
trusted. A cached map still gets its own content key from its cells (the stored map key), and the
harness judges every path from its own copy of the map, as it always did.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import json
import os
import threading
from pathlib import Path
from typing import Any

import numpy as np

from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.loaded import LoadedMap
from antbench.maps.scenario import Scenario

ENVIRONMENT = "ANTBENCH_CACHE_DIR"
OFF = "off"
LAYOUT = "maps-1"  # the entries' format; a new layout starts a new folder


def cache_dir() -> Path | None:
    """The folder of the cache, or None when it is turned off."""
    chosen = os.environ.get(ENVIRONMENT)
    if chosen is not None:
        return None if chosen.strip().lower() in (OFF, "") else Path(chosen) / LAYOUT
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "antbench" / LAYOUT


@functools.cache
def _source_hash(*modules: str) -> str | None:
    """The SHA-256 of the named modules' source files (a package: every .py under it), or None
    when a source cannot be read (then nothing that depends on it is cached)."""
    import importlib

    digest = hashlib.sha256()
    try:
        for name in modules:
            module = importlib.import_module(name)
            origin = Path(inspect.getsourcefile(module) or "")
            if not origin.is_file():
                return None
            package = origin.name == "__init__.py"
            for file in sorted(origin.parent.rglob("*.py")) if package else [origin]:
                digest.update(file.read_bytes())
    except (OSError, ImportError, TypeError):
        return None
    return digest.hexdigest()


def _key(*parts: Any) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()


class MapCache:
    """The entries of one cache folder (or none: every lookup misses and nothing is written)."""

    def __init__(self, folder: Path | None) -> None:
        self.folder = folder
        self.hits = self.misses = 0
        self._written = 0
        self._folders: set[Path] = set()  # the entry folders made (or found) so far

    @classmethod
    def default(cls) -> MapCache:
        return cls(cache_dir())

    # -- entries -----------------------------------------------------------------------------------
    def _path(self, kind: str, key: str) -> Path | None:
        return None if self.folder is None else self.folder / kind / key[:2] / key

    def _read(self, kind: str, key: str) -> bytes | None:
        path = self._path(kind, key)
        if path is None:
            return None
        try:
            data = path.read_bytes()
        except OSError:
            return None
        check, payload = data[:64], data[65:]
        if data[64:65] != b"\n" or hashlib.sha256(payload).hexdigest().encode() != check:
            return None
        return payload

    def _write(self, kind: str, key: str, payload: bytes) -> None:
        path = self._path(kind, key)
        if path is None:
            return
        # a name no other writer uses (process, thread, count), then renamed over the entry
        self._written += 1
        temporary = path.parent / f".{os.getpid()}-{threading.get_ident()}-{self._written}.part"
        try:
            if path.parent not in self._folders:
                path.parent.mkdir(parents=True, exist_ok=True)
                self._folders.add(path.parent)
            fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            try:
                with os.fdopen(fd, "wb") as handle:
                    handle.write(hashlib.sha256(payload).hexdigest().encode() + b"\n" + payload)
                os.replace(temporary, path)
            except BaseException:
                temporary.unlink(missing_ok=True)
                raise
        except OSError:  # a read-only or full disk: the cache is a help, never a requirement
            pass

    # -- generated maps ----------------------------------------------------------------------------
    def generated(self, generator: str, call: dict[str, Any], seed: int) -> LoadedMap:
        """The generator's map (`antbench.maps.generators.generate`), or the one it made before
        for the same parameters, seed and code."""
        from antbench.maps import generators

        def make() -> LoadedMap:
            return generators.generate(generator, seed=seed, **call)

        if self.folder is None:
            return make()
        function = generators._loaded(generator)  # an unknown name: generate's own error
        code = _source_hash(function.__module__, generators.__name__)
        if code is None:
            return make()
        key = _key("generated", generator, call, seed, code, np.__version__)
        found = self._read("generated", key)
        if found is not None:
            loaded = _loaded_from(found, key)
            if loaded is not None:
                self.hits += 1
                return loaded
        self.misses += 1
        loaded = make()
        self._write("generated", key, _loaded_bytes(loaded, key))
        return loaded

    # -- optima ------------------------------------------------------------------------------------
    def _optima_key(self, problem_key: str) -> str | None:
        code = _source_hash("antbench.maps.shortest", "antbench.maps.anyangle")
        return None if code is None else _key("optima", problem_key, code)

    def optima(self, problem_key: str) -> dict[str, Any] | None:
        """The stored {"grid": [cost, source] or None, "anyangle": [cost, note] or None}."""
        key = self._optima_key(problem_key)
        if self.folder is None or key is None:
            return None
        found = self._read("optima", key)
        try:
            value = json.loads(found) if found is not None else None
        except ValueError:
            value = None
        if not isinstance(value, dict) or value.get("problem") != problem_key:
            self.misses += 1
            return None
        self.hits += 1
        return value

    def keep_optima(self, problem_key: str, grid: list[Any] | None, anyangle: list[Any]) -> None:
        """Store a problem's Dijkstra optimum (None when it came from elsewhere, a `.scen`) and
        its any-angle optimum."""
        key = self._optima_key(problem_key)
        if self.folder is None or key is None:
            return
        value = {
            "problem": problem_key,
            "grid": grid,
            "anyangle": anyangle,
        }
        self._write("optima", key, json.dumps(value).encode())


def _loaded_bytes(loaded: LoadedMap, entry: str) -> bytes:
    grid = loaded.map
    head = {
        "entry": entry,  # an entry copied under another key is no hit there
        "shape": list(grid.blocked.shape),
        "name": grid.name,
        "connectivity": grid.motion.connectivity,
        "corner_cutting": grid.motion.corner_cutting,
        "start": list(loaded.default_start) if loaded.default_start is not None else None,
        "goal": list(loaded.default_goal) if loaded.default_goal is not None else None,
        "source": loaded.source,
        "family": loaded.family,
        "scenarios": [
            [s.index, s.bucket, list(s.start), list(s.goal), s.optimal_cost]
            for s in loaded.scenarios
        ],
        "key": grid.key,
    }
    cells = np.packbits(np.asarray(grid.blocked, dtype=bool).ravel()).tobytes()
    return json.dumps(head).encode() + b"\n" + cells


def _cell(value: Any) -> tuple[int, int]:
    row, col = value
    return int(row), int(col)


def _cost(value: Any) -> float | None:
    return None if value is None else float(value)


def _loaded_from(data: bytes, entry: str) -> LoadedMap | None:
    """The map entry `entry` holds, or None for one that does not make it whole."""
    try:
        text, cells = data.split(b"\n", 1)
        head = json.loads(text)
        if head["entry"] != entry:
            return None
        height, width = (int(n) for n in head["shape"])
        bits = np.unpackbits(np.frombuffer(cells, dtype=np.uint8))
        if bits.size < height * width or len(cells) != (height * width + 7) // 8:
            return None
        blocked = bits[: height * width].reshape(height, width).astype(bool)
        motion = MotionModel(
            connectivity=int(head["connectivity"]), corner_cutting=bool(head["corner_cutting"])
        )
        grid = GridMap(blocked, name=str(head["name"]), motion=motion)
        if grid.key != head["key"]:
            return None
        start, goal = head["start"], head["goal"]
        scenarios = tuple(
            Scenario(int(index), int(bucket), _cell(first), _cell(last), _cost(optimum))
            for index, bucket, first, last, optimum in head["scenarios"]
        )
        return LoadedMap(
            grid,
            scenarios=scenarios,
            default_start=_cell(start) if start is not None else None,
            default_goal=_cell(goal) if goal is not None else None,
            source=str(head["source"]),
            family=str(head["family"]),
        )
    except Exception:  # whatever a damaged entry raises: it is rebuilt, never trusted
        return None
