"""`report --planners A,B --maps M1,M2`: a report of part of a store.

Planners are chosen by label; maps by name, by family or by a shell pattern (as `run --only`).
A name that matches nothing is a ReportError with the closest name and every name.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from antbench.maps.checks import did_you_mean, listing, name_matches
from antbench.report.errors import ReportError, unknown_label
from antbench.results.reader import Results


def split(text: str | Sequence[str] | None) -> list[str]:
    """'a,b' or ['a', 'b,c'] -> ['a', 'b', 'c'] (empty items dropped)."""
    if text is None:
        return []
    parts = [text] if isinstance(text, str) else list(text)
    return [item.strip() for part in parts for item in part.split(",") if item.strip()]


def _unknown(what: str, name: str, choices: Sequence[str], where: str) -> ReportError:
    return ReportError(
        f"{where}: {what} {name!r} matches nothing{did_you_mean(name, choices)}"
        f"{listing(what + 's', choices)}"
    )


def select(
    results: Results,
    planners: Sequence[str] = (),
    maps: Sequence[str] = (),
    *,
    where: str = "",
) -> Results:
    """The part of `results` with these planner labels and maps (all when a list is empty)."""
    where = where or str(results.path)
    labels = list(dict.fromkeys(t.planner_label for t in results.trials))
    for label in planners:
        if label not in labels:
            raise unknown_label(f"{where}: --planners", label, labels)
    names = sorted({m.name for m in results.maps.values()})
    families = sorted({m.family for m in results.maps.values()})
    chosen_maps: set[str] = set()
    for pattern in maps:
        found = {
            key
            for key, m in results.maps.items()
            if name_matches(m.name, pattern) or m.family == pattern
        }
        if not found:
            raise _unknown("map", pattern, [*names, *families], f"{where}: --maps")
        chosen_maps |= found
    keep_labels = set(planners) if planners else None
    trials = [
        t
        for t in results.trials
        if (keep_labels is None or t.planner_label in keep_labels)
        and (not maps or t.map_key in chosen_maps)
    ]
    if not trials:
        raise ReportError(f"{where}: no trial of the chosen planners on the chosen maps")
    used_maps = {t.map_key for t in trials}
    used_problems = {t.problem_key for t in trials}
    return replace(
        results,
        trials=trials,
        maps={k: m for k, m in results.maps.items() if k in used_maps},
        problems={k: p for k, p in results.problems.items() if k in used_problems},
    )
