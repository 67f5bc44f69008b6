"""Run a suite into a results store: `antbench.benchmarks.run_suite`, which `antbench run` calls.

Everything a run needs besides parsing a command line lives here, so that a notebook and the CLI
run a suite the same way: reading the suite (a file, a shipped suite's name or a suite object),
the store's checks (a store that holds trials is refused unless `resume`), the `suite_runs` row
(`finished`, `interrupted` or `failed`), the local pool or dask, and Ctrl-C or SIGTERM keeping
every finished trial. One-line messages go to `log` (stderr by default), as `antbench run` prints
them.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from antbench.benchmarks import interrupts
from antbench.benchmarks.errors import HarnessError, SchedulerLost
from antbench.maps.checks import name_matches
from antbench.results.errors import StoreError

if TYPE_CHECKING:  # `antbench run --help` imports no numpy (tests/test_startup_imports.py)
    from antbench.benchmarks.suite import Suite
    from antbench.benchmarks.trials import Trial

Progress = bool | Callable[[Mapping[str, Any]], None]
Log = Callable[[str], None]


def _to_stderr(line: str) -> None:
    print(line, file=sys.stderr)


@dataclass(frozen=True)
class RunSummary:
    """What one `run_suite` call did (its `suite_runs` row is `run_id` in `store`)."""

    run_id: int
    suite_name: str
    store: Path
    status: str  # "finished" or "interrupted"
    trials_run: int  # finished and stored by this call
    failed: int  # of those, error, timeout, crashed, memory or failed
    invalid: int  # of those, with a path the harness judged invalid
    already_stored: int  # trials of the suite the store held before (resume)
    not_run: int  # trials left for a later `resume=True` (an interrupted run)
    seconds: float  # wall time of the trials (the suite's reading and the store's checks aside)

    def describe(self) -> str:
        """The run's last line, as `antbench run` prints it."""
        if self.status == "interrupted":
            return (
                f"antbench: interrupted: {self.trials_run} trials finished and kept in "
                f"{self.store} ({self.not_run} not run); run again with --resume to finish"
            )
        return (
            f"antbench: suite {self.suite_name!r}: {self.trials_run} trials run in "
            f"{self.seconds:.1f} s ({self.failed} failed, {self.invalid} invalid paths"
            + (f", {self.already_stored} already stored" if self.already_stored else "")
            + f") -> {self.store}"
        )


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) stopped the run; every finished trial is stored. `summary` says how
    many; `run_suite(..., resume=True)` runs the rest."""

    def __init__(self, summary: RunSummary, *, terminated: bool) -> None:
        super().__init__(summary.describe())
        self.summary = summary
        self.terminated = terminated  # SIGTERM rather than Ctrl-C


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C."""


def _on_sigterm(signum: int, frame: Any) -> None:
    raise _Terminated()


def selected(trials: Iterable[Trial], patterns: Sequence[str]) -> list[Trial]:
    """The trials whose planner label, map, problem or `problem/label` matches a pattern."""
    trials = list(trials)
    if not patterns:
        return trials
    return [
        t
        for t in trials
        if any(
            name_matches(name, pattern)
            for pattern in patterns
            for name in (
                t.planner_label,
                t.map_name,
                t.problem_name,
                f"{t.problem_name}/{t.planner_label}",
            )
        )
    ]


def warn_missing_optima(suite: Suite, log: Log = _to_stderr) -> None:
    """Say which problems have no any-angle optimum although the goal is reachable (the search
    passed its limit): their continuous planners get no `gap`, never a wrong one."""
    missing = [
        problem
        for suite_map in suite.maps
        for problem in suite_map.problems
        if problem.anyangle_cost is None and problem.anyangle_note != "unreachable"
    ]
    if missing:
        log(
            f"antbench: no any-angle optimum for {len(missing)} problem(s) "
            f"({missing[0].name}: {missing[0].anyangle_note}); the gap of continuous planners "
            "is left unknown there, gap_grid is stored"
        )


