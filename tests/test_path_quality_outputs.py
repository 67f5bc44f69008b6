"""Clearance, turning per length and cusps where people read them: `plan --json` and its text,
the store, the CSV export and its data dictionary, and the report's tables and paired tests."""

from __future__ import annotations

import csv
import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from clearance_oracles import along, brute_force
from harness_support import OPEN_MAP, WALL_MAP, store_suite_run, use_plugins

from antbench.benchmarks.cli import main
from antbench.maps.presets import load as load_preset

use_plugins()
NEW = ("clearance_min", "clearance_mean", "turning_per_length_mean", "turning_per_length_max",
       "cusps")  # fmt: skip
SUITE = (
    'name = "quality"\nseeds = 2\ntimeout = 5\n'
    + WALL_MAP
    + OPEN_MAP
    + '[[planners]]\nplanner = "misbehaving:Good"\nlabel = "good"\n'
    + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "seeded"\n'
    + '[report]\nmetrics = ["success", "clearance_min", "smoothness", "cusps"]\n'
)
# Every path of 7 steps from (0, 0) to (2, 5) around the wall ".####." goes down column 0 and
# along row 2, or along row 0 and down column 5 (the same by symmetry): half a cell from the wall
# where it runs beside it, sqrt(1/4 + u^2) for the half cell before and after; one 90 degree turn
# joining runs of 2 and 5.
WALL_CLEARANCE_MEAN = (4 * along(0.5, 0.5) + 2.5) / 7


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    return store_suite_run(tmp_path_factory.mktemp("quality") / "r.db", SUITE)


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_plan_json_and_text_carry_them_measured_on_the_harness_map(capsys):
    assert main(["plan", "paper-style-20a", "--planner", "astar", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    metrics = data["metrics"]
    assert set(NEW) <= set(metrics)
    grid = load_preset("paper-style-20a").map
    path = np.array(data["path"], dtype=float)
    least, mean = brute_force(grid.blocked, path)
    assert metrics["clearance_min"] == pytest.approx(least, abs=1e-12)
    assert metrics["clearance_mean"] == pytest.approx(mean, abs=1e-11)
    assert metrics["turning_per_length_mean"] == pytest.approx(
        math.radians(metrics["total_turning_deg"]) / metrics["length"]
    )
    assert metrics["cusps"] == metrics["turns_135"] + metrics["turns_180"]
    assert main(["plan", "paper-style-20a", "--planner", "astar"]) == 0
    text = capsys.readouterr().out
    assert re.search(rf"Least clearance +{metrics['clearance_min']:.4f} cells\n", text)
    assert "Mean turning per length" in text and "rad/cell" in text


def test_the_csv_export_has_them_with_units_and_hand_values(db, tmp_path):
    out = tmp_path / "r.csv"
    assert main(["export", str(db), "--format", "csv", "-o", str(out)]) == 0
    rows = read_csv(out)
    assert set(NEW) <= set(rows[0])
    wall = [r for r in rows if r["problem_name"] == "wall"]
    assert wall and all(r["success"] == "1" for r in wall)
    for row in wall:
        assert float(row["clearance_min"]) == 0.5
        assert float(row["clearance_mean"]) == pytest.approx(WALL_CLEARANCE_MEAN, abs=1e-12)
        assert float(row["turning_per_length_mean"]) == pytest.approx(math.pi / 2 / 7)
        assert float(row["turning_per_length_max"]) == pytest.approx(math.pi / 7)
        assert row["cusps"] == "0"
    # the open map has nothing blocked: no clearance, not a number made up from its border
    assert all(r["clearance_min"] == "" for r in rows if r["problem_name"] == "open")
    dictionary = {r["column"]: r for r in read_csv(tmp_path / "r.columns.csv")}
    assert dictionary["clearance_min"]["unit"] == "cells"
    assert dictionary["clearance_mean"]["unit"] == "cells"
    assert dictionary["turning_per_length_max"]["unit"] == "rad/cell"
    assert "90 degrees" in dictionary["cusps"]["meaning"]


def test_the_report_tables_and_the_suites_chosen_pairs_show_them(db, tmp_path):
    out = tmp_path / "report"
    assert main(["report", str(db), "-o", str(out), "--formats", "png"]) == 0
    by_map = {(r["map"], r["planner_label"]): r for r in read_csv(out / "tables" / "by_map.csv")}
    good = by_map[("wall", "good")]
    assert float(good["clearance_min_median"]) == 0.5
    assert float(good["clearance_mean_median"]) == pytest.approx(
        WALL_CLEARANCE_MEAN, rel=1e-5
    )  # 6 digits
    assert float(good["cusps_median"]) == 0
    assert by_map[("open", "good")]["clearance_min_median"] in ("", "nan")
    report_md = (out / "report.md").read_text()
    assert "Least clearance, cells" in report_md and "Max turning per length, rad/cell" in report_md
    comparisons = read_csv(out / "tables" / "comparisons.csv")
    assert {r["metric"] for r in comparisons} == {
        "success", "clearance_min", "turning_per_length_mean", "cusps"
    }  # fmt: skip
