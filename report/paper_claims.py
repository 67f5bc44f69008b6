"""The paper's four claims, each judged on the maps chosen for it before any result is read.

Zhang, Chen and Liu claim that their modified colony, against the classic one, finds shorter
paths, with fewer turns, escapes concave traps, and converges faster (`antbench.results.claims`
declares them). Each claim is one paired comparison of the candidate against its reference
(`antbench.report.roles.Roles.claims_pair`: declared standings, no planner names) on the maps of
the families that test it: the claim's default families (every map; the trap family for the
escape from traps) unless the suite's `[report] claims` names others. Never on the maps where a
planner happened to fail: that would choose the test by its outcome.

The verdict (docs/statistics.md, "The paper's claims: the decision rule"):

- **supported**: better in the pooled test over the claim's maps (problems as units, Holm) or,
  the rule over maps, significantly better on more than half of the claim's maps; and worse in
  no test;
- **supported on k of K ... maps**: better on some maps, worse on none, but neither rule met
  (a claim resting on one map says "supported on 1 of 9 trap maps");
- **mixed**: better in some test and worse in another;
- **not supported**: better in no test;
- **not tested**: no map of the claim's families, no pairs, or a metric the two planners count
  in different units.

`judge_claim` judges a claim on any comparison, so that a claim can also be judged for a pair
that tests one mechanism (a candidate against itself with the mechanism switched off): each
such judgement is one more `ClaimResult` row with its `tested_as`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from antbench.report import rounding
from antbench.report.compare import SUCCESS, Comparison, Row, compare_labels
from antbench.report.content import counted
from antbench.report.errors import ReportError
from antbench.report.judgement import Judgement, judge
from antbench.results.catalogue import ITERATIONS
from antbench.results.claims import CLAIMS, EVERY_FAMILY, ClaimSpec
from antbench.results.reader import Results

# verdict kinds; a PARTLY verdict is shown as "supported on k of K ... maps"
SUPPORTED = "supported"
PARTLY = "partly supported"
MIXED = "mixed"
NOT_SUPPORTED = "not supported"
NOT_TESTED = "not tested"
VERDICTS = (SUPPORTED, PARTLY, MIXED, NOT_SUPPORTED, NOT_TESTED)

Claim = ClaimSpec  # the declaration a result judges


@dataclass(frozen=True)
class ClaimResult:
    """A claim judged for one pair: the maps that tested it, the judgement, the verdict."""

    claim: ClaimSpec
    kind: str  # one of VERDICTS
    verdict: str  # as shown: the kind, or "supported on 1 of 9 trap maps"
    maps: tuple[str, ...]  # every map of the claim's families that the pair ran on
    families: tuple[str, ...]  # the families that test it (EVERY_FAMILY: every map)
    reason: str  # why the verdict, in a sentence
    judgement: Judgement | None = None
    baseline: str = ""  # the labels the claim was tested on
    candidate: str = ""
    tested_as: str = ""  # what the pair tests besides the whole method ("": the method)
    iteration_unit: str = ""  # both labels' iteration unit, when the claim counts iterations
    # which mechanisms carry the claim, as its sentence says it (`antbench.report.attribution`)
    credit: str = ""

    @property
    def pooled(self) -> Row | None:
        """The deciding test: all the claim's maps pooled (the one map's test when one)."""
        return self.judgement.test if self.judgement is not None else None

    @property
    def better(self) -> tuple[str, ...]:
        return tuple(r.map for r in self.judgement.better_maps) if self.judgement else ()

    @property
    def worse(self) -> tuple[str, ...]:
        return tuple(r.map for r in self.judgement.worse_maps) if self.judgement else ()


CSV_TEST_COLUMNS = (
    "map", "n_pairs", "baseline", "candidate", "difference", "ci_low", "ci_high", "pvalue",
    "p_holm",
)  # fmt: skip
CSV_COLUMNS = ("claim", "metric", "verdict", "reason", "families", "maps", "better_maps",
               "worse_maps", "n_problems", "baseline_label", "candidate_label", "tested_as",
               "credit", *CSV_TEST_COLUMNS)  # fmt: skip


def family_words(families: Sequence[str], count: int = 2) -> str:
    """'trap maps', 'trap and maze maps', 'maps' (every family); 'trap map' for a count of 1."""
    noun = "map" if count == 1 else "maps"
    if not families or EVERY_FAMILY in families:
        return noun
    names = list(families)
    joined = ", ".join(names[:-1]) + " and " + names[-1] if len(names) > 1 else names[0]
    return f"{joined} {noun}"


def as_dicts(claims: Sequence[ClaimResult]) -> list[dict[str, Any]]:
    """One CSV row per claim and pair: the verdict, every map that tested it, the pooled test."""
    rows = []
    for result in claims:
        row = result.pooled
        rows.append(
            {
                "claim": result.claim.name,
                "metric": result.claim.metric,
                "verdict": result.verdict,
                "reason": result.reason,
                "families": "; ".join(result.families),
                "maps": "; ".join(result.maps),
                "better_maps": "; ".join(result.better),
                "worse_maps": "; ".join(result.worse),
                "n_problems": result.judgement.units
                if result.judgement is not None and result.judgement.pooled
                else None,
                "baseline_label": result.baseline,
                "candidate_label": result.candidate,
                "tested_as": result.tested_as,
                "credit": result.credit,
                **{key: getattr(row, key) if row is not None else None for key in CSV_TEST_COLUMNS},
            }
        )
    return rows


def _not_tested(
    claim: ClaimSpec, reason: str, families: Sequence[str], maps: Sequence[str] = ()
) -> ClaimResult:
    return ClaimResult(claim, NOT_TESTED, NOT_TESTED, tuple(maps), tuple(families), reason)


def _p_list(rows: Sequence[Row]) -> str:
    shown = [rounding.pvalue(r.p_holm) for r in rows]
    return shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " and " + shown[-1]


def judge_claim(
    claim: ClaimSpec,
    comparison: Comparison,
    families: Sequence[str],
    *,
    maps: Sequence[str] | None = None,
    tested_as: str = "",
) -> ClaimResult:
    """The verdict of `claim` from `comparison` (the pair's tests on exactly the claim's maps;
    `maps`: their names, default the comparison's maps)."""
    judgement = judge(comparison.rows, claim.metric, comparison.alpha)
    maps = tuple(maps) if maps is not None else tuple(r.map for r in judgement.maps)
    base = dict(
        maps=maps,
        families=tuple(families),
        judgement=judgement,
        baseline=comparison.baseline,
        candidate=comparison.candidate,
        tested_as=tested_as,
        iteration_unit=comparison.iteration_unit,
    )
    tested = judgement.tested_maps
    if not tested:
        return dataclasses.replace(
            _not_tested(claim, f"no pairs with a {claim.metric} value on either side", families),
            **base,
        )
    better, worse = judgement.better_maps, judgement.worse_maps
    pooled = judgement.test
    testable = judgement.testable
    pooled_better = testable and pooled is not None and pooled.better
    pooled_worse = testable and pooled is not None and pooled.worse
    total = len(maps)
    # the maps with a test of their own ("of 16 maps with pairs (of 18)" when some have none)
    of = f"{len(tested)} {family_words(families, len(tested))}" + (
        f" with pairs (of {total})" if len(tested) < total else ""
    )
    pooled_text = (
        f"pooled over {counted(judgement.units, judgement.unit[:-1])}"
        if judgement.pooled
        else f"its one map over {counted(judgement.units, 'pair')}"
    )
    if not testable:
        pooled_text += f" cannot decide (its p cannot fall below {judgement.floor:.2g})"
    if (better or pooled_better) and (worse or pooled_worse):
        kind, verdict = MIXED, MIXED
        reason = (
            f"better on {len(better)} and worse on {len(worse)} of {of}"
            f"{'; worse ' + pooled_text if pooled_worse else ''}"
            f"{'; better ' + pooled_text if pooled_better else ''}"
        )
    elif not (better or pooled_better):
        kind, verdict = NOT_SUPPORTED, NOT_SUPPORTED
        if worse or pooled_worse:
            reason = f"worse on {len(worse)} of {of}, better on none"
        else:
            reason = f"no significant difference on any of {of}"
        reason += f"; {pooled_text}" if not testable else ""
    elif pooled_better:
        kind, verdict = SUPPORTED, SUPPORTED
        reason = f"better {pooled_text}; better on {len(better)} of {of}, worse on none"
    elif 2 * len(better) > total:
        kind, verdict = SUPPORTED, SUPPORTED
        reason = (
            f"better on {len(better)} of {of} (more than half of the {total}; Holm p "
            f"{_p_list(better) if len(better) <= 3 else 'below alpha on each'}), worse on none; "
            f"{pooled_text}"
        )
    else:
        kind = PARTLY
        verdict = f"supported on {len(better)} of {total} {family_words(families, total)}"
        named = f" ({', '.join(r.map for r in better)})" if len(better) <= 2 else ""
        reason = (
            f"better on {len(better)}{named} of {of} (Holm p {_p_list(better)}), "
            f"worse on none; neither the pooled test "
            f"({pooled_text if not testable else 'no detectable difference'}) nor more than half "
            "of the maps"
        )
    return ClaimResult(claim, kind, verdict, reason=reason, **base)


def claim_families(claim: ClaimSpec, settings: Mapping[str, Any]) -> tuple[str, ...]:
    """The families that test `claim`: the suite's `[report] claims` entry, else the default."""
    named = (settings.get("claims") or {}).get(claim.key)
    if isinstance(named, list) and named and all(isinstance(f, str) for f in named):
        return tuple(named)
    return claim.families


def _maps_of(results: Results, families: Sequence[str], labels: Sequence[str]) -> set[str]:
    """Map keys of the families (every map for EVERY_FAMILY) on which every label ran."""
    chosen = {
        key
        for key, record in results.maps.items()
        if EVERY_FAMILY in families or record.family in families
    }
    for label in labels:
        chosen &= {t.map_key for t in results.trials if t.planner_label == label}
    return chosen


def evaluate_claims(
    results: Results,
    pair: tuple[str, str] | None,
    *,
    settings: Mapping[str, Any] | None = None,
    comparison: Comparison | None = None,
    alpha: float = 0.05,
    seed: int = 0,
    tested_as: str = "",
) -> list[ClaimResult]:
    """Every claim judged on `results` with `pair` = (baseline, candidate) labels (the report's
    `Roles.claims_pair()`), each on the maps of its families (`settings`: the suite's `[report]`
    table). `comparison` (the report's own, of the same two labels on every map) is reused for a
    claim tested on every map, so its numbers are the tables'. `tested_as` says what the pair
    tests besides the method against its reference."""
    settings = settings or {}
    if pair is None:
        why = "no two labels of the store are a reference planner and a candidate of its family"
        return [_not_tested(claim, why, claim_families(claim, settings)) for claim in CLAIMS]
    baseline, candidate = pair
    out = []
    for claim in CLAIMS:
        families = claim_families(claim, settings)
        result = evaluate_pair(
            results, claim, families, baseline, candidate, comparison=comparison, alpha=alpha,
            seed=seed,
        )  # fmt: skip
        out.append(
            dataclasses.replace(result, baseline=baseline, candidate=candidate, tested_as=tested_as)
        )
    return out


def evaluate_pair(
    results: Results,
    claim: ClaimSpec,
    families: tuple[str, ...],
    baseline: str,
    candidate: str,
    *,
    comparison: Comparison | None = None,
    alpha: float = 0.05,
    seed: int = 0,
) -> ClaimResult:
    """`claim` judged for one pair of labels on the maps of `families` that both ran
    (`comparison`: theirs on every map, reused when the claim is tested on every map)."""
    labels = set(results.labels)
    if baseline not in labels or candidate not in labels:
        why = f"the store has no trials of both {baseline!r} and {candidate!r}"
        return _not_tested(claim, why, families)
    if claim.metric != SUCCESS.name and claim.metric not in results.metrics:
        return _not_tested(claim, f"the store's catalogue has no {claim.metric!r}", families)
    metric = SUCCESS if claim.metric == SUCCESS.name else results.metrics[claim.metric]
    if metric.unit == ITERATIONS:
        units = results.iteration_units()
        if units.get(baseline) != units.get(candidate):
            why = (
                f"{baseline} counts {units.get(baseline)} and {candidate} "
                f"{units.get(candidate)}: not one unit"
            )
            return _not_tested(claim, why, families)
    keys = _maps_of(results, families, (baseline, candidate))
    names = sorted(results.maps[key].name for key in keys)
    if not keys:
        where = family_words(families)
        return _not_tested(claim, f"the store has no {where} that both ran", families)
    every = _maps_of(results, (EVERY_FAMILY,), (baseline, candidate))
    if comparison is not None and claim.metric in comparison.metrics and keys == every:
        used = comparison
    else:
        subset = dataclasses.replace(
            results, trials=[t for t in results.trials if t.map_key in keys]
        )
        try:
            used = compare_labels(subset, baseline, candidate, [metric], alpha=alpha, seed=seed)
        except ReportError:
            return _not_tested(claim, f"no paired trials of {baseline} and {candidate}", families)
    return judge_claim(claim, used, families, maps=names)
