"""The report's scale targets (issue 23): a store of 10,000 trials reports in under 30 s and
500 MB with an `index.html` under 20 MB; what a trial costs in the store, by planner.

    pytest benchmarks/speed/test_report_scale.py                       # measure (about 3 min of
                                                                       # planning on two cores)
    pytest benchmarks/speed/test_report_scale.py --benchmark-disable   # smoke test: 300 trials

The store is `report-10k.toml` beside this file run through the harness (real trials: 440 small
generated maps, A* and two short colonies, 10,120 trials), so every row, path, trace and metric
is what a run writes; the report's work grows with problems and trials, not with how long each
trial planned, so short colonies make the store in minutes without changing what the report
does. The report is timed after imports, as `test_report_speed.py` times it; the peak memory is
sampled (every 20 ms) over this process and its drawing workers. Figures: docs/report.md,
"Cost", and docs/results-schema.md, "Size".
"""

from __future__ import annotations

import sqlite3
import threading
import time
from pathlib import Path

import psutil
import pytest

from antbench.benchmarks import run_suite
from antbench.benchmarks.suite import load_suite
from antbench.report.build import build_report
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


class PeakMemory:
    """The largest resident memory of this process alone and of it with the children it started
    in the block (the report's drawing workers; not the harness's fork server of the run that
    made the store), sampled in a thread while the block runs. Summing the workers' RSS counts
    the pages they share with this process (forked) once per process: an upper bound."""

    def __init__(self, every_s: float = 0.02) -> None:
        self.every_s = every_s
        self.own_mb = self.total_mb = 0.0
        self._stop = threading.Event()

    def _sample(self) -> None:
        me = psutil.Process()
        while not self._stop.is_set():
            try:
                own = me.memory_info().rss
                children = sum(
                    c.memory_info().rss
                    for c in me.children(recursive=True)
                    if c.pid not in self._before
                )
            except psutil.Error:  # a worker that ended between the listing and the read
                continue
            self.own_mb = max(self.own_mb, own / 1e6)
            self.total_mb = max(self.total_mb, (own + children) / 1e6)
            self._stop.wait(self.every_s)

    def __enter__(self) -> PeakMemory:
        self._before = {c.pid for c in psutil.Process().children(recursive=True)}
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()


def test_report_of_10000_trials(benchmark, scale_store, tmp_path, request):
    with sqlite3.connect(scale_store) as conn:
        trials = conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    out = tmp_path / "out"
    with PeakMemory() as memory:
        started = time.perf_counter()
        written = benchmark.pedantic(build_report, (scale_store, out), rounds=1, iterations=1)
        seconds = time.perf_counter() - started
    page_mb = (out / "index.html").stat().st_size / 1e6
    benchmark.extra_info.update(
        trials=trials,
        seconds=seconds,
        figures=len(list((out / "figures").glob("*.png"))),
        files=len(written),
        index_html_mb=page_mb,
        peak_rss_mb=memory.own_mb,
        peak_rss_with_workers_mb=memory.total_mb,
    )
    print(
        f"report of {trials} trials: {seconds:.1f} s (target {MAX_SECONDS:g}), index.html "
        f"{page_mb:.1f} MB (target {MAX_PAGE_MB:g}), peak RSS {memory.own_mb:.0f} MB, with the "
        f"drawing workers {memory.total_mb:.0f} MB (target {MAX_RSS_MB:g})"
    )
    # the page's size and the memory do not depend on the machine's load; the time does, and is
    # recorded, not asserted. The memory asserted is the report's own process (the largest): the
    # sum over it and its forked workers counts their shared pages once per process
    assert page_mb < MAX_PAGE_MB
    assert memory.own_mb < MAX_RSS_MB


def test_bytes_per_trial(scale_store):
    """What each planner's trial adds to the file (studies/store_bytes.py)."""
    sizes = bytes_per_trial(scale_store)
    for name, (count, size) in sizes.items():
        print(f"{name}: {count} trials, {size:,.0f} bytes per trial")
    assert set(sizes) == {"astar", "aco-classic", "aco-modified"}
    assert all(size > 0 for _, size in sizes.values())
