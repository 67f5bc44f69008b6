"""Paired statistics for planner comparisons; the definitions are in docs/statistics.md.

Every function takes plain arrays. A difference is always candidate minus baseline, so for a
lower-is-better metric a positive median difference means the candidate is worse.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import stats


def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values, in the input order (nan stays nan, not counted).

    Sorted ascending p(1) <= ... <= p(m): adj(i) = max over j <= i of min(1, (m - j + 1) p(j)).
    """
    p = np.asarray(pvalues, dtype=float)
    out = np.full(p.shape, math.nan)
    finite = np.flatnonzero(~np.isnan(p))
    m = finite.size
    if m == 0:
        return out
    order = finite[np.argsort(p[finite], kind="stable")]
    scaled = np.minimum(1.0, (m - np.arange(m)) * p[order])
    out[order] = np.maximum.accumulate(scaled)
    return out


def smallest_p(n: int) -> float:
    """The smallest two-sided p an exact sign-symmetric test over n units can give: 2 / 2^n, all
    n differences one way (Wilcoxon signed-rank with every rank on one side; McNemar with n
    discordant pairs all one way). A test over n units with 2 / 2^n >= alpha can never be
    significant at alpha, whatever the data (docs/statistics.md, "Too few units")."""
    # 2^(1-n) with the power taken as one float: 2.0**n overflows past n = 1023 units (a suite of
    # 1,680 problems), 2^(1-n) underflows to 0.0, which is what the bound is there
    return 1.0 if n < 1 else min(1.0, math.ldexp(1.0, 1 - n))


def rank_biserial(differences: Sequence[float]) -> float:
    """Matched-pairs rank-biserial correlation r = (T+ - T-) / (T+ + T-), zero differences dropped.

    T+ and T- are the sums of the (average) ranks of |d| over positive and negative differences.
    r is in [-1, 1]; 0 when no difference is non-zero.
    """
    d = np.asarray(differences, dtype=float)
    d = d[~np.isnan(d) & (d != 0)]
    if d.size == 0:
        return 0.0
    ranks = stats.rankdata(np.abs(d))
    plus, minus = ranks[d > 0].sum(), ranks[d < 0].sum()
    return float((plus - minus) / (plus + minus))


@dataclass(frozen=True)
class WilcoxonOutcome:
    statistic: float  # scipy's two-sided statistic: min(T+, T-)
    pvalue: float
    n_nonzero: int


# scipy's `method="auto"` runs an exact permutation test (all 2^n sign patterns) for at most
# this many differences when there are ties or zeros; above it, the normal approximation.
EXACT_PERMUTATION_MAX_N = 13
# ... and its exact null distribution for at most this many differences without ties or zeros:
# the same subset-sum count as the permutation branch (integer ranks), equal to scipy's p to the
# last bit (tests/test_stats.py), without scipy's per-call overhead (about 2 ms a call, a fifth
# of a 10,000-trial report's statistics)
EXACT_MAX_N = 50


def _exact_permutation_pvalue(ranks: np.ndarray, positive: np.ndarray) -> float:
    """Two-sided p of T+ over all sign patterns of the non-zero differences, exactly as
    `scipy.stats.permutation_test` computes it for scipy's Wilcoxon, without enumerating them.

    Average ranks are multiples of 1/2, so doubled ranks are integers and the null distribution
    of 2 T+ is a subset-sum count (one convolution per difference). Zero differences double
    every count and the total alike, which leaves each ratio, and so the p-value, unchanged.
    """
    doubled = np.rint(2.0 * ranks).astype(np.int64)
    counts = np.zeros(int(doubled.sum()) + 1, dtype=np.int64)
    counts[0] = 1
    reach = 0  # the largest sum so far
    for rank in doubled:  # each difference either adds its rank to T+ or not
        counts[rank : reach + rank + 1] += counts[: reach + 1].copy()
        reach += rank
    observed = int(doubled[positive].sum())
    total = float(2**doubled.size)
    cumulative = np.cumsum(counts)
    less = float(cumulative[observed]) / total
    greater = float(cumulative[-1] - (cumulative[observed - 1] if observed else 0)) / total
    return float(np.clip(min(less, greater) * 2.0, 0.0, 1.0))