def read_suite(
    suite: Suite | str | os.PathLike[str] | None,
    *,
    allow_module_targets: bool = False,
    map_roots: Sequence[str | os.PathLike[str]] = (),
    max_trials: int | None = None,
) -> Suite:
    """A suite object as it is, else the suite file or shipped suite of that name (None: the
    default suite), read with these permissions (`antbench.benchmarks.suite.ReadOptions`)."""
    from antbench.benchmarks.suite import (
        DEFAULT_MAX_TRIALS,
        ReadOptions,
        Suite,
        load_suite,
        resolve_suite_path,
    )

    if isinstance(suite, Suite):
        return suite
    roots = []
    for root in map_roots:
        if not os.path.isdir(root):
            raise HarnessError(f"--map-root {os.fspath(root)}: no such folder")
        roots.append(Path(root))
    options = ReadOptions(
        allow_module_targets=allow_module_targets,
        map_roots=tuple(roots),
        max_trials=DEFAULT_MAX_TRIALS if max_trials is None else max_trials,
    )
    return load_suite(resolve_suite_path(None if suite is None else os.fspath(suite)), options)


def planned_trials(
    suite: Suite,
    *,
    only: Sequence[str] = (),
    trials: Sequence[Trial] | None = None,
) -> list[Trial]:
    """The trials a run would run: `trials` (default: every trial of the suite) kept by `only`;
    `only` that keeps nothing is an error."""
    kept = selected(suite.trials() if trials is None else trials, only)
    if only and not kept:
        raise HarnessError(f"--only {' '.join(only)}: no trial of suite {suite.name!r} matches")
    return kept


def changed_label(store: Any, suite: Suite, planned: Sequence[Trial]) -> str | None:
    """None when every label of `planned` runs as the store's trials of that suite and label ran
    (planner, the parameters both hold, post-processing); else what differs, for one label.
    Resuming then would store two configurations under one label."""
    import json

    from antbench.benchmarks.execute import _params_json

    now: dict[str, tuple[str, dict[str, Any], str | None]] = {}
    for trial in planned:
        if trial.planner_label not in now:
            params = json.loads(_params_json(trial))
            now[trial.planner_label] = (trial.planner_name, params, trial.postprocess)
    for label, planner, params_json, postprocess in store.label_configurations(suite.name):
        if label not in now:
            continue
        planner_now, params_now, postprocess_now = now[label]
        differences = []
        if planner != planner_now:
            differences.append(f"planner {planner!r} (now {planner_now!r})")
        stored = json.loads(params_json or "{}")
        differences += [
            f"{name} = {json.dumps(stored[name])} (now {json.dumps(params_now[name])})"
            for name in sorted(stored.keys() & params_now.keys())
            if stored[name] != params_now[name]
        ]
        if postprocess != postprocess_now:
            differences.append(f"postprocess {postprocess!r} (now {postprocess_now!r})")
        if differences:
            return f"label {label!r} of suite {suite.name!r} ran with {', '.join(differences)}"
    return None


