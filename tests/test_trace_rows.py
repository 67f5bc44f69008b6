"""The harness's bounded trace (`trace_rows`, antbench.benchmarks.trace_rows): which rows it
keeps, that any planner's trace is thinned (a plugin's too), and that every reader of a stored
trace (the length curves of the convergence and anytime figures, the frame strip, the OMPL
export, the metrics compare and the gates read) gives the same answers for a thinned trace."""

from __future__ import annotations

import json
import math
import sqlite3

import numpy as np
import pytest

from antbench.benchmarks.execute import run_trial
from antbench.benchmarks.suite import parse_suite
from antbench.benchmarks.trace_rows import (
    DEFAULT_TRACE_ROWS,
    REPORTED_ROWS,
    TRACE_BYTES,
    kept_rows,
    stored_trace,
    thinned,
)
from antbench.report.build import build_report
from antbench.report.figures.convergence import step_values
from antbench.report.figures.frames import _best_lengths
from antbench.results.arrays import TICK_S, decode_trace, encode_trace
from antbench.results.export import export_ompl_logs
from antbench.results.reader import load_results
from antbench.results.store import ResultStore

ENV = {"antbench_version": "test", "host": "h", "cpu": "c"}


def _trace(rng: np.random.Generator, rows: int, improvements: int) -> dict[str, np.ndarray]:
    """A colony-like trace: inf until a first path, then a best cost that falls at
    `improvements` rows, and noisy per-iteration series."""
    best = np.full(rows, np.inf)
    at = np.sort(rng.choice(np.arange(5, rows), size=improvements, replace=False))
    for value, row in zip(np.linspace(200, 100, improvements), at, strict=True):
        best[row:] = value
    return {
        "iteration": np.arange(1, rows + 1),
        "seconds": np.cumsum(rng.random(rows)) * 1e-3,
        "best_cost": best,
        "best_length": best * 0.9,
        "dead_ends": rng.integers(0, 5, size=rows).astype(float),
        "stagnation": np.round(rng.random(rows), 4),
    }


def _changes(values: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.r_[True, values[1:].view(np.uint64) != values[:-1].view(np.uint64)])


@pytest.mark.parametrize("seed", range(30))
def test_a_bounded_trace_keeps_the_improvements_the_ends_and_an_even_stride(seed):
    rng = np.random.default_rng(seed)
    rows = int(rng.integers(201, 3000))
    limit = int(rng.integers(2, 400))
    improvements = int(rng.integers(1, 60))
    columns = _trace(rng, rows, improvements)
    kept = kept_rows(columns, limit)
    if rows <= limit:
        assert kept is None
        return
    assert kept is not None and np.all(np.diff(kept) > 0)  # rows of the trace, in order
    forced = set(_changes(columns["best_cost"]).tolist()) | {0, rows - 1}
    assert forced <= set(kept.tolist())
    assert len(kept) <= max(limit, len(forced))
    # the rest at one stride s, from row 0: every s-th row, s the least that fits
    rest = sorted(set(kept.tolist()) - forced)
    if rest:
        stride = min(np.diff(rest)) if len(rest) > 1 else rest[0]
        assert all(row % stride == 0 for row in rest)
        assert set(range(0, rows, stride)) <= set(kept.tolist())
        # the smallest such stride: one less would pass the bound
        if stride > 1:
            assert len(forced | set(range(0, rows, stride - 1))) > limit
    out, reported = thinned(columns, limit)
    assert reported == rows
    for name, values in columns.items():
        assert out[name].tobytes() == values[kept].tobytes(), name  # every column as reported
    again, _ = thinned({k: v.copy() for k, v in columns.items()}, limit)
    assert all(again[name].tobytes() == out[name].tobytes() for name in columns)  # deterministic


def test_no_bound_or_a_short_trace_keeps_every_row():
    columns = _trace(np.random.default_rng(1), 500, 10)
    for limit, rows in ((0, 500), (500, 500), (10_000, 500)):
        out, reported = thinned(columns, limit)
        assert reported is None and len(out["iteration"]) == rows
    out, reported = thinned(columns, DEFAULT_TRACE_ROWS)
    assert reported == 500 and len(out["iteration"]) <= DEFAULT_TRACE_ROWS
    ragged = {"iteration": np.arange(300), "other": np.arange(10.0)}  # no table of rows
    assert kept_rows(ragged, 20) is None


