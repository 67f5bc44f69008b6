"""Speed of `antbench report` and `antbench compare` (pytest-benchmark; not collected by plain
`pytest`).

    pytest benchmarks/speed/test_report_speed.py                       # measure
    pytest benchmarks/speed/test_report_speed.py --benchmark-disable   # smoke test, small store

The store is the default suite's, run once per session (520 trials; its first 40 in smoke mode),
and the same store made 5 and 10 times larger by copying every trial under new seeds (2,600 and
5,200 trials, the same maps and distributions), so that the report's growth with the number of
trials is measured without planning for ten minutes. Each timing covers the work of the command
after Python has started and imported it: reading the store, the statistics, the figures, the
files. Baselines in the same run: `compare` with scipy's own Wilcoxon (one sign pattern at a
time), the report with SVG beside PNG (the former default), and the report with every figure
drawn in this process (`workers=1`; by default one worker process per usable CPU draws them).
`test_default_report_in_a_process` measures the default report as issue 22's target states it
(within 10 s on two free cores): in a fresh process, wall and CPU time after the imports, the
drawing workers' CPU included, and the bound on two free cores (report_process.py); recorded and
printed against the target, and checked (asserted) only in a timed run on a machine with two
free cores (report_process.check_on_free_cores: the load average before the run under 0.5), as
the target is stated; the whole command's bound adds the CPU of Python's start and the imports,
which run before the drawing workers exist. Figures: docs/report.md, "Cost".
"""

from __future__ import annotations

import shutil
import sqlite3
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from report_process import check_on_free_cores, report_in_a_process
from scipy import stats as scipy_stats

from antbench.benchmarks import run_suite
from antbench.benchmarks.suite import load_suite, packaged_suites
from antbench.report import stats
from antbench.report.build import build_report
from antbench.report.compare import compare_labels, format_comparison, parse_metrics
from antbench.results.reader import load_results

# issue 22: the default suite's report within this many seconds on two free cores
DEFAULT_REPORT_TARGET_S = 10.0


@pytest.fixture(scope="session")
def default_store(tmp_path_factory, request) -> Path:
    """The default suite run into a store (its first 40 trials in smoke mode)."""
    suite = load_suite(packaged_suites()["default"])
    trials = suite.trials()
    if request.config.getoption("benchmark_disable", False):
        trials = trials[:40]
    path = tmp_path_factory.mktemp("report-speed") / "default.db"
    run_suite(suite, path, trials=trials, workers=2, progress=False, log=None)
    return path


def scaled_store(source: Path, target: Path, factor: int) -> Path:
    """`source` with every trial copied factor - 1 more times under new seeds and keys."""
    shutil.copyfile(source, target)
    with sqlite3.connect(target) as conn:
        columns = [row[1] for row in conn.execute("PRAGMA table_info(trials)")]
        others = [c for c in columns if c not in ("trial_key", "seed", "trial_id")]
        listed = ", ".join(others)
        for copy in range(1, factor):
            conn.execute(
                f"INSERT INTO trials (trial_key, seed, {listed}) "
                f"SELECT trial_key || '-x{copy}', seed + {copy * 100_000}, {listed} FROM trials "
                "WHERE trial_key NOT LIKE '%-x%'"
            )
            conn.execute(
                "INSERT INTO trial_metrics (trial_key, metric, value) "
                f"SELECT trial_key || '-x{copy}', metric, value FROM trial_metrics "
                "WHERE trial_key NOT LIKE '%-x%'"
            )
    return target


def _compare(db: Path) -> str:
    """What `antbench compare DB` does after start-up: read, pair, test, format."""
    results = load_results(db)
    metrics = parse_metrics(None, results.metrics)
    return format_comparison(compare_labels(results, "aco-classic", "aco-modified", metrics))


def test_compare(benchmark, default_store):
    text = benchmark(_compare, default_store)
    assert "result:" in text


