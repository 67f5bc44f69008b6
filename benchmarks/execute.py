"""Run one trial inside a worker process and return its results row (a plain dict).

The trial's steps (hand over, warm up, timed solve, take back, judge) are
`antbench.benchmarks.sequence`'s, the same as `antbench plan` runs. What only a worker does is
here: the phases told to the parent, the peak memory, the address-space limit and the row. The
row's verdict and metrics are the harness's (every metric of the catalogue,
`antbench.results.catalogue`); the planner's own counters are kept raw in `stats_json`.
"""

from __future__ import annotations

import json
import math
import os
import resource
import socket
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np

from antbench.benchmarks.sequence import (
    HAND_OVER,
    JUDGE,
    PREPARE,
    SOLVE,
    TAKE_BACK,
    WARM_UP,
    Observer,
    Outcome,
    Query,
    Timing,
    run_sequence,
)
from antbench.benchmarks.trace_rows import REPORTED_ROWS, stored_trace
from antbench.benchmarks.trials import Trial
from antbench.planners.api import Result, Status
from antbench.results.arrays import encode_path
from antbench.results.fields import encoded_extras
from antbench.results.values import capped, now_iso

# Harness statuses besides the planner's own (solved, exhausted, infeasible, failed).
ERROR, TIMEOUT, CRASHED, MEMORY = "error", "timeout", "crashed", "memory"

_MB = 1024 * 1024


def worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def set_memory_limit(memory_mb: float | None) -> None:
    """Cap this process's address space (soft limit) so a runaway planner gets MemoryError."""
    _, hard = resource.getrlimit(resource.RLIMIT_AS)
    if memory_mb is None:
        soft = hard
    else:
        soft = int(memory_mb * _MB)
        if hard != resource.RLIM_INFINITY:
            soft = min(soft, hard)
    resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _reset_peak_rss() -> bool:
    """Reset the kernel's peak resident memory mark (Linux >= 4.0); False if unavailable."""
    try:
        with open("/proc/self/clear_refs", "w") as handle:
            handle.write("5")
        return True
    except OSError:
        return False


def peak_rss_mb() -> float:
    """Peak resident memory of this process in MB (since the last reset, where supported)."""
    try:
        with open("/proc/self/status") as handle:
            for line in handle:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _params_json(trial: Trial) -> str:
    """The planner's full parameters; the label's own when the planner's params() fails (a
    plugin's override must not cost the row)."""
    try:
        return json.dumps(_plain(trial.planner.params()), sort_keys=True)
    except Exception:
        return json.dumps(_plain(trial.params), sort_keys=True)


def base_row(trial: Trial) -> dict[str, Any]:
    """The columns every row has, whatever happened."""
    return {
        "trial_key": trial.key,
        "suite_name": trial.suite_name,
        "problem_key": trial.problem_key,
        "map_key": trial.map_key,
        "planner_label": trial.planner_label,
        "planner_name": trial.planner_name,
        "params_json": _params_json(trial),
        "provenance_json": json.dumps(_plain(trial.provenance), sort_keys=True)
        if trial.provenance is not None
        else None,
        "seed": trial.seed,
        "seeds": list(trial.seeds),  # the suite seeds this row stands for (store: trial_seeds)
        "budget_iterations": trial.budget_iterations,
        "budget_seconds": trial.budget_seconds,
        "timeout_s": trial.timeout_s,
        "memory_mb": trial.memory_mb,
        "postprocess": trial.postprocess,
        "success": 0,
        "valid": None,
        "worker": worker_name(),
        "finished_at": now_iso(),
    }


def failure_row(
    trial: Trial, status: str, error: str, wall_s: float | None = None, setup_s: float | None = None
) -> dict:
    """A row for a trial that produced no result: error, timeout, crash or memory.

    Its only metrics are the time until the failure (for a timeout, the timeout) and the
    warm-up it paid.
    """
    from antbench.benchmarks.judge import unmeasured

    row = base_row(trial)
    row.update(
        status=status, error=capped(error), metrics=unmeasured(runtime_s=wall_s, setup_s=setup_s)
    )
    return row


# The phases of a trial in the worker, as `on_phase` reports them (the isolated worker tells its
# parent, which bounds each phase on its own: the warm-up and `solve` by the trial's timeout,
# everything from `solve`'s return on by MEASURE_S; antbench.benchmarks.pool). RETURNED: `solve`
# returned (its times; the answer not read yet); MEASURING: the answer was read, the judge is next.
# PREPARING: the planner's `prepare` (only for one that overrides it; bounded like the warm-up).
WARMING, PREPARING, SOLVING = "warming", "preparing", "solving"
RETURNED, MEASURING = "returned", "measuring"


