"""Stored fields (`Result.extras`, the ACO pheromone): encoding, the per-cell reduction, which
trials keep them, reading them back, and stores written before the table existed."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest
from report_fixtures import open_map, paired_trials, wall_map, write_store

from antbench.benchmarks.pool import run_local
from antbench.benchmarks.suite import parse_suite
from antbench.maps.grid import GridMap, MotionModel
from antbench.planners.aco.engine import pheromone_after
from antbench.planners.aco.fields import incoming_pheromone
from antbench.planners.api import Budget, Problem, Result, Status
from antbench.report.build import build_report
from antbench.results.fields import decode, encode, encoded_extras
from antbench.results.reader import load_results
from antbench.results.store import ResultStore

ENV = {"antbench_version": "test", "host": "h", "cpu": "c"}


@pytest.mark.parametrize(
    "array",
    [
        np.random.default_rng(1).random((7, 5)).astype(np.float32),
        np.arange(24, dtype=np.int32).reshape(2, 3, 4),
        np.array([1e-300, 3.5, np.inf]),
    ],
)
def test_encode_decode_round_trips_dtype_shape_and_values(array):
    back = decode(*encode(array))
    assert back.dtype == array.dtype and back.shape == array.shape
    assert np.array_equal(back, array)


def test_only_numeric_non_empty_extras_are_encoded():
    kept = encoded_extras({"a": np.ones((2, 2)), "b": np.array(["x"]), "c": np.zeros(0)})
    assert set(kept) == {"a"}
    with pytest.raises(TypeError, match="numeric"):
        encode(np.array(["x"]))


def test_incoming_pheromone_sums_the_legal_moves_into_each_cell():
    # a 1 x 3 corridor with 4-connected moves: only left/right moves are legal
    grid = GridMap(np.zeros((1, 3), dtype=bool), motion=MotionModel(connectivity=4))
    offsets = grid.motion.offsets
    tau = np.zeros((1, 3, len(offsets)))
    for k in range(len(offsets)):
        for c in range(3):
            tau[0, c, k] = 10 * (c + 1) + k  # an edge's value names its cell and move
    field = incoming_pheromone(tau.reshape(-1), grid)
    right, left = offsets.index((0, 1)), offsets.index((0, -1))
    expected = [tau[0, 1, left], tau[0, 0, right] + tau[0, 2, left], tau[0, 1, right]]
    assert field.dtype == np.float32
    assert field[0].tolist() == pytest.approx(expected)


def test_the_colony_returns_its_final_pheromone_per_cell():
    from antbench.planners.aco.configs import ClassicACO

    blocked = np.zeros((8, 8), dtype=bool)
    blocked[2:6, 4] = True
    problem = Problem(GridMap(blocked), (0, 0), (7, 7))
    planner = ClassicACO(ants=8, iterations=15)
    result = planner.solve(problem, Budget(iterations=15), seed=3)
    tau = pheromone_after(planner.settings, problem, Budget(iterations=15), seed=3)
    field = result.extras["pheromone"]
    assert field.shape == (8, 8) and not field.flags.writeable
    assert np.array_equal(field, incoming_pheromone(tau.reshape(-1), problem.map))
    assert field[blocked].max() == 0.0  # no legal move ends in a wall
    # the returned path's cells got pheromone: every cell after the start is entered
    cells = result.path.astype(int)[1:]
    assert (field[cells[:, 0], cells[:, 1]] > np.median(field[~blocked])).mean() > 0.5


def test_result_extras_pickle_with_the_result():
    import pickle

    result = Result(Status.EXHAUSTED, extras={"pheromone": np.ones((2, 3), dtype=np.float32)})
    back = pickle.loads(pickle.dumps(result))
    assert np.array_equal(back.extras["pheromone"], result.extras["pheromone"])


SUITE = """
name = "fields"
seeds = 5
{report}
[[maps]]
preset = "trap-20"

[[planners]]
planner = "aco-classic"
params = {{ ants = 10, iterations = 20 }}

