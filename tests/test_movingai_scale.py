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
SHARED_MAPS = "/work/shared/maps/movingai"  # as the suite names its folders
BG512 = "/work/data/movingai"
TRIALS, PROBLEMS, LABELS = 10_080, 1_680, 6  # as its header and docs/running.md state
# kept aside for independent checks: in no suite, ever (the Berlin maps all)
KEPT_ASIDE = re.compile(r"random512-10-0|8room_000|berlin", re.IGNORECASE)


def _folders(shared: Path) -> tuple[Path, Path]:
    bg512 = Path(os.environ.get("ANTBENCH_MOVINGAI", BG512))
    if not (bg512 / "AR0011SR.map.scen").is_file():
        pytest.skip(
            f"{bg512} (MovingAI's bg512 maps, not shipped; docs/running.md says where to get "
            "them) is absent; set ANTBENCH_MOVINGAI to their folder"
        )
    return shared / "maps" / "movingai", bg512


def test_the_suite_expands_to_whole_buckets_and_its_stated_trial_count(shared, capsys):
    movingai, bg512 = _folders(shared)
    text = SUITE.read_text(encoding="utf-8")
    text = text.replace(SHARED_MAPS, str(movingai)).replace(BG512, str(bg512))
    suite = parse_suite(text, path=SUITE, options=ReadOptions(map_roots=(movingai, bg512)))
    assert suite.trial_count == TRIALS == PROBLEMS * LABELS * len(suite.seeds)
    assert len(suite.seeds) == 1 and len(suite.planners) == LABELS and len(suite.maps) == 8
    assert sum(len(m.problems) for m in suite.maps) == PROBLEMS
    # every problem of each chosen bucket, none besides
    entries = re.findall(r'scenario = "([^"]+)"\n[^\n]*\nbuckets = \[(\d+), (\d+)\]', text)
    assert len(entries) == len(suite.maps)
    for (scen, low, high), suite_map in zip(entries, suite.maps, strict=True):
        chosen = [s for s in read_scen(Path(scen)) if int(low) <= s.bucket <= int(high)]
        assert len(suite_map.problems) == len(chosen) == 10 * (int(high) - int(low) + 1)
        assert suite_map.grid.blocked.shape[0] >= 209 and not KEPT_ASIDE.search(scen)
    assert sum(m.grid.blocked.shape == (512, 512) for m in suite.maps) == 7
    # the loader warns when a .scen's stated optimum is not the exact one: these are the originals
    assert "warning" not in capsys.readouterr().err
    assert suite.trials()[0].budget.seconds == 1.0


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
