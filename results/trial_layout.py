"""How schema 5 lays out a trial (docs/results-schema.md, "Trials"): what a trial shares with the
other trials of its label once, what is its own in its row, and a `trials` view that reads and
writes exactly the columns of schema 4's `trials` table.

Why: at about 4 KB a trial, a colony trial's parameters, provenance and counter names (about
1.4 KB of JSON, the same text for every trial of a label) and its keys were a third of it. Here:

- `trial_configs`: one row per distinct (suite, label, planner, parameters, provenance, budgets,
  timeout, memory limit, post-processing), found by comparing every value (`IS`: exact, NULL
  equal to NULL); a trial refers to it by `config_id`.
- `problem_ids`: the problem's 64-character key once, a trial refers to it by `problem_id`; the
  trial's `map_key` is the problem's (`problems.map_key`) and is stored in the row only when it
  is not (`COALESCE` on read).
- `stats_layouts`: the names of a trial's counters (`stats_json`'s keys, a JSON array) once; the
  row keeps the values as a JSON array whose number texts are those the harness wrote (`->`
  keeps a value's text). A trial's `stats_json` is rebuilt from the two in SQL, and the compact
  form is stored only when that rebuilt text equals, character for character, the text written
  (otherwise the row keeps the whole text, `stats_layout` NULL).
- `finished_at`: the milliseconds since 1970 as an integer when the text rebuilt from them
  (`strftime`, "+00:00") is the text written (`now_iso`), else the text.
- `trial_seeds` is a view too: a trial's own seed is a flag in its row (`stands_for_own`, no
  bytes), the other seeds it stands for (a deterministic planner's) rows of `trial_seed_rows`.

Every reader reads `trials` as before; the triggers make an INSERT, UPDATE or DELETE on it one
on `trial_rows` (the harness writes through them too, so the rules live in one place).
"""

from __future__ import annotations

# what every trial of a label shares (`trial_configs`), with each column's type
CONFIG_COLUMNS = (
    ("suite_name", "TEXT"),
    ("planner_label", "TEXT"),
    ("planner_name", "TEXT"),
    ("params_json", "TEXT"),
    ("provenance_json", "TEXT"),
    ("budget_iterations", "INTEGER"),
    ("budget_seconds", "REAL"),
    ("timeout_s", "REAL"),
    ("memory_mb", "REAL"),
    ("postprocess", "TEXT"),
)
# what each trial keeps in its own row, as it was written, with each column's type (schema 4's)
OWN_TYPES = (
    ("seed", "INTEGER"),
    ("status", "TEXT"),
    ("success", "INTEGER"),
    ("valid", "INTEGER"),
    ("invalid_reason", "TEXT"),
    ("error", "TEXT"),
    ("path", "BLOB"),
    ("trace", "BLOB"),
    ("worker", "TEXT"),
    ("peak_rss_since", "TEXT"),
)
OWN_COLUMNS = tuple(name for name, _ in OWN_TYPES)
# the view's columns, in schema 4's order (`SELECT *`, the exports' column order)
TRIAL_COLUMNS = (
    "trial_key", "run_id", "suite_name", "problem_key", "map_key", "planner_label",
    "planner_name", "params_json", "seed", "budget_iterations", "budget_seconds", "timeout_s",
    "memory_mb", "status", "success", "valid", "invalid_reason", "error", "path", "trace",
    "stats_json", "provenance_json", "worker", "finished_at", "peak_rss_since", "postprocess",
    "trial_id",
)  # fmt: skip

_CONFIG_NAMES = [name for name, _ in CONFIG_COLUMNS]


def _rebuilt_stats(keys: str, values: str) -> str:
    """SQL: the counters' JSON text from the JSON array of names `keys` and the JSON array of
    values `values` (Python's `json.dumps(..., sort_keys=True)` separators)."""
    return (
        f"(SELECT '{{' || group_concat(json_quote(k.value) || ': ' || ({values} -> "
        f"('$[' || k.key || ']')), ', ') || '}}' FROM json_each({keys}) k)"
    )


# SQL of the NEW row's counters split into names and values (None where not an object)
_NEW_KEYS = "(SELECT json_group_array(key) FROM json_each(NEW.stats_json))"
_NEW_VALUES = (
    "(SELECT '[' || group_concat(NEW.stats_json -> ('$.\"' || key || '\"'), ', ') || ']' "
    "FROM json_each(NEW.stats_json))"
)
# the NEW row's counters are kept split only when the split rebuilds their very text
_COMPACT = (
    "(NEW.stats_json IS NOT NULL AND json_valid(NEW.stats_json) AND "
    "json_type(NEW.stats_json) = 'object' AND "
    f"{_rebuilt_stats(_NEW_KEYS, _NEW_VALUES)} IS NEW.stats_json)"
)
_SAME_CONFIG = " AND ".join(f"{name} IS NEW.{name}" for name in _CONFIG_NAMES)


