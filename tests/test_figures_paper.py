"""Figures fit for a paper: legends and titles inside the figure, one iteration unit per axis,
the pheromone on a scale fitted to its own field with the path outlined, a note when the anytime
curves run over a growing set of trials. Checked on the drawn figure's geometry and artists."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.patheffects import withStroke
from report_fixtures import (
    DEFAULT_LIKE_SUITE,
    FixtureMap,
    FixtureTrial,
    default_like_trials,
    paired_trials,
    wall_map,
    write_store,
)

from antbench.maps.grid import GridMap
from antbench.report.figures.anytime import anytime_figure, solved_set_growth
from antbench.report.figures.convergence import convergence_figure
from antbench.report.figures.paths import path_overlay_figure
from antbench.report.figures.pheromone import draw_pheromone, field_scale
from antbench.report.figures.style import Styles
from antbench.report.mapplot import LEGEND_WIDTH, map_figure, wrapped_title
from antbench.results.reader import load_results

LONG = "comb-trap-50x50[count=4,depth=3,teeth=23]-s1"


def _inside(figure: Figure) -> None:
    """Every legend and title lies within the figure (nothing cut at its edge)."""
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    renderer = canvas.get_renderer()
    page = figure.bbox
    shown = [*figure.legends, *(ax.title for ax in figure.axes if ax.get_title())]
    assert shown
    for artist in shown:
        box = artist.get_window_extent(renderer)
        assert page.x0 - 1 <= box.x0 and box.x1 <= page.x1 + 1, (artist, box, page)
        assert page.y0 - 1 <= box.y0 and box.y1 <= page.y1 + 1, (artist, box, page)


def _long_store(tmp_path):
    blocked = np.zeros((50, 50), dtype=bool)
    blocked[:40, 25] = True
    long_map = FixtureMap(LONG, "trap", blocked, (0, 0), (0, 49), 100.0)
    trials = paired_trials(
        [long_map], range(4), baseline="aco-modified[alpha=0.5,beta=6,rho=0.2]",
        candidate="aco-modified[alpha=2,beta=6,rho=0.2]",
    )  # fmt: skip
    for trial in trials:
        trial.planner_name = "aco-modified"
    return load_results(write_store(tmp_path / "r.db", trials))


def test_a_map_figures_legend_and_title_are_inside_it_with_long_labels(tmp_path):
    results = _long_store(tmp_path)
    styles = Styles(results.labels, results.planner_names())
    figure = path_overlay_figure(results, next(iter(results.maps)), styles)
    (legend,) = figure.legends
    assert all(
        len(line) <= LEGEND_WIDTH for t in legend.get_texts() for line in t.get_text().split("\n")
    )
    _inside(figure)


def test_show_plots_legend_is_inside_the_figure():
    """`antbench show --plot` and `plan --plot` draw through `map_figure`."""
    blocked = np.zeros((30, 30), dtype=bool)
    grid = GridMap(blocked, name=LONG)
    path = np.array([[0.0, 0.0], [29.0, 29.0]])
    label = "aco-modified[alpha=2,beta=6,rho=0.2] (length 41.87, 13 turns)"
    figure = map_figure(grid, paths={label: path}, start=(0, 0), goal=(29, 29), title=LONG)
    _inside(figure)


def test_long_names_wrap_where_they_can_break():
    assert wrapped_title(f"{LONG} (trap), optimum 84.07") == f"{LONG}\n(trap), optimum 84.07"
    assert wrapped_title(LONG, 30) == "comb-trap-50x50[count=4,\ndepth=3,teeth=23]-s1"
    assert wrapped_title("trap-20 (trap), optimum 32.73") == "trap-20 (trap), optimum 32.73"


@pytest.fixture(scope="module")
def default_like(tmp_path_factory):
    db = write_store(
        tmp_path_factory.mktemp("paper") / "r.db", default_like_trials(seeds=4),
        suite_text=DEFAULT_LIKE_SUITE,
    )  # fmt: skip
    return load_results(db)


def test_convergence_puts_each_unit_on_its_own_axis(default_like):
    results = default_like
    styles = Styles(results.labels, results.planner_names())
    figure = convergence_figure(results, "trap", styles)
    colony, samples, by_time = figure.axes
    assert colony.get_xlabel() == "colony iterations"
    assert samples.get_xlabel().startswith("RRT* samples")
    assert by_time.get_xlabel().startswith("time")

    def drawn(ax):
        return {t.get_text().split(" (")[0] for t in ax.get_legend().get_texts()}

    assert drawn(colony) == {"aco-classic", "aco-modified"}
    assert drawn(samples) == {"rrtstar"}
    assert drawn(by_time) == {"aco-classic", "aco-modified", "astar", "rrtstar"}


@pytest.mark.parametrize(
    ("values", "kind", "limits"),
    [
        ([0.0, 744.0, 744.0], Normalize, (0.0, 744.0)),  # one value: the trail
        ([0.0, 2.0, 5.0, 8.0], Normalize, (2.0, 8.0)),  # a narrow range: linear over it
        ([0.0, 1e-33, 1e-4, 816.0], LogNorm, (1e-33, 816.0)),  # decades: log over all of them
        ([0.0, 0.0], type(None), None),
    ],
)
def test_the_pheromone_scale_is_fitted_to_the_fields_own_range(values, kind, limits):
    scale = field_scale(np.array(values))
    assert type(scale) is kind
    if scale is not None:
        assert (scale.vmin, scale.vmax) == pytest.approx(limits)


def test_the_path_is_outlined_over_a_perceptual_field():
    from matplotlib.figure import Figure

    blocked = np.zeros((10, 10), dtype=bool)
    blocked[2:8, 5] = True
    field = np.zeros((10, 10))
    field[0, :] = 500.0
    ax = Figure().add_subplot()
    image = draw_pheromone(
        ax, GridMap(blocked), field, path=np.array([[0.0, 0.0], [0.0, 9.0]]), start=(0, 0),
        goal=(0, 9),
    )  # fmt: skip
    assert image.get_cmap().name == "viridis_r" and image.norm.vmax == 500.0
    (path,) = [line for line in ax.get_lines() if line.get_label() == "path"]
    assert path.get_color() == "white"
    (outline,) = path.get_path_effects()
    assert isinstance(outline, withStroke) and outline._gc["foreground"] == "black"


def test_a_growing_set_of_solved_trials_is_noted_on_the_anytime_figure(tmp_path):
    """Seeds solved at different times: the left curves run over a growing set, which the
    figure says; when every trial is solved at once it says nothing."""
    m = wall_map()
    trials = []
    for seed in range(6):
        first = 0.1 * (seed + 1)
        seconds = [0.1 * (i + 1) for i in range(10)]
        best = [None if s < first - 1e-9 else 30.0 - seed for s in seconds]
        trace = {"iteration": list(range(1, 11)), "seconds": seconds, "best_cost": best}
        trials.append(FixtureTrial(map=m, label="aco-classic", seed=seed, trace=trace))
        at_once = {**trace, "best_cost": [30.0] * 10}
        trials.append(FixtureTrial(map=m, label="aco-modified", seed=seed, trace=at_once))
    results = load_results(write_store(tmp_path / "r.db", trials))
    styles = Styles(results.labels)
    figure = anytime_figure(results, results.trials, styles, "trap maps")
    note = figure.get_supxlabel()
    assert "aco-classic (1 to 6 of 6)" in note and "aco-modified" not in note
    steady = [t for t in results.trials if t.planner_label == "aco-modified"]
    assert anytime_figure(results, steady, styles, "trap maps").get_supxlabel() == ""
    small = anytime_figure(results, results.trials, styles, "one problem", small=True)
    assert small.axes[0].get_title().endswith("(more join later)")


def test_solved_set_growth_by_hand():
    assert solved_set_growth(np.array([0, 0, 0.5, 0.5, 1.0]), 4) == (2, 4)
    assert solved_set_growth(np.array([0, 1.0, 1.0]), 4) is None
    assert solved_set_growth(np.zeros(3), 4) is None


def test_an_iteration_budget_sweep_gives_each_unit_its_own_axes(tmp_path):
    """Budgets of 50 and 500 iterations mean colony iterations for a colony and RRT* samples for
    RRT*: one row of panels per unit, each with only its own planners."""
    from antbench.report.figures.anytime import budget_figure

    m = wall_map()
    trials = [  # the fixture's keys do not hold an iteration budget: other seeds per budget
        FixtureTrial(map=m, label=label, seed=seed + budget, budget_iterations=budget)
        for label in ("aco-classic", "rrtstar")
        for budget in (50, 500)
        for seed in range(3)
    ]
    results = load_results(write_store(tmp_path / "r.db", trials))
    figure = budget_figure(results, results.trials, Styles(results.labels), "trap maps")
    share_colony, cost_colony, share_samples, cost_samples = figure.axes
    assert share_colony.get_xlabel() == cost_colony.get_xlabel()
    assert share_colony.get_xlabel() == "budget, colony iterations (log scale)"
    assert cost_samples.get_xlabel() == "budget, RRT* samples (log scale)"
    assert share_colony.get_legend_handles_labels()[1] == ["aco-classic"]
    assert share_samples.get_legend_handles_labels()[1] == ["rrtstar"]
    (legend,) = figure.legends
    assert [t.get_text() for t in legend.get_texts()] == ["aco-classic", "rrtstar"]
