"""A report of many problems stays bounded: per-problem figures per family up to a limit, chosen
where the planners differ, figures linked beside the page once too many to embed, and `compare`
listing every map only when asked."""

from __future__ import annotations

import re
from dataclasses import replace

import pytest
from report_fixtures import open_map, paired_trials, wall_map, write_store

from antbench.benchmarks.cli import main
from antbench.report import build as report_build
from antbench.report import html as report_html
from antbench.report.bounded import MAX_PROBLEM_FIGURES, choose_problems
from antbench.report.build import build_report
from antbench.results.reader import load_results


def many_maps(randoms: int = 20, traps: int = 12) -> list:
    return [open_map(f"open-{i:02d}", "random") for i in range(randoms)] + [
        wall_map(f"wall-{i:02d}", "trap") for i in range(traps)
    ]


@pytest.fixture(scope="module")
def large_store(tmp_path_factory):
    """32 maps of two families; the candidate fails on seed 1 of three trap maps (where the
    planners differ most) and nowhere else."""
    folder = tmp_path_factory.mktemp("large")
    trials = paired_trials(many_maps(), range(3))
    failing = {"wall-03", "wall-07", "wall-10"}
    trials = [
        replace(t, success=False)
        if t.label == "aco-modified" and t.seed == 1 and t.map.name in failing
        else t
        for t in trials
    ]
    return write_store(folder / "results.db", trials)


def test_a_small_store_draws_every_problem(tmp_path):
    db = write_store(tmp_path / "r.db", paired_trials([wall_map(), open_map()], range(3)))
    choice = choose_problems(load_results(db))
    assert not choice.bounded and len(choice.problems) == choice.total == 2
    assert choice.note() == ""


def test_a_large_store_draws_a_share_per_family_where_the_planners_differ(large_store):
    results = load_results(large_store)
    choice = choose_problems(results, limit=8)
    assert choice.bounded and choice.total == 32 and len(choice.problems) == 8
    names = [results.problems[k].name for k in choice.problems]
    families = [results.maps[results.problems[k].map_key].family for k in choice.problems]
    assert families == ["random"] * 4 + ["trap"] * 4  # an equal share, in page order
    # the three trap maps where the candidate failed come first among the traps
    assert {"wall-03", "wall-07", "wall-10"} <= set(names)
    assert "of the store's 32 problems" in choice.note()
    assert choice == choose_problems(results, limit=8)  # the same store, the same choice


def test_the_report_of_a_large_store_has_bounded_per_problem_figures(large_store, tmp_path):
    out = tmp_path / "report"
    build_report(large_store, out)
    figures = {p.stem for p in (out / "figures").glob("*.png")}
    # the chosen problems as small multiples, one figure per family (anytime panels, maps with
    # their paths), and one map per family drawn large
    assert {s for s in figures if s.startswith(("map-", "anytime-problem", "paths-"))} == {
        "map-open-00", "map-wall-03", "anytime-problems-random", "anytime-problems-trap",
        "paths-random", "paths-trap",
    }  # fmt: skip
    page = (out / "index.html").read_text()
    assert page.count("data:image/png;base64,") == len(figures)  # few enough: embedded
    assert "drawn one by one: per map family" in page
    assert f"One of the {MAX_PROBLEM_FIGURES} of the store" in page  # the small multiples'
    assert "One of the 2 of the store" in page  # the maps drawn large
    markdown = (out / "report.md").read_text()
    assert markdown.count("](figures/map-") == 2
    # every problem is still in the per-map table
    by_map = (out / "tables" / "by_map.csv").read_text().splitlines()
    assert len(by_map) == 1 + 32 * 2


def test_figures_past_the_inline_limit_are_linked_files(large_store, tmp_path, monkeypatch):
    monkeypatch.setattr(report_html, "INLINE_BYTES", 1000)
    out = tmp_path / "report"
    build_report(large_store, out)
    page = (out / "index.html").read_text()
    assert "data:image/png" not in page
    sources = re.findall(r'<img src="([^"]+)" loading="lazy"', page)
    assert len(sources) == len(list((out / "figures").glob("*.png")))
    assert all((out / source).is_file() and source.startswith("figures/") for source in sources)
    assert "keep the folder with the page" in page


def test_a_long_table_is_paged_by_the_page_script(large_store, tmp_path):
    out = tmp_path / "report"
    build_report(large_store, out)
    page = (out / "index.html").read_text()
    assert "var size = rows.length > 50 ? 50 : 0" in page  # the script, with its page size


def test_compare_lists_every_map_only_on_request(large_store, capsys):
    assert main(["compare", str(large_store), "--metric", "success"]) == 0
    pooled = capsys.readouterr().out
    assert "(all maps, 32 problems)" in pooled
    assert "open-05" not in pooled  # a map without a verdict is counted, not listed
    assert "random: 20 maps: no map differs significantly" in pooled
    assert "trap: 12 maps: no map differs significantly" in pooled
    assert "(32 maps without a significant difference not listed: --per-map" in pooled
    assert main(["compare", str(large_store), "--metric", "success", "--per-map"]) == 0
    every = capsys.readouterr().out
    assert all(f"open-{i:02d}" in every for i in range(20))
    assert all(f"wall-{i:02d}" in every for i in range(12))
    assert "not listed" not in every


def test_a_partial_run_draws_only_the_maps_it_has_trials_on(tmp_path, monkeypatch):
    """A store holds its suite's maps from the start; a run with `--only` (or an interrupted one)
    has trials on a few: the maps figure shows those, not every map of the suite (which made a
    440-map figure of 1725x33000 pixels for the 10,000-trial suite's first 300 trials)."""
    suite = tmp_path / "many.toml"
    suite.write_text(
        'name = "many"\nseeds = 1\n[budget]\nseconds = 5.0\n'
        '[[maps]]\ngenerator = "random"\nheight = 10\nwidth = 10\n'
        "seeds = [1, 2, 3, 4, 5, 6, 7, 8]\n"
        '[[planners]]\nplanner = "astar"\n'
    )
    db = tmp_path / "many.db"
    assert main(["run", str(suite), "-o", str(db), "--only", "*s3*", "--workers", "1"]) == 0
    results = load_results(db)
    assert len(results.maps) == 8 and len(results.trials_by_map) == 1
    drawn: list[set[str]] = []
    real = report_build.gallery_figure

    def recording(results, keys=None):
        drawn.append(set(keys))
        return real(results, keys)

    monkeypatch.setattr(report_build, "gallery_figure", recording)
    build_report(db, tmp_path / "report", workers=1)
    assert drawn == [set(results.trials_by_map)]
