"""`antbench compare`: paired tests of a candidate planner against a baseline; exit 1 when worse.

    antbench compare results.db --baseline aco-classic --candidate aco-modified --metric turns
    antbench compare new.db --against old.db   # the same labels before and after a change

Exit status: 0 the candidate is not significantly worse on any chosen metric, 1 it is, 2 bad input.
The decision rule is in docs/statistics.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from antbench.benchmarks.cli.options import SEED, describe_exit_status, positive_seconds

EXIT_STATUS = {
    0: "the candidate is not significantly worse on any chosen metric",
    1: "the candidate is significantly worse on at least one metric (the regression gate's "
    "failure, not a crash)",
    2: "bad input: no such results file, unknown label or metric, bad --threshold or --alpha "
    "(one line on stderr)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from antbench.report.comparable import comparable, default_metrics

    parser.description = (
        "Paired statistical comparison of a candidate planner label against a baseline; exits "
        "with status 1 when the candidate is significantly worse (docs/statistics.md)."
    )
    parser.add_argument(
        "db", type=Path, metavar="DB", help="results file (with --against: the new one)"
    )
    parser.add_argument(
        "--baseline",
        metavar="LABEL",
        help="baseline planner label (default: the suite's first [report] compare pair, else the "
        "label of the planner that declares itself the reference; docs/report.md)",
    )
    parser.add_argument(
        "--candidate",
        metavar="LABEL",
        help="candidate planner label (default: as --baseline, the candidate's label)",
    )
    parser.add_argument(
        "--against",
        type=Path,
        metavar="OLD_DB",
        help="compare each planner label of DB with the same label in OLD_DB (same suite)",
    )
    parser.add_argument(
        "--label",
        action="append",
        metavar="LABEL",
        help="with --against: only this label (repeatable; default: every shared label)",
    )
    parser.add_argument(
        "--metric",
        help=f"comma-separated paired metrics: {', '.join(m.name for m in comparable())} and "
        "those the store's planners declare paired (docs/metrics.md lists them); default: the "
        f"suite's [report] metrics, else {','.join(default_metrics())}",
    )
    parser.add_argument(
        "--alpha", type=float, default=0.05, help="significance level after Holm (default 0.05)"
    )
    parser.add_argument(
        "--threshold",
        metavar="[METRIC=]X[,...]",
        help="smallest difference that counts as worse, for every metric (X) or per metric "
        "(length=0.5,success=0.05); default 0",
    )
    parser.add_argument(
        "--tolerance",
        metavar="METRIC=RATIO[,...]",
        help="let the candidate be up to RATIO times the baseline on METRIC before it is worse "
        "(runtime_s=4: up to 4x slower); numeric metrics only",
    )
    parser.add_argument(
        "--budget-seconds",
        type=positive_seconds,
        metavar="T",
        help="with trials at several time budgets (a budget sweep): compare those at T seconds "
        "(default: the largest budget both sides have)",
    )
    parser.add_argument(
        "--per-map",
        action="store_true",
        help="print a row for every map (default: the pooled row, the maps with a significant "
        "difference and a count per map family; --csv always holds every row)",
    )
    parser.add_argument("--seed", type=SEED, default=0, help="bootstrap seed (default 0)")
    parser.add_argument("--csv", type=Path, help="also write the comparison rows to this CSV file")
    describe_exit_status(parser, EXIT_STATUS)


def run(args: argparse.Namespace) -> int:
    from antbench.report.compare import (
        COLUMNS,
        as_dicts,
        compare_labels,
        compare_stores,
        format_comparison,
        parse_metrics,
        parse_thresholds,
        parse_tolerances,
    )
    from antbench.report.errors import ReportError
    from antbench.report.progress import Steps
    from antbench.report.roles import report_roles
    from antbench.report.tables import write_csv
    from antbench.results.atomic import not_the_store
    from antbench.results.catalogue import Catalogue
    from antbench.results.errors import ResultsError
    from antbench.results.reader import load_results

    progress = Steps(0, "compare")
    try:
        if args.csv is not None:  # never written over a store it compares
            for store in (args.db, args.against):
                if store is not None:
                    not_the_store(args.csv, store)
        new = load_results(args.db)
        old = load_results(args.against) if args.against is not None else None
        known = Catalogue([*new.metrics.values(), *(old.metrics.values() if old else ())])
        roles = report_roles(new)
        named = roles.settings.get("metrics")
        metrics = parse_metrics(args.metric if args.metric is not None else named, known)
        thresholds = parse_thresholds(args.threshold, metrics)
        shared = set(new.labels) & set(old.labels) if old is not None else {args.baseline}
        labels = len(args.label or shared)
        progress.add(len(metrics) * labels)
        tolerances = parse_tolerances(args.tolerance, metrics)
        options = dict(
            alpha=args.alpha,
            thresholds=thresholds,
            tolerances=tolerances,
            budget_seconds=args.budget_seconds,
            seed=args.seed,
            progress=progress.advance,
        )
        if old is not None:
            if args.baseline or args.candidate:
                raise ReportError("--against compares the same labels; drop --baseline/--candidate")
            comparisons = compare_stores(new, old, metrics, labels=args.label, **options)
        else:
            if args.label:
                raise ReportError("--label goes with --against; use --baseline and --candidate")
            baseline, candidate = _labels(args, roles.compare_pair(), new.path)
            comparisons = [compare_labels(new, baseline, candidate, metrics, **options)]
    except (ReportError, ResultsError) as error:
        print(f"antbench: error: {error}", file=sys.stderr)
        return 2
    finally:
        progress.close()
    print("\n\n".join(format_comparison(c, per_map=args.per_map) for c in comparisons))
    if args.csv is not None:
        rows = [row for c in comparisons for row in as_dicts(c)]
        write_csv(rows, args.csv, ("baseline_label", "candidate_label", *COLUMNS))
    return 1 if any(c.worse_metrics for c in comparisons) else 0


def _labels(args: argparse.Namespace, default: tuple[str, str] | None, db: Path) -> tuple[str, str]:
    """--baseline and --candidate, each defaulting to the store's own pair (docs/report.md)."""
    from antbench.report.errors import ReportError

    if args.baseline and args.candidate:
        return args.baseline, args.candidate
    if default is None:
        raise ReportError(
            f"{db}: give --baseline and --candidate: the store's suite names no [report] compare "
            "pair, and no two of its labels are a reference planner and a candidate of one family"
        )
    return args.baseline or default[0], args.candidate or default[1]
