"""Anytime and budget figures: their curves checked against values computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from report_fixtures import FixtureTrial, open_map, paired_trials, wall_map, write_store

from antbench.report.build import build_report
from antbench.report.figures.anytime import (
    anytime_figure,
    anytime_problems_figure,
    budget_axis,
    budget_figure,
    largest_budget,
    solved_quartiles,
)
from antbench.report.figures.style import Styles
from antbench.results.reader import load_results

BUDGETS = (0.05, 0.2, 1.0)


def timed_trace(first_at: float | None, cost: float, end: float) -> dict[str, list]:
    """Ten rows over [end/10, end]: no path before `first_at` (never when None), then `cost`."""
    seconds = [end * (i + 1) / 10 for i in range(10)]
    best = [None if first_at is None or s < first_at else cost for s in seconds]
    return {"iteration": list(range(1, 11)), "seconds": seconds, "best_cost": best}


def sweep_trials() -> list[FixtureTrial]:
    """Two labels on two maps under three budgets; the candidate solves more with more time: seed
    s is solved under budget b when s < 4 * (index of b + 1) (4, 8, 10 of 10 seeds)."""
    out = []
    for m in (wall_map(), open_map()):
        for b_index, budget in enumerate(BUDGETS):
            for seed in range(10):
                for label in ("aco-classic", "aco-modified"):
                    solved = label == "aco-classic" or seed < 4 * (b_index + 1)
                    cost = m.optimal_cost * (1.2 - 0.05 * b_index)
                    out.append(
                        FixtureTrial(
                            map=m, label=label, seed=seed, success=solved,
                            length=cost if solved else None,
                            trace=timed_trace(budget / 2 if solved else None, cost, budget),
                            budget_seconds=budget, budget_iterations=None,
                        )
                    )  # fmt: skip
    return out


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    return write_store(tmp_path_factory.mktemp("sweep") / "sweep.db", sweep_trials())


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    trials = paired_trials(
        [wall_map(), open_map()], range(8), length_shift=1.0, candidate_fails=[2]
    )
    return write_store(tmp_path_factory.mktemp("plain") / "plain.db", trials)


def test_solved_quartiles_are_over_the_trials_with_a_path_then():
    curves = np.array([[np.inf, np.inf, 3.0], [np.inf, 2.0, 2.0], [np.inf, 4.0, 1.0]])
    share, low, mid, high = solved_quartiles(curves)
    assert share.tolist() == pytest.approx([0.0, 2 / 3, 1.0])
    assert math.isnan(mid[0]) and math.isnan(low[0]) and math.isnan(high[0])
    assert mid[1] in (2.0, 4.0) and low[1] == 2.0 and high[1] == 4.0
    assert (low[2], mid[2], high[2]) == (1.0, 2.0, 3.0)


def test_largest_budget_keeps_each_labels_longest_runs(sweep):
    results = load_results(sweep)
    kept = largest_budget(results.trials)
    assert {t.budget_seconds for t in kept} == {1.0}
    assert len(kept) == len(results.trials) // len(BUDGETS)


def test_anytime_curves_start_at_the_first_solution_and_share_is_drawn_beside(sweep):
    results = load_results(sweep)
    styles = Styles(results.labels)
    figure = anytime_figure(results, results.trials, styles, "all maps")
    cost_ax, share_ax = figure.axes
    lines = {line.get_label().split(" (")[0]: line for line in cost_ax.get_lines()}
    assert set(lines) == {"aco-classic", "aco-modified"}
    # largest budget only (1 s): every classic and every modified trial solves at 0.5 s
    x, y = lines["aco-modified"].get_xdata(), lines["aco-modified"].get_ydata()
    assert np.all(np.isnan(y[x < 0.5 * 0.999]))
    assert np.all(np.isfinite(y[x >= 0.5 * 1.001]))
    assert np.nanmax(y) == pytest.approx(1.1)  # 1.2 - 0.05 * 2, relative to the optimum
    shares = {line.get_label(): line for line in share_ax.get_lines()}
    sx, sy = shares["aco-modified"].get_xdata(), shares["aco-modified"].get_ydata()
    assert np.all(sy[sx < 0.499] == 0.0) and np.all(sy[sx > 0.501] == 1.0)


def data_line(ax, label):
    """The data line of the error-bar series drawn for `label`."""
    return next(c.lines[0] for c in ax.containers if c.get_label() == label)


def test_solved_quartiles_are_numpys_inverted_cdf_percentiles():
    """Ties, unsolved moments (inf) and gaps (nan), columns with none solved: the same numbers as
    np.quantile's "inverted_cdf" over each column's finite values."""
    rng = np.random.default_rng(1)
    for trial in range(500):
        rows, columns = rng.integers(1, 15), rng.integers(1, 30)
        curves = rng.choice([1.0, 1.5, 2.0, 2.25, 3.0], size=(rows, columns))
        curves[rng.random((rows, columns)) < rng.random()] = np.inf
        if trial % 3 == 0:
            curves[rng.random((rows, columns)) < 0.3] = np.nan
        share, low, mid, high = solved_quartiles(curves)
        finite = np.isfinite(curves)
        assert np.array_equal(share, finite.mean(axis=0))
        for column in range(columns):
            values = curves[finite[:, column], column]
            got = [low[column], mid[column], high[column]]
            if values.size:
                expected = np.quantile(values, [0.25, 0.5, 0.75], method="inverted_cdf")
                assert got == expected.tolist()
            else:
                assert np.isnan(got).all()


@pytest.fixture(scope="module")
def one_family(tmp_path_factory):
    """Three trap maps (one family), the candidate failing its seed 2 on each."""
    maps = [wall_map("wall-a"), wall_map("wall-b", size=14), wall_map("wall-c", size=16)]
    trials = paired_trials(maps, range(6), length_shift=1.0, candidate_fails=[2])
    return write_store(tmp_path_factory.mktemp("family") / "family.db", trials)


def test_anytime_per_problem_is_one_figure_of_small_multiples_per_family(one_family, tmp_path):
    results = load_results(one_family)
    by_problem: dict[str, list] = {}
    for t in results.trials:
        by_problem.setdefault(t.problem_key, []).append(t)
    problems = [(f"p{i}", trials) for i, trials in enumerate(by_problem.values())]
    figure = anytime_problems_figure(results, problems, Styles(results.labels), "trap")
    assert len(figure.axes) == 2 * len(problems) == 6  # a pair of panels per problem
    cost_axes, share_axes = figure.axes[0::2], figure.axes[1::2]
    assert len({ax.get_xlim() for ax in figure.axes}) == 1  # one time axis
    assert {ax.get_xscale() for ax in figure.axes} == {"log"}
    assert {ax.get_ylim() for ax in share_axes} == {(-0.02, 1.05)}
    assert [ax.get_title() for ax in share_axes] == ["solved fraction"] * 3
    assert all(ax.get_title().startswith("best length") for ax in cost_axes)
    (legend,) = figure.legends  # one legend for every panel, each label once
    assert [t.get_text() for t in legend.get_texts()] == results.labels
    texts = [t.get_text() for t in figure.texts if t is not figure._suptitle]
    assert texts == [f"p{i} (n=6 per label)" for i in range(3)]
    assert figure.get_suptitle() == "Anytime per problem: trap maps"
    # only the bottom row labels its time axis (two problems to a row: the third's, the second's)
    labelled = [bool(ax.get_xlabel()) for ax in figure.axes]
    assert labelled == [False, False, True, True, True, True]
    names = {p.name for p in build_report(one_family, tmp_path / "report")}
    assert "anytime-problems-trap.png" in names
    assert not any(n.startswith("anytime-problem-") for n in names)


def test_budget_figure_is_the_solved_fraction_per_budget(sweep):
    results = load_results(sweep)
    assert budget_axis(results.trials) == "seconds"
    figure = budget_figure(results, results.trials, Styles(results.labels), "all maps")
    share_ax, cost_ax = figure.axes
    modified = data_line(share_ax, "aco-modified")
    assert modified.get_xdata().tolist() == list(BUDGETS)
    assert modified.get_ydata().tolist() == pytest.approx([0.4, 0.8, 1.0])
    classic = data_line(cost_ax, "aco-classic")
    assert classic.get_ydata().tolist() == pytest.approx([1.2, 1.15, 1.1])


def test_budget_figure_needs_a_sweep(plain):
    results = load_results(plain)
    assert budget_axis(results.trials) is None
    assert budget_figure(results, results.trials, Styles(results.labels), "x") is None


def test_report_draws_budget_figures_only_for_a_sweep(sweep, plain, tmp_path):
    names = {p.name for p in build_report(sweep, tmp_path / "sweep")}
    assert {"anytime-trap.png", "anytime-random.png", "budget-trap.png"} <= names
    # one problem per family: the family's anytime figure is that problem's, none drawn again
    assert not any(n.startswith("anytime-problem") for n in names)
    assert sum(n.startswith("budget-problem-") for n in names) == 2
    md = (tmp_path / "sweep" / "report.md").read_text()
    assert "### Budget" in md and "Planner Arena style" in md and "### Anytime" in md
    names = {p.name for p in build_report(plain, tmp_path / "plain", maps=["wall-12"])}
    assert "anytime-trap.png" in names and "anytime-random.png" not in names
    assert not any(n.startswith("budget") for n in names)
