"""Paired comparison of two planners and the regression decision (docs/statistics.md).

Trials pair when they ran the same suite, problem and seed: either two labels in one store, or one
label in two stores (before and after a change). A deterministic planner's one run per problem
stands for every seed, so it pairs with each seed of the other side; a pair of the same two trials
counts once. Per metric, every map is one test over its pairs, and all maps pooled is one more,
with the problem as the unit (one summary per problem); Holm's correction runs over those tests.
The candidate is worse on a metric when any test's adjusted p is below alpha and its difference
points the worse way by more than the metric's threshold (after its ratio tolerance, if any).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from antbench.report.comparable import SUCCESS, comparable, default_metrics
from antbench.report.errors import ReportError, unknown_label
from antbench.report.stats import holm, mcnemar_exact, paired_numeric, pooled_over_problems
from antbench.report.tables import NOISE
from antbench.results.catalogue import (
    ITERATIONS,
    Catalogue,
    Metric,
    UnknownMetricError,
    catalogue,
)
from antbench.results.reader import Results, TrialRecord

ALL_MAPS = "(all maps)"


def metric_value(metric: Metric, trial: TrialRecord) -> float:
    """The trial's value, nan when it does not count (a path metric of a failed trial)."""
    if metric.name == SUCCESS.name:
        return float(trial.success)
    if metric.successful_only and not trial.success:
        return math.nan
    return trial.value(metric.name)


def parse_metrics(
    text: str | Sequence[str] | None, metrics: Catalogue | None = None
) -> list[Metric]:
    """'turns,length,success' -> Metric list, by name or alias, from `metrics` (default: the
    installed catalogue); ReportError naming an unknown or unpaired metric."""
    known = metrics if metrics is not None else catalogue()
    if text is None:
        names = default_metrics(known)
    elif isinstance(text, str):
        names = [n.strip() for n in text.split(",") if n.strip()]
    else:
        names = list(text)
    if not names:
        raise ReportError("no metric given")
    chosen: list[Metric] = []
    offered = [m.name for m in comparable(known)]
    for name in names:
        try:
            resolved = known.resolve(name, extra=(SUCCESS.name,))
        except UnknownMetricError as error:
            raise ReportError(str(error)) from None
        if resolved not in offered:
            raise ReportError(
                f"metric {name!r} is not a paired metric; choose from {', '.join(offered)}"
            )
        metric = SUCCESS if resolved == SUCCESS.name else known[resolved]
        if metric not in chosen:
            chosen.append(metric)
    return chosen


def parse_thresholds(text: str | None, metrics: Sequence[Metric]) -> dict[str, float]:
    """'0.5' (every metric) or 'length=0.5,success=0.05' -> {metric: threshold >= 0}."""
    out = {m.name: 0.0 for m in metrics}
    aliases = {alias: m.name for m in metrics for alias in m.aliases}
    if not text:
        return out
    for part in (p.strip() for p in text.split(",") if p.strip()):
        name, sep, value = part.rpartition("=")
        try:
            number = float(value)
        except ValueError:
            raise ReportError(f"threshold {part!r}: {value!r} is not a number") from None
        if not math.isfinite(number) or number < 0:
            raise ReportError(f"threshold {part!r}: must be a finite number >= 0")
        name = aliases.get(name, name)
        if not sep:
            out = dict.fromkeys(out, number)
        elif name not in out:
            raise ReportError(f"threshold {part!r}: {name!r} is not one of the chosen metrics")
        else:
            out[name] = number
    return out


def parse_tolerances(text: str | None, metrics: Sequence[Metric]) -> dict[str, float]:
    """'runtime=4,ant_steps=1.5' -> {metric: ratio > 0}: the candidate may be up to `ratio` times
    the baseline (worse way) before it counts as worse. Numeric metrics only."""
    out: dict[str, float] = {}
    if not text:
        return out
    chosen = {m.name: m for m in metrics}
    aliases = {alias: m.name for m in metrics for alias in m.aliases}
    for part in (p.strip() for p in text.split(",") if p.strip()):
        name, sep, value = part.partition("=")
        name = aliases.get(name.strip(), name.strip())
        if not sep:
            raise ReportError(f"tolerance {part!r}: give METRIC=RATIO, e.g. runtime_s=4")
        try:
            ratio = float(value)
        except ValueError:
            raise ReportError(f"tolerance {part!r}: {value!r} is not a number") from None
        if not math.isfinite(ratio) or ratio <= 0:
            raise ReportError(f"tolerance {part!r}: the ratio must be a finite number > 0")
        if name not in chosen:
            raise ReportError(f"tolerance {part!r}: {name!r} is not one of the chosen metrics")
        if name == SUCCESS.name:
            raise ReportError(
                f"tolerance {part!r}: success is a rate, not a ratio; use --threshold success=X"
            )
        out[name] = ratio
    return out


