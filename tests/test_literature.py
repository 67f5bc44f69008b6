"""The literature bench (issue 24): the published maps as presets with their source, licence and
optima; suites' per-map motion and published figures; the `literature` suite read, run (two seeds)
and reported with its table; and no report module names a planner.
"""

from __future__ import annotations

import ast
import csv
import re
from pathlib import Path

import pytest
from plugins.harness_support import load_trusted, write_suite

from antbench.benchmarks.errors import SuiteError
from antbench.benchmarks.suite import ReadOptions, load_suite, packaged_suites
from antbench.maps import presets
from antbench.maps.grid import MotionModel
from antbench.maps.shortest import optimal_cost
from antbench.planners import registry

REPO = Path(__file__).resolve().parents[1]
LITERATURE = packaged_suites()["literature"]
CLASSIC = Path("/work/shared/maps/literature/classic_matlab_20.txt")  # as the suite names it
VARIANTS = ("aco-matlab", "aco-bend-mmas", "aco-maaco")
# (preset, optimum without corner cutting, with it): i24 study, sections 3.3 and 6
OPTIMA = {"literature-winsleo-20": (33.3137, 30.9706), "literature-winsleo-20b": (29.7990, 28.6274)}


@pytest.mark.parametrize("name", sorted(OPTIMA))
def test_published_presets_name_source_licence_and_both_optima(name):
    loaded = presets.load(name)
    ours, cutting = OPTIMA[name]
    start, goal = loaded.default_start, loaded.default_goal
    assert optimal_cost(loaded.map, start, goal) == pytest.approx(ours, abs=1e-4)
    cut = loaded.map.with_motion(MotionModel(8, corner_cutting=True))
    assert optimal_cost(cut, start, goal) == pytest.approx(cutting, abs=1e-4)
    text = presets.describe(name)
    assert "Winsleo/ant_colony_plan" in text and "Apache-2.0" in text
    assert f"{ours:.4f}" in text and f"{cutting:.4f}" in text
    licence = REPO / "maps" / "presets" / "winsleo-LICENSE"
    assert "Apache License" in licence.read_text() and "Version 2.0" in licence.read_text()


def test_a_map_may_set_its_own_motion(tmp_path):
    text = (
        "seeds = 1\n"
        '[[maps]]\npreset = "literature-winsleo-20"\nname = "cut"\n'
        "motion = { connectivity = 8, corner_cutting = true }\n"
        '[[maps]]\npreset = "literature-winsleo-20"\n'
        '[[planners]]\nplanner = "astar"\n'
    )
    suite = load_trusted(write_suite(tmp_path, text))
    motions = {m.name: m.grid.motion for m in suite.maps}
    assert motions == {"cut": MotionModel(8, True), "literature-winsleo-20": MotionModel(8, False)}
    optima = {m.name: m.problems[0].optimal_cost for m in suite.maps}
    assert optima["cut"] == pytest.approx(30.9706, abs=1e-4)


@pytest.mark.parametrize(
    ("body", "key", "words"),
    [
        ('motion = { corner_cutting = "yes" }\n', "maps[0].motion.corner_cutting", "true or false"),
        ("motion = { diagonal = true }\n", "maps[0].motion.diagonal", "unknown"),
    ],
)
def test_a_bad_map_motion_names_its_key(tmp_path, body, key, words):
    text = 'seeds = 1\n[[maps]]\npreset = "trap-20"\n' + body + '[[planners]]\nplanner = "astar"\n'
    with pytest.raises(SuiteError) as info:
        load_trusted(write_suite(tmp_path, text))
    assert key in str(info.value) and words in str(info.value)


PUBLISHED = (
    '[[report.published]]\nlabel = "{label}"\nmap = "{map}"\nlength = 31.5\nsource = "fig. 4"\n'
)


@pytest.mark.parametrize(
    ("label", "map_name", "key"),
    [
        ("aco-nothing", "trap-20", "report.published[0].label"),
        ("astar", "trap-21", "report.published[0].map"),
    ],
)
def test_published_figures_name_a_label_and_a_map_of_the_suite(tmp_path, label, map_name, key):
    text = (
        'seeds = 1\n[[maps]]\npreset = "trap-20"\n[[planners]]\nplanner = "astar"\n[report]\n'
        + PUBLISHED.format(label=label, map=map_name)
    )
    with pytest.raises(SuiteError) as info:
        load_trusted(write_suite(tmp_path, text))
    assert key in str(info.value) and "unknown" in str(info.value)