def answered(result: Any, wall: float, cpu: float, peak: float | None) -> dict[str, Any]:
    """What the worker tells its parent when `solve` returns, before the harness measures."""
    status = getattr(getattr(result, "status", None), "value", None)
    try:
        points = int(np.shape(result.path)[0]) if status is not None else 0
    except (AttributeError, IndexError, TypeError, ValueError):
        points = 0
    return {
        "status": status,
        "runtime_s": wall,
        "cpu_s": cpu,
        "peak_rss_mb": peak,
        "points": points,
    }


def returned(answer: Any, wall: float, cpu: float, peak: float | None) -> dict[str, Any]:
    """What the worker tells its parent the moment `solve` returns, before the answer is taken
    back: its status and point count read from the instance's own fields (no property or
    `__len__` of the planner's runs), so that a row the harness cannot measure in time keeps
    the planner's status however long taking the answer back takes."""
    fields = vars(answer) if isinstance(answer, Result) else {}
    status = fields.get("status")
    path = fields.get("path")
    try:
        points = len(path) if type(path) in (list, tuple, np.ndarray) else 0
    except TypeError:  # a 0-d array
        points = 0
    return {
        "status": status.value if isinstance(status, Status) else None,
        "runtime_s": wall,
        "cpu_s": cpu,
        "peak_rss_mb": peak,
        "points": points,
    }


def unmeasured_row(trial: Trial, answer: dict[str, Any], reason: str, setup_s: float) -> dict:
    """The row of a trial whose answer the harness could not measure (too slow, or the worker
    died measuring): the planner's status and times, judged invalid with the reason."""
    from antbench.benchmarks.judge import unmeasured

    row = base_row(trial)
    row.update(
        status=answer.get("status") or ERROR,
        valid=0,
        success=0,
        invalid_reason=reason,
        error=None,
        metrics=unmeasured(
            runtime_s=answer.get("runtime_s"),
            cpu_s=answer.get("cpu_s"),
            peak_rss_mb=answer.get("peak_rss_mb"),
            setup_s=setup_s,
        ),
    )
    return row


class _WorkerObserver(Observer):
    """What only a worker does around the shared steps: each phase told to its parent as it
    begins, the peak memory mark reset just before `solve` and read right after it."""

    def __init__(self, notify: Callable[[str, Any], None]) -> None:
        self.notify = notify
        self.peak_reset = False

    def warming(self, planner: Any) -> None:
        self.notify(WARMING, type(planner).__name__)

    def preparing(self, planner: Any) -> None:
        self.notify(PREPARING, type(planner).__name__)

    def solving(self) -> None:
        self.notify(SOLVING, None)
        self.peak_reset = _reset_peak_rss()

    def solved(self, timing: Timing, answer: Any = None) -> float | None:
        try:
            peak = peak_rss_mb()
        except MemoryError:  # still under the trial's limit: the row says MemoryError anyway
            peak = None
        # the planner's timeout stops now: reading its answer back is the harness's work
        self.notify(RETURNED, returned(answer, timing.wall_s, timing.cpu_s, peak))
        return peak

    def measuring(self, result: Any, timing: Timing, peak_rss_mb: float | None) -> None:
        self.notify(MEASURING, answered(result, timing.wall_s, timing.cpu_s, peak_rss_mb))


def run_trial(trial: Trial, on_phase: Callable[[str, Any], None] | None = None) -> dict[str, Any]:
    """Run one trial's sequence (`antbench.benchmarks.sequence`) and make its row; every failure
    becomes a row.

    The planner arrives built (and checked) with the trial; the worker imports nothing of its own.
    The keys are read from the trial's own copy before `solve`. `on_phase(phase, info)` is called
    as each phase begins: WARMING (only for a class this process has not run), PREPARING (only
    for a planner with its own `prepare`), SOLVING (just
    before `solve`; the isolated worker starts the trial's timeout there), RETURNED (as `solve`
    returned: the timeout stops; info is `answered(...)` with its times), MEASURING (the answer
    was read; info is `answered(...)` with its status and points).
    """
    from antbench.planners.api import Budget

    notify = on_phase if on_phase is not None else (lambda phase, info=None: None)
    try:
        identity = base_row(trial)  # every key before solve, from the trial's own copy
        budget = Budget(iterations=trial.budget_iterations, seconds=trial.budget_seconds)
    except MemoryError:
        return failure_row(trial, MEMORY, memory_text(trial, "building the problem"))
    except Exception:
        return failure_row(trial, ERROR, traceback.format_exc())
    query = Query(
        trial.map,
        trial.start,
        trial.goal,
        optimal_cost=trial.optimal_cost,
        anyangle_cost=trial.anyangle_cost,
        name=trial.problem_name,
        postprocess=trial.postprocess,
        problem_key=trial.problem_key,  # computed where the suite was read
    )
    observer = _WorkerObserver(notify)
    outcome = run_sequence(trial.planner, query, budget, trial.seed, observer)
    if outcome.failed_at is not None:
        return _failed_row(trial, outcome)
    result, verdict = outcome.result, outcome.verdict
    assert result is not None
    row = {**identity, "finished_at": now_iso()}
    try:
        # the trace bounded to the suite's `trace_rows` (benchmarks.trace_rows); the judge read
        # every row
        trace, reported = stored_trace(result.trace.columns(), trial.trace_rows)
        stats = dict(result.stats)
        if reported is not None:
            stats[REPORTED_ROWS] = reported
        row.update(
            status=result.status.value,
            error=result.message or None,
            peak_rss_since="trial" if observer.peak_reset else "process",
            stats_json=json.dumps(_plain(stats), sort_keys=True),
            trace=trace,
            fields=encoded_extras(result.extras),  # kept or not by the store (docs/suites.md)
            valid=None if verdict.valid is None else int(verdict.valid),
            invalid_reason=verdict.invalid_reason,
            success=int(verdict.success),
            metrics=verdict.metrics,
        )
        if outcome.measured:
            row["path"] = encode_path(result.path)
    except MemoryError:
        return failure_row(
            trial, MEMORY, _memory_text(trial, "measuring the result"), _wall(outcome)
        )
    except Exception:
        text = "measuring the result failed:\n" + traceback.format_exc()
        return failure_row(trial, ERROR, text, _wall(outcome), outcome.setup_s)
    return row


