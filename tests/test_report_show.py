"""`antbench show`: one trial's metrics and its picture; the list of trial keys; bad input."""

from __future__ import annotations

import re
import sqlite3

import numpy as np
import pytest
from report_fixtures import open_map, paired_trials, wall_map, write_store

from antbench.benchmarks.cli import main
from antbench.report.errors import ReportError
from antbench.report.show import find_trial
from antbench.results.reader import load_results


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    trials = paired_trials(
        [wall_map(), open_map()], range(4), length_shift=1.0, candidate_fails=[2]
    )
    return write_store(tmp_path_factory.mktemp("show") / "r.db", trials)


def keys(db, where: str = "1") -> list[tuple[str, str, int, int]]:
    with sqlite3.connect(db) as conn:
        query = f"SELECT trial_key, planner_label, seed, success FROM trials WHERE {where}"
        return conn.execute(query).fetchall()


def stored_length(db, key: str) -> float:
    with sqlite3.connect(db) as conn:
        query = "SELECT value FROM trial_metrics WHERE trial_key = ? AND metric = 'length'"
        return conn.execute(query, (key,)).fetchone()[0]


def test_show_prints_the_trials_metrics_with_labels_and_units(store, capsys):
    key, label, seed, _ = keys(store, "success = 1 AND planner_label = 'aco-modified'")[0]
    assert main(["show", str(store), key[:10]]) == 0  # a unique prefix is enough
    out = capsys.readouterr().out
    assert f"trial     {key}" in out
    assert f"planner   {label}" in out and f"seed      {seed}" in out
    assert "outcome   solved; success yes; valid path yes" in out
    length = stored_length(store, key)
    assert re.search(rf"^  Length +{re.escape(f'{length:.6g}')} cells$", out, re.MULTILINE), out
    assert re.search(r"^  Runtime +[0-9.e-]+ s$", out, re.MULTILINE)  # the catalogue's unit
    assert re.search(r"^  Gap to optimum +[0-9.e-]+%$", out, re.MULTILINE)  # a fraction in %
    assert "optimum" in out and ("wall-12" in out or "open-10" in out)


def test_show_of_a_failed_trial_says_so(store, capsys):
    key = keys(store, "success = 0")[0][0]
    assert main(["show", str(store), key]) == 0
    out = capsys.readouterr().out
    assert "success no" in out and "Length" not in out


def test_show_plot_draws_the_path_over_the_map(store, tmp_path, capsys):
    key = keys(store, "success = 1")[0][0]
    out = tmp_path / "trial.png"
    assert main(["show", str(store), key, "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {out}" in capsys.readouterr().out
    from PIL import Image

    with Image.open(out) as image:
        assert image.width > 400 and image.height > 300


def test_list_filters_by_planner_and_map(store, capsys):
    assert main(["show", str(store), "--list", "--planner", "aco-classic", "--map", "wall-*"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["trial_key", "planner", "map", "seed", "status", "length"]
    body = lines[1:-1]
    assert lines[-1] == "4 trial(s)" and len(body) == 4
    assert all(line.split()[1:3] == ["aco-classic", "wall-12"] for line in body)
    expected = {k for k, label, _, _ in keys(store, "planner_label = 'aco-classic'")}
    assert {line.split()[0] for line in body} <= expected


@pytest.mark.parametrize(
    "argv, message",
    [
        (["zzzzzz"], "trial 'zzzzzz': no such trial key (16 trials; `antbench show"),
        (["--list", "--planner", "aco-clasic"], "--planner: unknown planner label 'aco-clasic'; "
                                                "did you mean 'aco-classic'?"),
        (["--list", "--map", "wal-12"], "--map 'wal-12': matches no map; did you mean 'wall-12'?"),
        ([], "give a TRIAL_KEY or --list (not both)"),
        (["--list", "--plot", "x.png"], "--plot goes with a TRIAL_KEY"),
    ],
)  # fmt: skip
def test_bad_input_is_one_line(store, capsys, argv, message):
    assert main(["show", str(store), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


def test_an_ambiguous_prefix_and_a_bad_plot_suffix(store, capsys, tmp_path):
    results = load_results(store)
    first, second = results.trials[:2]
    first.trial_key, second.trial_key = "abcd0001", "abcd0002"
    with pytest.raises(ReportError, match="'abcd' is ambiguous: 2 keys start with it"):
        find_trial(results, "abcd")
    assert find_trial(results, "abcd0002") is second
    with pytest.raises(ReportError, match="no such trial key"):
        find_trial(results, "abc")  # too short to be a prefix
    key = keys(store)[0][0]
    assert main(["show", str(store), key, "--plot", str(tmp_path / "x.gif")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot draw the trial" in err and ".gif" in err


def test_show_plot_draws_the_stored_pheromone_field(tmp_path, capsys):
    from matplotlib.colors import LogNorm

    from antbench.report.show import pheromone_trial_figure

    m = wall_map()
    field = np.where(m.blocked, 0.0, np.linspace(1.0, 1e3, m.blocked.size).reshape(m.blocked.shape))
    trials = paired_trials([m], range(3))
    trials[0].fields = {"pheromone": field.astype(np.float32)}
    db = write_store(tmp_path / "f.db", trials)
    results = load_results(db)
    with_field = results.trials[0]
    assert (
        results.fields(with_field.trial_key)["pheromone"].tolist()
        == field.astype(np.float32).tolist()
    )
    out = tmp_path / "field.png"
    assert main(["show", str(db), with_field.trial_key, "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    record, problem = results.maps[with_field.map_key], results.problems[with_field.problem_key]
    figure = pheromone_trial_figure(record.grid(), field, None, problem, "t")
    ax, bar = figure.axes  # the map with the field, and its colour bar
    logged = [im for im in ax.get_images() if isinstance(im.norm, LogNorm)]
    assert len(logged) == 1 and logged[0].norm.vmax == pytest.approx(1e3)
    shown = logged[0].get_array()
    assert shown.mask[m.blocked].all() and not shown.mask[~m.blocked].any()
    assert bar.get_ylabel() == "pheromone into the cell (log)"
    # a trial without a field: the plain path picture (no colour bar)
    plain = tmp_path / "plain.png"
    assert main(["show", str(db), results.trials[1].trial_key, "--plot", str(plain)]) == 0
    from PIL import Image

    with Image.open(out) as a, Image.open(plain) as b:
        assert a.size != b.size
