"""The report's newer figure sections (pheromone, frame strips, anytime and budget), each as
(section, stem, title, caption, build) builders that `antbench.report.build` draws in page order.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from matplotlib.figure import Figure

from antbench.report.bounded import ProblemChoice
from antbench.report.figures.anytime import (
    anytime_figure,
    anytime_problems_figure,
    budget_axis,
    budget_figure,
)
from antbench.report.figures.frames import frame_labels, frame_strip_figure
from antbench.report.figures.pheromone import field_labels, pheromone_figure, trail_note
from antbench.report.figures.style import Styles, figure_stem
from antbench.results.fields import FRAMES, PHEROMONE
from antbench.results.reader import Results, TrialRecord

# (section, file stem, title, caption, draw): a figure the report may hold (None: nothing to draw)
Builder = tuple[str, str, str, str, Callable[[], Figure | None]]


FRAMES_CAPTION = (
    "The best path so far of one run per map family (the label's median-length success on the "
    "main problem of the family's largest map, when its frames are stored) after 1, 5, 10, 25 "
    "and 50 iterations and at the end of the run, as the run recorded them: the colony keeps "
    "its best path after those iterations, stored beside its pheromone field for the trials the "
    "suite's `[report] pheromone` keeps. A store written before the colonies recorded their "
    "frames has none, and its colonies draw no strip."
)


def frame_builders(results: Results, styles: Styles) -> list[Builder]:
    """One frame strip per label with stored frames."""
    with_frames = results.field_trials(FRAMES)
    return [
        (
            "Colony over iterations",
            f"frames-{figure_stem(label)}",
            f"{label}: the best path over the iterations",
            FRAMES_CAPTION,
            lambda label=label: frame_strip_figure(results, label, styles, with_frames),
        )
        for label in (frame_labels(results, with_frames) if with_frames else [])
    ]


PHEROMONE_CAPTION = (
    "The final pheromone of one run of {label} per map family, on the main problem of the "
    "family's largest map, drawn over the map (log colours over the top four decades; dimmer "
    "cells show the map) with the path that run returned (white). Per cell: the sum of the "
    "pheromone on the legal moves into it. The run is the label's median-length trial when its "
    'field is stored (the suite\'s `[report] pheromone`, by default "median"), else the stored '
    "one with the lowest seed."
)


def pheromone_builders(results: Results) -> list[Builder]:
    """One pheromone figure per label with stored fields."""
    with_field = results.field_trials(PHEROMONE)
    return [
        (
            "Pheromone",
            f"pheromone-{figure_stem(label)}",
            f"Pheromone of {label}",
            PHEROMONE_CAPTION.format(label=label) + trail_note(results, label, with_field),
            lambda label=label: pheromone_figure(results, label, with_field),
        )
        for label in (field_labels(results, with_field) if with_field else [])
    ]


ANYTIME_CAPTION = (
    "Left: length of the best path so far{relative}, median (line) and interquartile band over "
    "the trials that have a path at that moment, so a curve starts at its label's first "
    "solution. Right: the share of trials that have a path by then (the rest are unsolved). "
    "Time is each planner's own clock from its start; in a budget sweep only each label's "
    "largest budget enters."
)
ANYTIME_PROBLEMS_CAPTION = (
    "Each problem of the family as in the family's anytime figure: left of each pair, length of "
    "the best path so far{relative} (median line, interquartile band over the trials that have a "
    "path at that moment); right, the share of trials that have a path by then. Every panel shares "
    "the time axis (each planner's own clock, log scale) and every right panel the share axis; "
    '"more join later" marks a problem where a label\'s solved set grows after its first '
    "solution, so a rise can be a slower trial joining."
)
BUDGET_CAPTION = (
    "Planner Arena style, from the budget sweep: left, the share of trials solved within each "
    "budget (95% Wilson intervals); right, the median length of the solved trials{relative} with "
    "interquartile bars. Every budget is its own set of trials."
)


def _relative(results: Results, trials: Sequence[TrialRecord]) -> str:
    if all((p := results.problems.get(t.problem_key)) and p.optimal_cost for t in trials):
        return " relative to the optimum"
    return ""


def _problem_title(results: Results, problem_key: str) -> str:
    problem = results.problems.get(problem_key)
    record = results.maps.get(problem.map_key) if problem else None
    map_name = record.name if record else "?"
    name = problem.name if problem else problem_key[:12]
    return map_name if name == map_name else f"{map_name} ({name})"


def anytime_builders(results: Results, styles: Styles, choice: ProblemChoice) -> list[Builder]:
    """Anytime figures per family and per chosen problem (`antbench.report.bounded`); budget
    figures when the store has a sweep."""
    by_family: dict[str, list[TrialRecord]] = {}
    by_problem: dict[str, list[TrialRecord]] = {}
    for t in results.trials:
        by_family.setdefault(results.family_of(t), []).append(t)
        by_problem.setdefault(t.problem_key, []).append(t)
    chosen_problems = set(choice.problems)
    problems = sorted((k for k in by_problem if k in chosen_problems),
                      key=lambda k: (results.family_of(by_problem[k][0]),
                                     _problem_title(results, k)))  # fmt: skip
    builders: list[Builder] = []
    for kind, figure, caption in (
        ("Anytime", anytime_figure, ANYTIME_CAPTION),
        ("Budget", budget_figure, BUDGET_CAPTION),
    ):
        if kind == "Budget" and budget_axis(results.trials) is None:
            continue
        for family in results.families:
            chosen = by_family[family]
            builders.append(
                (
                    kind,
                    f"{kind.lower()}-{figure_stem(family)}",
                    f"{kind} on {family} maps",
                    caption.format(relative=_relative(results, chosen)),
                    lambda f=figure, c=chosen, w=f"{family} maps": f(results, c, styles, w),
                )
            )
        if kind == "Anytime":  # small multiples: one figure per family, a pair of panels a problem
            builders += _anytime_per_problem(results, styles, choice, problems, by_problem)
            continue
        for key in problems:
            chosen, where = by_problem[key], _problem_title(results, key)
            builders.append(
                (
                    f"{kind} per problem",
                    f"{kind.lower()}-problem-{figure_stem(where)}-{key[:8]}",
                    f"{kind} on {where}",
                    caption.format(relative=_relative(results, chosen)) + choice.note(),
                    lambda f=figure, c=chosen, w=where: f(results, c, styles, w, small=True),
                )
            )
    return builders


def _anytime_per_problem(
    results: Results,
    styles: Styles,
    choice: ProblemChoice,
    problems: Sequence[str],
    by_problem: dict[str, list[TrialRecord]],
) -> list[Builder]:
    """The chosen problems' anytime panels, one small-multiples figure per map family of two
    problems or more."""
    by_family: dict[str, list[str]] = {}
    for key in problems:
        by_family.setdefault(results.family_of(by_problem[key][0]), []).append(key)
    builders: list[Builder] = []
    for family, keys in by_family.items():
        if len(keys) < 2:  # the family's own anytime figure is its one problem's
            continue
        chosen = [(_problem_title(results, k), by_problem[k]) for k in keys]
        every = [t for k in keys for t in by_problem[k]]
        builders.append(
            (
                "Anytime per problem",
                f"anytime-problems-{figure_stem(family)}",
                f"Anytime per problem on {family} maps",
                ANYTIME_PROBLEMS_CAPTION.format(relative=_relative(results, every)) + choice.note(),
                lambda c=chosen, f=family: anytime_problems_figure(results, c, styles, f),
            )
        )
    return builders