[[planners]]
planner = "astar"
"""


def run_suite(path, report: str = ""):
    suite = parse_suite(SUITE.format(report=report))
    with ResultStore(path) as store:
        run_id = store.begin_run(suite, ENV, backend="local", workers=1, planned=0, skipped=0)
        run_local(suite.trials(), lambda row: store.add_trial(run_id, row), workers=1)
        store.end_run(run_id, "finished")
    return suite


def stored(path) -> list[tuple[str, str, int, float]]:
    with sqlite3.connect(path) as conn:
        return conn.execute(
            "SELECT t.trial_key, t.planner_label, t.seed, m.value FROM trial_fields f "
            "JOIN trials t USING (trial_key) LEFT JOIN trial_metrics m "
            "ON m.trial_key = t.trial_key AND m.metric = 'length' WHERE f.name = 'pheromone' "
            "ORDER BY t.seed"
        ).fetchall()


@pytest.fixture(scope="module")
def all_fields(tmp_path_factory):
    path = tmp_path_factory.mktemp("all") / "all.db"
    suite = run_suite(path, '[report]\npheromone = "all"')
    return path, suite


def test_all_keeps_every_colony_trials_field_and_it_reads_back_as_the_planner_gave_it(
    all_fields,
):
    path, suite = all_fields
    rows = stored(path)
    assert [r[1] for r in rows] == ["aco-classic"] * 5  # A* returns no extras
    results = load_results(path)
    trial = next(t for t in suite.trials() if t.planner_label == "aco-classic" and t.seed == 2)
    again = trial.planner.solve(
        Problem(trial.map, trial.start, trial.goal), Budget(iterations=20), trial.seed
    )
    read = results.fields(trial.key)["pheromone"]
    assert read.dtype == np.float32 and np.array_equal(read, again.extras["pheromone"])


def test_median_keeps_the_median_length_trial_per_label_and_problem(all_fields, tmp_path):
    path, _ = all_fields
    run_suite(tmp_path / "median.db")  # the default: median
    kept = stored(tmp_path / "median.db")
    assert len(kept) == 1
    by_length = sorted(stored(path), key=lambda r: (r[3], r[2]))
    assert kept[0][0] == by_length[(len(by_length) - 1) // 2][0]


def test_none_stores_no_field(tmp_path):
    run_suite(tmp_path / "none.db", '[report]\npheromone = "none"')
    assert stored(tmp_path / "none.db") == []


def test_the_report_draws_the_pheromone_of_each_colony_label(all_fields, tmp_path):
    path, _ = all_fields
    names = {p.name for p in build_report(path, tmp_path / "out")}
    assert "pheromone-aco-classic.png" in names
    assert not any(n.startswith("pheromone-astar") for n in names)
    assert "### Pheromone" in (tmp_path / "out" / "report.md").read_text()


def test_a_store_without_the_fields_table_still_reports_and_a_writer_adds_it(tmp_path):
    db = write_store(tmp_path / "old.db", paired_trials([wall_map(), open_map()], range(4)))
    with sqlite3.connect(db) as conn:
        conn.execute("DROP TABLE trial_fields")
    results = load_results(db)
    assert results.field_trials("pheromone") == set()
    assert results.fields(results.trials[0].trial_key) == {}
    names = {p.name for p in build_report(db, tmp_path / "out")}
    assert "index.html" in names and not any(n.startswith("pheromone") for n in names)
    with ResultStore(db):
        pass
    with sqlite3.connect(db) as conn:
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master")}
    assert "trial_fields" in tables


def test_the_frame_strip_draws_the_frames_the_run_stored(all_fields, tmp_path):
    import shutil

    from antbench.report.figures.frames import frame_labels, frame_strip_figure, strip_runs
    from antbench.report.figures.style import Styles
    from antbench.results.fields import FRAME_ITERATIONS, FRAMES

    path, suite = all_fields
    results = load_results(path)
    with_frames = results.field_trials(FRAMES)
    assert frame_labels(results, with_frames) == ["aco-classic"]  # A* stores none
    ((record, trial),) = strip_runs(results, "aco-classic", with_frames)
    stored_frames = results.fields(trial.trial_key)
    assert stored_frames[FRAME_ITERATIONS].tolist() == [1, 5, 10]  # before the run's 20
    # the stored frames are the run's own: the same trial solved again gives them
    again = next(t for t in suite.trials() if t.key == trial.trial_key)
    result = again.planner.solve(
        Problem(again.map, again.start, again.goal), Budget(iterations=20), again.seed
    )
    assert np.array_equal(stored_frames[FRAMES], result.extras[FRAMES])
    curve = results.length_curves([trial.trial_key])[trial.trial_key]
    figure = frame_strip_figure(results, "aco-classic", Styles(results.labels), with_frames)
    titles = [ax.get_title() for ax in figure.axes if ax.get_title()]
    assert [t.split("\n")[0] for t in titles] == [
        "iteration 1", "iteration 5", "iteration 10", "final: iteration 20"
    ]  # fmt: skip
    for title, k in zip(titles, (1, 5, 10, 20), strict=True):
        expected = curve.best_length[k - 1]
        assert title.endswith(f"length {expected:.1f}" if np.isfinite(expected) else "no path yet")
    # the drawn lines are the stored frames' cells
    width = record.blocked.shape[1]
    for ax, row in zip(figure.axes, stored_frames[FRAMES], strict=False):
        flat = row[row >= 0]
        if len(flat):
            xs, ys = _path_line(ax)
            assert list(ys * width + xs) == flat.tolist()
    # a store written before the colonies recorded frames: no strip
    old = shutil.copy(path, tmp_path / "old.db")
    with sqlite3.connect(old) as conn:
        conn.execute("DELETE FROM trial_fields WHERE name != 'pheromone'")
    old_results = load_results(old)
    assert old_results.field_trials(FRAMES) == set()
    names = {p.name for p in build_report(old, tmp_path / "old-report")}
    assert not any(n.startswith("frames-") for n in names)
    assert any(n.startswith("pheromone-") for n in names)


def _path_line(ax):
    """(columns, rows) of the frame's path: the one line of more than two points."""
    for line in ax.get_lines():
        xs, ys = line.get_data()
        if len(xs) >= 2 and line.get_marker() in ("None", "", None):
            return np.asarray(xs, dtype=float).astype(int), np.asarray(ys, dtype=float).astype(int)
    raise AssertionError("no path line")


