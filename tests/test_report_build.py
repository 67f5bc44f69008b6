"""`antbench report`: files exist, CSVs have their columns, Markdown and HTML hold together."""

from __future__ import annotations

import csv
import os
import re
from pathlib import Path

import pytest
from report_fixtures import (
    FixtureTrial,
    end_of_run_trace,
    open_map,
    paired_trials,
    wall_map,
    write_store,
)

from antbench.benchmarks.cli import main
from antbench.report import build as report_build
from antbench.report import drawing, views
from antbench.report.build import build_report
from antbench.report.errors import ReportError
from antbench.results.errors import StoreError
from antbench.results.reader import load_results

EXTRA = {"aco-modified[staged=False]": {"params": {"staged": False}, "length": 0.3}}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    trials = paired_trials(
        [wall_map(), open_map()], range(8), length_shift=1.0, candidate_fails=[1],
        extra_labels=EXTRA,
    )  # fmt: skip
    db = write_store(folder / "results.db", trials)
    out = folder / "out"
    assert main(["report", str(db), "-o", str(out), "--formats", "png,svg"]) == 0
    return db, out


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_report_files_exist(built):
    _, out = built
    assert (out / "index.html").is_file() and (out / "report.md").is_file()
    pngs = sorted(p.stem for p in (out / "figures").glob("*.png"))
    svgs = sorted(p.stem for p in (out / "figures").glob("*.svg"))
    assert pngs == svgs  # every figure also as vector graphics
    expected = {"overview", "maps", "map-open-10", "map-wall-12", "convergence-random",
                "convergence-trap", "distributions-random", "distributions-trap",
                "turn-angles", "ablation-aco-modified", "anytime-random",
                "anytime-trap"}  # fmt: skip
    # one problem per family: its family's anytime figure is the problem's and its map is drawn
    # large, so no small multiples (per family, of two problems or more); no budget figure (no
    # sweep), no pheromone (none stored), no frame strip (the fixture stores no colony frames)
    assert set(pngs) == expected
    for name in ("by_family.csv", "by_map.csv", "comparisons.csv"):
        assert (out / "tables" / name).is_file()


def test_summary_csv_columns_and_values(built):
    _, out = built
    rows = read_csv(out / "tables" / "by_family.csv")
    columns = list(rows[0])
    for column in ("family", "planner_label", "planner_name", "trials", "successes",
                   "success_rate", "success_ci_low", "success_ci_high", "length_median",
                   "length_q1", "length_q3", "gap_median", "turns_median",
                   "weighted_turn_cost_median",
                   "runtime_s_median", "iter_best_median"):  # fmt: skip
        assert column in columns
    assert {(r["family"], r["planner_label"]) for r in rows} == {
        (f, label) for f in ("random", "trap")
        for label in ("aco-classic", "aco-modified", "aco-modified[staged=False]")
    }  # fmt: skip
    modified = next(r for r in rows if r["planner_label"] == "aco-modified")
    assert (modified["trials"], modified["successes"]) == ("8", "7")
    assert float(modified["success_rate"]) == pytest.approx(7 / 8)
    assert float(modified["success_ci_low"]) < 7 / 8 < float(modified["success_ci_high"])
    by_map = read_csv(out / "tables" / "by_map.csv")
    assert {r["map"] for r in by_map} == {"open-10", "wall-12"}


def test_comparison_csv_pairs_every_label_with_the_first_stored_label(built):
    """The fixture's suite text lists no planners: the first label stored is the baseline."""
    _, out = built
    rows = read_csv(out / "tables" / "comparisons.csv")
    assert {r["baseline_label"] for r in rows} == {"aco-classic"}
    assert {r["candidate_label"] for r in rows} == {"aco-modified", "aco-modified[staged=False]"}
    assert {r["metric"] for r in rows} == {"success", "length", "turns", "runtime_s"}
    length = [r for r in rows if r["candidate_label"] == "aco-modified"
              and r["metric"] == "length"]  # fmt: skip
    assert all(float(r["difference"]) == pytest.approx(1.0) for r in length)
    # each map's pairs show it; pooled over two problems (the unit) nothing can be significant
    assert [r["verdict"] for r in length if r["map"] != "(all maps)"] == ["WORSE", "WORSE"]
    pooled = next(r for r in length if r["map"] == "(all maps)")
    assert (pooled["verdict"], pooled["detail"]) == ("-", "2 problems")