def _time_text(ms: str) -> str:
    """SQL: `now_iso`'s text of the integer milliseconds since 1970 `ms`."""
    return f"(strftime('%Y-%m-%dT%H:%M:%f', {ms} / 1000.0, 'unixepoch') || '+00:00')"


_NEW_MS = (
    "CAST(round((julianday(substr(NEW.finished_at, 1, 23)) - 2440587.5) * 86400000) AS INTEGER)"
)
_NEW_FINISHED = (
    f"CASE WHEN typeof(NEW.finished_at) = 'text' AND {_time_text(_NEW_MS)} IS NEW.finished_at "
    f"THEN {_NEW_MS} ELSE NEW.finished_at END"
)


def _new_row_parts() -> tuple[str, list[str]]:
    """(the statements that add the NEW row's shared parts, the row's column values in SQL)."""
    shared = f"""
    INSERT INTO trial_configs ({", ".join(_CONFIG_NAMES)})
        SELECT {", ".join(f"NEW.{n}" for n in _CONFIG_NAMES)}
        WHERE NOT EXISTS (SELECT 1 FROM trial_configs WHERE {_SAME_CONFIG});
    INSERT OR IGNORE INTO problem_ids (problem_key)
        SELECT NEW.problem_key WHERE NEW.problem_key IS NOT NULL;
    INSERT OR IGNORE INTO stats_layouts (keys) SELECT {_NEW_KEYS} WHERE {_COMPACT};"""
    values = [
        "NEW.trial_key",
        "NEW.run_id",
        f"(SELECT config_id FROM trial_configs WHERE {_SAME_CONFIG})",
        "(SELECT problem_id FROM problem_ids WHERE problem_key = NEW.problem_key)",
        "CASE WHEN NEW.map_key IS NOT NULL AND NEW.map_key IS (SELECT map_key FROM problems "
        "WHERE problem_key = NEW.problem_key) THEN NULL ELSE NEW.map_key END",
        *(f"NEW.{name}" for name in OWN_COLUMNS),
        _NEW_FINISHED,
        f"CASE WHEN {_COMPACT} THEN (SELECT layout_id FROM stats_layouts "
        f"WHERE keys = {_NEW_KEYS}) END",
        f"CASE WHEN {_COMPACT} THEN {_NEW_VALUES} ELSE NEW.stats_json END",
    ]
    return shared, values


_ROW_NAMES = [
    "trial_key", "run_id", "config_id", "problem_id", "map_key", *OWN_COLUMNS, "finished_at",
    "stats_layout", "stats",
]  # fmt: skip


def _view_sources() -> dict[str, str]:
    """Each view column's SQL over `trial_rows r`, `trial_configs c`, `problem_ids p`,
    `problems q` and `stats_layouts l`."""
    sources = {name: f"c.{name}" for name in _CONFIG_NAMES}
    sources.update({name: f"r.{name}" for name in ("trial_key", "run_id", "trial_id")})
    sources.update({name: f"r.{name}" for name in OWN_COLUMNS})
    sources["problem_key"] = "p.problem_key"
    sources["map_key"] = "COALESCE(r.map_key, q.map_key)"
    sources["finished_at"] = (
        f"CASE WHEN typeof(r.finished_at) = 'integer' THEN {_time_text('r.finished_at')} "
        "ELSE r.finished_at END"
    )
    sources["stats_json"] = (
        f"CASE WHEN r.stats_layout IS NULL THEN r.stats "
        f"ELSE {_rebuilt_stats('l.keys', 'r.stats')} END"
    )
    return sources