def _noisy(rng: np.random.Generator, rows: int, improvements: int) -> dict[str, np.ndarray]:
    """A trace whose rows cost many bytes: full-precision floats and counts in every column, as
    a MAX-MIN run's on a 512x512 map (its 200 rows took up to 4.3 KB)."""
    trace = _trace(rng, rows, improvements)
    for name in ("iteration_best", "mean_ant_cost", "branching", "roulette_moves"):
        trace[name] = rng.random(rows) * 1000.0
    return trace


@pytest.mark.parametrize("seed", range(8))
def test_a_bounded_trace_fits_its_bytes_by_fewer_rows_of_the_same_rule(seed):
    rng = np.random.default_rng(seed)
    rows = int(rng.integers(150, 2000))
    columns = _noisy(rng, rows, int(rng.integers(1, 30)))
    blob, reported = stored_trace(columns, DEFAULT_TRACE_ROWS)
    assert len(blob) <= TRACE_BYTES < len(encode_trace(thinned(columns, DEFAULT_TRACE_ROWS)[0]))
    assert reported == rows
    stored = decode_trace(blob)
    kept = np.flatnonzero(np.isin(columns["iteration"], stored["iteration"]))
    assert {0, rows - 1} <= set(kept.tolist())
    assert set(_changes(columns["best_cost"]).tolist()) <= set(kept.tolist())
    for name, values in columns.items():  # every kept row as the planner reported it
        if name == "seconds":  # the store keeps seconds in its ticks (TICK_S)
            np.testing.assert_allclose(stored[name], values[kept], rtol=0, atol=TICK_S)
        else:
            np.testing.assert_array_equal(stored[name], values[kept])
    assert stored_trace(columns, DEFAULT_TRACE_ROWS) == (blob, reported)  # the same blob again


def test_every_row_means_every_byte_and_improvements_beat_the_byte_bound():
    rng = np.random.default_rng(5)
    columns = _noisy(rng, 600, 10)
    blob, reported = stored_trace(columns, 0)
    assert reported is None and blob == encode_trace(columns) and len(blob) > TRACE_BYTES
    # more changes of the best than fit in the bytes: all kept with the ends, nothing else
    many = _noisy(rng, 900, 600)
    blob, reported = stored_trace(many, DEFAULT_TRACE_ROWS)
    stored = decode_trace(blob)
    changes = set(_changes(many["best_cost"]).tolist()) | {0, 899}
    assert reported == 900 and set((stored["iteration"] - 1).tolist()) == changes
    # a short trace within both bounds is stored whole
    short = _trace(rng, 50, 3)
    assert stored_trace(short, DEFAULT_TRACE_ROWS) == (encode_trace(short), None)


def test_more_improvements_than_the_bound_are_all_kept():
    columns = _trace(np.random.default_rng(2), 400, 80)
    kept = kept_rows(columns, 20)
    forced = set(_changes(columns["best_cost"]).tolist()) | {0, 399}
    assert set(kept.tolist()) == forced


SUITE = """
name = "thinned"
seeds = 3
{rows}
[[maps]]
preset = "trap-20"

[[planners]]
planner = "aco-classic"
params = {{ ants = 8, iterations = 90 }}

[[planners]]
planner = "{plugin}"
params = {{ ants = 8, iterations = 90 }}

[[planners]]
planner = "astar"
"""


def _plugin() -> str:
    from antbench.planners import registry

    plugins = [n for n in registry.available() if n in ("aco-matlab", "aco-maaco")]
    if not plugins:
        pytest.skip("no colony plugin installed (plugins/antbench-aco-matlab)")
    return plugins[0]