def test_report_modules_name_no_planner():
    """The report reads planners' declarations from the store: no module of it names one (its
    code's strings, docstrings included, hold no registered planner name)."""
    names = {info.name for info in registry.discover()} | set(VARIANTS)
    pattern = re.compile(r"(?<![\w-])(" + "|".join(map(re.escape, sorted(names))) + r")(?![\w-])")
    found = []
    for module in sorted((REPO / "report").rglob("*.py")):
        for node in ast.walk(ast.parse(module.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                found += [
                    f"{module.relative_to(REPO)}:{node.lineno}: {m}"
                    for m in pattern.findall(node.value)
                ]
    assert not found, found


def _literature_ready() -> None:
    missing = [name for name in VARIANTS if name not in {i.name for i in registry.discover()}]
    if missing:
        pytest.skip(f"the plugins {missing} are not installed (README: the test command)")
    if not CLASSIC.is_file():
        pytest.skip(f"{CLASSIC} (the classic MATLAB map, not shipped: no licence) is absent")


def test_the_literature_suite_reads_every_map_under_both_rules():
    _literature_ready()
    suite = load_suite(LITERATURE, ReadOptions(map_roots=(CLASSIC.parent,)))
    optima = {
        m.name: (m.grid.motion.corner_cutting, m.problems[0].optimal_cost) for m in suite.maps
    }
    assert optima["classic-matlab-20-cut"] == (True, pytest.approx(34.3848, abs=1e-4))
    assert optima["classic-matlab-20"] == (False, pytest.approx(37.8995, abs=1e-4))
    for name, (ours, cutting) in OPTIMA.items():
        assert optima[f"{name}-cut"] == (True, pytest.approx(cutting, abs=1e-4))
        assert optima[name] == (False, pytest.approx(ours, abs=1e-4))
    labels = {p.label for p in suite.planners}
    assert {"aco-classic", "aco-modified", "aco-mmas", "aco-acs", *VARIANTS} <= labels
    budgets = {(p.budget_iterations, p.budget_seconds) for p in suite.planners}
    assert len(budgets) == 1  # one equal time budget
    assert {e["label"] for e in suite.report.published} == {"aco-bend-mmas"}
    with pytest.raises(SuiteError, match="--map-root"):  # outside the suite's folder
        load_suite(LITERATURE)


@pytest.mark.timeout(600)
def test_the_literature_suite_runs_and_its_report_has_the_table(tmp_path):
    """The suite with two seeds: run, reported, its Literature table holds every (map, label)
    with the published figures beside the variant's own."""
    _literature_ready()
    from antbench.benchmarks.running import run_suite
    from antbench.report.build import build_report

    text = LITERATURE.read_text(encoding="utf-8").replace("\nseeds = 20\n", "\nseeds = 2\n")
    assert "\nseeds = 2\n" in text
    suite_file = tmp_path / "literature.toml"
    suite_file.write_text(text, encoding="utf-8")
    db = tmp_path / "lit.db"
    run_suite(suite_file, db, workers=2, map_roots=(CLASSIC.parent,), progress=False, log=None)
    build_report(db, tmp_path / "report", workers=1)
    with open(tmp_path / "report" / "tables" / "literature.csv", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    suite = load_suite(suite_file, ReadOptions(map_roots=(CLASSIC.parent,)))
    expected = {(m.name, p.label) for m in suite.maps for p in suite.planners}
    assert {(r["map"], r["planner_label"]) for r in rows} == expected
    published = {(r["map"], r["planner_label"]): r for r in rows if r["published_length"]}
    assert set(published) == {
        ("literature-winsleo-20-cut", "aco-bend-mmas"),
        ("literature-winsleo-20b-cut", "aco-bend-mmas"),
    }
    assert float(
        published["literature-winsleo-20-cut", "aco-bend-mmas"]["published_gap"]
    ) == pytest.approx(100 * (31.5563 / 30.970562748 - 1), abs=1e-3)
    astar = [r for r in rows if r["planner_label"] == "astar"]
    assert all(float(r["success_rate"]) == 1.0 and float(r["gap_median"]) == 0.0 for r in astar)
    page = (tmp_path / "report" / "report.md").read_text(encoding="utf-8")
    assert "### Literature: per map" in page and "Winsleo/ant_colony_plan" in page