def test_markdown_references_pngs_that_exist(built):
    _, out = built
    text = (out / "report.md").read_text()
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(images) == len(list((out / "figures").glob("*.png")))
    for ref in images:
        assert ref.endswith(".png") and (out / ref).is_file()
    assert "## Suite" in text and 'name = "fixture"' in text
    assert "## Environment" in text and "fixture-host" in text
    assert r"| Family | Planner | Trials | Success \[95% CI\] | Length, cells |" in text


def test_html_is_self_contained(built):
    _, out = built
    text = (out / "index.html").read_text()
    assert not re.search(r"https?://|//[a-z0-9.-]+\.[a-z]{2,}/", text, re.IGNORECASE)
    sources = re.findall(r'<(?:img|script|link|iframe)[^>]*(?:src|href)="([^"]*)"', text)
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
    assert len(sources) == len(list((out / "figures").glob("*.png")))
    assert "<pre>" in text and "fixture-host" in text  # the suite text and the environment
    assert "Paired comparisons" in text and 'class="worse"' in text


def test_report_of_a_store_with_unfinished_run_says_so(tmp_path):
    db = write_store(tmp_path / "r.db", paired_trials([open_map()], range(3)))
    import sqlite3

    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE suite_runs SET status = 'interrupted', ended_at = NULL")
    written = build_report(db, tmp_path / "out")
    assert "did not finish" in (tmp_path / "out" / "index.html").read_text()
    assert all(p.exists() for p in written)
    # the same store and seed give byte-identical files (seeded bootstrap, fixed SVG ids)
    again = build_report(db, tmp_path / "again")
    assert [p.relative_to(tmp_path / "again") for p in again] == [
        p.relative_to(tmp_path / "out") for p in written
    ]
    for first, second in zip(written, again, strict=True):
        assert first.read_bytes() == second.read_bytes(), first.name