def _run(path, rows: str) -> None:
    suite = parse_suite(SUITE.format(rows=rows, plugin=_plugin()))
    with ResultStore(path) as store:
        run_id = store.begin_run(suite, ENV, backend="local", workers=1, planned=0, skipped=0)
        for trial in suite.trials():
            store.add_trial(run_id, run_trial(trial))
        store.end_run(run_id, "finished")


def _stored(path) -> dict[str, tuple[str, dict, dict]]:
    with sqlite3.connect(path) as conn:
        rows = conn.execute("SELECT trial_key, planner_label, stats_json, trace FROM trials")
        return {k: (label, json.loads(s), decode_trace(t)) for k, label, s, t in rows}


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    folder = tmp_path_factory.mktemp("thinned")
    full, thin = folder / "full.db", folder / "thin.db"
    _run(full, "trace_rows = 0")
    _run(thin, "trace_rows = 12")
    return full, thin


def test_every_planners_stored_trace_is_bounded_and_says_so(stores):
    full, thin = (_stored(path) for path in stores)
    assert full.keys() == thin.keys()
    labels = set()
    for key, (label, stats, trace) in thin.items():
        _, full_stats, full_trace = full[key]
        rows = len(full_trace["iteration"])
        assert REPORTED_ROWS not in full_stats
        if rows <= 12:
            assert REPORTED_ROWS not in stats and len(trace["iteration"]) == rows
            continue
        labels.add(label)
        assert stats[REPORTED_ROWS] == rows
        assert {k: v for k, v in stats.items() if k != REPORTED_ROWS} == full_stats
        kept = np.searchsorted(full_trace["iteration"], trace["iteration"])
        assert np.array_equal(full_trace["iteration"][kept], trace["iteration"])
        for name, values in trace.items():
            if name != "seconds":  # wall times differ between the two runs
                assert values.tobytes() == full_trace[name][kept].tobytes(), (label, name)
        changes = _changes(full_trace["best_cost"])
        assert len(trace["iteration"]) <= max(12, len(changes) + 2)
        assert set(changes.tolist()) <= set(kept.tolist())
    assert {"aco-classic", _plugin()} <= labels  # a plugin's trace is thinned too


def test_readers_give_the_same_answers_for_a_thinned_trace(stores, tmp_path):
    full, thin = (load_results(path) for path in stores)
    keys = [t.trial_key for t in full.trials]

    # the metrics (what compare, the report's tables and the gates read) were judged from
    # every row
    def judged(trial) -> dict:  # the measured times and memory differ run to run
        return {k: v for k, v in trial.metrics.items() if not k.endswith(("_s", "_mb"))}

    assert [judged(t) for t in full.trials] == [judged(t) for t in thin.trials]
    assert all("iter_best" in judged(t) for t in thin.trials if t.planner_label == "aco-classic")
    full_curves, thin_curves = full.length_curves(keys), thin.length_curves(keys)
    thinned = 0
    for trial in full.trials:
        curve, other = full_curves[trial.trial_key], thin_curves[trial.trial_key]
        thinned += len(other.iteration) < len(curve.iteration)
        # the convergence figure's step curve by iteration, at every iteration the run had
        every = np.arange(0, int(curve.iteration[-1]) + 2)
        assert np.array_equal(
            step_values(curve.iteration, curve.best_length, every),
            step_values(other.iteration, other.best_length, every),
        )
        # the frame strip's best length after iteration k
        best, thin_best = _best_lengths(full, trial), _best_lengths(thin, trial)
        for k in every:
            assert best(int(k)) == thin_best(int(k)) or math.isnan(best(int(k))), k
    assert thinned >= 6
    # the OMPL log's progress (time, best cost, iteration) per run: the thinned rows, each one
    # a row of the full trace's
    for path in export_ompl_logs(stores[1], tmp_path / "logs"):
        text = path.read_text()
        assert "3 progress properties for each run" in text
        samples = [line for line in text.splitlines() if line.endswith(",;")]
        assert samples and all(line.count(";") <= 12 + 60 for line in samples)
    # the whole report draws from the thinned store
    names = {p.name for p in build_report(stores[1], tmp_path / "out")}
    assert "index.html" in names
