"""Reading a suite of 2,000 generated 20x20 maps (their cells and each problem's grid and any-angle
optimum) with the map cache off, cold (an empty cache folder: made and written) and warm (every
entry there), in one run (pytest-benchmark; benchmarks/map_cache.py).

    pytest benchmarks/speed/test_suite_read_speed.py                       # measure
    pytest benchmarks/speed/test_suite_read_speed.py --benchmark-disable   # smoke test

Figures: docs/suites.md, "The map cache".
"""

from __future__ import annotations

import itertools
import shutil

import pytest

from antbench.benchmarks import map_cache
from antbench.benchmarks.suite import parse_suite

MAPS = 2000
SUITE = f"""
name = "read-2000"
seeds = 1
[[maps]]
generator = "random"
height = 20
width = 20
seeds = [{", ".join(str(s) for s in range(1, MAPS + 1))}]
params = {{ density = 0.2 }}
[[planners]]
planner = "astar"
"""


def _read() -> None:
    assert len(parse_suite(SUITE).maps) == MAPS


@pytest.mark.benchmark(group="suite-read")
def test_read_without_the_cache(benchmark, monkeypatch):
    monkeypatch.setenv(map_cache.ENVIRONMENT, map_cache.OFF)
    benchmark.pedantic(_read, rounds=3)


@pytest.mark.benchmark(group="suite-read")
def test_read_cold(benchmark, monkeypatch, tmp_path):
    folders = (tmp_path / str(n) for n in itertools.count())

    def empty() -> None:
        folder = next(folders)
        monkeypatch.setenv(map_cache.ENVIRONMENT, str(folder))

    benchmark.pedantic(_read, setup=empty, rounds=3)
    shutil.rmtree(tmp_path, ignore_errors=True)


@pytest.mark.benchmark(group="suite-read")
def test_read_warm(benchmark, monkeypatch, tmp_path):
    monkeypatch.setenv(map_cache.ENVIRONMENT, str(tmp_path))
    _read()
    benchmark.pedantic(_read, rounds=5)
