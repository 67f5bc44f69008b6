"""Suite order and default-parameter labels: stored with each run (`run_labels`), or read from the
suite text a store written before that holds."""

from __future__ import annotations

import sqlite3

import pytest
from report_fixtures import FixtureTrial, open_map, write_store

from antbench.report.errors import ReportError
from antbench.report.suite_labels import suite_labels
from antbench.results.reader import load_results

GRID_SUITE = """
name = "fixture"
seeds = 2

[[planners]]
planner = "my-ants"
label = "ants"
grid = { beta = [4.0, 2.0], rho = [0.5, 0.2] }

[[planners]]
planner = "my-search"

[[planners]]
planner = "my-ants"
label = "ants-default"
params = {}

[[planners]]
planner = "my-ants"
label = "ants-unmarked"
none = ["mark_lifetime"]
"""

# (label, planner name, params) in the order the trials are stored: not the suite's order
STORED = [
    ("my-search", "my-search", {}),
    ("ants[beta=2,rho=0.5]", "my-ants", {"beta": 2.0, "rho": 0.5}),
    ("ants-unmarked", "my-ants", {"mark_lifetime": None}),
    ("ants[beta=4,rho=0.2]", "my-ants", {"beta": 4.0, "rho": 0.2}),
    ("ants-default", "my-ants", {}),
    ("ants[beta=2,rho=0.2]", "my-ants", {"beta": 2.0, "rho": 0.2}),
    ("ants[beta=4,rho=0.5]", "my-ants", {"beta": 4.0, "rho": 0.5}),
    ("leftover", "my-ants", {}),  # a label no suite text names
]


def store(tmp_path, suite_text: str, rows=STORED, old=True):
    """A store of these trials; `old`: written before `run_labels` (only the text says)."""
    trials = [
        FixtureTrial(map=open_map(), label=label, planner_name=name, params=params, seed=seed)
        for seed in range(2)
        for label, name, params in rows
    ]
    return load_results(write_store(tmp_path / "r.db", trials, suite_text=suite_text, old=old))


def test_stored_label_rows_give_the_order_and_the_defaults_without_the_text(tmp_path):
    """The rows the writer stores when the run begins are read as they are: the suite text
    (here one that says otherwise) is not parsed again."""
    path = tmp_path / "r.db"
    store(tmp_path, GRID_SUITE, old=False)
    first = ["leftover", "ants-default"]
    wanted = [*first, *(label for label, _, _ in STORED if label not in first)]
    with sqlite3.connect(path) as conn:
        for position, label in enumerate(wanted):
            conn.execute(
                "UPDATE run_labels SET position = ?, defaults = ? WHERE planner_label = ?",
                (position, int(label == "leftover"), label),
            )
    labels = suite_labels(load_results(path))
    assert labels.order == tuple(wanted)
    # `leftover` is stored as running with its planner's defaults, and `ants-default` has the
    # same planner and parameters: both are
    assert labels.defaults == {"leftover", "ants-default"}


def test_a_run_without_label_rows_is_read_from_its_text(tmp_path):
    """A store resumed by this writer has older runs without rows: each such run's text is
    parsed, the others' rows read."""
    path = tmp_path / "r.db"
    store(tmp_path, GRID_SUITE, old=False)
    with sqlite3.connect(path) as conn:
        conn.execute("DELETE FROM run_labels")
        conn.execute(
            "INSERT INTO suite_runs (run_id, suite_name, suite_text, status) "
            "VALUES (2, 'fixture', '', 'finished')"
        )
        conn.execute(
            "INSERT INTO run_labels (run_id, position, planner_label, planner_name, family, "
            "standing, params_json, defaults, metrics_json) "
            "VALUES (2, 0, 'leftover', 'my-ants', '', '', '{}', 1, '[]')"
        )
    labels = suite_labels(load_results(path))
    assert labels.order[:4] == ("ants[beta=4,rho=0.5]", "ants[beta=4,rho=0.2]",
                                "ants[beta=2,rho=0.5]", "ants[beta=2,rho=0.2]")  # fmt: skip
    assert labels.order[-1] == "leftover" and "leftover" in labels.defaults


def test_order_follows_the_suite_text_with_grid_labels_in_product_order(tmp_path):
    labels = suite_labels(store(tmp_path, GRID_SUITE))
    assert labels.order == (
        "ants[beta=4,rho=0.5]",
        "ants[beta=4,rho=0.2]",
        "ants[beta=2,rho=0.5]",
        "ants[beta=2,rho=0.2]",
        "my-search",
        "ants-default",
        "ants-unmarked",
        "leftover",
    )
    assert labels.first == "ants[beta=4,rho=0.5]"


def test_defaults_are_entries_without_parameters_and_labels_with_equal_params(tmp_path):
    labels = suite_labels(store(tmp_path, GRID_SUITE))
    # `params = {}` sets nothing; `leftover` is not in the suite text but has the same params
    assert labels.defaults == {"my-search", "ants-default", "leftover"}


@pytest.mark.parametrize("text", ['name = "fixture"\n', "not [ toml", 'planners = "astar"\n'])
def test_without_usable_suite_text_the_order_is_the_stored_order(tmp_path, text):
    labels = suite_labels(store(tmp_path, text))
    assert labels.order == tuple(label for label, _, _ in STORED)
    assert labels.defaults == frozenset()


def test_a_suite_label_of_another_planner_name_is_not_matched(tmp_path):
    text = '[[planners]]\nplanner = "astar"\nlabel = "my-search"\n'
    labels = suite_labels(store(tmp_path, text))
    assert labels.order[0] == "my-search"  # stored order, not matched to the astar entry
    assert labels.defaults == frozenset()


def test_check_names_the_labels_and_the_closest(tmp_path):
    labels = suite_labels(store(tmp_path, GRID_SUITE))
    assert labels.check("my-search", "--baseline") == "my-search"
    with pytest.raises(ReportError) as caught:
        labels.check("my-serch", "--baseline")
    message = str(caught.value)
    assert message.startswith("--baseline: unknown planner label 'my-serch'")
    assert "did you mean 'my-search'?" in message and "\n" not in message
    assert "(planner labels: ants[beta=4,rho=0.5], " in message and message.endswith("leftover)")
    with pytest.raises(ReportError) as caught:
        labels.check("zzz", "--baseline")
    assert "did you mean" not in str(caught.value)
