"""`antbench report` options: --planners, --maps, --formats; the files it owns; the progress bar;
the colours per planner name."""

from __future__ import annotations

import contextlib
import io
import json
import re

import pytest
from matplotlib.colors import to_rgba
from report_fixtures import open_map, paired_trials, wall_map, write_store

from antbench.benchmarks.cli import main
from antbench.report.build import build_report
from antbench.report.figures.style import COLOURS, PALETTE, Styles
from antbench.report.owned import MANIFEST
from antbench.report.progress import Steps
from antbench.results.reader import load_results

EXTRA = {"aco-modified[staged=False]": {"params": {"staged": False}, "length": 0.3}}


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    trials = paired_trials([wall_map(), open_map()], range(6), length_shift=1.0, extra_labels=EXTRA)
    return write_store(tmp_path_factory.mktemp("options") / "r.db", trials)


def stems(folder, suffix=".png"):
    return {p.stem for p in (folder / "figures").glob(f"*{suffix}")}


def test_planners_and_maps_report_part_of_the_store(store, tmp_path):
    out = tmp_path / "out"
    code = main(["report", str(store), "-o", str(out), "--planners", "aco-classic,aco-modified",
                 "--maps", "wall-*"])  # fmt: skip
    assert code == 0
    results_md = (out / "report.md").read_text()
    assert "trials of 2 planner labels on 1 map (1 problem)" in results_md
    assert "map-wall-12" in stems(out) and "map-open-10" not in stems(out)
    assert "ablation-aco-modified" not in stems(out)  # one label of the planner is left
    rows = (out / "tables" / "by_map.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 and all("wall-12" in r for r in rows[1:])
    # a family name selects its maps
    assert main(["report", str(store), "-o", str(tmp_path / "f"), "--maps", "random"]) == 0
    assert {s for s in stems(tmp_path / "f") if s.startswith("map-")} == {"map-open-10"}


@pytest.mark.parametrize(
    "option, value, expected",
    [
        ("--planners", "aco-clasic", "--planners: unknown planner label 'aco-clasic'; "
                                     "did you mean 'aco-classic'?"),
        ("--maps", "wal-12", "--maps: map 'wal-12' matches nothing; did you mean 'wall-12'?"),
        ("--formats", "png,jpg", "--formats: 'jpg' is not a figure format (choose from png, "
                                 "svg, pdf)"),
    ],
)  # fmt: skip
def test_bad_options_are_one_line_errors_before_anything_is_written(
    store, tmp_path, capsys, option, value, expected
):
    out = tmp_path / "out"
    assert main(["report", str(store), "-o", str(out), option, value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err, err
    assert not out.exists()


def test_formats_writes_only_the_formats_asked_for(store, tmp_path):
    out = tmp_path / "out"
    build_report(store, out, formats="svg,pdf")
    assert stems(out, ".png") == stems(out, ".svg") == stems(out, ".pdf")
    assert stems(out, ".pdf")
    assert (out / "figures" / "overview.pdf").read_bytes()[:5] == b"%PDF-"
    plain = tmp_path / "plain"
    build_report(store, plain)
    assert stems(plain) and not stems(plain, ".svg") and not stems(plain, ".pdf")


def test_report_removes_only_the_figures_it_wrote_before(store, tmp_path):
    out = tmp_path / "out"
    build_report(store, out, formats="png,svg")
    listed = json.loads((out / MANIFEST).read_text())["files"]
    assert "figures/map-open-10.png" in listed and "tables/by_family.csv" in listed
    mine = out / "figures" / "my-notes.png"
    mine.write_bytes(b"not the report's")
    (out / "keep.txt").write_text("mine")
    build_report(store, out, maps=["wall-12"])  # the open map left the report, SVG too
    assert "map-open-10" not in stems(out) and not stems(out, ".svg")
    assert mine.read_bytes() == b"not the report's" and (out / "keep.txt").read_text() == "mine"
    assert "figures/map-open-10.png" not in json.loads((out / MANIFEST).read_text())["files"]


def test_a_folder_without_the_list_loses_nothing(store, tmp_path):
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    stale = out / "figures" / "map-gone.png"
    stale.write_bytes(b"x")
    build_report(store, out)
    assert stale.exists()


def test_a_list_naming_files_outside_figures_and_tables_is_not_followed(store, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    outside = tmp_path / "precious.txt"
    outside.write_text("keep")
    (out / "notes.md").write_text("keep")
    (out / MANIFEST).write_text(json.dumps({"files": ["../precious.txt", "notes.md",
                                                      "figures/../../precious.txt"]}))  # fmt: skip
    build_report(store, out)
    assert outside.read_text() == "keep" and (out / "notes.md").read_text() == "keep"


def test_progress_bar_only_on_a_terminal(store, tmp_path):
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    shown = Terminal()
    bar = Steps(0, "report", stream=shown)
    build_report(store, tmp_path / "a", progress=bar)
    bar.close()
    assert bar.done == bar.total > 5  # every step announced was done
    assert f"report:   0%|          | 0/{bar.total}" in shown.getvalue()
    piped = io.StringIO()
    quiet = Steps(0, "report", stream=piped)
    build_report(store, tmp_path / "b", progress=quiet)
    quiet.close()
    assert piped.getvalue() == "" and quiet.done == bar.done


DEFAULT = ["astar", "aco-classic", "aco-modified", "rrtstar"]
STANDING = {"aco-classic": "reference", "aco-modified": "candidate"}


def test_colours_follow_the_planner_name_whatever_else_is_in_the_report():
    alone = Styles(["rrtstar"])
    crowd = Styles(DEFAULT, None, STANDING)
    assert alone.colour("rrtstar") == crowd.colour("rrtstar")
    assert Styles(["aco-modified"], None, STANDING).colour("aco-modified") == crowd.colour(
        "aco-modified"
    )
    # the declared candidate and reference keep the first two colours; the others a hash slot
    assert crowd.colour("aco-modified") == COLOURS[0] and crowd.colour("aco-classic") == COLOURS[1]
    assert len({crowd.colour(label) for label in DEFAULT}) == 4
    # names of no standing: a stable colour whatever the order, distinct from each other
    plugins = Styles(["my-ants", "my-search", "my-rrt"])
    again = Styles(["my-search", "my-rrt", "my-ants"])
    shown = [plugins.colour(n) for n in ["my-ants", "my-search", "my-rrt"]]
    assert shown == [again.colour(n) for n in ["my-ants", "my-search", "my-rrt"]]
    assert len(set(shown)) == 3 and set(shown) <= set(PALETTE)


def _hue(colour: str) -> float:
    import colorsys

    from matplotlib.colors import to_rgb

    return colorsys.rgb_to_hls(*to_rgb(colour))[0]


def test_one_planners_labels_are_shades_of_its_hue_with_their_own_line_styles():
    """A sweep reads as one planner: its labels share the planner's hue, lighter and lighter in
    the suite's order (the first label the planner's own colour), and differ in line style."""
    labels = ["modified", *(f"modified-no-{k}" for k in "abcde"), "classic"]
    names = {label: "aco-modified" for label in labels} | {"classic": "aco-classic"}
    standing = {label: "candidate" for label in labels} | {"classic": "reference"}
    styles = Styles(labels, names, standing)
    sweep = [styles.colour(label) for label in labels[:-1]]
    assert len(set(sweep)) == len(sweep)  # each label its own shade
    assert sweep[0] == COLOURS[0] and styles.colour("classic") == COLOURS[1]
    assert all(abs(_hue(c) - _hue(COLOURS[0])) < 0.02 for c in sweep)  # one hue
    lightness = [sum(to_rgba(c)[:3]) for c in sweep]
    assert lightness == sorted(lightness)  # a ramp in the suite's order
    lines = [styles.line(label)["linestyle"] for label in labels[:4]]
    assert lines == ["-", "--", "-.", ":"]
    assert len({styles.marker(label) for label in labels[:-1]}) == 1  # the planner's marker
    # the palette has room for 15 planner names; past it colours repeat
    many = [f"p{i}" for i in range(len(PALETTE) + 3)]
    crowd = Styles(many)
    assert len({crowd.colour(label) for label in many}) == len(PALETTE)


@pytest.mark.parametrize("colour", COLOURS)
def test_every_shade_shows_on_white(colour):
    """The lightest shade of a sweep of ten still differs from the page (a light hue darkens)."""
    from antbench.report.figures.style import shades

    ramp = shades(colour, 10)
    assert ramp[0] == colour and len(set(ramp)) == 10
    assert all(min(to_rgba(c)[:3]) < 0.7 for c in ramp), ramp


def test_report_figures_use_the_planner_names_colour(store, tmp_path):
    results = load_results(store)
    from antbench.report.figures.turns import turn_histogram_figure
    from antbench.report.roles import report_roles

    roles = report_roles(results)
    styles = Styles(roles.order, results.planner_names(), roles.standing)
    figure = turn_histogram_figure(results, styles)
    bars = {c.get_label().split(" (")[0]: c.patches[0].get_facecolor()
            for c in figure.axes[0].containers}  # fmt: skip
    assert bars["aco-classic"] == to_rgba(COLOURS[1])  # declared "reference"
    assert bars["aco-modified"] == to_rgba(COLOURS[0])  # declared "candidate"
    # another label of the candidate: a shade of its hue, not another planner's colour
    other = bars["aco-modified[staged=False]"]
    assert other != bars["aco-modified"] and abs(_hue(other[:3]) - _hue(COLOURS[0])) < 0.02


def test_compare_reports_each_metric_done_to_its_progress_bar(store, monkeypatch, capsys):
    from antbench.report.compare import compare_labels, parse_metrics

    results = load_results(store)
    seen: list[str] = []
    metrics = parse_metrics("success,length", results.metrics)
    compare_labels(results, "aco-classic", "aco-modified", metrics, progress=seen.append)
    assert seen == ["success", "length"]
    # the command's bar: drawn on a terminal only, all steps done
    bars: list[Steps] = []

    class Recorded(Steps):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            bars.append(self)

    monkeypatch.setattr("antbench.report.progress.Steps", Recorded)
    assert main(["compare", str(store), "--metric", "success,length,turns"]) in (0, 1)
    assert capsys.readouterr().err == ""  # not a terminal: nothing drawn
    assert bars[0].done == bars[0].total == 3


def test_a_generated_map_name_with_brackets_selects_itself(tmp_path):
    """Generated names hold brackets (`comb-trap-30x30[teeth=8]-s1`): given in full, a name
    selects its map in `report --maps` and `show --list --map` (a shell pattern alone would read
    `[teeth=8]` as a character class and match nothing); patterns still work beside it."""
    bracketed = "comb-trap-12x12[teeth=3]-s1"
    trials = paired_trials([wall_map(bracketed), open_map()], range(3), length_shift=1.0)
    db = write_store(tmp_path / "r.db", trials)
    out = tmp_path / "out"
    assert main(["report", str(db), "-o", str(out), "--maps", bracketed]) == 0
    # its figure: the name's safe stem and a hash of the name (report.figures.style.slug)
    (figure,) = (s for s in stems(out) if s.startswith("map-"))
    assert re.fullmatch(r"map-comb-trap-12x12-teeth-3-s1-[0-9a-f]{16}", figure)
    listed = io.StringIO()
    with contextlib.redirect_stdout(listed):
        assert main(["show", str(db), "--list", "--map", bracketed]) == 0
    *rows, count = listed.getvalue().splitlines()[1:]
    assert rows and all(bracketed in row for row in rows)
    assert count == f"{len(rows)} trial(s)"
    assert main(["report", str(db), "-o", str(tmp_path / "p"), "--maps", "comb-trap-*"]) == 0