def scaled_candidate(metric: Metric, value: float, ratio: float) -> float:
    """The candidate's value brought back by its tolerance: divided by the ratio when lower is
    better (a candidate `ratio` times the baseline then ties it), multiplied when higher is."""
    return value * ratio if metric.higher_is_better else value / ratio


@dataclass(frozen=True)
class Row:
    """One test: one metric on one map (or all maps pooled, with the problem as the unit)."""

    metric: str
    map: str
    family: str
    n_pairs: int
    baseline: float  # median (success: rate) over the pairs used
    candidate: float
    difference: float  # candidate - baseline: median difference (success: rate difference)
    ci_low: float
    ci_high: float
    pvalue: float
    p_holm: float
    effect: float  # rank-biserial r (success: (c - b) / (b + c))
    worse: bool
    better: bool
    detail: str = ""  # success: the discordant counts; pooled: the problem count
    n_problems: int = 0  # the pooled row's unit count (its problems); 0 on a map's row


@dataclass
class Comparison:
    baseline: str
    candidate: str
    alpha: float
    thresholds: dict[str, float]
    n_pairs: int = 0
    rows: list[Row] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    metrics: dict[str, Metric] = field(default_factory=dict)
    tolerances: dict[str, float] = field(default_factory=dict)
    # what both sides count their iterations in (a metric of unit ITERATIONS is in it); "" when
    # no such metric is compared
    iteration_unit: str = ""

    @property
    def worse_metrics(self) -> list[str]:
        return list(dict.fromkeys(r.metric for r in self.rows if r.worse))


PairKey = tuple[str, str, int]


def _by_pair_key(
    trials: Iterable[TrialRecord], notes: list[str], side: str
) -> dict[PairKey, TrialRecord]:
    """Suite, problem, seed -> trial, for every seed a trial stands for (a deterministic
    planner's one run stands for all of them); a repeated key (the suite changed a label's
    parameters and ran into the same store) keeps the latest trial and says so."""
    out: dict[PairKey, TrialRecord] = {}
    repeated = 0
    for trial in trials:
        for seed in trial.seeds:
            key = (trial.suite_name, trial.problem_key, seed)
            repeated += key in out
            out[key] = trial
    if repeated:
        notes.append(
            f"{side}: {repeated} repeated trial(s) of the same problem and seed; kept the latest"
        )
    return out


def _pairs(
    base: Mapping[PairKey, TrialRecord], cand: Mapping[PairKey, TrialRecord]
) -> list[tuple[TrialRecord, TrialRecord]]:
    """Trials of both sides on the same key; the same two trials (two deterministic planners,
    paired once per seed) make one pair, not one per seed."""
    seen: set[tuple[str, str]] = set()
    out = []
    for key, b in base.items():
        c = cand.get(key)
        if c is None or (b.trial_key, c.trial_key) in seen:
            continue
        seen.add((b.trial_key, c.trial_key))
        out.append((b, c))
    return out


def at_one_budget(
    sides: Sequence[list[TrialRecord]], budget_seconds: float | None, notes: list[str]
) -> list[list[TrialRecord]]:
    """Keep the trials of one time budget when a side holds several (a budget sweep): the
    `budget_seconds` asked for, else the largest both sides have. Sides of one budget each are
    returned as they are (two labels may have different budgets: the suite said so)."""
    budgets = [
        {t.budget_seconds for t in side if not math.isnan(t.budget_seconds)} for side in sides
    ]
    if budget_seconds is None and all(len(b) <= 1 for b in budgets):
        return [list(side) for side in sides]
    common = set.intersection(*budgets) if budgets else set()
    if budget_seconds is None:
        if not common:
            raise ReportError("the two sides share no time budget (a budget sweep each)")
        budget_seconds = max(common)
        shown = ", ".join(f"{b:g}" for b in sorted(set.union(*budgets)))
        notes.append(
            f"trials at several budgets ({shown} s): compared at {budget_seconds:g} s "
            "(choose with --budget-seconds)"
        )
    elif budget_seconds not in common:
        shown = ", ".join(f"{b:g}" for b in sorted(common)) or "none"
        raise ReportError(f"no trials of both sides at {budget_seconds:g} s (shared: {shown})")
    return [[t for t in side if t.budget_seconds == budget_seconds] for side in sides]