def test_a_bad_pheromone_choice_is_one_line_naming_the_key():
    from antbench.benchmarks.errors import SuiteError

    with pytest.raises(SuiteError) as error:
        parse_suite(SUITE.format(report='[report]\npheromone = "al"'))
    message = str(error.value)
    assert "report.pheromone" in message and "did you mean 'all'" in message
    assert "\n" not in message
    with pytest.raises(SuiteError, match=r"report\.colour"):
        parse_suite(SUITE.format(report='[report]\ncolour = "x"'))


def test_the_share_of_the_path_on_the_trail_reads_the_stored_field_and_path():
    from antbench.report.figures.pheromone import trail_share

    blocked = np.zeros((3, 5), dtype=bool)
    blocked[1, 1:4] = True
    field = np.full((3, 5), 0.2, dtype=np.float32)
    field[0, :] = 50.0  # the trail runs along the top row
    top = np.array([[1, 0], [0, 1], [0, 2], [0, 3], [1, 4]], dtype=float)
    bottom = np.array([[1, 0], [2, 1], [2, 2], [2, 3], [1, 4]], dtype=float)
    assert trail_share(field, top, blocked) == pytest.approx(3 / 5)
    assert trail_share(field, bottom, blocked) == 0.0
    field[1, 0] = field[1, 4] = 50.0
    assert trail_share(field, top, blocked) == 1.0
    assert np.isnan(trail_share(field, None, blocked))
    assert np.isnan(trail_share(np.full((3, 5), 1.0), top, blocked))  # a flat field has no trail


def test_the_pheromone_caption_gives_each_panels_share_of_the_path_on_the_trail(all_fields):
    from antbench.report.figure_sections import pheromone_builders

    path, _ = all_fields
    results = load_results(path)
    ((_section, stem, _title, caption, _draw),) = pheromone_builders(results)
    assert stem == "pheromone-aco-classic"
    assert "Share of the returned path's cells on the final trail" in caption
    assert "trap-20: " in caption and "%" in caption.split("trap-20: ")[1]
