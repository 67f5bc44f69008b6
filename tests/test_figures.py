"""Report figures, checked on their structure (lines, bars, labels, legends), not on pixels."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from report_fixtures import (
    FixtureTrial,
    end_of_run_trace,
    open_map,
    paired_trials,
    sliced_trace,
    wall_map,
    write_store,
)

from antbench.report.figures.ablation import ablation_figure, ablation_groups
from antbench.report.figures.convergence import (
    ITERATION_POINTS,
    band,
    convergence_figure,
    has_iteration_axis,
    iteration_grid,
    step_values,
)
from antbench.report.figures.distributions import distribution_figure
from antbench.report.figures.paths import path_overlay_figure, representative_trials
from antbench.report.figures.style import Styles, tick_text
from antbench.report.figures.turns import turn_histogram_figure
from antbench.report.roles import report_roles
from antbench.results.reader import LengthCurve, load_results

LABELS = ["aco-classic", "aco-modified", "aco-modified[turn_weight=0]"]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    trials = paired_trials(
        [wall_map(), open_map()], range(10), length_shift=1.0, turns_shift=1,
        candidate_fails=[2],
        extra_labels={"aco-modified[turn_weight=0]": {"params": {"turn_weight": 0}, "length": 0.5}},
    )  # fmt: skip
    # a planner that records one trace row at the end of its search, as A* does; trap family only
    trials += [
        FixtureTrial(
            map=wall_map(), label="astar", seed=s, length=27.83, turns=3,
            trace=end_of_run_trace(27.83),
        )
        for s in range(10)
    ]  # fmt: skip
    return load_results(write_store(tmp_path_factory.mktemp("fig") / "r.db", trials))


@pytest.fixture(scope="module")
def styles(results):
    return Styles(results.labels)


def legend_texts(ax_or_figure) -> list[str]:
    legend = ax_or_figure.get_legend() if hasattr(ax_or_figure, "get_legend") else None
    if legend is None and hasattr(ax_or_figure, "legends"):
        legend = ax_or_figure.legends[0]
    return [t.get_text() for t in legend.get_texts()]


def map_key(results, name):
    return next(k for k, m in results.maps.items() if m.name == name)


def test_path_overlay_has_one_line_per_planner_plus_start_and_goal(results, styles):
    figure = path_overlay_figure(results, map_key(results, "wall-12"), styles)
    assert isinstance(figure, Figure)
    (ax,) = figure.axes[:1]
    texts = legend_texts(figure)  # beside the map, outside it: the figure's legend
    planners = [t for t in texts if t not in ("start", "goal")]
    assert [t.split("\n")[0].split(" (")[0] for t in planners] == sorted([*LABELS, "astar"])
    assert "start" in texts and "goal" in texts
    assert all("length" in t and "turns" in t for t in planners)
    path_lines = [line for line in ax.get_lines() if " (length " in line.get_label()]
    assert len(path_lines) == 4
    assert "wall-12" in ax.get_title() and "optimum 27.83" in ax.get_title()
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("column", "row")
    # each planner drawn in its report-wide colour
    for line in path_lines:
        assert line.get_color() == styles.colour(line.get_label().split(" (")[0])


def test_path_overlay_draws_every_other_successful_seed_faintly(results, styles):
    figure = path_overlay_figure(results, map_key(results, "wall-12"), styles)
    ax = figure.axes[0]
    faint = [line for line in ax.get_lines() if line.get_label() == "_every seed"]
    problem = next(p for p in results.problems.values() if p.map_key == map_key(results, "wall-12"))
    for label in [*LABELS, "astar"]:
        solved = [t for t in results.trials if t.problem_key == problem.problem_key
                  and t.planner_label == label and t.success]  # fmt: skip
        mine = [line for line in faint if line.get_color() == styles.colour(label)]
        assert len(mine) >= len(solved) - 1  # labels of one name share a colour
    assert all(line.get_alpha() < 0.5 for line in faint)


def test_map_gallery_has_one_thumbnail_per_map_with_start_and_goal(results):
    from antbench.report.figures.gallery import gallery_figure

    figure = gallery_figure(results)
    drawn = [ax for ax in figure.axes if ax.get_images()]
    assert len(drawn) == len(results.maps)
    assert sorted(ax.get_title().split("\n")[0] for ax in drawn) == sorted(
        m.name for m in results.maps.values()
    )
    for ax in drawn:
        assert {line.get_label() for line in ax.get_lines()} == {"start", "goal"}


def test_representative_path_is_the_median_length_success(results):
    problem = results.problems[next(iter(results.problems))]
    chosen = representative_trials(results, problem.problem_key)
    for label, trial in chosen.items():
        lengths = sorted(
            t.value("length") for t in results.trials
            if t.planner_label == label and t.problem_key == problem.problem_key and t.success
        )  # fmt: skip
        assert trial.success
        assert trial.value("length") == lengths[(len(lengths) - 1) // 2]


def test_convergence_by_iteration_for_traces_with_an_iteration_axis_by_time_for_all(
    results, styles
):
    figure = convergence_figure(results, "trap", styles)
    by_iter, by_time = figure.axes
    assert by_iter.get_xlabel() == "colony iterations"  # linear: every label ran 40 iterations
    assert by_iter.get_xscale() == "linear"
    assert by_time.get_xlabel().startswith("time")
    assert by_time.get_xscale() == "log"
    assert by_iter.get_ylabel() == "best path length / grid optimum"
    iter_labels = [t.split(" (")[0] for t in legend_texts(by_iter)]
    time_labels = [t.split(" (")[0] for t in legend_texts(by_time)]
    assert iter_labels == LABELS  # astar's one-row traces have no iteration axis
    assert time_labels == sorted([*LABELS, "astar"])
    assert len(by_iter.get_lines()) == 3 and len(by_time.get_lines()) == 4
    assert len(by_iter.collections) == 3  # one IQR band per line
    assert "(n=10)" in legend_texts(by_iter)[0]
    # the median line approaches the final cost ratio of the fixture (length / optimum)
    final = by_iter.get_lines()[0].get_ydata()[-1]
    assert 1.0 < final < 1.3


def test_convergence_without_an_iteration_axis_says_so(tmp_path, styles):
    trials = [
        FixtureTrial(map=open_map(), label="astar", seed=s, trace=end_of_run_trace(14.0))
        for s in range(3)
    ]
    results = load_results(write_store(tmp_path / "a.db", trials))
    figure = convergence_figure(results, "random", Styles(results.labels))
    by_iter, by_time = figure.axes
    assert not by_iter.get_lines()
    assert any("records progress by iteration" in t.get_text() for t in by_iter.texts)
    assert len(by_time.get_lines()) == 1


@pytest.mark.parametrize(
    ("iteration", "expected"),
    [
        ([], False),
        ([412], False),  # A*: one row at the end (its expansions)
        ([0], False),  # an OMPL planner's start-equals-goal answer
        ([1, 2, 3], True),  # a colony: one row per iteration
        ([3, 30, 300, 3000], True),  # OMPL: one row per slice
        ([5, 5], False),
        ([1, 3, 2], False),
    ],
)
def test_has_iteration_axis(iteration, expected):
    n = len(iteration)
    trace = LengthCurve(np.array(iteration, float), np.linspace(0.1, 1, n), np.full(n, 3.0))
    assert has_iteration_axis(trace) is expected


def test_iteration_grid_keeps_the_recorded_iterations_and_thins_by_rank():
    dense = LengthCurve(np.arange(1.0, 41.0), np.zeros(40), np.zeros(40))
    sparse = LengthCurve(np.array([10.0, 100.0, 5000.0]), np.zeros(3), np.zeros(3))
    np.testing.assert_array_equal(iteration_grid([dense, sparse]), [*range(1, 41), 100.0, 5000.0])
    many = LengthCurve(np.arange(1.0, 10_001.0), np.zeros(10_000), np.zeros(10_000))
    grid = iteration_grid([many])
    assert grid.size == ITERATION_POINTS and (grid[0], grid[-1]) == (1.0, 10_000.0)
    assert set(grid) <= set(many.iteration)


def test_convergence_draws_sliced_traces_as_steps_on_a_log_axis_beside_a_colony(tmp_path):
    """A user's sampling planner (one row per slice up to 10,000 iterations) next to a colony of
    40 iterations: both by iteration, as step curves, on a log axis; a label's curve ends at its
    last recorded iteration."""
    m = wall_map()
    trials = []
    for seed in range(6):
        trials.append(FixtureTrial(map=m, label="my-ants", seed=seed))
        trials.append(
            FixtureTrial(
                map=m, label="my-sampler", seed=seed, trace=sliced_trace(m.optimal_cost, 10_000)
            )
        )
    results = load_results(write_store(tmp_path / "s.db", trials))
    figure = convergence_figure(results, "trap", Styles(results.labels))
    by_iter, _ = figure.axes
    assert [t.split(" (")[0] for t in legend_texts(by_iter)] == ["my-ants", "my-sampler"]
    # neither planner is installed: both count plain "iterations", one unit on one axis
    assert by_iter.get_xscale() == "log" and by_iter.get_xlabel() == "iterations (log scale)"
    ants, sampler = by_iter.get_lines()
    assert {ants.get_drawstyle(), sampler.get_drawstyle()} == {"steps-post"}
    assert ants.get_xdata()[-1] == 39 and sampler.get_xdata()[-1] == 10_000
    # the sampler's grid is its own slice ends (beyond the colony's iterations)
    ends = sliced_trace(m.optimal_cost, 10_000)["iteration"]
    assert [x for x in sampler.get_xdata() if x > 39] == [e for e in ends if e > 39]
    # no path in the first two slices: the median starts at the third slice end
    ydata = np.asarray(sampler.get_ydata(), dtype=float)
    xdata = np.asarray(sampler.get_xdata(), dtype=float)
    assert np.isnan(ydata[xdata < ends[2]]).all() and np.isfinite(ydata[xdata >= ends[2]]).all()


def test_step_values_and_band_by_hand():
    xs = np.array([0.0, 2.0, 5.0])
    ys = np.array([np.inf, 10.0, 8.0])
    grid = np.array([-1.0, 0.0, 1.0, 2.0, 4.9, 5.0, 9.0])
    np.testing.assert_array_equal(step_values(xs, ys, grid), [np.inf, np.inf, np.inf, 10, 10, 8, 8])
    curves = np.array([[np.inf, 4.0], [np.inf, 2.0], [3.0, 6.0], [1.0, 8.0]])
    low, mid, high = band(curves)
    # column 0: sorted 1, 3, inf, inf -> q25 = 1, median = 3 (inverted cdf), q75 = inf -> nan
    assert (low[0], mid[0]) == (1.0, 3.0) and np.isnan(high[0])
    np.testing.assert_array_equal([low[1], mid[1], high[1]], [2.0, 4.0, 6.0])


def test_distributions_have_one_box_per_planner_in_each_panel(results, styles):
    figure = distribution_figure(results, "random", styles)
    axes = figure.axes
    assert [ax.get_ylabel() for ax in axes] == [
        "length / optimum", "turns", "runtime, s (log scale)",
    ]  # fmt: skip
    for ax in axes:
        # each label as a tick shows it (wrapped: "aco-modified[turn_weight=0]" is two lines)
        assert [t.get_text() for t in ax.get_xticklabels()] == [tick_text(x) for x in LABELS]
        assert len(ax.patches) == len(LABELS)  # the boxes (patch_artist)
        assert "random" in ax.get_title()
    assert axes[2].get_yscale() == "log"


def test_turn_histogram_bins_and_means(results, styles):
    figure = turn_histogram_figure(results, styles)
    (ax,) = figure.axes
    assert [t.get_text() for t in ax.get_xticklabels()] == ["45°", "90°", "135°", "180°"]
    bars = {c.get_label().split(" (")[0]: [b.get_height() for b in c] for c in ax.containers}
    assert set(bars) == {*LABELS, "astar"}
    # the fixture puts every turn in the 45-degree bin: mean turns per solved trial
    solved = [t for t in results.trials if t.planner_label == "astar" and t.success]
    assert bars["astar"] == [pytest.approx(np.mean([t.value("turns") for t in solved])), 0, 0, 0]
    assert ax.get_xlabel() == "heading change"


def test_ablation_only_for_a_planner_with_several_labels_of_different_params(
    results, styles, tmp_path
):
    (group,) = ablation_groups(results, report_roles(results))
    assert (group.planner_name, group.reference) == ("aco-modified", "aco-modified")
    assert group.others == ("aco-modified[turn_weight=0]",)
    assert group.reference_has_defaults  # its stored label row sets no parameter
    assert "the label with aco-modified's default parameters" in group.why_reference
    figure = ablation_figure(results, group, styles)
    axes = figure.axes
    assert len(axes) == 3
    ticks = [t.get_text() for t in axes[0].get_yticklabels()]
    assert ticks == ["aco-modified[turn_weight=0]\n(turn_weight=0)"]
    # the extra label is 0.5 longer than the baseline, the reference 1.0 longer: median -0.5
    centre = axes[0].lines[0].get_xdata()[0]
    assert centre == pytest.approx(-0.5)
    assert "Ablation of aco-modified" in figure.get_suptitle()
    assert figure.get_supxlabel() == "label minus aco-modified (95% CI)"  # once, not per panel
    single = load_results(write_store(tmp_path / "s.db", paired_trials([open_map()], range(3))))
    assert ablation_groups(single, report_roles(single)) == []
    # two labels of one planner with the same parameters: nothing to ablate
    same = paired_trials([open_map()], range(3), extra_labels={"aco-modified-again": {}})
    same_params = load_results(write_store(tmp_path / "p.db", same))
    assert {"aco-modified", "aco-modified-again"} <= set(same_params.labels)
    names = same_params.planner_names()
    assert names["aco-modified-again"] == names["aco-modified"] == "aco-modified"
    assert [g.planner_name for g in ablation_groups(same_params, report_roles(same_params))] == []


def test_convergence_traces_use_path_length_when_the_planner_records_it() -> None:
    """aco-modified's own cost counts turns; curves must show path length for every planner."""
    import json

    with_length = json.dumps(
        {
            "iteration": [1, 2],
            "seconds": [0.1, 0.2],
            "best_cost": [12.0, 11.0],
            "best_length": [10.0, 10.5],
        }
    )
    cost_only = json.dumps({"iteration": [1, 2], "seconds": [0.1, 0.2], "best_cost": [None, 9.0]})
    assert LengthCurve.from_json(with_length).best_length.tolist() == [10.0, 10.5]
    assert LengthCurve.from_json(cost_only).best_length.tolist() == [float("inf"), 9.0]


