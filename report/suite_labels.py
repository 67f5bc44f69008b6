"""The suite's planner labels in suite order, and which labels run with their planner's defaults.

Both facts are stored when a run begins (`run_labels`: each label in suite order, with whether the
suite sets any parameter for it; `antbench.results.labels`): the trials table holds the order
trials finished in and every parameter with its value, but not which order the suite listed its
labels in, nor which values a planner chose by default. A run stored before `run_labels` existed
has only its suite text (`suite_runs.suite_text`): its `[[planners]]` entries are then read with
tomllib, a `grid` entry's labels matched to stored labels by their parameter values. Nothing here
imports the harness or a planner.
"""

from __future__ import annotations

import itertools
import json
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from antbench.report.errors import unknown_label
from antbench.results.reader import Results

# An entry that sets none of these keys runs its planner with the planner's defaults.
PARAMETER_KEYS = ("params", "none", "grid")


@dataclass(frozen=True)
class SuiteLabels:
    """Every stored label in suite order, and those known to run with their planner's defaults.

    `order`: the labels of each run's `[[planners]]` entries in the order written (runs by run
    id), then the stored labels no suite text names, in the order their first trial was stored.
    `defaults`: the labels of entries that set no `params`, `none` or `grid`, and every label of
    the same planner whose stored parameters equal one of those.
    """

    order: tuple[str, ...]
    defaults: frozenset[str]

    @property
    def first(self) -> str:
        return self.order[0]

    def check(self, label: str, what: str) -> str:
        """The label if the store has it; else the ReportError of an unknown label, `what` (the
        file and option) first."""
        if label in self.order:
            return label
        raise unknown_label(what, label, self.order)


def params_key(params: dict[str, Any]) -> str:
    """A label's parameters as comparable text (equal parameters, equal text)."""
    return json.dumps(params, sort_keys=True, default=str)


def suite_labels(results: Results) -> SuiteLabels:
    """Read the label order and the default-parameter labels of a store (see SuiteLabels)."""
    stored = list(dict.fromkeys(t.planner_label for t in results.trials))
    names = results.planner_names()
    params = {}
    for trial in results.trials:
        params.setdefault(trial.planner_label, trial.params)
    recorded: dict[int, list[tuple[str, bool]]] = {}
    for record in results.label_records:
        if names.get(record.label) == record.planner_name:
            recorded.setdefault(record.run_id, []).append((record.label, record.defaults))
    order: list[str] = []
    defaults: set[str] = set()
    for run in sorted(results.runs, key=lambda r: r.run_id):
        if run.run_id in recorded:
            labels = recorded[run.run_id]
        else:  # written before `run_labels`: the suite text says it
            labels = list(_text_labels(run.suite_text, stored, names, params))
        for found, sets_nothing in labels:
            if found not in order:
                order.append(found)
            if sets_nothing:
                defaults.add(found)
    order += [label for label in stored if label not in order]
    default_params = {(names[label], params_key(params[label])) for label in defaults}
    defaults |= {
        label for label in stored if (names[label], params_key(params[label])) in default_params
    }
    return SuiteLabels(order=tuple(order), defaults=frozenset(defaults))


def _text_labels(
    text: str | None,
    stored: list[str],
    names: dict[str, str],
    params: dict[str, dict[str, Any]],
) -> Iterator[tuple[str, bool]]:
    """(stored label, the entry sets no parameter) of each label a suite text names."""
    for entry in _planner_entries(text):
        for label, chosen in _entry_labels(entry):
            found = _stored_label(label, chosen, entry["planner"], stored, names, params)
            if found is not None:
                yield found, not any(entry.get(key) for key in PARAMETER_KEYS)


def _planner_entries(text: str | None) -> list[dict[str, Any]]:
    """A suite text's `[[planners]]` tables that name a planner; none if it does not parse."""
    try:
        data = tomllib.loads(text or "")
    except tomllib.TOMLDecodeError:
        return []
    entries = data.get("planners")
    if not isinstance(entries, list):
        return []
    return [e for e in entries if isinstance(e, dict) and isinstance(e.get("planner"), str)]


def _entry_labels(entry: dict[str, Any]) -> Iterator[tuple[str, dict[str, Any] | None]]:
    """(label, grid values) per label of an entry, in suite order; grid values None without one."""
    label = entry.get("label", entry["planner"])
    if not isinstance(label, str):
        return
    grid = entry.get("grid")
    if not isinstance(grid, dict) or not grid:
        yield label, None
        return
    if not all(isinstance(values, list) and values for values in grid.values()):
        return
    for combo in itertools.product(*grid.values()):
        yield label, dict(zip(grid.keys(), combo, strict=True))


def _stored_label(
    label: str,
    grid_values: dict[str, Any] | None,
    planner: str,
    stored: list[str],
    names: dict[str, str],
    params: dict[str, dict[str, Any]],
) -> str | None:
    """The stored label an entry (or one grid combination of it) produced, if it is in the store.

    A grid label is `label[k=v,...]`: the stored label of that planner with that prefix whose
    parameters hold the combination's values.
    """
    if grid_values is None:
        return label if label in names and names[label] == planner else None
    for candidate in stored:
        if names[candidate] != planner or not candidate.startswith(f"{label}["):
            continue
        if all(params[candidate].get(k) == v for k, v in grid_values.items()):
            return candidate
    return None
