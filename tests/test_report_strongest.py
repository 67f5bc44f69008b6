"""The strongest standard colony per map family (antbench.report.strongest): on a hand-made store
where each family's strongest colony is known by construction the report names it, by the rule
(success, then median gap, then runtime), never a mechanism probe or another planner family; the
sentences agree with the section's tables (tests/summary_check.py); no section without a standard
colony and a candidate; and a plugin colony of standing "standard", run through the harness, is a
candidate too."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import pytest
from report_fixtures import FixtureTrial, open_map, paired_trials, wall_map, write_store
from summary_check import check_summary

from antbench.benchmarks import run_suite
from antbench.benchmarks.suite import ReadOptions, parse_suite
from antbench.report.build import build_report
from antbench.report.strongest import ANCHOR, TITLE

PLUGINS = Path(__file__).resolve().parent / "plugins"
PROBE = "aco-classic + turning operator"
ACS_BACK = "aco-acs stepping back"
# per family: each label's (seeds it fails of 10, gap to the optimum, runtime in s)
TRAP = {
    "aco-modified": (0, 0.05, 0.030),
    "aco-classic": (3, 0.10, 0.010),
    "aco-mmas": (1, 0.03, 0.020),
    ACS_BACK: (0, 0.08, 0.020),
    PROBE: (0, 0.01, 0.010),  # would win, but is a mechanism added to Ant System
    "astar": (0, 0.00, 0.001),  # would win, but is no colony
}
RANDOM = {  # all succeed: the lowest median gap wins
    "aco-modified": (0, 0.04, 0.030),
    "aco-classic": (0, 0.09, 0.010),
    "aco-mmas": (0, 0.02, 0.020),
    ACS_BACK: (0, 0.06, 0.020),
    PROBE: (0, 0.01, 0.010),
    "astar": (0, 0.00, 0.001),
}
PAPER = {  # MAX-MIN and ACS tie on success and gap: the faster wins
    "aco-modified": (0, 0.04, 0.030),
    "aco-classic": (0, 0.09, 0.010),
    "aco-mmas": (0, 0.03, 0.025),
    ACS_BACK: (0, 0.03, 0.015),
    PROBE: (0, 0.01, 0.010),
    "astar": (0, 0.00, 0.001),
}
PLANNER = {ACS_BACK: "aco-acs", PROBE: "aco-classic"}
PARAMS = {ACS_BACK: {"dead_end": "backtrack"}, PROBE: {"turning_operator": [1, 0.9, 0.7, 0.5, 0.1]}}
ATTRIBUTION = {
    "attribution": {
        "labels": [{"label": PROBE, "base": "aco-classic", "adds": "turning operator"}],
    }
}


def _family_trials(maps, spec, seeds: int = 10) -> list[FixtureTrial]:
    out = []
    for m in maps:
        for seed in range(seeds):
            wiggle = 0.002 * ((seed * 7 + len(m.name)) % 5)  # no two seeds alike
            for label, (fails, gap, runtime) in spec.items():
                out.append(
                    FixtureTrial(
                        map=m, label=label, seed=seed, success=seed >= fails,
                        length=m.optimal_cost * (1 + gap + wiggle), wall_s=runtime + wiggle / 10,
                        planner_name=PLANNER.get(label, label), params=PARAMS.get(label, {}),
                    )
                )  # fmt: skip
    return out


def _known_trials() -> list[FixtureTrial]:
    trap = [wall_map(f"wall-{size}", "trap", size) for size in range(10, 22, 2)]  # 6 problems
    random = [open_map(f"open-{size}", "random", size) for size in (10, 12, 14)]  # 3 problems
    paper = [open_map(f"paper-{size}", "paper", size) for size in (16, 18)]
    return (
        _family_trials(trap, TRAP) + _family_trials(random, RANDOM) + _family_trials(paper, PAPER)
    )


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def known(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("strongest")
    order = ["astar", "aco-classic", "aco-modified", "aco-mmas", ACS_BACK, PROBE]
    db = write_store(folder / "r.db", _known_trials(), report=ATTRIBUTION, label_order=order)
    out = folder / "out"
    build_report(db, out, workers=1)
    return db, out


def test_the_report_names_each_familys_strongest_standard_colony(known):
    _, out = known
    rows = _csv(out / "tables" / "strongest.csv")
    named = {r["family"]: r["label"] for r in rows if r["strongest"] == "True"}
    assert named == {"trap": ACS_BACK, "random": "aco-mmas", "paper": ACS_BACK}
    # the candidates: the reference and standard colonies, with any dead-end handling; never the
    # mechanism probe nor A*, though either is shorter
    for family in named:
        ranked = [r["label"] for r in rows if r["family"] == family]
        assert sorted(ranked) == sorted(["aco-classic", "aco-mmas", ACS_BACK]), family
    trap = {r["label"]: r for r in rows if r["family"] == "trap"}
    assert float(trap["aco-classic"]["success"]) == pytest.approx(0.7)
    assert [trap[label]["rank"] for label in (ACS_BACK, "aco-mmas", "aco-classic")] == [
        "1", "2", "3",
    ]  # fmt: skip
    assert trap[ACS_BACK]["settings"] == "dead_end = backtrack"
    assert trap["aco-mmas"]["settings"] == "its planner's defaults"


def test_the_sentences_direction_and_n_match_the_section_tables(known):
    db, out = known
    checked = check_summary(out, db)
    assert sorted(checked.strongest) == sorted(
        [("trap", ACS_BACK), ("random", "aco-mmas"), ("paper", ACS_BACK)]
    )
    said = {
        (family, metric): (direction, n)
        for family, metric, direction, n in checked.strongest_clauses
    }
    # every headline metric of each family's test is said
    assert {metric for _, metric in said} == {"success", "length", "turns", "runtime_s"}
    # trap: the modified colony is shorter than ACS stepping back on every seed of 6 maps
    assert said[("trap", "length")] == ("better", "6")
    assert said[("random", "length")] == ("too few problems to test", "3")
    assert said[("paper", "success")] == ("too few problems to test", "2")
    text = (out / "report.md").read_text(encoding="utf-8")
    line = next(row for row in text.splitlines() if "on trap maps, aco-acs stepping back" in row)
    assert "length better over 6 problems" in line
    # random: longer than MAX-MIN on every seed, but 3 problems cannot decide
    line = next(row for row in text.splitlines() if "on random maps, aco-mmas" in row)
    assert "too few problems to test over 3 problems (its p cannot fall below 0.25)" in line
    assert "length worse on 3 of 3 maps" in line
    assert "the winner's curse" in line


def test_the_section_shows_in_html_and_markdown_with_the_rule(known):
    _, out = known
    text = (out / "report.md").read_text(encoding="utf-8")
    assert f"### {TITLE}" in text or f"## {TITLE}" in text
    assert "the highest success rate" in text and "then by the lower median runtime" in text
    html = (out / "index.html").read_text(encoding="utf-8")
    assert f'id="{ANCHOR}"' in html and "dead_end = backtrack" in html


def test_no_section_without_a_standard_colony(tmp_path):
    trials = paired_trials(
        [wall_map("trap-a", size=12)], range(10), baseline="astar", candidate="aco-modified"
    )
    db = write_store(tmp_path / "r.db", trials)
    out = tmp_path / "out"
    build_report(db, out, workers=1)
    assert not (out / "tables" / "strongest.csv").exists()
    assert TITLE not in (out / "report.md").read_text(encoding="utf-8")
    assert TITLE not in (out / "index.html").read_text(encoding="utf-8")


def test_no_section_without_the_candidate(tmp_path):
    trials = paired_trials(
        [wall_map("trap-a", size=12)], range(10), baseline="aco-classic", candidate="aco-mmas"
    )
    for trial in trials:
        trial.planner_name = trial.label
    db = write_store(tmp_path / "r.db", trials)
    out = tmp_path / "out"
    build_report(db, out, workers=1)
    assert not (out / "tables" / "strongest.csv").exists()
    assert TITLE not in (out / "report.md").read_text(encoding="utf-8")


PLUGIN_SUITE = """
name = "strongest-plugin"
seeds = 4