def run_suite(
    suite: Suite | str | os.PathLike[str] | None,
    store: str | os.PathLike[str],
    *,
    workers: int | None = None,
    resume: bool = False,
    progress: Progress = True,
    only: Sequence[str] = (),
    budget_seconds: float | None = None,
    dask: str | bool | None = None,
    trials: Sequence[Trial] | None = None,
    allow_module_targets: bool = False,
    map_roots: Sequence[str | os.PathLike[str]] = (),
    max_trials: int | None = None,
    log: Log | None = _to_stderr,
    argv: Sequence[str] | None = None,
    force: bool = False,
) -> RunSummary:
    """Run a suite's trials in isolated workers into the results store `store`.

    `suite`: a suite file, a shipped suite's name (`"default"`, `"regression"`, ...), None for the
    default suite, or a suite object (`antbench.benchmarks.suite.load_suite`). The reading options
    (`allow_module_targets`, `map_roots`, `max_trials`) apply when it is read here.
    `store`: the SQLite results file; one that holds trials is refused unless `resume`, which runs
    only the trials it does not hold and again those the dask cluster failed to run (their rows
    kept in `superseded_trials`), and is refused when a label's configuration (planner,
    parameters, post-processing) differs from the one its stored trials ran with, unless `force`.
    `workers`: local worker processes (default: the CPU count),
    or with `dask=True` the workers of a local dask cluster; `dask` may also be a scheduler's
    address. `only`: shell patterns, as `antbench run --only`. `budget_seconds`: every label's
    budget, as `--budget-seconds`. `trials`: run these trials of the suite instead of all of them
    (`only` still applies). `progress`: True for the progress bar (drawn on a terminal or in a
    Jupyter kernel), False for none, or a function called with each stored row. `log`: where the
    one-line messages go (None: nowhere). `argv`: the command line recorded with the run.

    Returns a `RunSummary`. Ctrl-C (or SIGTERM) raises `RunInterrupted` after the finished trials
    are stored and the run is marked `interrupted`; so does a lost dask scheduler, with
    `SchedulerLost` (its `summary` the run's); any other error marks it `failed`.
    """
    from antbench.benchmarks import fork_server
    from antbench.results.store import ResultStore

    say = log if log is not None else (lambda line: None)
    # a damaged or foreign store is its one line before anything else runs (reading the suite,
    # the fork server's preload: either may print, a first compile for one)
    ResultStore.check_existing(store)
    # the workers' fork server preloads numpy, networkx and the kernels in its own process while
    # this one reads the suite (about 0.5 s of a short run's wall time)
    early = not dask and fork_server.start_early()
    try:
        return _run(
            suite,
            store,
            workers=workers,
            resume=resume,
            progress=progress,
            only=tuple(only),
            budget_seconds=budget_seconds,
            dask=dask,
            trials=trials,
            read=dict(
                allow_module_targets=allow_module_targets,
                map_roots=tuple(map_roots),
                max_trials=max_trials,
            ),
            say=say,
            argv=None if argv is None else list(argv),
            force=force,
        )
    except RunInterrupted:
        raise
    except BaseException:
        if early:
            fork_server.stop()
        raise


def _bar(
    progress: Progress, todo: Sequence[Trial], workers: int | None
) -> tuple[Any, Callable[[Mapping[str, Any]], None]]:
    """The counter of finished rows (with its bar when asked for) and the user's callback;
    `workers`: how many trials run at once, when known (the bar's ETA shares the work left)."""
    from antbench.benchmarks.progress import Progress as Bar

    if callable(progress):
        return Bar(todo, enabled=False, workers=workers), progress
    enabled = None if progress else False  # None: drawn on a terminal
    if progress and "ipykernel" in sys.modules:
        enabled = True  # a notebook's stderr is no terminal, but it shows the bar
    return Bar(todo, enabled=enabled, workers=workers), lambda row: None


def _retried(store: Any, trials: Sequence[Trial]) -> set[str]:
    """The keys among `trials` stored as crashed by the dask cluster, not their planner: no
    result, so this run runs them again (`ResultStore.supersede_trial`)."""
    crashed = store.infrastructure_crashes()
    return {t.key for t in trials if t.key in crashed}


def _retried_note(retried: set[str]) -> str:
    if not retried:
        return ""
    return (
        f" ({len(retried)} of them again: stored as crashed by the dask cluster, not by their "
        "planner; the old rows are kept in superseded_trials)"
    )


def _scheduler_lost(lost: SchedulerLost, done: RunSummary) -> str:
    """The line of a run whose dask scheduler went away (recorded `interrupted`)."""
    return (
        f"antbench: {lost}: {done.trials_run} trials finished and kept in {done.store} "
        f"({done.not_run} not run); the run is recorded as interrupted: start the scheduler "
        "again and run with --resume to finish"
    )


