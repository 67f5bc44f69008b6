"""Schema 5's trial layout (antbench.results.trial_layout): what a label's trials share is stored
once, and every column of every trial reads back through the `trials` view exactly as the harness
wrote it, for every installed planner."""

from __future__ import annotations

import json
import math
import sqlite3
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, parse_trusted

from antbench.benchmarks.execute import run_trial
from antbench.planners import registry
from antbench.results.reader import load_results
from antbench.results.schema import PAGE_SIZE
from antbench.results.store import ResultStore
from antbench.results.trial_layout import TRIAL_COLUMNS

ENV = {"antbench_version": "0", "host": "h", "cpu": "c"}
PLANNERS = sorted(registry.available())
# columns the store gives a row, not the harness
ASSIGNED = {"run_id", "trial_id"}


def _suite(planners, seeds: int = 2):
    labels = "".join(
        f'[[planners]]\nplanner = "{name}"\nbudget = {{ iterations = 5, seconds = 0.5 }}\n'
        for name in planners
    )
    return parse_trusted(f'name = "layout"\nseeds = {seeds}\n' + WALL_MAP + OPEN_MAP + labels)


def _store(path: Path, suite, rows):
    with ResultStore(path) as store:
        run_id = store.begin_run(suite, ENV, backend="local", workers=1, planned=0, skipped=0)
        for row in rows:
            store.add_trial(run_id, row)
        store.end_run(run_id, "finished")
    return run_id


def _stored(path: Path) -> dict[str, dict]:
    conn = sqlite3.connect(path)
    conn.row_factory = sqlite3.Row
    try:
        return {r["trial_key"]: dict(r) for r in conn.execute("SELECT * FROM trials")}
    finally:
        conn.close()


def _same(stored, written) -> bool:
    """Equal in value and kind (a REAL column holds an integer budget as a float, as before)."""
    if isinstance(written, float) and math.isnan(written):
        return isinstance(stored, float) and math.isnan(stored)
    if isinstance(written, bool):
        written = int(written)
    return stored == written and (written is None or isinstance(stored, type(written) | float))


@pytest.mark.timeout(600)
def test_every_column_of_every_planner_reads_back_as_the_harness_wrote_it(tmp_path):
    suite = _suite(PLANNERS)
    rows = [run_trial(trial) for trial in suite.trials()]
    assert {row["planner_name"] for row in rows} == set(PLANNERS)
    db = tmp_path / "r.db"
    _store(db, suite, rows)
    stored = _stored(db)
    assert list(next(iter(stored.values()))) == list(TRIAL_COLUMNS)  # schema 4's order
    for row in rows:
        back = stored[row["trial_key"]]
        for column in TRIAL_COLUMNS:
            if column in ASSIGNED:
                continue
            written = row.get(column)
            assert _same(back[column], written), (row["planner_name"], column)
    conn = sqlite3.connect(db)
    seeds: dict[str, set[int]] = {}
    for key, seed in conn.execute("SELECT trial_key, seed FROM trial_seeds"):
        seeds.setdefault(key, set()).add(seed)
    conn.close()
    assert seeds == {row["trial_key"]: set(row["seeds"]) for row in rows}
    assert any(len(row["seeds"]) > 1 for row in rows)  # a deterministic planner's stand-ins
    results = load_results(db)
    assert [t.trial_key for t in results.trials] == [row["trial_key"] for row in rows]  # order
    for row in rows:
        key = row["trial_key"]
        record = next(t for t in results.trials if t.trial_key == key)
        assert record.metrics == {k: float(v) for k, v in row["metrics"].items()}
        assert record.params_json == row["params_json"]
        assert record.seeds == tuple(sorted(row["seeds"]))  # what pairing reads
        assert results.details(key)["stats"] == json.loads(row.get("stats_json") or "{}")
    conn = sqlite3.connect(db)
    # one configuration per label, one id per problem, few counter layouts; the page size
    configs = conn.execute("SELECT COUNT(*) FROM trial_configs").fetchone()[0]
    problems = conn.execute("SELECT COUNT(*) FROM problem_ids").fetchone()[0]
    assert configs == len(PLANNERS) and problems == 2
    assert conn.execute("PRAGMA page_size").fetchone()[0] == PAGE_SIZE
    # every finish time as an integer of milliseconds, rebuilt to the text written
    assert conn.execute(
        "SELECT COUNT(*) FROM trial_rows WHERE typeof(finished_at) != 'integer'"
    ).fetchone() == (0,)
    # the map key is the problem's: not kept in the row
    assert (
        conn.execute("SELECT COUNT(*) FROM trial_rows WHERE map_key IS NOT NULL").fetchone()[0] == 0
    )
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    conn.close()


ODD_STATS = {
    "plain": {"a": 1, "b": 2.5, "c": 1 / 3, "d": None, "e": True, "f": "text", "g": -0.0},
    "nan": {"a": math.nan, "b": 1},  # json.dumps writes NaN, which SQLite's JSON refuses
    "unicode key": {"größe": 1},  # json.dumps escapes it, SQLite's json_quote does not
    "quote in key": {'a"b': 1, "c\\d": 2},
    "nested": {"a": [1, 2.5, {"b": None}], "c": {"d": 1e300}},
    "empty": {},
}


