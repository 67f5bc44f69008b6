"""Drawing the report's figures in worker processes and in this one: the figures are
independent, so on two cores one worker draws them while the parent works out the tables, and the
parent, its tables done, draws the figures the worker has not begun (from the end of the queue,
the worker takes from its front). A second worker would hold a second copy of what the figures
touch (about 130 MB for a 10,000-trial store) and gain nothing while the parent's tables are the
longer path; the parent drawing as well gives two drawers on a store whose tables are quick.

The workers are forked (they inherit the loaded store and the figure builders, which close over
it and cannot be pickled); each returns only the paths it wrote. The figures come back in the
builders' order whatever order they finish in, and a figure's files do not depend on the process
that drew it, so the report is the same file for file as when drawn serially. Where fork is not
available, or only one CPU is usable, everything is drawn in this process.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path

from matplotlib import rc_context
from matplotlib.figure import Figure

from antbench.report.figures.style import save

# (file stem, draw): a figure to draw (None: nothing to draw) and save under its stem
Job = tuple[str, Callable[[], Figure | None]]

# the jobs of the pool being started: set before the fork, so that the workers inherit them
_JOBS: Sequence[Job] = ()
# figures that cost several times a plain one (a frame strip draws a map per frame): started
# first
HEAVY_PREFIXES = ("frames-",)


def usable_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


# Titles at a fixed height (the default one) instead of placed by matplotlib, which measures
# every axes' tick labels at each draw to keep a title clear of ticks on top; the report's
# figures have none there, so their files are byte for byte the same, at about 4% less CPU.
DRAWING_RC = {"axes.titley": 1.0}


def draw_one(job: Job, folder: Path, formats: Sequence[str]) -> tuple[Path, ...]:
    stem, build = job
    with rc_context(DRAWING_RC):  # the axes take it when they are made
        figure = build()
        return () if figure is None else tuple(save(figure, folder, stem, formats))


def _draw_index(index: int, folder: Path, formats: Sequence[str]) -> tuple[Path, ...]:
    return draw_one(_JOBS[index], folder, formats)


class Drawing:
    """The figures of `jobs`, drawn by `workers` drawers: `workers - 1` forked processes from
    construction on, and this process in `results` for the figures no worker has begun;
    `results` gives each job's saved paths in job order."""

    def __init__(
        self, jobs: Sequence[Job], folder: Path, formats: Sequence[str], workers: int
    ) -> None:
        global _JOBS
        self._jobs, self._folder, self._formats = list(jobs), folder, tuple(formats)
        self._pool: ProcessPoolExecutor | None = None
        self._futures: dict[int, Future] = {}
        self._order: list[int] = []  # the submission order, heavy figures first
        forkable = "fork" in multiprocessing.get_all_start_methods()
        if workers < 2 or len(self._jobs) < 2 or not forkable:
            return
        _JOBS = self._jobs
        context = multiprocessing.get_context("fork")
        self._pool = ProcessPoolExecutor(min(workers - 1, len(self._jobs)), mp_context=context)
        heavy = [i for i, (stem, _) in enumerate(self._jobs) if stem.startswith(HEAVY_PREFIXES)]
        self._order = heavy + [i for i in range(len(self._jobs)) if i not in set(heavy)]
        for index in self._order:
            self._futures[index] = self._pool.submit(
                _draw_index, index, self._folder, self._formats
            )

    def _draw_the_rest_here(self) -> dict[int, tuple[Path, ...]]:
        """Draw, last first, the jobs no worker has begun (a cancelled future is one no worker
        took), until one has: the workers have begun or drawn everything before it."""
        drawn: dict[int, tuple[Path, ...]] = {}
        for index in reversed(self._order):
            if not self._futures[index].cancel():
                break
            drawn[index] = draw_one(self._jobs[index], self._folder, self._formats)
        return drawn

    def results(self, done: Callable[[str], None]) -> list[tuple[Path, ...]]:
        """Each job's paths in job order; `done(stem)` as each is collected."""
        out = []
        try:
            drawn = self._draw_the_rest_here() if self._pool is not None else {}
            for index, job in enumerate(self._jobs):
                if self._pool is None:
                    out.append(draw_one(job, self._folder, self._formats))
                elif index in drawn:
                    out.append(drawn[index])
                else:
                    out.append(self._futures[index].result())
                done(job[0])
        finally:
            self.close()
        return out

    def close(self) -> None:
        global _JOBS
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
            _JOBS = ()