def wilcoxon_signed_rank(differences: Sequence[float]) -> WilcoxonOutcome:
    """Two-sided Wilcoxon signed-rank test of the paired differences (zeros dropped: "wilcox").

    The p-value is scipy's `method="auto"` (docs/statistics.md says which method applies when);
    its exact branches (the permutation test, which scipy runs one sign pattern at a time, and
    the exact distribution without ties) are computed here from the exact null distribution,
    with the same result to the last bit; the normal approximation is scipy's own.
    No non-zero difference means no evidence of a difference: p = 1.
    """
    d = np.asarray(differences, dtype=float)
    d = d[~np.isnan(d)]
    nonzero = int(np.count_nonzero(d))
    if nonzero == 0:
        return WilcoxonOutcome(0.0, 1.0, 0)
    kept = d[d != 0]
    ranks = stats.rankdata(np.abs(kept))
    has_ties = np.unique(ranks).size < ranks.size
    untied = not has_ties and nonzero == d.size
    if (untied and d.size <= EXACT_MAX_N) or d.size <= EXACT_PERMUTATION_MAX_N:
        plus = float(ranks[kept > 0].sum())
        minus = float(ranks[kept < 0].sum())
        pvalue = _exact_permutation_pvalue(ranks, kept > 0)
        return WilcoxonOutcome(min(plus, minus), pvalue, nonzero)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = stats.wilcoxon(d, zero_method="wilcox", alternative="two-sided")
    return WilcoxonOutcome(float(result.statistic), float(result.pvalue), nonzero)


# -- the percentile bootstrap: scipy.stats.bootstrap's draws and interval, without its per-call
# checks (docs/statistics.md, "Bootstrap"). A report asks for thousands of intervals (one per map,
# pair and metric), most of them over the same number of seeds; scipy.stats.bootstrap validated
# its arguments, drew a fresh index matrix and called np.median's partition for each, which was
# most of a large report's statistics (a third of the parent process at 10,000 trials). The
# numbers are scipy's to the last bit (tests/test_stats.py compares them).


@lru_cache(maxsize=256)
def _resample_indices(n: int, n_resamples: int, seed: int) -> np.ndarray:
    """The index matrix scipy.stats.bootstrap draws for one sample of n values with
    `rng=numpy.random.default_rng(seed)`: every call with the same (n, n_resamples, seed) draws
    the same matrix, so it is drawn once (read-only) and shared."""
    indices = np.random.default_rng(seed).integers(0, n, (n_resamples, n))
    indices.flags.writeable = False
    return indices


def row_medians(values: np.ndarray) -> np.ndarray:
    """np.median along the last axis (no nan), to the last bit: the middle value of each sorted
    row, or the mean of the middle two. Sorting a short row beats np.median's partition, whose
    per-call overhead dominated for the few values of a map's seeds."""
    ordered = np.sort(values, axis=-1)
    n = ordered.shape[-1]
    half = n // 2
    if n % 2:
        return ordered[..., half]
    return (ordered[..., half - 1] + ordered[..., half]) / 2.0


def percentile_interval(draws: np.ndarray, confidence: float) -> tuple[float, float]:
    """The two-sided percentile interval of the bootstrap draws, as scipy.stats.bootstrap's
    `method="percentile"` computes it (scipy.stats.quantile, its default "linear" method: type 7
    of Hyndman and Fan), to the last bit."""
    alpha = (1.0 - confidence) / 2.0
    ordered = np.sort(draws)
    n = float(ordered.size)
    p = np.array([alpha, 1.0 - alpha])
    jg = p * n + (1.0 - p)
    jp1 = jg // 1
    j = jp1 - 1
    g = jg % 1
    g[j < 0] = 0.0
    lower = ordered[np.clip(j, 0.0, n - 1).astype(np.int64)]
    upper = ordered[np.clip(jp1, 0.0, n - 1).astype(np.int64)]
    low, high = (1 - g) * lower + g * upper
    return float(low), float(high)


