"""The scale figure (report/figures/scale.py): drawn for a store whose maps span sizes, with one
line per label and family, its points at each map's free cells; nothing for a store of one size."""

from __future__ import annotations

import numpy as np
from report_fixtures import FixtureTrial, open_map, write_store

from antbench.report.figures.scale import PANELS, scale_figure
from antbench.report.figures.style import Styles
from antbench.results.reader import load_results

SIZES = (10, 40, 160)


def _store(tmp_path, sizes):
    trials = []
    for size in sizes:
        m = open_map(f"open-{size}", size=size)
        for seed in range(3):
            trials.append(
                FixtureTrial(map=m, label="astar", seed=seed, length=m.optimal_cost, turns=1)
            )
            solved = seed < 2 or size < 100  # the colony fails one of three at 160x160
            trials.append(
                FixtureTrial(
                    map=m, label="aco-classic", seed=seed, success=solved,
                    length=1.2 * m.optimal_cost if solved else None, turns=4,
                    ant_steps=1000 * size,
                    extra_metrics={"death_rate": 0.5, "walks_cut": 0.0, "stopped_by_time": 0.0},
                )
            )  # fmt: skip
    return load_results(write_store(tmp_path / "s.db", trials))


def test_scale_figure_draws_each_label_at_each_size(tmp_path):
    results = _store(tmp_path, SIZES)
    figure = scale_figure(results, Styles(results.labels))
    assert figure is not None
    axes = figure.axes
    assert [ax.get_title() for ax in axes] == [panel[0] for panel in PANELS]
    assert all(ax.get_xscale() == "log" for ax in axes)
    free = sorted(int((~m.blocked).sum()) for m in results.maps.values())
    drawn = [line for line in axes[0].lines if len(line.get_xdata())]  # not the legend's
    assert all(list(line.get_xdata()) == free for line in drawn)
    success = sorted(list(line.get_ydata()) for line in drawn)
    assert success == [[1.0, 1.0, 2 / 3], [1.0, 1.0, 1.0]]  # the colony, astar
    gaps = [np.asarray(line.get_ydata()) for line in axes[1].lines if len(line.get_xdata())]
    assert any(np.allclose(g, 20.0) for g in gaps)  # the colony's 20% gap at every size
    # the colonies' panels draw only the colony (it has ant steps; astar has none)
    assert len([line for line in axes[3].lines if len(line.get_xdata())]) == 1


def test_scale_figure_needs_maps_of_several_sizes(tmp_path):
    results = _store(tmp_path, (10,))
    assert scale_figure(results, Styles(results.labels)) is None