def _run(
    suite_arg: Suite | str | os.PathLike[str] | None,
    store_arg: str | os.PathLike[str],
    *,
    workers: int | None,
    resume: bool,
    progress: Progress,
    only: tuple[str, ...],
    budget_seconds: float | None,
    dask: str | bool | None,
    trials: Sequence[Trial] | None,
    read: dict[str, Any],
    say: Log,
    argv: list[str] | None,
    force: bool,
) -> RunSummary:
    from antbench.benchmarks import environment
    from antbench.results.store import ResultStore

    suite = read_suite(suite_arg, **read)
    warn_missing_optima(suite, say)
    if budget_seconds is not None:
        if trials is not None:
            raise HarnessError("give either trials or budget_seconds, not both")
        suite = suite.with_budget(budget_seconds)
    planned = planned_trials(suite, only=only, trials=trials)
    if dask:
        from antbench.benchmarks.distributed import require_dask

        require_dask()  # before the store is opened: the extra's name, not a half-begun run
    address = dask if isinstance(dask, str) else None
    workers = workers if workers is not None else (os.cpu_count() or 1)
    shown = os.fspath(store_arg)

    store = ResultStore(store_arg)
    try:
        if store.trial_count() and not resume:
            raise StoreError(
                f"{shown} already holds {store.trial_count()} trials: pass --resume to run "
                "only the missing ones into it, or -o another file"
            )
        changed = None if force or not store.trial_count() else changed_label(store, suite, planned)
        if changed is not None:
            raise StoreError(
                f"{shown}: {changed}: resuming would store two "
                "configurations under one label; write to a new store with -o, give the label a "
                "new name, or pass --force to resume anyway"
            )
        done_keys = store.trial_keys()
        retried = _retried(store, planned)
        todo = [t for t in planned if t.key not in done_keys or t.key in retried]
        skipped = len(planned) - len(todo)
        backend = "dask" if address else "dask-local" if dask else "local"
        run_id = store.begin_run(
            suite,
            environment.describe(),
            backend=backend,
            workers=workers,
            planned=len(planned),
            skipped=skipped,
            argv=argv,
        )
        say(
            f"antbench: suite {suite.name!r}: {suite.describe_count()}; running {len(todo)}"
            + (f" (--only keeps {len(planned)})" if only else "")
            + _retried_note(retried)
            + (f", {skipped} already stored" if skipped else "")
        )
        # a stored deterministic trial now also stands for any seed the suite gained since
        store.add_seeds([t for t in planned if t.key in done_keys])
        counter, callback = _bar(progress, todo, None if address else workers)

        def on_row(row: dict[str, Any]) -> None:
            (store.supersede_trial if row["trial_key"] in retried else store.add_trial)(run_id, row)
            counter.update(row)
            callback(row)

        def summary(status: str) -> RunSummary:
            return RunSummary(
                run_id=run_id,
                suite_name=suite.name,
                store=Path(shown),
                status=status,
                trials_run=counter.done,
                failed=counter.failed,
                invalid=counter.invalid,
                already_stored=skipped,
                not_run=len(todo) - counter.done,
                seconds=time.perf_counter() - started,
            )

        # SIGTERM is Ctrl-C's twin; a handler can only be set from the main thread
        main_thread = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGTERM, _on_sigterm) if main_thread else None
        started = time.perf_counter()
        # Ctrl-C and SIGTERM are taken between rows of a local run (benchmarks/interrupts.py);
        # one arriving after the last row, as the run is recorded finished, is raised after it
        try:
            with contextlib.nullcontext() if dask else interrupts.deferred():
                try:
                    if dask:
                        from antbench.benchmarks.distributed import run_dask

                        run_dask(
                            todo,
                            on_row,
                            address=address,
                            local_workers=workers,
                            on_workers=counter.set_workers,
                        )
                    else:
                        from antbench.benchmarks.pool import run_local

                        run_local(todo, on_row, workers=workers)
                except KeyboardInterrupt as interrupt:
                    if main_thread:
                        signal.signal(signal.SIGTERM, signal.SIG_IGN)
                    counter.close()
                    store.end_run(run_id, "interrupted")
                    done = summary("interrupted")
                    say(done.describe())
                    terminated = isinstance(interrupt, _Terminated)
                    raise RunInterrupted(done, terminated=terminated) from None
                except SchedulerLost as lost:  # every pending trial went with it: interrupted
                    counter.close()
                    store.end_run(run_id, "interrupted")
                    lost.summary = summary("interrupted")
                    say(_scheduler_lost(lost, lost.summary))
                    raise
                except BaseException:  # a harness or store error: the run must not stay "running"
                    counter.close()
                    with contextlib.suppress(Exception):
                        store.end_run(run_id, "failed")
                    raise
                counter.close()
                store.end_run(run_id, "finished")
                done = summary("finished")
                say(done.describe())
        finally:
            if main_thread:
                with contextlib.suppress(ValueError, TypeError):
                    signal.signal(signal.SIGTERM, previous)
        return done
    finally:
        store.close()