def median_difference_ci(
    differences: Sequence[float],
    *,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> tuple[float, float, float]:
    """Median of the differences and its percentile bootstrap interval (seeded, reproducible):
    the numbers of `scipy.stats.bootstrap((d,), np.median, method="percentile",
    rng=numpy.random.default_rng(seed))`, computed without its per-call overhead.

    With fewer than two values, or all values equal, the interval is the median itself.
    """
    d = np.asarray(differences, dtype=float)
    d = d[~np.isnan(d)]
    if d.size == 0:
        return math.nan, math.nan, math.nan
    median = float(np.median(d))
    if d.size < 2 or np.all(d == d[0]):
        return median, median, median
    draws = row_medians(d[_resample_indices(d.size, n_resamples, seed)])
    low, high = percentile_interval(draws, confidence)
    return median, low, high


@dataclass(frozen=True)
class McNemarOutcome:
    n: int  # pairs
    baseline_only: int  # b: baseline succeeded, candidate failed
    candidate_only: int  # c: candidate succeeded, baseline failed
    pvalue: float

    @property
    def rate_difference(self) -> float:
        """Candidate success rate minus baseline success rate over the pairs: (c - b) / n."""
        return (self.candidate_only - self.baseline_only) / self.n if self.n else math.nan


def mcnemar_exact(baseline: Sequence[bool], candidate: Sequence[bool]) -> McNemarOutcome:
    """Exact McNemar test: two-sided binomial test of b successes in b + c trials at p = 1/2."""
    base = np.asarray(baseline, dtype=bool)
    cand = np.asarray(candidate, dtype=bool)
    if base.shape != cand.shape:
        raise ValueError(f"paired success arrays differ in length: {base.size} vs {cand.size}")
    b = int(np.count_nonzero(base & ~cand))
    c = int(np.count_nonzero(cand & ~base))
    pvalue = 1.0 if b + c == 0 else float(stats.binomtest(b, b + c, 0.5).pvalue)
    return McNemarOutcome(int(base.size), b, c, pvalue)


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a success rate (scipy's binomtest); nan for n = 0."""
    if n == 0:
        return math.nan, math.nan
    ci = stats.binomtest(int(successes), int(n)).proportion_ci(
        confidence_level=confidence, method="wilson"
    )
    return float(ci.low), float(ci.high)


@dataclass(frozen=True)
class PairedNumeric:
    """A numeric metric over pairs where both planners have a value (both succeeded)."""

    n_pairs: int
    baseline_median: float
    candidate_median: float
    median_difference: float
    ci_low: float
    ci_high: float
    statistic: float
    pvalue: float
    effect: float  # rank-biserial; > 0 means the candidate's values tend to be larger


def paired_numeric(
    baseline: Sequence[float],
    candidate: Sequence[float],
    *,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> PairedNumeric:
    """Median difference with bootstrap CI, Wilcoxon signed-rank and rank-biserial, on the pairs
    where both values are present (a nan on either side drops the pair)."""
    base = np.asarray(baseline, dtype=float)
    cand = np.asarray(candidate, dtype=float)
    if base.shape != cand.shape:
        raise ValueError(f"paired arrays differ in length: {base.size} vs {cand.size}")
    keep = ~np.isnan(base) & ~np.isnan(cand)
    base, cand = base[keep], cand[keep]
    diff = cand - base
    median, low, high = median_difference_ci(
        diff, confidence=confidence, n_resamples=n_resamples, seed=seed
    )
    test = wilcoxon_signed_rank(diff)
    return PairedNumeric(
        n_pairs=int(diff.size),
        baseline_median=float(np.median(base)) if base.size else math.nan,
        candidate_median=float(np.median(cand)) if cand.size else math.nan,
        median_difference=median,
        ci_low=low,
        ci_high=high,
        statistic=test.statistic if diff.size else math.nan,
        pvalue=test.pvalue if diff.size else math.nan,
        effect=rank_biserial(diff),
    )


# -- pooled over problems: the problem is the unit (docs/statistics.md, "Pooling") ---------------
def hierarchical_bootstrap_ci(
    groups: Sequence[Sequence[float]],
    *,
    inner: str = "median",
    outer: str = "median",
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> tuple[float, float, float]:
    """A statistic pooled over groups (problems) and its two-level percentile bootstrap interval.

    The statistic is `outer` (median or mean) over the groups of `inner` over each group's
    values. A resample draws as many groups as there are, with replacement, then within each
    drawn group as many values as it has, with replacement (a group drawn twice is resampled
    twice, independently); seeded by `numpy.random.default_rng(seed)`. Empty groups and nan
    values are dropped. One group gives the within-group bootstrap; no group gives nan.
    """
    reduce = {"median": np.median, "mean": np.mean}
    inner_f, outer_f = reduce[inner], reduce[outer]
    cleaned = [np.asarray(g, dtype=float) for g in groups]
    cleaned = [g[~np.isnan(g)] for g in cleaned]
    cleaned = [g for g in cleaned if g.size]
    if not cleaned:
        return math.nan, math.nan, math.nan
    estimate = float(outer_f([inner_f(g) for g in cleaned]))
    if all(np.all(g == cleaned[0][0]) for g in cleaned):
        return estimate, estimate, estimate
    rng = np.random.default_rng(seed)
    count = len(cleaned)
    drawn = rng.integers(0, count, size=(n_resamples, count))
    values = np.empty(n_resamples * count)
    # the slots that drew each group, in row-major order (a stable sort keeps it): one pass, not
    # one comparison of the whole matrix per group (which grew with the square of the problems)
    order = np.argsort(drawn, axis=None, kind="stable")
    bounds = np.cumsum(np.bincount(drawn.ravel(), minlength=count))
    inner_rows = row_medians if inner == "median" else lambda picked: np.mean(picked, axis=1)
    for index, group in enumerate(cleaned):
        slots = order[(bounds[index - 1] if index else 0) : bounds[index]]
        picks = rng.integers(0, group.size, size=(slots.size, group.size))
        values[slots] = inner_rows(group[picks])
    pooled = outer_f(values.reshape(n_resamples, count), axis=1)
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(pooled, [tail, 1.0 - tail])
    return estimate, float(low), float(high)


@dataclass(frozen=True)
class PooledOutcome:
    """A comparison pooled over problems, each problem one unit (one summary value each)."""

    n_problems: int  # problems with at least one usable pair
    n_pairs: int
    baseline: float  # outer summary over problems of each problem's baseline summary
    candidate: float
    difference: float  # outer summary of the per-problem differences
    ci_low: float
    ci_high: float
    pvalue: float  # Wilcoxon signed-rank over the per-problem differences
    effect: float  # rank-biserial over the per-problem differences


def pooled_over_problems(
    baselines: Sequence[Sequence[float]],
    candidates: Sequence[Sequence[float]],
    *,
    rate: bool = False,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> PooledOutcome:
    """Pool paired values problem by problem: one summary difference per problem, tested by the
    Wilcoxon signed-rank test over those (n = problems, however many seeds each has), with a
    hierarchical bootstrap interval (problems, then pairs within problems).

    Numeric metrics (`rate=False`): a problem's difference is the median of its paired
    differences and the pooled difference is the median over problems. Success (`rate=True`,
    values 0/1): a problem's difference is its success-rate difference and the pooled one the
    mean over problems (every problem weighs the same, whatever its pair count). A pair with a
    nan on either side is dropped.
    """
    inner = "mean" if rate else "median"
    outer = "mean" if rate else "median"
    reduce = {"median": np.median, "mean": np.mean}
    diffs, base_summary, cand_summary = [], [], []
    pairs = 0
    for base, cand in zip(baselines, candidates, strict=True):
        b, c = np.asarray(base, dtype=float), np.asarray(cand, dtype=float)
        keep = ~np.isnan(b) & ~np.isnan(c)
        b, c = b[keep], c[keep]
        if not b.size:
            continue
        pairs += b.size
        diffs.append(c - b)
        base_summary.append(reduce[inner](b))
        cand_summary.append(reduce[inner](c))
    if not diffs:
        nan = math.nan
        return PooledOutcome(0, 0, nan, nan, nan, nan, nan, nan, nan)
    per_problem = np.array([reduce[inner](d) for d in diffs])
    estimate, low, high = hierarchical_bootstrap_ci(
        diffs,
        inner=inner,
        outer=outer,
        confidence=confidence,
        n_resamples=n_resamples,
        seed=seed,
    )
    return PooledOutcome(
        n_problems=len(diffs),
        n_pairs=pairs,
        baseline=float(reduce[outer](base_summary)),
        candidate=float(reduce[outer](cand_summary)),
        difference=estimate,
        ci_low=low,
        ci_high=high,
        pvalue=wilcoxon_signed_rank(per_problem).pvalue,
        effect=rank_biserial(per_problem),
    )