def test_compare_with_scipys_wilcoxon_baseline(benchmark, default_store, monkeypatch):
    """The same, with scipy.stats.wilcoxon's own exact permutation test: the former cost."""

    def scipy_wilcoxon(differences):
        d = np.asarray(differences, dtype=float)
        d = d[~np.isnan(d)]
        if not np.any(d):
            return stats.WilcoxonOutcome(0.0, 1.0, 0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            result = scipy_stats.wilcoxon(d, zero_method="wilcox")
        return stats.WilcoxonOutcome(
            float(result.statistic), float(result.pvalue), int(np.count_nonzero(d))
        )

    ours = _compare(default_store)
    monkeypatch.setattr(stats, "wilcoxon_signed_rank", scipy_wilcoxon)
    text = benchmark.pedantic(_compare, (default_store,), rounds=1, iterations=1)
    assert text == ours  # the same output, byte for byte


@pytest.mark.parametrize("factor", [1, 5, 10])
def test_report(benchmark, default_store, tmp_path, factor):
    """The default report (PNG figures) of 520, 2,600 and 5,200 trials."""
    db = default_store if factor == 1 else scaled_store(default_store, tmp_path / "x.db", factor)
    trials = len(load_results(db).trials)
    started = time.perf_counter()
    written = benchmark.pedantic(build_report, (db, tmp_path / "out"), rounds=1, iterations=1)
    seconds = time.perf_counter() - started
    # the report's time per 100 trials (what a user waits for, as the store grows)
    benchmark.extra_info.update(
        trials=trials, files=len(written), seconds_per_100_trials=100 * seconds / trials
    )
    assert (tmp_path / "out" / "index.html").is_file()


def test_report_with_svg_baseline(benchmark, default_store, tmp_path):
    """The report with every figure also as SVG, as the report always wrote before."""
    benchmark.pedantic(
        build_report, (default_store, tmp_path / "out"), {"formats": "png,svg"}, rounds=1,
        iterations=1,
    )  # fmt: skip
    assert list((tmp_path / "out" / "figures").glob("*.svg"))


def test_report_serial_baseline(benchmark, default_store, tmp_path):
    """The default report with its figures drawn in this process, one after another, as before
    they were drawn in worker processes."""
    benchmark.pedantic(
        build_report, (default_store, tmp_path / "out"), {"workers": 1}, rounds=1, iterations=1
    )
    assert (tmp_path / "out" / "index.html").is_file()


def test_default_report_in_a_process(benchmark, default_store, tmp_path, request):
    """The default report as its target is stated: the whole command in a fresh process (its
    start and imports included), and the work after its imports; the target is checked on the
    whole command's bound on two free cores when the machine has them (check_on_free_cores)."""
    measured = benchmark.pedantic(
        report_in_a_process, (default_store, tmp_path / "out"), rounds=1, iterations=1
    )
    figures = len(list((tmp_path / "out" / "figures").glob("*.png")))
    benchmark.extra_info.update(
        measured, trials=len(load_results(default_store).trials), figures=figures
    )
    checked = check_on_free_cores(
        request, measured["whole_free_two_core_seconds"], DEFAULT_REPORT_TARGET_S,
        "issue 22, the whole command within 10 s",
    )  # fmt: skip
    print(
        f"default report ({figures} figures): the whole command {measured['whole_seconds']:.1f} s "
        f"wall here, {measured['whole_cpu_seconds']:.1f} s CPU, on two free cores at least "
        f"{measured['whole_free_two_core_seconds']:.1f} s (target {DEFAULT_REPORT_TARGET_S:g}); "
        f"after its imports {measured['seconds']:.1f} s wall, {measured['cpu_seconds']:.1f} s "
        f"CPU (parent {measured['parent_cpu_seconds']:.1f} s), at least "
        f"{measured['free_two_core_seconds']:.1f} s; peak RSS {measured['own_mb']:.0f} MB. "
        + checked
    )
    assert (tmp_path / "out" / "index.html").is_file()
