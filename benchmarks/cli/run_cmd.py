"""`antbench run [SUITE]`: run a suite's trials in isolated workers into an SQLite results file."""

from __future__ import annotations

import argparse
import sys

from antbench.benchmarks.cli.options import describe_exit_status, positive_seconds, whole_number
from antbench.benchmarks.errors import SchedulerLost

SCHEDULER_LOST_EXIT = 75  # sysexits' EX_TEMPFAIL: try again (with --resume)
EXIT_STATUS = {
    0: "every trial ran and is stored (a planner that fails, raises or times out is a recorded "
    "trial, not an error)",
    2: "bad input: a bad suite, a results file of another schema or already holding trials "
    "without --resume, a label whose configuration changed since its stored trials (without "
    "--force), --only matching nothing (one line on stderr)",
    130: "interrupted (Ctrl-C): the finished trials are kept; --resume runs the rest",
    143: "terminated (SIGTERM), as for 130",
    SCHEDULER_LOST_EXIT: "the dask scheduler was lost mid-run: the finished trials are kept and "
    "the run is recorded interrupted; --resume on a running scheduler continues it",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "suite",
        nargs="?",
        default=None,
        metavar="SUITE",
        help="suite TOML file, or the name of a shipped suite (default: the default suite)",
    )
    parser.add_argument(
        "-o",
        "--output",
        default="results.db",
        metavar="DB",
        help="results file (SQLite; default %(default)s)",
    )
    parser.add_argument(
        "--workers",
        type=whole_number(minimum=1),
        default=None,
        metavar="N",
        help="local worker processes (default: the CPU count); with --dask-local, dask workers",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--dask", metavar="ADDRESS", help="run on the dask scheduler at ADDRESS")
    where.add_argument("--dask-local", action="store_true", help="run on a local dask cluster")
    parser.add_argument(
        "--only",
        metavar="PATTERN",
        action="append",
        default=[],
        help="keep trials whose planner label, map or problem name matches this shell pattern "
        "(repeat for several; a trial matching any is kept)",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue into an existing results file: run only the trials it does not hold, and "
        "again those stored as crashed by the dask cluster (their rows kept as superseded)",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="with --resume: resume even when a label's planner, parameters or post-processing "
        "differ from those its stored trials ran with (its rows then mix two configurations)",
    )
    parser.add_argument(
        "--budget-seconds",
        type=positive_seconds,
        metavar="T",
        help="give every planner label the same budget of T seconds (no iteration limit), in "
        'place of the suite\'s budgets (docs/suites.md, "Budgets")',
    )
    parser.add_argument("--list", action="store_true", help="print the trials and exit")
    parser.add_argument(
        "--max-trials",
        type=whole_number(minimum=1),
        default=None,
        metavar="N",
        help="refuse a suite of more than N trials before expanding it (default 100000)",
    )
    parser.add_argument(
        "--allow-module-targets",
        action="store_true",
        help="let the suite name planners as module:Class, which imports (runs) that module",
    )
    parser.add_argument(
        "--map-root",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder besides the suite's own that its map files may come from (repeatable)",
    )
    describe_exit_status(parser, EXIT_STATUS)


def run(args: argparse.Namespace) -> int:
    """Parse nothing more: `antbench.benchmarks.running` runs the suite and prints its lines."""
    from antbench.benchmarks.running import RunInterrupted, run_suite

    if args.list:
        return _list(args)
    try:
        run_suite(
            args.suite,
            args.output,
            workers=args.workers,
            resume=args.resume,
            only=args.only,
            budget_seconds=args.budget_seconds,
            dask=args.dask or args.dask_local,
            allow_module_targets=args.allow_module_targets,
            map_roots=args.map_root,
            max_trials=args.max_trials,
            argv=sys.argv[1:],
            force=args.force,
        )
    except RunInterrupted as interrupted:
        return 143 if interrupted.terminated else 130
    except SchedulerLost:  # the run said what happened and that --resume continues it
        return SCHEDULER_LOST_EXIT
    return 0


def _list(args: argparse.Namespace) -> int:
    """`--list`: the trials a run would run, one line each, and the suite's size."""
    from antbench.benchmarks.running import planned_trials, read_suite, warn_missing_optima

    suite = read_suite(
        args.suite,
        allow_module_targets=args.allow_module_targets,
        map_roots=args.map_root,
        max_trials=args.max_trials,
    )
    warn_missing_optima(suite)
    if args.budget_seconds is not None:
        suite = suite.with_budget(args.budget_seconds)
    for trial in planned_trials(suite, only=args.only):
        print(f"{trial.key[:12]}  {trial.display}")
    print(f"antbench: suite {suite.name!r}: {suite.describe_count()}", file=sys.stderr)
    return 0
