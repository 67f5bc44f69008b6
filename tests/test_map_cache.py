"""The map cache (benchmarks/map_cache.py): a suite read from it is the suite read without it;
a damaged entry is ignored and rebuilt; concurrent readers leave whole entries; off means off."""

from __future__ import annotations

import multiprocessing
from pathlib import Path

import numpy as np
import pytest

from antbench.benchmarks import map_cache
from antbench.benchmarks.suite import parse_suite
from antbench.maps import generators

SUITE = """
name = "cached"
seeds = 1
[[maps]]
generator = "random"
height = 24
width = 24
seeds = [1, 2, 3]
params = { density = [0.15, 0.3] }
[[maps]]
generator = "concave-traps"
height = 20
width = 20
seeds = [4]
[[maps]]
preset = "paper-style-20a"
[[planners]]
planner = "astar"
"""


def _read(folder: Path | str, monkeypatch) -> list[tuple]:
    """Each map of the suite as (name, key, cells, motion, problems with their optima)."""
    monkeypatch.setenv(map_cache.ENVIRONMENT, str(folder))
    suite = parse_suite(SUITE)
    return [
        (
            m.name,
            m.grid.key,
            m.grid.blocked.tobytes(),
            m.grid.motion,
            m.family,
            tuple(
                (
                    p.start,
                    p.goal,
                    p.key,
                    p.optimal_cost,
                    p.optimal_source,
                    p.anyangle_cost,
                    p.anyangle_note,
                )
                for p in m.problems
            ),
        )
        for m in suite.maps
    ]


def _entries(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file())


@pytest.fixture
def uncached(monkeypatch):
    return _read("off", monkeypatch)


def test_a_suite_read_from_the_cache_is_the_suite_read_without_it(tmp_path, monkeypatch, uncached):
    assert _read(tmp_path, monkeypatch) == uncached  # fills the cache
    entries = _entries(tmp_path)
    assert len([p for p in entries if "generated" in p.parts]) == 7
    assert len([p for p in entries if "optima" in p.parts]) == 8
    made = []
    real = generators.generate
    monkeypatch.setattr(generators, "generate", lambda *a, **k: made.append(a) or real(*a, **k))
    from antbench.maps import anyangle, shortest

    monkeypatch.setattr(shortest, "optimal_cost", lambda *a, **k: pytest.fail("not cached"))
    monkeypatch.setattr(anyangle, "anyangle_optimum", lambda *a, **k: pytest.fail("not cached"))
    assert _read(tmp_path, monkeypatch) == uncached
    assert made == []  # every generated map came from the cache


@pytest.mark.parametrize("damage", ["truncate", "flip", "empty", "garbage", "other-map"])
def test_a_damaged_entry_is_ignored_and_rebuilt(tmp_path, monkeypatch, uncached, damage):
    _read(tmp_path, monkeypatch)
    entries = _entries(tmp_path)
    first_map = next(p for p in entries if "generated" in p.parts)
    other_map = [p for p in entries if "generated" in p.parts][1]
    for entry in entries:
        data = entry.read_bytes()
        if damage == "truncate":
            entry.write_bytes(data[: len(data) // 2])
        elif damage == "flip":
            entry.write_bytes(data[:-1] + bytes([data[-1] ^ 0x01]))
        elif damage == "empty":
            entry.write_bytes(b"")
        elif damage == "garbage":
            entry.write_bytes(b"0" * 64 + b"\nnot an entry")
    if damage == "other-map":  # a whole, checksummed entry that holds another map's cells
        first_map.write_bytes(other_map.read_bytes())
    assert _read(tmp_path, monkeypatch) == uncached
    again = map_cache.MapCache(tmp_path / map_cache.LAYOUT)
    for entry in _entries(tmp_path):  # rebuilt: every entry is whole again
        kind, key = entry.parts[-3], entry.name
        assert again._read(kind, key) is not None, entry
    if damage == "other-map":
        assert first_map.read_bytes() != other_map.read_bytes()


def _read_in_process(folder: str, done) -> None:
    import os

    os.environ[map_cache.ENVIRONMENT] = folder
    suite = parse_suite(SUITE)
    done.put([(m.grid.key, m.problems[0].optimal_cost) for m in suite.maps])


def test_concurrent_readers_leave_whole_entries_and_read_the_same_suite(tmp_path, uncached):
    context = multiprocessing.get_context("spawn")
    done = context.Queue()
    readers = [
        context.Process(target=_read_in_process, args=(str(tmp_path), done)) for _ in range(4)
    ]
    for reader in readers:
        reader.start()
    results = [done.get(timeout=600) for _ in readers]
    for reader in readers:
        reader.join(timeout=600)
        assert reader.exitcode == 0
    expected = [(m[1], m[5][0][3]) for m in uncached]
    assert all(result == expected for result in results)
    cache = map_cache.MapCache(tmp_path / map_cache.LAYOUT)
    entries = _entries(tmp_path)
    assert entries and not [p for p in entries if p.name.endswith(".part")]
    assert all(cache._read(p.parts[-3], p.name) is not None for p in entries)


def test_off_writes_nothing_and_the_folder_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv(map_cache.ENVIRONMENT, "off")
    assert map_cache.cache_dir() is None
    monkeypatch.setenv(map_cache.ENVIRONMENT, str(tmp_path))
    assert map_cache.cache_dir() == tmp_path / map_cache.LAYOUT
    monkeypatch.delenv(map_cache.ENVIRONMENT)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert map_cache.cache_dir() == tmp_path / "xdg" / "antbench" / map_cache.LAYOUT
    cache = map_cache.MapCache(None)
    loaded = cache.generated("random", {"height": 9, "width": 9}, 1)
    assert cache.hits == cache.misses == 0 and loaded.map.shape == (9, 9)
    assert not (tmp_path / "xdg").exists()


def test_an_unwritable_folder_only_costs_the_cache(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    cache = map_cache.MapCache(blocker / "cache")
    first = cache.generated("random", {"height": 9, "width": 9}, 1)
    second = cache.generated("random", {"height": 9, "width": 9}, 1)
    assert np.array_equal(first.map.blocked, second.map.blocked)
    assert cache.hits == 0 and cache.misses == 2


def test_a_bad_generator_is_the_same_error_with_the_cache(tmp_path, monkeypatch):
    from antbench.benchmarks.errors import SuiteError

    bad = SUITE.replace('generator = "concave-traps"', 'generator = "no-such-generator"')
    errors = []
    for folder in ("off", str(tmp_path)):
        monkeypatch.setenv(map_cache.ENVIRONMENT, folder)
        with pytest.raises(SuiteError) as raised:
            parse_suite(bad)
        errors.append(str(raised.value))
    assert errors[0] == errors[1] and "maps[1].generator" in errors[0]
