"""The report's scale targets (issue 23): a store of 10,000 trials reports in under 30 s and
500 MB with an `index.html` under 20 MB; what a trial costs in the store, by planner.

    pytest benchmarks/speed/test_report_scale.py                       # measure (about 3 min of
                                                                       # planning on two cores)
    pytest benchmarks/speed/test_report_scale.py --benchmark-disable   # smoke test: 300 trials

The store is `report-10k.toml` beside this file run through the harness (real trials: 440 small
generated maps, A* and two short colonies, 10,120 trials), so every row, path, trace and metric
is what a run writes; the report's work grows with problems and trials, not with how long each
trial planned, so short colonies make the store in minutes without changing what the report
does. The report runs in a fresh process of its own (report_process.py), timed there after its
imports, wall and CPU (its drawing workers' included); the peak memory is sampled (every 20 ms)
over that process and its drawing workers (not over this test process, which holds what the
speed suite's other benchmarks loaded). The time target is judged on two free cores: the bound
`free_two_core_seconds` (CPU over two, at least the parent's own), printed beside the wall time
this machine gave, and checked (asserted) only in a timed run on a machine with two free cores
(report_process.check_on_free_cores). Figures: docs/report.md, "Cost", and
docs/results-schema.md, "Size".
"""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
from report_process import check_on_free_cores, report_in_a_process

from antbench.benchmarks import run_suite
from antbench.benchmarks.suite import load_suite
from studies.store_bytes import bytes_per_trial

SUITE = Path(__file__).with_name("report-10k.toml")
SMOKE_TRIALS = 300
# the targets (issue 23, "A report that scales")
MAX_SECONDS, MAX_RSS_MB, MAX_PAGE_MB = 30.0, 500.0, 20.0


@pytest.fixture(scope="session")
def scale_store(tmp_path_factory, request) -> Path:
    """The 10,000-trial store (its first SMOKE_TRIALS trials in smoke mode)."""
    suite = load_suite(SUITE)
    trials = suite.trials()
    if request.config.getoption("benchmark_disable", False):
        trials = trials[:SMOKE_TRIALS]
    path = tmp_path_factory.mktemp("report-scale") / "scale.db"
    run_suite(suite, path, trials=trials, workers=2, progress=False, log=None)
    return path


def test_report_of_10000_trials(benchmark, scale_store, tmp_path, request):
    with sqlite3.connect(scale_store) as conn:
        trials = conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    out = tmp_path / "out"
    measured = benchmark.pedantic(report_in_a_process, (scale_store, out), rounds=1, iterations=1)
    seconds = measured["seconds"]
    page_mb = (out / "index.html").stat().st_size / 1e6
    benchmark.extra_info.update(
        trials=trials,
        seconds=seconds,
        cpu_seconds=measured["cpu_seconds"],
        parent_cpu_seconds=measured["parent_cpu_seconds"],
        whole_cpu_seconds=measured["whole_cpu_seconds"],
        free_two_core_seconds=measured["free_two_core_seconds"],
        figures=len(list((out / "figures").glob("*.png"))),
        files=measured["files"],
        index_html_mb=page_mb,
        peak_rss_mb=measured["own_mb"],
        peak_rss_with_workers_mb=measured["total_mb"],
        peak_pss_with_workers_mb=measured["pss_mb"],
    )
    print(
        f"report of {trials} trials: {seconds:.1f} s wall here, {measured['cpu_seconds']:.1f} s "
        f"CPU (parent {measured['parent_cpu_seconds']:.1f} s): on two free cores at least "
        f"{measured['free_two_core_seconds']:.1f} s (target {MAX_SECONDS:g}), index.html "
        f"{page_mb:.1f} MB (target {MAX_PAGE_MB:g}), peak RSS {measured['own_mb']:.0f} MB, with "
        f"the drawing workers {measured['total_mb']:.0f} MB (shared pages counted per process), "
        f"peak PSS with the workers {measured['pss_mb']:.0f} MB (target {MAX_RSS_MB:g})"
    )
    # the page's size and the memory do not depend on the machine's load; the time does, and is
    # checked only on two free cores. The memory asserted is the report's whole: the peak of the
    # proportional set sizes of its process and its forked drawing workers summed (each shared
    # page once); their RSS summed counts the shared pages once per process
    what = f"issue 23, {trials} trials within {MAX_SECONDS:g} s"
    print(check_on_free_cores(request, measured["free_two_core_seconds"], MAX_SECONDS, what))
    assert page_mb < MAX_PAGE_MB
    assert measured["pss_mb"] < MAX_RSS_MB


def test_bytes_per_trial(scale_store):
    """What each planner's trial adds to the file (studies/store_bytes.py)."""
    sizes = bytes_per_trial(scale_store)
    for name, (count, size) in sizes.items():
        print(f"{name}: {count} trials, {size:,.0f} bytes per trial")
    assert set(sizes) == {"astar", "aco-classic", "aco-modified"}
    # the file grows a page (16 KB) at a time: a planner with a few trials may add none
    assert all(size >= 0 for _, size in sizes.values())
    assert sizes["aco-classic"][1] > 0 and sizes["aco-modified"][1] > 0