def _decide(
    metric: Metric, difference: float, p_holm: float, alpha: float, threshold: float
) -> tuple[bool, bool]:
    if math.isnan(p_holm) or math.isnan(difference) or p_holm >= alpha:
        return False, False
    worse_by = -difference if metric.higher_is_better else difference
    return worse_by > threshold, -worse_by > threshold


def _pooled_row(
    metric: Metric,
    pairs: Sequence[tuple[TrialRecord, TrialRecord]],
    tolerance: float,
    seed: int,
) -> dict:
    """All maps pooled with the problem as the unit: a problem's pairs give one summary each
    (docs/statistics.md, "Pooling over problems")."""
    by_problem: dict[str, list[tuple[TrialRecord, TrialRecord]]] = {}
    for pair in pairs:
        by_problem.setdefault(pair[0].problem_key, []).append(pair)
    rate = metric.name == SUCCESS.name
    base = [[metric_value(metric, b) for b, _ in group] for group in by_problem.values()]
    cand = [
        [scaled_candidate(metric, metric_value(metric, c), tolerance) for _, c in group]
        for group in by_problem.values()
    ]
    outcome = pooled_over_problems(base, cand, rate=rate, seed=seed)
    # shown as measured (medians and means commute with the scaling); the difference, interval
    # and test are after the tolerance
    candidate = scaled_candidate(metric, outcome.candidate, 1.0 / tolerance)
    return dict(
        map=ALL_MAPS,
        family="",
        n_pairs=outcome.n_pairs,
        baseline=outcome.baseline,
        candidate=candidate,
        difference=outcome.difference,
        ci_low=outcome.ci_low,
        ci_high=outcome.ci_high,
        pvalue=outcome.pvalue,
        effect=outcome.effect,
        detail=f"{outcome.n_problems} problems",
        n_problems=outcome.n_problems,
    )


def _metric_rows(
    metric: Metric,
    groups: list[tuple[str, str, list[tuple[TrialRecord, TrialRecord]]]],
    alpha: float,
    threshold: float,
    seed: int,
    tolerance: float = 1.0,
) -> list[Row]:
    raw: list[dict] = []
    for map_name, family, pairs in groups:
        if map_name == ALL_MAPS:
            raw.append(_pooled_row(metric, pairs, tolerance, seed))
        elif metric.name == SUCCESS.name:
            outcome = mcnemar_exact([b.success for b, _ in pairs], [c.success for _, c in pairs])
            discordant = outcome.baseline_only + outcome.candidate_only
            n = outcome.n
            raw.append(
                dict(
                    map=map_name,
                    family=family,
                    n_pairs=n,
                    baseline=(sum(b.success for b, _ in pairs) / n) if n else math.nan,
                    candidate=(sum(c.success for _, c in pairs) / n) if n else math.nan,
                    difference=outcome.rate_difference,
                    ci_low=math.nan,
                    ci_high=math.nan,
                    pvalue=outcome.pvalue if n else math.nan,
                    effect=((outcome.candidate_only - outcome.baseline_only) / discordant)
                    if discordant
                    else 0.0,
                    detail=f"b={outcome.baseline_only} c={outcome.candidate_only}",
                )
            )
        else:
            base = np.array([metric_value(metric, b) for b, _ in pairs], dtype=float)
            cand = np.array([metric_value(metric, c) for _, c in pairs], dtype=float)
            scaled = np.array([scaled_candidate(metric, v, tolerance) for v in cand])
            summary = paired_numeric(base, scaled, seed=seed)
            both = ~np.isnan(base) & ~np.isnan(cand)
            raw.append(
                dict(
                    map=map_name,
                    family=family,
                    n_pairs=summary.n_pairs,
                    baseline=summary.baseline_median,
                    candidate=float(np.median(cand[both])) if both.any() else math.nan,
                    difference=summary.median_difference,
                    ci_low=summary.ci_low,
                    ci_high=summary.ci_high,
                    pvalue=summary.pvalue,
                    effect=summary.effect,
                )
            )
    adjusted = holm([r["pvalue"] for r in raw])
    rows = []
    for r, p_adj in zip(raw, adjusted, strict=True):
        worse, better = _decide(metric, r["difference"], p_adj, alpha, threshold)
        better = better and tolerance == 1.0  # beating a tolerated ratio is not being better
        rows.append(Row(metric=metric.name, p_holm=float(p_adj), worse=worse, better=better, **r))
    return rows


