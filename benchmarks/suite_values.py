"""The checks a suite file's values need beyond `antbench.maps.checks`: tables, cells, seeds.

Shared by the suite reader (`antbench.benchmarks.suite`) and the map sources
(`antbench.benchmarks.map_sources`); every error is a `SuiteError` naming the file, key and value.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from antbench.benchmarks.errors import SuiteError
from antbench.maps.checks import SEED_MAX, Checker, is_whole
from antbench.maps.grid import Cell


class SuiteChecker(Checker):
    """`Checker` for one suite file (its path is the origin of every error)."""

    def __init__(self, path: Path | None) -> None:
        super().__init__(str(path) if path is not None else "<suite>", SuiteError)

    def table(self, key: str, value: Any) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key, value, "must be a table")
        return value

    def cell(self, key: str, value: Any) -> Cell:
        if not isinstance(value, list) or len(value) != 2 or not all(map(is_whole, value)):
            raise self.fail(key, value, "must be [row, col], two whole numbers")
        return (value[0], value[1])

    def seeds(self, key: str, value: Any) -> Sequence[int]:
        """A list of distinct seeds (`Checker.seed`'s rule), or a count N meaning 0..N-1.

        A count stays a `range`: its length is known without listing a hundred million seeds.
        """
        if isinstance(value, list):
            seeds = tuple(self.seed(f"{key}[{i}]", v) for i, v in enumerate(value))
            if not seeds:
                raise self.fail(key, value, "must list at least one seed")
            if len(set(seeds)) != len(seeds):
                raise self.fail(key, value, "lists a seed twice")
            return seeds
        count = self.integer(key, value, minimum=1, maximum=SEED_MAX + 1)
        return range(count)
