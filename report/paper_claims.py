"""The paper's four claims, each judged on the stored suite: supported, not supported, mixed, or
not tested.

Zhang, Chen and Liu claim that their modified colony, against the classic one, finds shorter
paths, with fewer turns, escapes concave traps, and converges faster. Each claim is one paired
comparison of the modified planner (candidate) against the classic one (baseline) on the maps that
test it, by `antbench.report.compare` (Wilcoxon or McNemar per map, Holm over the maps and the
pooled test, the pooled one with the problem as the unit: docs/statistics.md). Which labels those
are is declared, not named here: the planners' `standing` ("reference" and "candidate" of one
family, `antbench.report.roles.Roles.claims_pair`).

- shorter paths: `length` on every map both ran;
- fewer turns: `turns` on every map;
- escape from concave traps: `success` on the trap maps where the classic planner failed at least
  once (a trap the classic colony always gets out of cannot show an escape);
- faster convergence: `iter_best` (the iteration of the best path) on every map.

A claim is supported when some test finds the candidate better and none finds it worse, not
supported when none finds it better, mixed when some find it better and some worse, and not
tested when no map tests it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from antbench.report.compare import ALL_MAPS, SUCCESS, Comparison, Row, compare_labels
from antbench.report.errors import ReportError
from antbench.results.reader import Results, TrialRecord

SUPPORTED = "supported"
NOT_SUPPORTED = "not supported"
MIXED = "mixed"
NOT_TESTED = "not tested"
VERDICTS = (SUPPORTED, NOT_SUPPORTED, MIXED, NOT_TESTED)

TRAP_FAMILY = "trap"


@dataclass(frozen=True)
class Claim:
    """One claim of the paper: what it says, the metric that tests it, which maps can."""

    name: str
    statement: str
    metric: str
    maps: str  # which maps test it, in words


CLAIMS = (
    Claim("shorter paths", "the modified colony finds shorter paths", "length", "every map"),
    Claim("fewer turns", "its paths turn fewer times", "turns", "every map"),
    Claim(
        "escape from concave traps",
        "it escapes concave traps that catch the classic colony",
        SUCCESS.name,
        "trap maps where the classic planner failed at least once",
    ),
    Claim(
        "faster convergence",
        "it converges to its best path in fewer iterations",
        "iter_best",
        "every map",
    ),
)


CSV_TEST_COLUMNS = (
    "map", "n_pairs", "baseline", "candidate", "difference", "ci_low", "ci_high", "pvalue",
    "p_holm",
)  # fmt: skip
CSV_COLUMNS = ("claim", "metric", "verdict", "reason", "maps", "better_maps", "worse_maps",
               *CSV_TEST_COLUMNS)  # fmt: skip


@dataclass(frozen=True)
class ClaimResult:
    """A claim judged: the maps that tested it, the pooled test, which maps went which way."""

    claim: Claim
    verdict: str
    maps: tuple[str, ...]
    pooled: Row | None  # all the claim's maps pooled (the one map's row when there is one)
    better: tuple[str, ...]  # maps where the candidate is significantly better
    worse: tuple[str, ...]
    reason: str  # why the verdict, in a sentence
    baseline: str = ""  # the labels the claim was tested on
    candidate: str = ""


def as_dicts(claims: Sequence[ClaimResult]) -> list[dict]:
    """One CSV row per claim: the verdict, every map that tested it, the pooled test's values."""
    rows = []
    for result in claims:
        row = result.pooled
        rows.append(
            {
                "claim": result.claim.name,
                "metric": result.claim.metric,
                "verdict": result.verdict,
                "reason": result.reason,
                "maps": "; ".join(result.maps),
                "better_maps": "; ".join(result.better),
                "worse_maps": "; ".join(result.worse),
                **{key: getattr(row, key) if row is not None else None for key in CSV_TEST_COLUMNS},
            }
        )
    return rows


def _trials_on(results: Results, keep: Callable[[TrialRecord], bool]) -> Results:
    return dataclasses.replace(results, trials=[t for t in results.trials if keep(t)])


def _trap_maps_that_test(results: Results, baseline: str) -> tuple[list[str], list[str]]:
    """The trap maps (keys) with a failed baseline trial, and every trap map's name."""
    traps = {key for key, m in results.maps.items() if m.family == TRAP_FAMILY}
    failed = {
        t.map_key
        for t in results.trials
        if t.planner_label == baseline and t.map_key in traps and not t.success
    }
    ran = {t.map_key for t in results.trials if t.planner_label == baseline and t.map_key in traps}
    names = sorted(results.maps[key].name for key in ran)
    return sorted(failed), names