def compare_pairs(
    pairs: Sequence[tuple[TrialRecord, TrialRecord]],
    map_info: Mapping[str, tuple[str, str]],
    *,
    baseline: str,
    candidate: str,
    metrics: Sequence[Metric],
    alpha: float = 0.05,
    thresholds: Mapping[str, float] | None = None,
    tolerances: Mapping[str, float] | None = None,
    seed: int = 0,
    notes: Sequence[str] = (),
    progress: Callable[[str], None] | None = None,
    iteration_unit: str = "",
) -> Comparison:
    """Tests per metric on each map and all maps pooled; `map_info`: map_key -> (name, family).

    `tolerances` (metric -> ratio) scale the candidate's values back before every test of that
    metric (`scaled_candidate`). `progress` is called with each metric's name once its tests are
    done (a progress bar)."""
    if not 0 < alpha < 1:
        raise ReportError(f"alpha must be between 0 and 1, got {alpha}")
    if not pairs:
        raise ReportError(
            f"no paired trials of {baseline!r} and {candidate!r} (same problem and seed)"
        )
    limits = {m.name: 0.0 for m in metrics} | dict(thresholds or {})
    ratios = dict(tolerances or {})
    by_map: dict[str, list[tuple[TrialRecord, TrialRecord]]] = {}
    for pair in pairs:
        by_map.setdefault(pair[0].map_key, []).append(pair)
    groups = [
        (*map_info.get(key, (key, "unknown")), group)
        for key, group in sorted(by_map.items(), key=lambda kv: map_info.get(kv[0], (kv[0],))[0])
    ]
    if len(groups) > 1:
        groups.append((ALL_MAPS, "", list(pairs)))
    result = Comparison(
        baseline,
        candidate,
        alpha,
        dict(limits),
        len(pairs),
        notes=list(notes),
        metrics={m.name: m for m in metrics},
        tolerances=ratios,
        iteration_unit=iteration_unit,
    )
    for metric in metrics:
        ratio = ratios.get(metric.name, 1.0)
        result.rows.extend(_metric_rows(metric, groups, alpha, limits[metric.name], seed, ratio))
        if progress is not None:
            progress(metric.name)
    return result


def _map_info(results: Results) -> dict[str, tuple[str, str]]:
    return {key: (m.name, m.family) for key, m in results.maps.items()}


def _check_label(results: Results, label: str, option: str) -> None:
    if label not in results.labels:
        raise unknown_label(f"{results.path}: {option}", label, results.labels)