# what each failed step's MemoryError was doing, in the row's text
_MEMORY_PHASES = {
    HAND_OVER: "building the problem",
    WARM_UP: "building the problem",
    PREPARE: "the planner's prepare()",
    SOLVE: "solve",
    TAKE_BACK: "reading the result",
    JUDGE: "measuring the result",
}


def _wall(outcome: Outcome) -> float | None:
    return outcome.timing.wall_s if outcome.timing is not None else None


def _failed_row(trial: Trial, outcome: Outcome) -> dict[str, Any]:
    """The row of a trial whose sequence stopped at a step: error or memory, with the costs it
    had paid (none before `solve`)."""
    error, step = outcome.error, outcome.failed_at
    assert step is not None
    paid = (_wall(outcome), outcome.setup_s) if outcome.timing is not None else (None, None)
    if step == PREPARE:  # the warm-up and the prepare it paid, no solve
        paid = (None, outcome.setup_s)
    if isinstance(error, MemoryError):
        return failure_row(
            trial, MEMORY, _memory_text(trial, _MEMORY_PHASES[step], outcome.error_text), *paid
        )
    text = outcome.error_text
    if step == SOLVE and isinstance(error, SystemExit):
        text = f"the planner called sys.exit({error.code!r}) inside solve\n" + text
    elif step == TAKE_BACK and isinstance(error, TypeError):
        text = str(error)
    elif step == JUDGE:
        text = "measuring the result failed:\n" + text
    elif step == PREPARE:
        text = f"the planner's prepare() (before the timed solve) raised:\n{text}"
    return failure_row(trial, ERROR, text, *paid)


def memory_text(trial: Trial, phase: str) -> str:
    """A MemoryError's row text, inside its `except` block (the traceback is the current one)."""
    return _memory_text(trial, phase, traceback.format_exc())


def _memory_text(trial: Trial, phase: str, trace: str | None = None) -> str:
    """A MemoryError's row text: the limit, what the worker had mapped before the trial, and the
    traceback (the current one when `trace` is None)."""
    limit = f"{trial.memory_mb:g} MB" if trial.memory_mb is not None else "no limit"
    return (
        f"MemoryError in {phase}: the trial's address-space limit is {limit} (memory_mb; the "
        f"worker's libraries alone map about {_address_space_mb():.0f} MB)\n"
        + (traceback.format_exc() if trace is None else trace)
    )


def _address_space_mb() -> float:
    try:
        with open("/proc/self/status") as handle:
            for line in handle:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        pass
    return math.nan


def _plain_array(array: np.ndarray) -> list:
    """`tolist()` of the whole array, non-finite floats as None: one pass in numpy per array, not
    a Python call per element (a 200-iteration ACO trace has about 3,000 numbers)."""
    if array.dtype.kind == "f":
        finite = np.isfinite(array)
        if finite.all():
            return array.tolist()
        marked = array.astype(object)
        marked[~finite] = None
        return marked.tolist()
    if array.dtype.kind in "iub":
        return array.tolist()
    return _plain(array.tolist())


def _plain(value: Any) -> Any:
    """JSON-ready copy: numpy scalars/arrays to Python, non-finite floats to None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain_array(value)
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, (str, int, bool)) or value is None:
        return value
    return str(value)
