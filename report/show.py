"""`antbench show`: one trial of a store, as text and as a picture; or the keys of some trials.

A trial key may be given in full or as a unique prefix (as git takes a commit). Metric names,
labels and units come from the store's own declarations, so a plugin's metric shows like a
built-in one. Matplotlib is imported only to draw.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from antbench.maps.checks import did_you_mean, listing, name_matches
from antbench.report import rounding
from antbench.report.errors import ReportError, unknown_label
from antbench.results.catalogue import ITERATIONS
from antbench.results.fields import PHEROMONE
from antbench.results.labels import PLAIN_ITERATIONS, iteration_count
from antbench.results.reader import ProblemRecord, Results, TrialRecord

MIN_PREFIX = 4  # a shorter prefix of a 16-hex-digit key matches too much to mean anything


def find_trial(results: Results, key: str) -> TrialRecord:
    """The trial whose key is `key` or starts with it; a ReportError when none or several do."""
    exact = [t for t in results.trials if t.trial_key == key]
    if exact:
        return exact[0]
    found = (
        [t for t in results.trials if t.trial_key.startswith(key)] if len(key) >= MIN_PREFIX else []
    )
    if len(found) == 1:
        return found[0]
    where = f"{results.path}: trial {key!r}"
    if found:
        shown = ", ".join(t.trial_key for t in found[:5])
        raise ReportError(f"{where} is ambiguous: {len(found)} keys start with it ({shown}, ...)")
    hint = did_you_mean(key, [t.trial_key for t in results.trials])
    raise ReportError(
        f"{where}: no such trial key{hint} ({len(results.trials)} trials; "
        f"`antbench show {results.path} --list` lists them)"
    )


def _number(value: float, integer: bool) -> str:
    if integer and float(value).is_integer():
        return str(int(value))
    return f"{value:.6g}"


def describe(results: Results, trial: TrialRecord) -> str:
    """The trial's identity, outcome, metrics (with labels and units) and planner counters."""
    record = results.maps.get(trial.map_key)
    problem = results.problems.get(trial.problem_key)
    details = results.details(trial.trial_key)
    lines = [f"trial     {trial.trial_key} (run {trial.run_id}, suite {trial.suite_name})"]
    name = "" if trial.planner_name == trial.planner_label else f" ({trial.planner_name})"
    lines.append(f"planner   {trial.planner_label}{name}")
    if trial.params:
        lines.append(f"params    {json.dumps(trial.params, sort_keys=True)}")
    if record is not None:
        cutting = "on" if record.corner_cutting else "off"
        motion = f"{record.connectivity}-connected, corner cutting {cutting}"
        lines.append(
            f"map       {record.name} (family {record.family}, {record.height}x{record.width}, "
            f"{motion})"
        )
    if problem is not None:
        optimum = (
            f", optimum {problem.optimal_cost:.6g} ({problem.optimal_source})"
            if problem.optimal_cost is not None
            else ", optimum unknown"
        )
        lines.append(
            f"problem   {problem.name}: start {problem.start}, goal {problem.goal}{optimum}"
        )
    budget = [
        f"{_number(trial.budget_iterations, True)} iterations"
        if math.isfinite(trial.budget_iterations)
        else "",
        f"{trial.budget_seconds:g} s" if math.isfinite(trial.budget_seconds) else "",
    ]
    lines.append(f"seed      {trial.seed}; budget {', '.join(b for b in budget if b) or 'none'}")
    valid = "unknown" if trial.valid is None else "yes" if trial.valid else "no"
    outcome = f"{trial.status}; success {'yes' if trial.success else 'no'}; valid path {valid}"
    if trial.invalid_reason:
        outcome += f" ({trial.invalid_reason})"
    lines.append(f"outcome   {outcome}")
    if details.get("error"):  # the planner's message: an error only when the trial failed
        heading = "error  " if not trial.success else "message"
        lines.append(f"{heading}   {str(details['error']).splitlines()[0]}")
    lines.append("metrics")
    declared = results.metrics
    known = [m for m in declared.values() if m.name in trial.metrics]
    width = max([len(m.label) for m in known] + [6])
    iterations = results.iteration_units().get(trial.planner_label, PLAIN_ITERATIONS)
    for metric in known:
        if metric.unit == ITERATIONS:  # counted in the planner's own iterations, from 1
            shown = iteration_count(trial.metrics[metric.name], iterations)
            lines.append(f"  {metric.label:<{width}}  {shown}")
            continue
        factor, suffix = rounding.scale(metric)
        unit = suffix or (f" {metric.unit}" if metric.unit else "")
        value = _number(trial.metrics[metric.name] * factor, metric.integer)
        lines.append(f"  {metric.label:<{width}}  {value}{unit}")
    for name in sorted(set(trial.metrics) - {m.name for m in known}):  # undeclared: raw name
        lines.append(f"  {name:<{width}}  {trial.metrics[name]:.6g}")
    stats = details.get("stats") or {}
    if stats:
        lines.append("planner counters")
        lines += [f"  {k}: {v}" for k, v in sorted(stats.items())]
    return "\n".join(lines)


