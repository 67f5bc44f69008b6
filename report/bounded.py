"""Which problems get figures of their own (a path map, an anytime and a budget figure each).

All of them in a store of a few problems (the default suite's 18); in a larger one a bounded
choice per map family: two figures per problem made a 148 MB page of 2,008 figures for 1,000
problems, while the families' own figures (convergence, anytime, distributions) and the tables
already cover every problem. The choice shows where the planners differ most, so the figures drawn
are the ones that carry information; the caption says how they were chosen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from antbench.results.reader import Results, TrialRecord

# figures of one per-problem kind at most; a store with no more problems draws every one
MAX_PROBLEM_FIGURES = 24


@dataclass(frozen=True)
class ProblemChoice:
    """The problems drawn one by one, in page order (family, then map), out of `total`."""

    problems: tuple[str, ...]
    total: int

    @property
    def bounded(self) -> bool:
        return len(self.problems) < self.total

    def note(self) -> str:
        """The caption's sentence on the choice ("" when every problem is drawn)."""
        if not self.bounded:
            return ""
        return (
            f" One of the {len(self.problems)} of the store's {self.total} problems drawn one by "
            "one: per map family, those where the planners' success rates differ most, then "
            "their median gaps (the family's own figures and the tables cover every problem)."
        )


def _spread(trials: list[TrialRecord]) -> tuple[float, float]:
    """(range of the labels' success rates, range of their median gaps) on one problem."""
    by_label: dict[str, list[TrialRecord]] = {}
    for trial in trials:
        by_label.setdefault(trial.planner_label, []).append(trial)
    rates = [np.mean([t.success for t in group]) for group in by_label.values()]
    gaps = []
    for group in by_label.values():
        values = [t.value("gap") for t in group if t.success]
        values = [v for v in values if not math.isnan(v)]
        if values:
            gaps.append(float(np.median(values)))
    return (
        float(max(rates) - min(rates)) if rates else 0.0,
        float(max(gaps) - min(gaps)) if len(gaps) > 1 else 0.0,
    )


def choose_problems(results: Results, limit: int = MAX_PROBLEM_FIGURES) -> ProblemChoice:
    """Every problem when there are at most `limit`; else up to `limit` of them, an equal share
    per map family (the families in name order, the leftover places to the first ones), each
    family's problems ranked by `_spread`, largest first, then by map and problem name."""
    by_problem: dict[str, list[TrialRecord]] = {}
    for trial in results.trials:
        by_problem.setdefault(trial.problem_key, []).append(trial)

    def name(key: str) -> tuple[str, str]:
        problem = results.problems.get(key)
        record = results.maps.get(problem.map_key) if problem else None
        return (record.name if record else "", problem.name if problem else key)

    def family(key: str) -> str:
        return results.family_of(by_problem[key][0])

    ordered = sorted(by_problem, key=lambda k: (family(k), *name(k)))
    if len(ordered) <= limit:
        return ProblemChoice(tuple(ordered), len(ordered))
    families: dict[str, list[str]] = {}
    for key in ordered:
        families.setdefault(family(key), []).append(key)
    share, extra = divmod(limit, len(families))
    chosen: set[str] = set()
    for index, members in enumerate(families.values()):
        ranked = sorted(members, key=lambda k: (*(-s for s in _spread(by_problem[k])), *name(k)))
        chosen.update(ranked[: share + (index < extra)])
    return ProblemChoice(tuple(k for k in ordered if k in chosen), len(ordered))