@pytest.mark.parametrize(
    ("planner", "iterations", "expected"),
    [("astar", None, False), ("aco-classic", 8, True), ("rrtstar", 400, True)],
)
def test_has_iteration_axis_on_what_the_built_in_planners_record(planner, iterations, expected):
    """The rule is read off real traces, through the JSON the store holds: A* records one row,
    a colony one per iteration, an OMPL planner one per slice."""
    import json

    from antbench.maps.grid import GridMap
    from antbench.planners import registry
    from antbench.planners.api import Budget, Problem

    blocked = np.zeros((12, 12), dtype=bool)
    blocked[:9, 6] = True
    problem = Problem(GridMap(blocked, name="wall"), (0, 0), (0, 11))
    result = registry.make(planner).solve(problem, Budget(iterations=iterations), seed=3)
    trace = LengthCurve.from_json(json.dumps(result.trace.to_dict()))
    assert has_iteration_axis(trace) is expected
    if expected:
        assert len(trace.iteration) > 2


def test_a_long_label_is_wrapped_under_the_axis_and_the_layout_holds(tmp_path):
    """A suite's label can be any text: one written on one line under a rotated axis pushed the
    axes out until matplotlib drew them collapsed (with a warning)."""
    import warnings

    from antbench.report.figures.style import TICK_LINES, TICK_WIDTH, save, tick_text

    long = "aco-modified stepping back without the turning operator and with a staged rule " * 2
    trials = paired_trials([open_map()], range(6), candidate=long)
    results = load_results(write_store(tmp_path / "results.db", trials))
    figure = distribution_figure(results, "random", Styles(results.labels))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # "constrained_layout not applied ..." fails the test
        save(figure, tmp_path, "distributions", ("png",))
    ticks = [t.get_text() for t in figure.axes[0].get_xticklabels()]
    assert tick_text(long) in ticks and "aco-classic" in ticks
    lines = tick_text(long).split("\n")
    assert len(lines) == TICK_LINES and lines[-1].endswith("…")
    assert all(len(line) <= TICK_WIDTH for line in lines)
    assert tick_text("short") == "short"


@pytest.mark.parametrize(
    "low, high", [(0.005, 0.025), (0.2, 0.9), (1.0023, 1.0132), (0.01, 100.0), (3e-4, 0.02)]
)
def test_a_log_axis_always_has_numbers_inside_its_span(low, high):
    """Decade ticks alone left an axis whose values lie within a decade with no number on it."""
    from antbench.report.figures.style import SpanLogLocator

    ticks = [t for t in SpanLogLocator().tick_values(low, high) if low <= t <= high]
    assert len(ticks) >= 2, ticks
    assert all(t > 0 for t in ticks)