def plot_trial(results: Results, trial: TrialRecord, out: Path) -> Path:
    """Draw the trial's path over its map with start and goal (PNG, SVG or PDF by suffix)."""
    from antbench.report.mapplot import save_map_figure

    record = results.maps.get(trial.map_key)
    problem = results.problems.get(trial.problem_key)
    if record is None or problem is None:
        raise ReportError(f"{results.path}: trial {trial.trial_key} has no stored map or problem")
    path = results.paths([trial.trial_key]).get(trial.trial_key)
    length = trial.value("length")
    shown = f"{trial.planner_label} (length {length:.2f})" if math.isfinite(length) else (
        trial.planner_label)  # fmt: skip
    paths = {shown: path} if path is not None and len(path) else {}
    title = f"{record.name}: {trial.planner_label}, seed {trial.seed} ({trial.status})"
    field = results.fields(trial.trial_key).get(PHEROMONE)
    try:
        if field is not None and field.shape == record.blocked.shape:
            return save_pheromone_figure(out, record.grid(), field, path, problem, title)
        return save_map_figure(
            out, record.grid(), paths=paths, start=problem.start, goal=problem.goal, title=title
        )
    except Exception as error:  # a MapError for a bad suffix, OSError for a bad folder
        raise ReportError(f"{out}: cannot draw the trial ({error})") from None


def pheromone_trial_figure(
    grid: Any, field: np.ndarray, path: np.ndarray | None, problem: ProblemRecord, title: str
) -> Any:
    """The trial's stored pheromone over its map with its path and a colour bar."""
    from matplotlib.figure import Figure

    from antbench.report.figures.pheromone import colour_bar, draw_pheromone

    h, w = grid.shape
    figure = Figure(figsize=(6.0 * min(1.0, w / h) + 2.2, 6.0 * min(1.0, h / w) + 0.8))
    figure.set_layout_engine("constrained")
    ax = figure.add_subplot()
    image = draw_pheromone(
        ax, grid, field, path=path, start=problem.start, goal=problem.goal, title=title
    )
    if image is not None:
        colour_bar(figure, image, ax)
    return figure


def save_pheromone_figure(
    out: Path,
    grid: Any,
    field: np.ndarray,
    path: np.ndarray | None,
    problem: ProblemRecord,
    title: str,
) -> Path:
    """`pheromone_trial_figure` saved as PNG, SVG or PDF by the suffix of `out`."""
    from antbench.maps.errors import MapError
    from antbench.report.mapplot import FIGURE_TYPES

    if out.suffix.lower() not in FIGURE_TYPES:
        raise MapError(f"{out}: cannot save a figure as {out.suffix!r}; use .png, .svg or .pdf")
    figure = pheromone_trial_figure(grid, field, path, problem, title)
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=120)
    return out


def _matches(
    results: Results, trial: TrialRecord, planners: Sequence[str], maps: Sequence[str]
) -> bool:
    if planners and trial.planner_label not in planners and trial.planner_name not in planners:
        return False
    if maps:
        record = results.maps.get(trial.map_key)
        name = record.name if record is not None else trial.map_key
        return any(name_matches(name, pattern) for pattern in maps)
    return True


def list_trials(results: Results, planners: Sequence[str] = (), maps: Sequence[str] = ()) -> str:
    """One line per matching trial: key, label, map, seed, status, length; in store order."""
    labels = sorted(
        {t.planner_label for t in results.trials} | {t.planner_name for t in results.trials}
    )
    for name in planners:
        if name not in labels:
            where = f"{results.path}: --planner"
            raise unknown_label(where, name, labels, "planner labels and names")
    map_names = sorted({m.name for m in results.maps.values()})
    for pattern in maps:
        if not any(name_matches(n, pattern) for n in map_names):
            raise ReportError(
                f"{results.path}: --map {pattern!r}: matches no map"
                f"{did_you_mean(pattern, map_names)}{listing('maps', map_names)}"
            )
    chosen = [t for t in results.trials if _matches(results, t, planners, maps)]
    names = {k: m.name for k, m in results.maps.items()}
    rows = [("trial_key", "planner", "map", "seed", "status", "length")]
    for t in chosen:
        length = t.value("length")
        rows.append(
            (
                t.trial_key,
                t.planner_label,
                names.get(t.map_key, t.map_key),
                str(t.seed),
                t.status,
                f"{length:.2f}" if math.isfinite(length) else "-",
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [
        "  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)).rstrip() for r in rows
    ]
    return "\n".join([*lines, f"{len(chosen)} trial(s)"])