@pytest.mark.parametrize("kind", ["missing", "empty", "v1", "directory"])
def test_bad_stores_are_one_line_errors(tmp_path, capsys, kind):
    db = tmp_path / "x.db"
    if kind == "empty":
        write_store(db, [])
    elif kind == "v1":
        write_store(db, paired_trials([open_map()], range(2)), schema_version="1")
    elif kind == "directory":
        db.mkdir()
    code = main(["report", str(db), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("antbench: error:") and err.count("\n") == 1
    with pytest.raises((ReportError, StoreError)):
        build_report(db, tmp_path / "out2")


SMALL_SUITE = """
name = "report-smoke"
seeds = 2

[[maps]]
preset = "paper-style-20a"

[[planners]]
planner = "astar"

[[planners]]
planner = "aco-classic"
budget = { iterations = 15 }

[[planners]]
planner = "aco-modified"
budget = { iterations = 15 }

[[planners]]
planner = "aco-modified"
label = "aco-modified-unstaged"
params = { staged = false }
budget = { iterations = 15 }
"""


def test_report_and_compare_on_a_real_run(tmp_path, capsys):
    """`antbench run` writes the store; the report and compare read what it really wrote."""
    suite = tmp_path / "small.toml"
    suite.write_text(SMALL_SUITE)
    db = tmp_path / "real.db"
    assert main(["run", str(suite), "-o", str(db), "--workers", "1"]) == 0
    results = load_results(db)
    # 2 seeds x 3 colonies, and A* once: it is deterministic, its one run stands for both seeds
    assert len(results.trials) == 7 and set(results.labels) == {
        "astar", "aco-classic", "aco-modified", "aco-modified-unstaged",
    }  # fmt: skip
    assert all(t.status for t in results.trials)
    out = tmp_path / "out"
    written = build_report(db, out)
    stems = {p.stem for p in written if p.suffix == ".png"}
    assert {
        "map-paper-style-20a",
        "convergence-paper",
        "overview",
        "ablation-aco-modified",
    } <= stems
    assert "success" not in stems  # the overview's left panel: not drawn twice
    assert not any(s.startswith("ablation-") and s != "ablation-aco-modified" for s in stems)
    # the suite's first label is the baseline; the reference of the ablation has the defaults
    comparisons = read_csv(out / "tables" / "comparisons.csv")
    assert {r["baseline_label"] for r in comparisons} == {"astar", "aco-classic"}
    # a standard colony in the suite is also a baseline for every aco-modified label
    extra = {r["candidate_label"] for r in comparisons if r["baseline_label"] == "aco-classic"}
    assert extra == {"aco-modified", "aco-modified-unstaged"}
    # the mechanism diagnostics per family, for the colonies only
    mechanisms = read_csv(out / "tables" / "mechanisms.csv")
    assert {r["planner_label"] for r in mechanisms} == {
        "aco-classic", "aco-modified", "aco-modified-unstaged",
    }  # fmt: skip
    by_label = {r["planner_label"]: r for r in mechanisms}
    assert float(by_label["aco-classic"]["backtracks_median"]) == 0
    assert float(by_label["aco-modified"]["backtracks_median"]) > 0
    assert 0 <= float(by_label["aco-classic"]["death_rate_median"]) <= 1
    report_md = (out / "report.md").read_text()
    assert "Mechanisms" in report_md and "First-iteration death rate" in report_md
    assert "Reference: aco-modified, the label with aco-modified's default parameters" in report_md
    # by iteration: the colonies (one trace row per iteration), not A* (one row at the end)
    from antbench.report.figures.convergence import convergence_figure
    from antbench.report.figures.style import Styles

    by_iter, _ = convergence_figure(results, "paper", Styles(results.labels)).axes
    drawn = {t.get_text().split(" (")[0] for t in by_iter.get_legend().get_texts()}
    assert drawn == {"aco-classic", "aco-modified", "aco-modified-unstaged"}
    astar = [t for t in results.trials if t.planner_label == "astar"]
    assert all(t.success and t.value("gap") == pytest.approx(0.0, abs=1e-9) for t in astar)
    capsys.readouterr()
    code = main(["compare", str(db), "--baseline", "astar", "--candidate", "aco-classic",
                 "--metric", "length"])  # fmt: skip
    assert code in (0, 1)  # two seeds are too few to decide; the command must still run
    assert "(all maps)" not in capsys.readouterr().out  # one map: no pooled row


MY_SUITE = """
name = "fixture"
seeds = 6

[[planners]]
planner = "my-search"

[[planners]]
planner = "my-ants"
label = "my-ants-greedy"
params = { greedy = 0.5 }

[[planners]]
planner = "my-ants"
"""


@pytest.fixture(scope="module")
def my_store(tmp_path_factory):
    """A user's own planners: `my-ants` (a colony-like trace, two labels of different params)
    and `my-search` (one trace row at the end, as A* records). Stored order: my-ants first."""
    trials = []
    for m in (wall_map(), open_map()):
        for seed in range(6):
            common = dict(map=m, seed=seed, planner_name="my-ants")
            trials.append(FixtureTrial(label="my-ants", length=m.optimal_cost * 1.1, **common))
            trials.append(
                FixtureTrial(
                    label="my-ants-greedy",
                    params={"greedy": 0.5},
                    length=m.optimal_cost * 1.1 + 0.7,
                    **common,
                )
            )
            trials.append(
                FixtureTrial(
                    map=m, seed=seed, label="my-search", length=m.optimal_cost,
                    trace=end_of_run_trace(m.optimal_cost),
                )
            )  # fmt: skip
    folder = tmp_path_factory.mktemp("mine")
    order = ("my-search", "my-ants-greedy", "my-ants")  # MY_SUITE's, as the writer stores it
    return write_store(folder / "mine.db", trials, suite_text=MY_SUITE, label_order=order)


def test_a_users_own_ant_planner_gets_convergence_by_iteration_and_ablation(my_store, tmp_path):
    out = tmp_path / "out"
    assert main(["report", str(my_store), "-o", str(out)]) == 0
    stems = {p.stem for p in (out / "figures").glob("*.png")}
    assert {"convergence-trap", "convergence-random", "ablation-my-ants"} <= stems
    assert not any(s.startswith("ablation-my-search") for s in stems)
    from antbench.report.figures.convergence import convergence_figure
    from antbench.report.figures.style import Styles

    results = load_results(my_store)
    by_iter, by_time = convergence_figure(results, "trap", Styles(results.labels)).axes
    legend = [t.get_text().split(" (")[0] for t in by_iter.get_legend().get_texts()]
    assert legend == ["my-ants", "my-ants-greedy"]
    assert len(by_time.get_lines()) == 3
    text = (out / "report.md").read_text()
    # the reference is the label with the defaults, though the suite lists it last
    assert "Ablation of my-ants" in text
    assert "Reference: my-ants, the label with my-ants's default parameters" in text
    # the default baseline is the suite's first label (not the first stored, not alphabetical)
    rows = read_csv(out / "tables" / "comparisons.csv")
    assert {r["baseline_label"] for r in rows} == {"my-search"}
    assert {r["candidate_label"] for r in rows} == {"my-ants", "my-ants-greedy"}
    assert "against the baseline **my-search**" in text


def test_baseline_option_picks_the_paired_tables_baseline(my_store, tmp_path):
    out = tmp_path / "out"
    assert main(["report", str(my_store), "-o", str(out), "--baseline", "my-ants"]) == 0
    rows = read_csv(out / "tables" / "comparisons.csv")
    assert {r["baseline_label"] for r in rows} == {"my-ants"}
    assert {r["candidate_label"] for r in rows} == {"my-ants-greedy", "my-search"}
    pooled = next(r for r in rows if r["candidate_label"] == "my-ants-greedy"
                  and r["metric"] == "length" and r["map"] == "(all maps)")  # fmt: skip
    assert float(pooled["difference"]) == pytest.approx(0.7)
    # the ablation's reference does not follow --baseline: it is the planner's defaults label
    assert "Reference: my-ants, the label" in (out / "report.md").read_text()


def test_unknown_baseline_is_a_one_line_error_before_anything_is_written(
    my_store, tmp_path, capsys
):
    out = tmp_path / "out"
    code = main(["report", str(my_store), "-o", str(out), "--baseline", "my-antz"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith(
        f"antbench: error: {my_store}: --baseline: unknown planner label 'my-antz'"
    )
    assert "did you mean 'my-ants'?" in err
    assert "(planner labels: my-search, my-ants-greedy, my-ants)" in err
    assert not out.exists()


def test_report_md_renders_as_markdown_without_raw_html(built):
    """What a Markdown viewer (CommonMark with GitHub's tables) makes of report.md: headings,
    tables and images, and not one raw HTML block or tag."""
    from markdown_it import MarkdownIt

    _, out = built
    text = (out / "report.md").read_text()
    tokens = MarkdownIt("commonmark").enable("table").parse(text)

    def walk(items):
        for token in items:
            yield token
            yield from walk(token.children or [])

    kinds = [t.type for t in walk(tokens)]
    assert "html_block" not in kinds and "html_inline" not in kinds
    assert kinds.count("table_open") >= 4  # by family, by map, the comparisons
    headings = [tokens[i + 1].content for i, t in enumerate(tokens) if t.type == "heading_open"]
    assert headings[:3] == ["antbench report: fixture", "Summary", "Tables"]
    images = [t.attrs["src"] for t in walk(tokens) if t.type == "image"]
    assert images and all((out / src).is_file() for src in images)
    # every link to evidence points at a heading of the page (GitHub's anchor rule)
    anchors = {views.anchor(h) for h in headings}
    links = [t.attrs["href"] for t in walk(tokens) if t.type == "link_open"]
    assert links and all(href.lstrip("#") in anchors for href in links if href.startswith("#"))


def test_markdown_shows_labels_as_text(tmp_path):
    """A label is text in report.md, as in index.html: no emphasis, link, image, HTML or cell
    break can come out of it."""
    evil = "x*bold* [link](http://e) <img src=y onerror=alert(1)> a|b `code`"
    trials = paired_trials([open_map()], range(6), candidate=evil)
    db = write_store(tmp_path / "results.db", trials)
    build_report(db, tmp_path / "out")
    text = (tmp_path / "out" / "report.md").read_text()
    escaped = r"x\*bold\* \[link\](http://e) \<img src=y onerror=alert(1)\> a\|b \`code\`"
    assert escaped in text
    for raw in ("*bold*", "[link](", "<img", "a|b", "`code`"):
        assert raw not in text.replace(escaped, ""), raw


@pytest.mark.parametrize("workers", [2, 3])
def test_figures_drawn_in_workers_are_the_files_drawn_serially(built, tmp_path, workers):
    """The worker processes (and this one drawing what they have not begun) change nothing a
    reader sees: the same files, byte for byte, and the same page (so the figures in the same
    order); each figure is drawn once, by one process."""
    db, _ = built
    serial, pooled = tmp_path / "serial", tmp_path / "pooled"
    build_report(db, serial, workers=1)
    log = tmp_path / "drawn.log"
    real = drawing.draw_one

    def logged(job, folder, formats):
        with log.open("a") as f:  # one short line per write: appends do not interleave
            f.write(f"{os.getpid()} {job[0]}\n")
        return real(job, folder, formats)

    with pytest.MonkeyPatch.context() as patch:  # the forked workers inherit it
        patch.setattr(drawing, "draw_one", logged)
        build_report(db, pooled, workers=workers)
    stems = [line.split()[1] for line in log.read_text().splitlines()]
    assert sorted(stems) == sorted(set(stems)) and stems
    assert {p.stem for p in (pooled / "figures").glob("*.png")} <= set(stems)
    files = sorted(p.relative_to(serial) for p in serial.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(pooled) for p in pooled.rglob("*") if p.is_file())
    assert any(f.suffix == ".png" for f in files)
    for name in files:
        assert (serial / name).read_bytes() == (pooled / name).read_bytes(), name


def test_a_store_where_no_run_found_a_path_still_reports(tmp_path):
    """Every trial failed (a wall cuts the start off the goal): the report is written, the
    verdict table says no trial succeeded, the time axes of the convergence figure (log scale over
    no drawable point) do not fail the build."""
    from antbench.benchmarks.cli import main

    suite = tmp_path / "walled.toml"
    suite.write_text(
        'name = "walled"\nseeds = 3\n[[maps]]\nname = "walled"\n'
        'grid = ["..#..", "..#..", "..#.."]\nstart = [0, 0]\ngoal = [0, 4]\n'
        '[[planners]]\nplanner = "aco-classic"\n'
    )
    db, out = tmp_path / "r.db", tmp_path / "out"
    assert main(["run", str(suite), "-o", str(db), "--workers", "1"]) == 0
    assert main(["report", str(db), "-o", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert "3 trials of 1 planner label on 1 map (1 problem)" in text
    assert r"| inline | aco-classic | 3 | 0% \[0, 56\] | – | – |" in text
    assert (out / "figures" / "convergence-inline.png").stat().st_size > 0


def test_maps_whose_names_look_alike_get_a_figure_each(tmp_path, monkeypatch):
    """Maps named `w/1` and `w-1` shared one figure file, so one section showed the other map
    (issue 25, case 6); and on a case-insensitive file system so would `W-1` and `w-1`."""
    names = ["w/1", "w-1", "W-1", "w-1-" + "0" * 16]
    maps = [wall_map(name=name, size=12 + i) for i, name in enumerate(names)]
    db = write_store(tmp_path / "r.db", paired_trials(maps, range(3)))
    out = tmp_path / "out"
    # one family: every map drawn large (by default one per family is, the others in the
    # family's small multiples), so that each map's own file is checked
    monkeypatch.setattr(report_build, "LARGE_MAPS_PER_FAMILY", len(names))
    build_report(db, out)
    figures = sorted(p.name for p in (out / "figures").glob("map-*.png"))
    assert len(figures) == len(names), figures
    assert len({name.lower() for name in figures}) == len(names)
    assert "map-w-1.png" in figures  # a name that is a safe stem is its own
    markdown = (out / "report.md").read_text()
    linked = r"Representative paths on ([^\]\n]+?)\]\((figures/map-[^)]+\.png)\)"
    shown = re.findall(linked, markdown)
    assert len({figure for _, figure in shown}) == len(names), shown
