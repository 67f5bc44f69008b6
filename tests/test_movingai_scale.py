"""The MovingAI-scale suite (issue 23, point 3): whole scenario buckets, the stated trial count, and
no suite naming a map kept aside for independent checks."""

from __future__ import annotations

import os
import re
import tomllib
from pathlib import Path

import pytest

from antbench.benchmarks.suite import ReadOptions, packaged_suites, parse_suite
from antbench.maps.formats.movingai import read_scen

SUITE = packaged_suites()["movingai-scale"]
BG512 = "/work/data/movingai"  # where this machine keeps the bg512 maps (ANTBENCH_MOVINGAI)
TRIALS, PROBLEMS, LABELS = 10_080, 1_680, 6  # as its header and docs/running.md state
# kept aside for independent checks: in no suite, ever (the Berlin maps all)
KEPT_ASIDE = re.compile(r"random512-10-0|8room_000|berlin", re.IGNORECASE)


def _folders(shared: Path) -> tuple[Path, Path]:
    """(shared's MovingAI folder, the bg512 folder); skips with the reason when one is absent."""
    bg512 = Path(os.environ.get("ANTBENCH_MOVINGAI", BG512))
    if not (bg512 / "AR0011SR.map.scen").is_file():
        pytest.skip(
            f"{bg512} (MovingAI's bg512 maps, not shipped; docs/running.md says where to get "
            "them) is absent; set ANTBENCH_MOVINGAI to their folder"
        )
    return shared / "maps" / "movingai", bg512


def _suite_text(shared: Path) -> tuple[str, tuple[Path, Path]]:
    """The suite's text (its maps named relative to a map root) and the two map roots."""
    return SUITE.read_text(encoding="utf-8"), _folders(shared)


def _located(name: str, roots: tuple[Path, ...]) -> Path:
    """The file a suite's relative name stands for: in the first root that has it."""
    return next(root / name for root in roots if (root / name).is_file())


def test_the_suite_names_its_maps_relative_to_a_map_root():
    data = tomllib.loads(SUITE.read_text(encoding="utf-8"))
    assert all(not Path(entry["scenario"]).is_absolute() for entry in data["maps"])


def test_whole_buckets_give_the_stated_trial_count(shared):
    text, roots = _suite_text(shared)
    data = tomllib.loads(text)
    assert len(data["maps"]) == 8 and data["seeds"] == 1 and len(data["planners"]) == LABELS
    problems = 0
    for entry in data["maps"]:
        assert set(entry) == {"scenario", "family", "buckets"}  # no sample: whole buckets
        low, high = entry["buckets"]
        scen = _located(entry["scenario"], roots)
        chosen = [s for s in read_scen(scen) if low <= s.bucket <= high]
        assert len(chosen) == 10 * (high - low + 1)  # every problem of each bucket (10 a bucket)
        problems += len(chosen)
    assert problems == PROBLEMS and problems * LABELS == TRIALS


def test_the_suite_expands_each_bucket_whole_with_exact_optima(shared, capsys):
    """The suite as antbench reads it, each bucket range cut to its first bucket (the whole suite
    takes minutes to read: 1,680 exact and any-angle optima on 512x512 maps)."""
    text, roots = _suite_text(shared)
    firsts = re.sub(r"buckets = \[(\d+), \d+\]", r"buckets = [\1, \1]", text)
    suite = parse_suite(firsts, path=SUITE, options=ReadOptions(map_roots=roots))
    data = tomllib.loads(text)
    assert len(suite.maps) == 8 and suite.trial_count == 8 * 10 * LABELS
    for entry, suite_map in zip(data["maps"], suite.maps, strict=True):
        first = entry["buckets"][0]
        chosen = [s for s in read_scen(_located(entry["scenario"], roots)) if s.bucket == first]
        assert [p.name for p in suite_map.problems] == [
            f"{Path(entry['scenario']).name.removesuffix('.scen')}#{s.index}" for s in chosen
        ]
        assert suite_map.family == entry["family"] and not KEPT_ASIDE.search(entry["scenario"])
    assert sum(m.grid.blocked.shape == (512, 512) for m in suite.maps) == 7
    # the loader warns when a .scen states an optimum that is not the exact one: none here
    assert "warning" not in capsys.readouterr().err
    assert {t.budget_seconds for t in suite.trials()} == {1.0}


def _strings(value: object) -> list[str]:
    if isinstance(value, str):
        return [value]
    if isinstance(value, dict):
        return [s for v in value.values() for s in _strings(v)]
    if isinstance(value, list):
        return [s for v in value for s in _strings(v)]
    return []


@pytest.mark.parametrize("name", sorted(packaged_suites()))
def test_no_suite_names_a_map_kept_aside(name):
    data = tomllib.loads(packaged_suites()[name].read_text(encoding="utf-8"))
    named = _strings(data.get("maps", []))
    assert named and not [s for s in named if KEPT_ASIDE.search(s)]
