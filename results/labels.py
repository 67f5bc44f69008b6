"""What a store says about its planner labels and what its suites asked the report to compare.

Written when a run begins (`run_labels`, `suite_runs.report_json`; docs/results-schema.md): each
label's planner, the planner's declared family and standing, the parameters the suite set for it
and whether it runs with the planner's defaults, in the suite's order; and the suite's `[report]`
table. A reader needs neither the suite text parsed again nor the planners installed.

A store written before these existed has no such rows (`LabelRecord`s are then empty) and its
metric declarations lack `role`, `source` and `headline`: `complete_declarations` takes those
from the installed declarations of the same name (the harness's, and those of the installed
planners the store names), the only case in which reading a store imports a planner class.
"""

from __future__ import annotations

import functools
import json
import sqlite3
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from antbench.results.connection import has_table

# The declaration keys a writer added with planner-declared metrics.
NEW_KEYS = ("role", "source", "headline")
# What a planner that declares no `iteration` counts in.
PLAIN_ITERATIONS = "iterations"
_ARTICLES = ("one ", "a ", "an ")


def iteration_unit(declared: str) -> str:
    """The plural noun a planner's iterations are counted in, from its declared `iteration`
    (docs/contract.md): the declaration's head, without its leading "one" and up to the first
    ":", "(", "," or ";", its last word made plural. "one colony iteration: all ants walk, ..."
    -> "colony iterations"; "one node expansion" -> "node expansions"; "" -> "iterations"."""
    head = str(declared or "").strip()
    for stop in ":(,;":
        head = head.split(stop, 1)[0]
    head = " ".join(head.split())
    for article in _ARTICLES:
        if head.lower().startswith(article):
            head = head[len(article) :]
            break
    if not head:
        return PLAIN_ITERATIONS
    if head.endswith("s") and not head.endswith(("ss", "us")):
        return head  # already plural ("iterations", "samples")
    return head + ("es" if head.endswith(("s", "x", "ch", "sh")) else "s")


@dataclass(frozen=True)
class LabelRecord:
    """One label of one run's suite (`run_labels`), in the suite's order."""

    run_id: int
    position: int
    label: str
    planner_name: str
    family: str  # Planner.family ("" when the planner declares none)
    standing: str  # Planner.standing: "candidate", "reference", "standard" or ""
    params: dict[str, Any] = field(default_factory=dict)  # as the suite sets them
    defaults: bool = False  # the suite sets no parameter: the planner's defaults
    metrics: tuple[str, ...] = ()  # the metrics the planner declares (`Planner.metrics`)
    # what one iteration of the planner is (`Planner.iteration`); "" when it declares none or
    # the store was written before the column existed
    iteration: str = ""


def _json(text: Any, default: Any) -> Any:
    try:
        value = json.loads(text) if text else default
    except (TypeError, ValueError):
        return default
    return value if isinstance(value, type(default)) else default


def read_labels(conn: sqlite3.Connection) -> list[LabelRecord]:
    """Every stored label row, by run and suite position; [] for a store without the table."""
    if not has_table(conn, "run_labels"):
        return []
    columns = {row[1] for row in conn.execute("PRAGMA table_info(run_labels)")}
    iteration = "iteration" if "iteration" in columns else "NULL"
    rows = conn.execute(
        "SELECT run_id, position, planner_label, planner_name, family, standing, params_json, "
        f"defaults, metrics_json, {iteration} FROM run_labels ORDER BY run_id, position"
    )
    out = []
    for run_id, position, label, name, family, standing, params, defaults, metrics, text in rows:
        out.append(
            LabelRecord(
                run_id=int(run_id),
                position=int(position),
                label=str(label),
                planner_name=str(name),
                family=str(family or ""),
                standing=str(standing or ""),
                params=_json(params, {}),
                defaults=bool(defaults),
                metrics=tuple(str(n) for n in _json(metrics, [])),
                iteration=str(text or ""),
            )
        )
    return out


