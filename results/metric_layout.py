"""How schema 5 stores a trial's metric values: one row per trial in `metric_rows`, one REAL column
per metric id (`m<id>`, NULL where the trial has no value), and `trial_values` a view of version
4's (trial_id, metric_id, value) rows over it.

Why: as a row per (trial, metric) a colony trial's 36 values took about 520 bytes, two thirds of
it the cell and record overhead of each row and its repeated trial id; as columns of one row they
take their values and a byte of record header each. A column is added (`ALTER TABLE`) when a
metric gets its id, and the view and its triggers are made again for the columns there are
(`views_sql`), so an INSERT, UPDATE or DELETE on `trial_values` (the `trial_metrics` view writes
through it) changes the column of its metric, or, for a metric with no column yet (a name SQL
wrote into `trial_metrics`: a trigger cannot add a column), a row of `trial_value_rows`. Values
read back exactly: a REAL column keeps every float64 (SQLite keeps a whole-valued one as an
integer on disk and gives it back as a float).
"""

from __future__ import annotations

TABLE = "metric_rows"
# the values of metrics that have no column (written by SQL into `trial_metrics` under a name the
# store has not given a column yet): version 4's rows, one per (trial, metric)
OTHER_VALUES = "trial_value_rows"
OTHER_VALUES_TABLE = f"""CREATE TABLE IF NOT EXISTS {OTHER_VALUES} (
    trial_id INTEGER NOT NULL REFERENCES trial_rows(trial_id),
    metric_id INTEGER NOT NULL REFERENCES metric_ids(metric_id),
    value REAL NOT NULL,
    PRIMARY KEY (trial_id, metric_id)
) WITHOUT ROWID"""


def column(metric_id: int) -> str:
    """The column of `metric_rows` that holds metric `metric_id`'s values."""
    return f"m{int(metric_id)}"


def views_sql(metric_ids: list[int]) -> list[str]:
    """The statements that make `trial_values` and its triggers again for these metric ids (the
    columns of `metric_rows`); a value of any other metric is a row of `OTHER_VALUES`."""
    ids = sorted(int(i) for i in metric_ids)
    arms = [
        f"SELECT trial_id, {i} AS metric_id, {column(i)} AS value FROM {TABLE} "
        f"WHERE {column(i)} IS NOT NULL"
        for i in ids
    ]
    arms.append(f"SELECT trial_id, metric_id, value FROM {OTHER_VALUES}")

    def setting(value: str, which: str) -> str:
        cases = ", ".join(
            f"{column(i)} = CASE WHEN {which}.metric_id = {i} THEN {value} ELSE {column(i)} END"
            for i in ids
        )
        return f"UPDATE {TABLE} SET {cases} WHERE trial_id = {which}.trial_id;" if ids else ""

    known = ", ".join(str(i) for i in ids)  # SQLite takes an empty list: IN () is false
    row = (
        f"INSERT OR IGNORE INTO {TABLE} (trial_id) SELECT NEW.trial_id "
        f"WHERE NEW.metric_id IN ({known});"
    )
    other = (
        f"INSERT INTO {OTHER_VALUES} SELECT NEW.trial_id, NEW.metric_id, NEW.value "
        f"WHERE NEW.metric_id NOT IN ({known});"
    )
    forget = (
        f"DELETE FROM {OTHER_VALUES} WHERE trial_id = OLD.trial_id AND metric_id = OLD.metric_id;"
    )
    checks = f"""
    SELECT RAISE(ABORT, 'NOT NULL constraint failed: trial_values.value') WHERE NEW.value IS NULL;
    SELECT RAISE(ABORT, 'UNIQUE constraint failed: trial_values.trial_id, trial_values.metric_id')
        WHERE NEW.metric_id IN ({known}) AND EXISTS (SELECT 1 FROM trial_values
        WHERE trial_id = NEW.trial_id AND metric_id = NEW.metric_id);"""
    return [
        "DROP VIEW IF EXISTS trial_values",
        "CREATE VIEW trial_values AS " + " UNION ALL ".join(arms),
        f"""CREATE TRIGGER trial_values_insert INSTEAD OF INSERT ON trial_values BEGIN{checks}
    {row}
    {setting("NEW.value", "NEW")}
    {other}
END""",
        f"""CREATE TRIGGER trial_values_update INSTEAD OF UPDATE ON trial_values BEGIN
    {setting("NULL", "OLD")}
    {forget}
    INSERT INTO trial_values VALUES (NEW.trial_id, NEW.metric_id, NEW.value);
END""",
        f"""CREATE TRIGGER trial_values_delete INSTEAD OF DELETE ON trial_values BEGIN
    {setting("NULL", "OLD")}
    {forget}
END""",
    ]