def compare_labels(
    results: Results,
    baseline: str,
    candidate: str,
    metrics: Sequence[Metric],
    *,
    alpha: float = 0.05,
    thresholds: Mapping[str, float] | None = None,
    tolerances: Mapping[str, float] | None = None,
    budget_seconds: float | None = None,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> Comparison:
    """Two planner labels of one store, paired on suite, problem and seed (at one budget). A
    count of iterations (unit ITERATIONS) pairs only labels that count in one unit."""
    for label, option in ((baseline, "--baseline"), (candidate, "--candidate")):
        _check_label(results, label, option)
    if baseline == candidate:
        raise ReportError(f"baseline and candidate are the same label {baseline!r}")
    unit = shared_iteration_unit(results, baseline, candidate, metrics)
    notes: list[str] = []
    base_trials, cand_trials = at_one_budget(
        [
            [t for t in results.trials if t.planner_label == baseline],
            [t for t in results.trials if t.planner_label == candidate],
        ],
        budget_seconds,
        notes,
    )
    base = _by_pair_key(base_trials, notes, baseline)
    cand = _by_pair_key(cand_trials, notes, candidate)
    paired_keys = base.keys() & cand.keys()
    unpaired = len(base) + len(cand) - 2 * len(paired_keys)
    if unpaired:
        notes.append(f"{unpaired} trial(s) without a partner were left out")
    pairs = _pairs(base, cand)
    if len(pairs) < len(paired_keys):
        notes.append(
            f"{len(paired_keys) - len(pairs)} repeats of the same two deterministic trials "
            "(one per seed) counted once"
        )
    return compare_pairs(
        pairs,
        _map_info(results),
        baseline=baseline,
        candidate=candidate,
        metrics=metrics,
        alpha=alpha,
        thresholds=thresholds,
        tolerances=tolerances,
        seed=seed,
        notes=notes,
        progress=progress,
        iteration_unit=unit,
    )


def iteration_metrics(metrics: Iterable[Metric]) -> list[Metric]:
    """The metrics that count a planner's own iterations (iter_best, iter_first)."""
    return [m for m in metrics if m.unit == ITERATIONS]


def shared_iteration_unit(
    results: Results, baseline: str, candidate: str, metrics: Sequence[Metric]
) -> str:
    """The unit both labels count iterations in when an iteration count is among `metrics`
    ("" when none is); a ReportError naming both units when they differ (colony iterations
    against node expansions are no pair of numbers)."""
    counted = iteration_metrics(metrics)
    if not counted:
        return ""
    units = results.iteration_units()
    base, cand = units.get(baseline, ""), units.get(candidate, "")
    if base != cand:
        names = ", ".join(m.name for m in counted)
        raise ReportError(
            f"{names}: {baseline} counts its iterations in {base} and {candidate} in {cand}; "
            "counts in two units cannot be paired (leave the metric out)"
        )
    return base


def compare_stores(
    new: Results,
    old: Results,
    metrics: Sequence[Metric],
    *,
    labels: Sequence[str] | None = None,
    alpha: float = 0.05,
    thresholds: Mapping[str, float] | None = None,
    tolerances: Mapping[str, float] | None = None,
    budget_seconds: float | None = None,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> list[Comparison]:
    """Each planner label in both stores: old (baseline) against new (candidate)."""
    new_suites = {t.suite_name for t in new.trials}
    old_suites = {t.suite_name for t in old.trials}
    if not new_suites & old_suites:
        raise ReportError(
            f"{new.path} (suite {', '.join(sorted(new_suites)) or 'none'}) and {old.path} "
            f"(suite {', '.join(sorted(old_suites)) or 'none'}) hold different suites"
        )
    chosen = list(labels) if labels else [label for label in new.labels if label in old.labels]
    if not chosen:
        raise ReportError(f"{new.path} and {old.path} share no planner label")
    notes = []
    new_hashes = {r.suite_hash for r in new.runs if r.suite_name in old_suites}
    old_hashes = {r.suite_hash for r in old.runs if r.suite_name in new_suites}
    if new_hashes and old_hashes and not new_hashes & old_hashes:
        notes.append("the suite file's text differs between the two stores")
    comparisons = []
    info = _map_info(old) | _map_info(new)
    for label in chosen:
        _check_label(new, label, "--label")
        _check_label(old, label, "--label")
        label_notes = list(notes)
        old_trials, new_trials = at_one_budget(
            [
                [t for t in old.trials if t.planner_label == label],
                [t for t in new.trials if t.planner_label == label],
            ],
            budget_seconds,
            label_notes,
        )
        base = _by_pair_key(old_trials, label_notes, "old")
        cand = _by_pair_key(new_trials, label_notes, "new")
        paired_keys = base.keys() & cand.keys()
        if len(paired_keys) < max(len(base), len(cand)):
            label_notes.append(
                f"{max(len(base), len(cand)) - len(paired_keys)} trial(s) without a partner"
            )
        pairs = _pairs(base, cand)
        unit = new.iteration_units().get(label, "") if iteration_metrics(metrics) else ""
        comparisons.append(
            compare_pairs(
                pairs,
                info,
                baseline=f"{label} (old)",
                candidate=f"{label} (new)",
                iteration_unit=unit,
                metrics=metrics,
                alpha=alpha,
                thresholds=thresholds,
                tolerances=tolerances,
                seed=seed,
                notes=label_notes,
                progress=progress,
            )
        )
    return comparisons


COLUMNS = (
    "metric",
    "map",
    "family",
    "n_pairs",
    "baseline",
    "candidate",
    "difference",
    "ci_low",
    "ci_high",
    "pvalue",
    "p_holm",
    "effect",
    "verdict",
    "detail",
)


def verdict(row: Row) -> str:
    return "WORSE" if row.worse else "better" if row.better else "-"


def as_dicts(comparison: Comparison) -> list[dict]:
    """Rows as plain dicts (COLUMNS plus baseline/candidate labels) for CSV and HTML."""
    out = []
    for row in comparison.rows:
        values = {name: getattr(row, name) for name in COLUMNS if name != "verdict"}
        values["verdict"] = verdict(row)
        out.append(
            {"baseline_label": comparison.baseline, "candidate_label": comparison.candidate}
            | values
        )
    return out


def _family_lines(rows: Sequence[Row]) -> list[str]:
    """One line per map family: on how many of its maps the candidate is better and worse."""
    by_family: dict[str, list[Row]] = {}
    for row in rows:
        if row.map != ALL_MAPS:
            by_family.setdefault(row.family or "unknown", []).append(row)
    lines = []
    for family, members in sorted(by_family.items()):
        counts = [
            f"{word} on {n}"
            for word, n in (("better", sum(r.better for r in members)),
                            ("worse", sum(r.worse for r in members)))
            if n
        ]  # fmt: skip
        verdicts = ", ".join(counts) if counts else "no map differs significantly"
        lines.append(f"  {family}: {len(members)} map{'s' * (len(members) != 1)}: {verdicts}")
    return lines


def format_comparison(comparison: Comparison, per_map: bool = True) -> str:
    """Plain-text table for the terminal, one block per metric. Without `per_map`, a metric's
    block shows the pooled row, the maps with a verdict (better or worse) and one line per map
    family counting them; the maps without one are counted, not listed. A comparison on one map
    (no pooled row) shows that map's row either way."""

    def num(x: float, digits: int = 4, snap: bool = True) -> str:
        if isinstance(x, float) and math.isnan(x):
            return "-"
        return "0" if snap and abs(x) < NOISE else f"{x:.{digits}g}"

    lines = [
        f"paired comparison: baseline {comparison.baseline!r}, candidate {comparison.candidate!r}; "
        f"{comparison.n_pairs} pairs; alpha {comparison.alpha} (Holm across maps)",
    ]
    lines += [f"note: {note}" for note in comparison.notes]

    def shown(row: Row) -> str:
        pooled = row.map == ALL_MAPS and row.detail
        return f"{ALL_MAPS[:-1]}, {row.detail})" if pooled else row.map

    width = max([len(shown(r)) for r in comparison.rows] + [3])
    for metric in dict.fromkeys(r.metric for r in comparison.rows):
        declared = comparison.metrics[metric]
        shown_unit = comparison.iteration_unit if declared.unit == ITERATIONS else declared.unit
        unit = f", {shown_unit}" if shown_unit else ""
        description = declared.description + unit
        threshold = comparison.thresholds.get(metric, 0.0)
        lines.append("")
        limit = -threshold if declared.higher_is_better else threshold
        bound = f"{'below' if declared.higher_is_better else 'above'} {limit + 0.0:g}"
        ratio = comparison.tolerances.get(metric)
        if ratio is None:
            what = "the difference"
        else:
            scaled = f"cand * {ratio:g}" if declared.higher_is_better else f"cand / {ratio:g}"
            what = f"the difference ({scaled} - base: tolerance {ratio:g}x)"
        lines.append(f"{metric}: {description}; worse when significant and {what} is {bound}")
        header = ("map", "n", "base", "cand", "diff", "95% CI", "p", "p_holm", "effect")
        lines.append(
            "  {:<{w}}  {:>4}  {:>8}  {:>8}  {:>8}  {:>19}  {:>8}  {:>8}  {:>6}  verdict".format(
                *header, w=width
            )
        )
        rows = [r for r in comparison.rows if r.metric == metric]
        pooled = any(r.map == ALL_MAPS for r in rows)
        shown_rows = [
            r for r in rows if per_map or not pooled or r.map == ALL_MAPS or r.worse or r.better
        ]
        for row in shown_rows:
            ci = "" if math.isnan(row.ci_low) else f"[{num(row.ci_low)}, {num(row.ci_high)}]"
            lines.append(
                f"  {shown(row):<{width}}  {row.n_pairs:>4}  {num(row.baseline):>8}  "
                f"{num(row.candidate):>8}  {num(row.difference):>8}  {ci or row.detail:>19}  "
                f"{num(row.pvalue, 3, snap=False):>8}  {num(row.p_holm, 3, snap=False):>8}  "
                f"{num(row.effect, 2):>6}  "
                f"{verdict(row)}"
            )
        if not per_map and pooled:
            hidden = len(rows) - len(shown_rows)
            lines += _family_lines(rows)
            if hidden:
                lines.append(
                    f"  ({hidden} map{'s' * (hidden != 1)} without a significant difference not "
                    "listed: --per-map lists every map)"
                )
    worse = comparison.worse_metrics
    lines.append("")
    lines.append(
        f"result: candidate significantly worse on {', '.join(worse)}"
        if worse
        else "result: candidate not significantly worse on any chosen metric"
    )
    return "\n".join(lines)