def read_report_settings(conn: sqlite3.Connection) -> dict[int, dict[str, Any]]:
    """run_id -> the run's stored `[report]` table ({} when the store predates it)."""
    columns = {row[1] for row in conn.execute("PRAGMA table_info(suite_runs)")}
    if "report_json" not in columns:
        return {}
    query = "SELECT run_id, report_json FROM suite_runs ORDER BY run_id"
    return {int(run_id): _json(text, {}) for run_id, text in conn.execute(query)}


def complete_declarations(
    declared: Iterable[Mapping[str, Any]], planner_names: Iterable[str]
) -> list[dict[str, Any]]:
    """Declarations read from a store, each with `role`, `source` and `headline`: a store
    written before they were declared gets them from the installed declaration of that name
    (the harness's own, or one of the store's planners'), else the harness's defaults."""
    declared = [dict(d) for d in declared]
    _complete_iteration_units(declared)
    if all(all(key in d for key in NEW_KEYS) for d in declared):
        return declared
    installed = _installed(planner_names)
    for values in declared:
        found = installed.get(values.get("name"))
        for key in NEW_KEYS:
            if key not in values and found is not None:
                values[key] = found[key]
    return declared


def iteration_count(value: float, unit: str) -> str:
    """'1 colony iteration', '44 colony iterations': a whole count in a planner's unit."""
    count = int(value)
    if count != 1:
        return f"{count:,} {unit}"
    for plural, cut in (("ses", 2), ("xes", 2), ("ches", 2), ("shes", 2), ("s", 1)):
        if unit.endswith(plural):
            return f"1 {unit[:-cut]}"
    return f"1 {unit}"


@functools.cache
def installed_iteration(planner_name: str) -> str:
    """What one iteration is for the installed planner of this name (`Planner.iteration`), for a
    store written before `run_labels.iteration`; "" when it is not installed or is a
    module:Class target (reading a store imports no module by path)."""
    if ":" in planner_name:
        return ""
    from antbench.planners import registry
    from antbench.planners.errors import PlannerError

    try:
        return str(registry.load(planner_name).iteration or "")
    except PlannerError:
        return ""


def _complete_iteration_units(declared: list[dict[str, Any]]) -> None:
    """A harness metric that counts the planner's iterations was stored without a unit before
    that unit was declared (`catalogue.ITERATIONS`): it takes the harness's unit of today."""
    from antbench.results.catalogue import HARNESS, ITERATIONS

    counted = {m.name for m in HARNESS if m.unit == ITERATIONS}
    for values in declared:
        if values.get("name") in counted and not values.get("unit"):
            values["unit"] = ITERATIONS


def _installed(planner_names: Iterable[str]) -> dict[str, dict[str, Any]]:
    """Declarations by name: the installed catalogue's and those of the installed planners of
    these names (a planner that is not installed, or fails to load, adds nothing)."""
    from antbench.planners import registry
    from antbench.planners.errors import PlannerError
    from antbench.results.catalogue import Metric, catalogue, planner_metrics
    from antbench.results.errors import ResultsError

    out = {name: metric.declaration() for name, metric in catalogue().items()}
    for name in dict.fromkeys(planner_names):
        if ":" in name:  # a module:Class target: reading a store never imports a module by path
            continue
        try:
            metrics: list[Metric] = planner_metrics([registry.load(name)])
        except (PlannerError, ResultsError):
            continue
        for metric in metrics:
            out.setdefault(metric.name, metric.declaration())
    return out


@functools.cache
def installed_class_facts(planner_name: str) -> tuple[str, str, tuple[str, ...]]:
    """(family, standing, metric names) the installed class of a stored planner name declares,
    for a store written before `run_labels`; nothing when it is not installed or is a
    module:Class target (reading a store imports no module by path)."""
    if ":" in planner_name:
        return "", "", ()
    from antbench.planners import registry
    from antbench.planners.errors import PlannerError

    try:
        cls = registry.load(planner_name)
    except PlannerError:
        return "", "", ()
    return str(cls.family or ""), str(cls.standing or ""), tuple(m.name for m in cls.metrics)