def trials_sql() -> str:
    """The schema-5 statements of the trial tables, the `trials` view and its triggers."""
    shared, values = _new_row_parts()
    sources = _view_sources()
    config_columns = ",\n    ".join(f"{name} {kind}" for name, kind in CONFIG_COLUMNS)
    own = ",\n    ".join(f"{name} {kind}" for name, kind in OWN_TYPES)
    updated = ", ".join(f"{name} = {value}" for name, value in zip(_ROW_NAMES, values, strict=True))
    return f"""
CREATE TABLE IF NOT EXISTS trial_configs (
    config_id INTEGER PRIMARY KEY,
    {config_columns}
);
CREATE TABLE IF NOT EXISTS problem_ids (
    problem_id INTEGER PRIMARY KEY, problem_key TEXT NOT NULL UNIQUE
);
CREATE TABLE IF NOT EXISTS stats_layouts (
    layout_id INTEGER PRIMARY KEY, keys TEXT NOT NULL UNIQUE
);
CREATE TABLE IF NOT EXISTS trial_rows (
    trial_id INTEGER PRIMARY KEY,
    trial_key TEXT NOT NULL UNIQUE,
    run_id INTEGER REFERENCES suite_runs(run_id),
    config_id INTEGER REFERENCES trial_configs(config_id),
    problem_id INTEGER REFERENCES problem_ids(problem_id),
    map_key TEXT,
    {own},
    finished_at,
    stats_layout INTEGER REFERENCES stats_layouts(layout_id),
    stats TEXT,
    stands_for_own INTEGER
);
CREATE VIEW IF NOT EXISTS trials AS SELECT
    {", ".join(f"{sources[name]} AS {name}" for name in TRIAL_COLUMNS)}
    FROM trial_rows r
    LEFT JOIN trial_configs c ON c.config_id = r.config_id
    LEFT JOIN problem_ids p ON p.problem_id = r.problem_id
    LEFT JOIN problems q ON q.problem_key = p.problem_key
    LEFT JOIN stats_layouts l ON l.layout_id = r.stats_layout;
CREATE TRIGGER IF NOT EXISTS trials_insert INSTEAD OF INSERT ON trials BEGIN{shared}
    INSERT INTO trial_rows (trial_id, {", ".join(_ROW_NAMES)})
        VALUES (NEW.trial_id, {", ".join(values)});
END;
CREATE TRIGGER IF NOT EXISTS trials_update INSTEAD OF UPDATE ON trials BEGIN{shared}
    INSERT OR IGNORE INTO trial_seed_rows SELECT OLD.trial_key, OLD.seed FROM trial_rows
        WHERE trial_id = OLD.trial_id AND stands_for_own AND OLD.seed IS NOT NEW.seed;
    UPDATE trial_rows SET trial_id = NEW.trial_id, {updated}, stands_for_own = CASE
        WHEN OLD.seed IS NEW.seed THEN stands_for_own ELSE EXISTS (SELECT 1 FROM
        trial_seed_rows WHERE trial_key = OLD.trial_key AND seed IS NEW.seed) END
        WHERE trial_id = OLD.trial_id;
    DELETE FROM trial_seed_rows
        WHERE trial_key = NEW.trial_key AND seed IS NEW.seed AND OLD.seed IS NOT NEW.seed;
END;
CREATE TRIGGER IF NOT EXISTS trials_delete INSTEAD OF DELETE ON trials BEGIN
    DELETE FROM trial_rows WHERE trial_id = OLD.trial_id;
END;
CREATE TABLE IF NOT EXISTS trial_seed_rows (
    trial_key TEXT NOT NULL REFERENCES trial_rows(trial_key),
    seed INTEGER NOT NULL,
    PRIMARY KEY (trial_key, seed)
) WITHOUT ROWID;
CREATE VIEW IF NOT EXISTS trial_seeds AS
    SELECT trial_key, seed FROM trial_rows WHERE stands_for_own
    UNION ALL SELECT trial_key, seed FROM trial_seed_rows;
CREATE TRIGGER IF NOT EXISTS trial_seeds_insert INSTEAD OF INSERT ON trial_seeds BEGIN
    SELECT RAISE(ABORT, 'trial_seeds.seed may not be NULL') WHERE NEW.seed IS NULL;
    UPDATE trial_rows SET stands_for_own = 1
        WHERE trial_key = NEW.trial_key AND seed IS NEW.seed;
    INSERT INTO trial_seed_rows SELECT NEW.trial_key, NEW.seed WHERE NOT EXISTS
        (SELECT 1 FROM trial_rows WHERE trial_key = NEW.trial_key AND seed IS NEW.seed);
END;
CREATE TRIGGER IF NOT EXISTS trial_seeds_delete INSTEAD OF DELETE ON trial_seeds BEGIN
    UPDATE trial_rows SET stands_for_own = NULL
        WHERE trial_key = OLD.trial_key AND seed IS OLD.seed;
    DELETE FROM trial_seed_rows WHERE trial_key = OLD.trial_key AND seed = OLD.seed;
END;
"""