def _verdict(
    rows: Sequence[Row], pooled: Row | None
) -> tuple[str, tuple[str, ...], tuple[str, ...]]:
    per_map = [r for r in rows if r.map != ALL_MAPS]
    better = tuple(r.map for r in per_map if r.better)
    worse = tuple(r.map for r in per_map if r.worse)
    any_better = bool(better) or bool(pooled and pooled.better)
    any_worse = bool(worse) or bool(pooled and pooled.worse)
    if any_better and any_worse:
        return MIXED, better, worse
    if any_better:
        return SUPPORTED, better, worse
    return NOT_SUPPORTED, better, worse


def _named(maps: Sequence[str], most: int = 2) -> str:
    """The maps in brackets when they are few enough to read in a sentence."""
    return f" ({', '.join(maps)})" if 0 < len(maps) <= most else ""


def _judge(claim: Claim, comparison: Comparison) -> ClaimResult:
    rows = [r for r in comparison.rows if r.metric == claim.metric]
    per_map = [r for r in rows if r.map != ALL_MAPS]
    pooled = next((r for r in rows if r.map == ALL_MAPS), per_map[0] if len(per_map) == 1 else None)
    if not any(r.n_pairs for r in per_map):
        return _not_tested(claim, f"no pairs with a {claim.metric} value on either side")
    verdict, better, worse = _verdict(rows, pooled)
    maps = tuple(r.map for r in per_map)
    if verdict == SUPPORTED:
        reason = f"better on {len(better)}{_named(better)} of {len(maps)} map(s), worse on none"
    elif verdict == MIXED:
        reason = (
            f"better on {len(better)} map(s){_named(better)}, worse on {len(worse)}"
            f"{_named(worse)} of {len(maps)}"
        )
    elif worse or (pooled and pooled.worse):
        reason = f"worse on {len(worse)}{_named(worse)} of {len(maps)} map(s), better on none"
    else:
        reason = f"no significant difference on any of {len(maps)} map(s) or pooled"
    return ClaimResult(claim, verdict, maps, pooled, better, worse, reason)


def _not_tested(claim: Claim, reason: str, maps: Sequence[str] = ()) -> ClaimResult:
    return ClaimResult(claim, NOT_TESTED, tuple(maps), None, (), (), reason)


def evaluate_claims(
    results: Results,
    pair: tuple[str, str] | None,
    *,
    comparison: Comparison | None = None,
    alpha: float = 0.05,
    seed: int = 0,
) -> list[ClaimResult]:
    """Every claim judged on `results` with `pair` = (baseline, candidate) labels (the report's
    `Roles.claims_pair()`); `comparison` (the report's own, of the same two labels on every map)
    is reused for the claims judged on every map, so the numbers are the tables'."""
    if pair is None:
        why = "no two labels of the store are a reference planner and a candidate of its family"
        return [_not_tested(claim, why) for claim in CLAIMS]
    baseline, candidate = pair
    out = _evaluate(results, baseline, candidate, comparison, alpha, seed)
    return [dataclasses.replace(r, baseline=baseline, candidate=candidate) for r in out]


def _evaluate(
    results: Results,
    baseline: str,
    candidate: str,
    comparison: Comparison | None,
    alpha: float,
    seed: int,
) -> list[ClaimResult]:
    labels = set(results.labels)
    if baseline not in labels or candidate not in labels:
        why = f"the store has no trials of both {baseline!r} and {candidate!r}"
        return [_not_tested(claim, why) for claim in CLAIMS]
    metrics = {name: results.metrics[name] for name in results.metrics}
    out = []
    for claim in CLAIMS:
        if claim.metric != SUCCESS.name and claim.metric not in metrics:
            out.append(_not_tested(claim, f"the store's catalogue has no {claim.metric!r}"))
            continue
        metric = SUCCESS if claim.metric == SUCCESS.name else metrics[claim.metric]
        if claim.metric == SUCCESS.name:
            keys, trap_names = _trap_maps_that_test(results, baseline)
            if not keys:
                why = (
                    f"{baseline} succeeded in every trial on the {len(trap_names)} trap map(s)"
                    if trap_names
                    else "the suite has no trap maps"
                )
                out.append(_not_tested(claim, why, trap_names))
                continue
            subset = _trials_on(results, lambda t, keys=set(keys): t.map_key in keys)
            used = _compare(subset, baseline, candidate, metric, alpha, seed)
        elif comparison is not None and claim.metric in comparison.metrics:
            used = comparison
        else:
            used = _compare(results, baseline, candidate, metric, alpha, seed)
        if used is None:
            out.append(_not_tested(claim, f"no paired trials of {baseline} and {candidate}"))
            continue
        out.append(_judge(claim, used))
    return out


def _compare(
    results: Results, baseline: str, candidate: str, metric, alpha: float, seed: int
) -> Comparison | None:
    try:
        return compare_labels(results, baseline, candidate, [metric], alpha=alpha, seed=seed)
    except ReportError:
        return None