[budget]
iterations = 20

[motion]
connectivity = 8
corner_cutting = false

[[maps]]
preset = "paper-style-20a"

[[maps]]
preset = "trap-20"

[[planners]]
planner = "aco-classic"

[[planners]]
planner = "aco-modified"

[[planners]]
planner = "standard_colony:SteppingMaxMin"
label = "plugin max-min"
"""


def test_a_plugin_colony_of_standing_standard_is_a_candidate(tmp_path, monkeypatch):
    """Run through the harness: the plugin's declared family and standing, stored with the run,
    make it one of the colonies the strongest is chosen from (it steps back, so it solves every
    run where dying Ant System may not)."""
    monkeypatch.syspath_prepend(str(PLUGINS))
    monkeypatch.setenv("PYTHONPATH", str(PLUGINS))
    sys.modules.pop("standard_colony", None)
    suite = parse_suite(PLUGIN_SUITE, options=ReadOptions(allow_module_targets=True))
    db = tmp_path / "r.db"
    run_suite(suite, db, workers=1, progress=False, log=None, allow_module_targets=True)
    out = tmp_path / "out"
    build_report(db, out, workers=1)
    rows = _csv(out / "tables" / "strongest.csv")
    assert {r["family"] for r in rows} == {"paper", "trap"}
    for family in ("paper", "trap"):
        ranked = {r["label"] for r in rows if r["family"] == family}
        assert ranked == {"aco-classic", "plugin max-min"}, family
    checked = check_summary(out, db)
    assert len(checked.strongest) == 2
