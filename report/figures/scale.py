"""The scale figure (issue 23): success, gap and runtime against the map's free cells, per
planner, on log axes; and for the colonies, what ended their runs: deaths, the step cap, the
clock.

One point per label and problem (its trials over the seeds), joined within a map family in the
order of the free cells; the x axis is the map's free cells (what a colony's walks and a sampling
planner's space grow with). Drawn when the store holds maps of at least SIZES_NEEDED sizes
spanning at least a decade of free cells, such as the `scale` suite's.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from matplotlib.figure import Figure

from antbench.report.figures.style import Styles, log_ticks, new_figure
from antbench.results.reader import Results, TrialRecord

SIZES_NEEDED = 3  # distinct free-cell counts
SPAN_NEEDED = 10.0  # largest / smallest free cells

CAPTION = (
    "Against the free cells of each map (log axis), one point per planner label and problem "
    "(its trials over the seeds), joined within a map family (line style by family): the share "
    "of trials solved; the median gap to the grid optimum of the solved ones (log axis, gaps "
    "below 0.1% drawn at 0.1%); the median runtime. Bottom, for the colonies: the median share "
    "of ants that died (no move left and no step back), the median number of walks the step cap "
    "ended, and the share of runs the clock ended before their iterations. Every planner had the "
    "same time budget; a colony ends at its own iteration count when that comes first."
)


def _free_cells(results: Results, trial: TrialRecord) -> int:
    record = results.maps[trial.map_key]
    return int((~np.asarray(record.blocked, dtype=bool)).sum())


def _median(values: list[float]) -> float:
    finite = [v for v in values if np.isfinite(v)]
    return float(np.median(finite)) if finite else np.nan


# (title, y label, log y, per-problem statistic over its trials, colonies only)
Panel = tuple[str, str, bool, Callable[[list[TrialRecord]], float], bool]
GAP_FLOOR = 1e-3  # the gap axis is logarithmic: a gap below 0.1% is drawn at 0.1%


def _median_of(metric: str) -> Callable[[list[TrialRecord]], float]:
    return lambda trials: _median([t.value(metric) for t in trials])


def _success(trials: list[TrialRecord]) -> float:
    return float(np.mean([t.success for t in trials]))


def _gap_percent(trials: list[TrialRecord]) -> float:
    return 100 * max(GAP_FLOOR, _median([t.value("gap") for t in trials if t.success]))


def _clock_share(trials: list[TrialRecord]) -> float:
    stopped = [t.value("stopped_by_time") for t in trials]
    return float(np.mean(stopped)) if all(np.isfinite(stopped)) else np.nan


PANELS: tuple[Panel, ...] = (
    ("Success", "share solved", False, _success, False),
    ("Gap, solved", "median gap (%)", True, _gap_percent, False),
    ("Runtime", "median runtime (s)", True, _median_of("runtime_s"), False),
    ("Colonies: deaths", "median death rate", False, _median_of("death_rate"), True),
    ("Colonies: step cap", "median walks cut", False, _median_of("walks_cut"), True),
    ("Colonies: clock", "share ended by the clock", False, _clock_share, True),
)

FAMILY_LINES = ("-", "--", ":", "-.")


def _is_colony(trials: list[TrialRecord]) -> bool:
    return any(np.isfinite(t.value("ant_steps")) for t in trials)


def scale_figure(results: Results, styles: Styles) -> Figure | None:
    """The six panels, or None when the store's maps do not span sizes."""
    free = {t.map_key: _free_cells(results, t) for t in results.trials}
    sizes = sorted(set(free.values()))
    if len(sizes) < SIZES_NEEDED or sizes[-1] < SPAN_NEEDED * max(1, sizes[0]):
        return None
    groups: dict[tuple[str, str, str], list[TrialRecord]] = {}
    for trial in results.trials:
        key = (trial.planner_label, results.family_of(trial), trial.problem_key)
        groups.setdefault(key, []).append(trial)
    families = results.families
    figure = new_figure(11.0, 6.6)
    axes = figure.subplots(2, 3).ravel()
    for ax, (title, ylabel, log_y, statistic, colonies_only) in zip(axes, PANELS, strict=True):
        for label in results.labels:
            for f, family in enumerate(families):
                points = sorted(
                    (free[trials[0].map_key], statistic(trials))
                    for (lab, fam, _problem), trials in groups.items()
                    if lab == label and fam == family and (not colonies_only or _is_colony(trials))
                )
                points = [(x, y) for x, y in points if np.isfinite(y)]
                if not points:
                    continue
                xs, ys = zip(*points, strict=True)
                look = {**styles.points(label), "color": styles.colour(label)}
                line = FAMILY_LINES[f % len(FAMILY_LINES)]
                ax.plot(xs, ys, linestyle=line, linewidth=1.0, markersize=4, **look)
        ax.set_xscale("log")
        log_ticks(ax.xaxis)
        if log_y:
            ax.set_yscale("log")
            log_ticks(ax.yaxis)
        ax.set_title(title, fontsize="medium")
        ax.set_ylabel(ylabel)
        ax.set_xlabel("free cells")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylim(-0.03, 1.05)
    axes[5].set_ylim(-0.03, 1.05)
    handles = [
        axes[0].plot([], [], label=label, **styles.points(label), linestyle="-")[0]
        for label in results.labels
    ]
    handles += [
        axes[0].plot([], [], color="grey", linestyle=FAMILY_LINES[f % len(FAMILY_LINES)],
                     label=f"{family} maps")[0]
        for f, family in enumerate(families)
    ]  # fmt: skip
    figure.legend(handles=handles, loc="outside lower center", fontsize="small", ncols=5)
    return figure


def scale_builders(results: Results, styles: Styles) -> list[tuple]:
    """The report's builder of the figure: (section, stem, title, caption, draw)."""
    return [
        (
            "Scale",
            "scale",
            "Success, gap and runtime against the map's free cells",
            CAPTION,
            lambda: scale_figure(results, styles),
        )
    ]