def _rows_with(suite, stats_texts):
    rows = []
    for trial, text in zip(suite.trials(), stats_texts, strict=False):
        row = run_trial(trial)
        row["stats_json"] = text
        rows.append(row)
    return rows


def test_counters_the_split_cannot_rebuild_are_kept_whole(tmp_path):
    texts = [json.dumps(v, sort_keys=True) for v in ODD_STATS.values()]
    texts += ["[1, 2]", "not json", None, '{"b": 1, "a": 2}', '{"a":1}']  # not as json.dumps
    suite = _suite(["astar", "aco-classic"], seeds=5)
    rows = _rows_with(suite, texts)
    assert len(rows) == len(texts)
    db = tmp_path / "r.db"
    _store(db, suite, rows)
    stored = _stored(db)
    for row in rows:
        assert stored[row["trial_key"]]["stats_json"] == row["stats_json"], row["stats_json"]
    conn = sqlite3.connect(db)
    split = dict(conn.execute("SELECT trial_key, stats_layout IS NOT NULL FROM trial_rows"))
    conn.close()
    by_text = {row["stats_json"]: split[row["trial_key"]] for row in rows}
    assert by_text[texts[0]] and by_text['{"b": 1, "a": 2}']  # in its own order, rebuilt
    for name in ("nan", "unicode key", "empty"):
        assert not by_text[json.dumps(ODD_STATS[name], sort_keys=True)], name


def test_rows_written_and_changed_through_the_view_read_back_exactly(tmp_path):
    suite = _suite(["aco-classic"], seeds=2)
    rows = [run_trial(trial) for trial in suite.trials()]
    odd_times = ["2026-12-24T18:15:59.492123+00:00", "yesterday", None]
    for row, finished in zip(rows[1:], odd_times, strict=True):
        row["finished_at"] = finished
    db = tmp_path / "r.db"
    _store(db, suite, rows)
    first, second = rows[0]["trial_key"], rows[1]["trial_key"]
    conn = sqlite3.connect(db)
    with conn:
        # another map key than the problem's (a hand edit) is kept in the row
        conn.execute(
            "UPDATE trials SET params_json = '{\"x\": 1}', map_key = 'elsewhere', seed = 99 "
            "WHERE trial_key = ?",
            (first,),
        )
    stored = _stored(db)
    assert stored[first]["params_json"] == '{"x": 1}' and stored[first]["seed"] == 99
    # the seeds it stands for are those written, whatever its own seed became
    stood = conn.execute("SELECT seed FROM trial_seeds WHERE trial_key = ?", (first,)).fetchall()
    assert stood == [(rows[0]["seed"],)]
    assert stored[first]["map_key"] == "elsewhere"
    assert stored[second]["params_json"] == rows[1]["params_json"]
    assert stored[second]["map_key"] == rows[1]["map_key"]
    assert conn.execute("SELECT COUNT(*) FROM trial_configs").fetchone()[0] == 2
    with conn:
        conn.execute("DELETE FROM trials WHERE trial_key = ?", (second,))
    assert set(_stored(db)) == {first, *(r["trial_key"] for r in rows[2:])}
    kept = _stored(db)
    assert [kept[r["trial_key"]]["finished_at"] for r in rows[2:]] == odd_times[1:]
    assert kept[first]["finished_at"] == rows[0]["finished_at"]
    # a key stored already: refused, never replaced
    with pytest.raises(sqlite3.IntegrityError), conn:
        conn.execute(
            "INSERT INTO trials (trial_key, planner_label, seed) VALUES (?, 'x', 1)", (first,)
        )
    assert _stored(db)[first]["seed"] == 99
    conn.close()


def test_metric_values_written_by_sql_read_back_with_the_stored_ones(tmp_path):
    """A trial's values are one row of `metric_rows`; `trial_metrics` still takes an INSERT,
    UPDATE or DELETE, a metric with no column yet as a row of `trial_value_rows`."""
    suite = _suite(["aco-classic"], seeds=1)
    rows = [run_trial(trial) for trial in suite.trials()]
    db = tmp_path / "r.db"
    _store(db, suite, rows)
    key = rows[0]["trial_key"]
    conn = sqlite3.connect(db)
    with conn:
        conn.execute("INSERT INTO trial_metrics VALUES (?, 'energy_j', 1.25)", (key,))
        conn.execute(
            "UPDATE trial_metrics SET value = 7.5 WHERE trial_key = ? AND metric = 'turns'", (key,)
        )
        conn.execute("DELETE FROM trial_metrics WHERE trial_key = ? AND metric = 'length'", (key,))
    back = dict(conn.execute("SELECT metric, value FROM trial_metrics WHERE trial_key = ?", (key,)))
    expected = {k: float(v) for k, v in rows[0]["metrics"].items() if k != "length"}
    assert back == {**expected, "turns": 7.5, "energy_j": 1.25}
    assert conn.execute("SELECT COUNT(*) FROM trial_value_rows").fetchone() == (1,)
    with pytest.raises(sqlite3.IntegrityError), conn:  # one value per trial and metric
        conn.execute("INSERT INTO trial_metrics VALUES (?, 'turns', 1.0)", (key,))
    conn.close()
    # a store opened again makes the views again; the value stays where it was written
    with ResultStore(db):
        pass
    other = next(t for t in load_results(db).trials if t.trial_key == key)
    assert other.metrics == {**expected, "turns": 7.5, "energy_j": 1.25}
