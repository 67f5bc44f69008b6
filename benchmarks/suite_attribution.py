"""A suite's `[report.attribution]` table: which label adds or removes which mechanism
(docs/suites.md, "[report] attribution").

The report credits each of the paper's claims to the mechanisms that carry it (`antbench.report.
attribution`); it knows no planner and no parameter, so the suite declares, for each label, the
label it is measured against (`base`) and the one mechanism it `adds` to it or `removes` from it;
which mechanisms are readings of ours, with the sentence the report prints for each; and the
labels the paper's claims are judged against besides the reference (`against`: Ant System with
the candidate's own dead-end handling), each with what it shares with the candidate.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from antbench.benchmarks.suite_values import SuiteChecker
from antbench.maps.checks import unknown_name

ATTRIBUTION_KEYS = ("labels", "readings", "against")
ROW_KEYS = ("label", "base", "adds", "removes")
WAYS = ("adds", "removes")


def read_attribution(check: SuiteChecker, raw: Any, labels: Sequence[str]) -> dict[str, Any]:
    """The checked table as the store keeps it: {"labels": [{label, base, adds|removes}],
    "readings": {mechanism: sentence}, "against": {label: sentence}}."""
    where = "report.attribution"
    table = check.table(where, raw)
    check.known_keys(table, ATTRIBUTION_KEYS, f"{where}.")
    rows = table.get("labels", [])
    if not isinstance(rows, list) or not rows:
        raise check.fail(f"{where}.labels", rows, "must be a non-empty list of tables")
    out_rows: list[dict[str, str]] = []
    seen: set[str] = set()
    for i, row in enumerate(rows):
        key = f"{where}.labels[{i}]"
        row = check.table(key, row)
        check.known_keys(row, ROW_KEYS, f"{key}.")
        label = _label(check, f"{key}.label", row.get("label"), labels)
        base = _label(check, f"{key}.base", row.get("base"), labels)
        if label == base:
            raise check.fail(f"{key}.base", base, "is the row's own label")
        if label in seen:
            raise check.fail(f"{key}.label", label, "is declared twice")
        seen.add(label)
        ways = [way for way in WAYS if way in row]
        if len(ways) != 1:
            raise check.fail(key, row, "must name exactly one of 'adds' or 'removes'")
        mechanism = check.text(f"{key}.{ways[0]}", row[ways[0]])
        out_rows.append({"label": label, "base": base, ways[0]: mechanism})
    mechanisms = {row.get("adds") or row.get("removes") for row in out_rows}
    readings = check.table(f"{where}.readings", table.get("readings", {}))
    for mechanism, sentence in readings.items():
        if mechanism not in mechanisms:
            problem = unknown_name("mechanism", mechanism, sorted(mechanisms), "mechanisms")
            raise check.fail(f"{where}.readings.{mechanism}", sentence, problem)
        check.text(f"{where}.readings.{mechanism}", sentence)
    against = check.table(f"{where}.against", table.get("against", {}))
    for label, sentence in against.items():
        _label(check, f"{where}.against", label, labels)
        check.text(f"{where}.against.{label}", sentence)
    return {"labels": out_rows, "readings": dict(readings), "against": dict(against)}


def _label(check: SuiteChecker, key: str, value: Any, labels: Sequence[str]) -> str:
    if value is None:
        raise check.fail(key, value, "is missing")
    text = check.text(key, value)
    if text not in labels:
        raise check.fail(key, value, unknown_name("planner label", text, list(labels)))
    return text
