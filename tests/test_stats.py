"""Statistics against values worked out by hand on small inputs (docs/statistics.md)."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy import stats as scipy_stats

from antbench.report.stats import (
    hierarchical_bootstrap_ci,
    holm,
    mcnemar_exact,
    median_difference_ci,
    paired_numeric,
    pooled_over_problems,
    rank_biserial,
    smallest_p,
    wilcoxon_signed_rank,
    wilson_interval,
)


def test_holm_on_a_known_p_vector():
    # sorted: 0.005*4 = 0.02, 0.01*3 = 0.03, 0.03*2 = 0.06, 0.04*1 = 0.04 -> max so far 0.06
    adjusted = holm([0.01, 0.04, 0.03, 0.005])
    np.testing.assert_allclose(adjusted, [0.03, 0.06, 0.06, 0.02])


def test_holm_caps_at_one_and_skips_nan():
    adjusted = holm([0.5, math.nan, 0.2])
    # m = 2 (the nan is not a test): 0.2*2 = 0.4, 0.5*1 = 0.5
    np.testing.assert_allclose(adjusted[[0, 2]], [0.5, 0.4])
    assert math.isnan(adjusted[1])
    np.testing.assert_allclose(holm([0.6, 0.7]), [1.0, 1.0])
    assert holm([]).size == 0


def test_holm_keeps_the_order_of_ties_and_a_single_p():
    np.testing.assert_allclose(holm([0.01, 0.01]), [0.02, 0.02])
    np.testing.assert_allclose(holm([0.03]), [0.03])


def test_wilcoxon_on_a_tiny_sample_by_hand():
    # |d| ranks 1..5; T- = 3 (the -3), T+ = 12. Exact null: of the 32 sign patterns, 5 have a
    # rank sum <= 3 ({}, {1}, {2}, {3}, {1, 2}), so the two-sided p is 2 * 5 / 32.
    result = wilcoxon_signed_rank([1, 2, -3, 4, 5])
    assert result.statistic == 3
    assert result.pvalue == pytest.approx(10 / 32)
    assert result.n_nonzero == 5
    assert result.pvalue == pytest.approx(scipy_stats.wilcoxon([1, 2, -3, 4, 5]).pvalue)


def test_wilcoxon_drops_zero_differences_and_all_zero_is_no_evidence():
    assert wilcoxon_signed_rank([1, 2, -3, 4, 5, 0, 0]).pvalue == pytest.approx(10 / 32)
    nothing = wilcoxon_signed_rank([0, 0, 0])
    assert (nothing.pvalue, nothing.n_nonzero) == (1.0, 0)


def test_wilcoxon_all_positive_reaches_the_exact_minimum():
    # 8 positive differences: only the all-positive pattern is as extreme: p = 2 / 2**8
    assert wilcoxon_signed_rank(np.arange(1, 9)).pvalue == pytest.approx(2 / 256)


def _scipy_wilcoxon(d):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = scipy_stats.wilcoxon(d, zero_method="wilcox", alternative="two-sided")
    return float(result.statistic), float(result.pvalue)


@pytest.mark.parametrize("seed", range(2))
def test_wilcoxon_equals_scipy_to_the_last_bit_on_tied_grid_differences(seed):
    """Grid metrics are full of ties and zeros (steps of 1 and sqrt(2), integer turns): the
    exact branch computed here must give scipy's own statistic and p exactly, not nearly."""
    rng = np.random.default_rng(seed)
    steps = np.array([0.0, 1.0, -1.0, 2.0, -2.0, math.sqrt(2), -math.sqrt(2), 2 - math.sqrt(2)])
    checked = 0
    for _ in range(30):
        n = int(rng.integers(2, 12))
        d = rng.choice(steps, n) if rng.random() < 0.5 else rng.integers(-3, 4, n).astype(float)
        if not np.any(d):
            continue
        ours = wilcoxon_signed_rank(d)
        assert (ours.statistic, ours.pvalue) == _scipy_wilcoxon(d), d
        checked += 1
    assert checked > 20
    largest = np.array([0, 1, 1, -1, 2, 2, -2, 3, 3, 1.5, -0.5, 0.5, 4])  # n = 13, the limit
    ours = wilcoxon_signed_rank(largest)
    assert (ours.statistic, ours.pvalue) == _scipy_wilcoxon(largest)


@pytest.mark.parametrize("seed", range(2))
def test_wilcoxon_without_ties_equals_scipys_exact_test_to_the_last_bit(seed):
    """Continuous differences (no ties, no zeros) up to scipy's exact limit of 50: the exact
    distribution computed here gives scipy's statistic and p exactly; past 50, scipy's own."""
    rng = np.random.default_rng(seed)
    for n in (*range(1, 16), 20, 31, 49, 50, 51, 60):
        d = rng.normal(0.3, 1.0, size=n)
        ours = wilcoxon_signed_rank(d)
        assert (ours.statistic, ours.pvalue) == _scipy_wilcoxon(d), n


def test_wilcoxon_beyond_the_exact_limit_is_scipys_normal_approximation():
    # 14 differences with ties: scipy's auto method leaves the exact test for the normal one
    d = np.array([1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, -1, -2], dtype=float)
    assert (wilcoxon_signed_rank(d).statistic, wilcoxon_signed_rank(d).pvalue) == (
        _scipy_wilcoxon(d)
    )
    z = scipy_stats.wilcoxon(d, method="asymptotic", correction=False).pvalue
    assert wilcoxon_signed_rank(d).pvalue == z


def test_wilcoxon_exact_with_ties_by_hand():
    # |d| = 1, 1, 2 -> ranks 1.5, 1.5, 3; T+ = 1.5 + 3 = 4.5 (d = 1, 2), T- = 1.5. The 8 sign
    # patterns give T+ = 0, 1.5, 1.5, 3, 3, 4.5, 4.5, 6: P(T+ >= 4.5) = 3/8, P(T+ <= 4.5) = 7/8,
    # so p = 2 * 3/8.
    result = wilcoxon_signed_rank([1, -1, 2])
    assert (result.statistic, result.pvalue) == (1.5, 0.75)


def test_rank_biserial_by_hand():
    assert rank_biserial([1, 2, -3, 4, 5]) == pytest.approx((12 - 3) / 15)
    # ties: |d| = 1, 1, 2 -> ranks 1.5, 1.5, 3; T+ = 1.5 + 3, T- = 1.5 -> r = 3 / 6
    assert rank_biserial([1, -1, 2, 0]) == pytest.approx(0.5)
    assert rank_biserial([3, 1, 2]) == 1.0
    assert rank_biserial([-3, -1]) == -1.0
    assert rank_biserial([0, 0]) == 0.0


def test_mcnemar_exact_on_known_discordant_counts():
    # b = 3, c = 0: two-sided binomial p = 2 * 0.5**3
    base = [1, 1, 1, 0, 1]
    cand = [0, 0, 0, 0, 1]
    outcome = mcnemar_exact(base, cand)
    assert (outcome.n, outcome.baseline_only, outcome.candidate_only) == (5, 3, 0)
    assert outcome.pvalue == pytest.approx(0.25)
    assert outcome.rate_difference == pytest.approx(-3 / 5)
    # b = 1, c = 9: p = 2 * (C(10,0) + C(10,1)) / 2**10
    base = [True] * 1 + [False] * 9 + [True] * 5
    cand = [False] * 1 + [True] * 9 + [True] * 5
    outcome = mcnemar_exact(base, cand)
    assert (outcome.baseline_only, outcome.candidate_only) == (1, 9)
    assert outcome.pvalue == pytest.approx(22 / 1024)
    # concordant pairs only: no evidence
    assert mcnemar_exact([1, 0], [1, 0]).pvalue == 1.0


def test_mcnemar_rejects_unpaired_lengths():
    with pytest.raises(ValueError, match="differ in length"):
        mcnemar_exact([1, 0], [1])


def test_wilson_interval_matches_published_values():
    low, high = wilson_interval(3, 10)
    assert (low, high) == (pytest.approx(0.1078, abs=1e-4), pytest.approx(0.6032, abs=1e-4))
    low, high = wilson_interval(10, 10)
    assert high == pytest.approx(1.0) and low == pytest.approx(0.7225, abs=1e-4)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_bootstrap_interval_contains_the_median_and_repeats_with_the_seed():
    rng = np.random.default_rng(7)
    diffs = rng.normal(1.0, 2.0, size=40)
    median, low, high = median_difference_ci(diffs, seed=3)
    assert median == pytest.approx(np.median(diffs))
    assert low < median < high
    assert median_difference_ci(diffs, seed=3) == (median, low, high)
    other = median_difference_ci(diffs, seed=4)
    assert other[0] == median and other[1:] != (low, high)
    # a wider confidence level gives a wider interval
    _, low99, high99 = median_difference_ci(diffs, seed=3, confidence=0.99)
    assert low99 <= low and high99 >= high


@pytest.mark.parametrize("n", [2, 3, 10, 11, 40])
def test_bootstrap_interval_is_scipys_to_the_last_bit(n):
    """The interval is scipy.stats.bootstrap's (percentile method, the same seeded draws), computed
    without its per-call overhead: equal as floats, with ties and at several levels and sizes."""
    rng = np.random.default_rng(n)
    samples = [
        rng.normal(size=n),
        rng.integers(-2, 3, size=n).astype(float),
        rng.exponential(size=n),
    ]
    for values in samples:
        if np.all(values == values[0]):
            continue
        for confidence, resamples, seed in ((0.95, 2000, 0), (0.99, 999, 3), (0.5, 100, 7)):
            ours = median_difference_ci(
                values, confidence=confidence, n_resamples=resamples, seed=seed
            )
            theirs = scipy_stats.bootstrap(
                (values,), np.median, n_resamples=resamples, confidence_level=confidence,
                method="percentile", vectorized=True, rng=np.random.default_rng(seed),
            ).confidence_interval  # fmt: skip
            assert ours == (float(np.median(values)), float(theirs.low), float(theirs.high))


def test_bootstrap_of_constant_or_empty_differences():
    assert median_difference_ci([2.0, 2.0, 2.0]) == (2.0, 2.0, 2.0)
    assert all(math.isnan(v) for v in median_difference_ci([]))


def test_paired_numeric_drops_pairs_with_a_missing_side():
    base = [10.0, 11.0, math.nan, 12.0, 13.0, 14.0]
    cand = [11.0, 12.0, 5.0, math.nan, 14.0, 16.0]
    summary = paired_numeric(base, cand, seed=0)
    assert summary.n_pairs == 4
    assert summary.median_difference == pytest.approx(1.0)  # diffs 1, 1, 1, 2
    assert summary.baseline_median == pytest.approx(12.0)
    assert summary.effect == 1.0
    assert summary.pvalue == pytest.approx(scipy_stats.wilcoxon([1, 1, 1, 2]).pvalue)


# -- pooled over problems ------------------------------------------------------------------------
def test_pooled_test_runs_over_one_median_difference_per_problem():
    rng = np.random.default_rng(3)
    base = [rng.normal(10, 1, n) for n in (5, 8, 3, 6, 7, 4)]
    shifts = [0.5, 1.0, -0.2, 0.8, 1.5, 0.3]
    cand = [b + s + rng.normal(0, 0.1, b.size) for b, s in zip(base, shifts, strict=True)]
    outcome = pooled_over_problems(base, cand, seed=1)
    medians = [np.median(c - b) for b, c in zip(base, cand, strict=True)]
    assert outcome.n_problems == 6 and outcome.n_pairs == 5 + 8 + 3 + 6 + 7 + 4
    assert outcome.difference == pytest.approx(np.median(medians))
    assert outcome.pvalue == pytest.approx(scipy_stats.wilcoxon(medians).pvalue)
    assert outcome.effect == pytest.approx(rank_biserial(medians))
    assert outcome.ci_low <= outcome.difference <= outcome.ci_high


def test_more_copies_of_the_same_pairs_do_not_shrink_the_pooled_p():
    """Seven problems, each pair repeated 1, 3 or 30 times (a deterministic planner against
    another, counted once per seed): the pooled p is that of the seven differences."""
    diffs = [1.0, 2.0, 0.5, 3.0, 1.5, 0.7, 2.2]
    p = {}
    for copies in (1, 3, 30):
        base = [np.zeros(copies) for _ in diffs]
        cand = [np.full(copies, d) for d in diffs]
        p[copies] = pooled_over_problems(base, cand).pvalue
    assert p[1] == p[3] == p[30] == pytest.approx(2 / 2**7)
    assert wilcoxon_signed_rank(np.repeat(diffs, 30)).pvalue < 1e-30  # what per-pair pooling says


def test_pooled_success_is_the_mean_per_problem_rate_difference():
    base = [np.ones(20), np.ones(10), np.array([1.0, 0.0, 1.0, 1.0])]
    cand = [np.r_[np.zeros(5), np.ones(15)], np.ones(10), np.array([1.0, 1.0, 0.0, 0.0])]
    outcome = pooled_over_problems(base, cand, rate=True)
    # per problem: -5/20, 0, -1/4: each problem weighs the same, whatever its pair count
    assert outcome.difference == pytest.approx((-0.25 + 0.0 - 0.25) / 3)
    assert outcome.baseline == pytest.approx((1 + 1 + 0.75) / 3)


def test_hierarchical_bootstrap_is_seeded_and_degenerate_when_constant():
    rng = np.random.default_rng(0)
    groups = [rng.normal(0.0, 1.0, n) for n in (5, 3, 8, 4)]
    assert hierarchical_bootstrap_ci(groups, seed=4) == hierarchical_bootstrap_ci(groups, seed=4)
    assert hierarchical_bootstrap_ci(groups, seed=4) != hierarchical_bootstrap_ci(groups, seed=5)
    assert hierarchical_bootstrap_ci([np.full(4, 2.0), np.full(9, 2.0)]) == (2.0, 2.0, 2.0)
    assert all(math.isnan(v) for v in hierarchical_bootstrap_ci([np.array([math.nan])]))


def test_hierarchical_interval_covers_where_the_pair_level_one_does_not():
    """Problems differ (between-problem sd 1) and each has 5 seeds (within sd 1); the true pooled
    median difference is 0. Resampling problems, then seeds, covers 0 about as often as it
    should; resampling all pairs as if independent is too narrow and misses it far more."""
    rng = np.random.default_rng(11)
    hierarchical = pairwise = 0
    sims = 200
    for k in range(sims):
        groups = [effect + rng.normal(0.0, 1.0, 5) for effect in rng.normal(0.0, 1.0, 20)]
        _, low, high = hierarchical_bootstrap_ci(groups, n_resamples=400, seed=k)
        hierarchical += low <= 0.0 <= high
        _, low, high = median_difference_ci(np.concatenate(groups), n_resamples=400, seed=k)
        pairwise += low <= 0.0 <= high
    assert hierarchical / sims >= 0.9
    assert pairwise / sims <= 0.85


@pytest.mark.parametrize("n", [1, 2, 10, 1023, 1024, 1680, 100_000])
def test_smallest_p_is_two_over_two_to_the_n_at_any_n(n):
    """The floor of an exact sign test over n units: 2 / 2^n, also past 1,023 units (the
    MovingAI-scale suite's 1,680 problems), where 2.0**n overflows."""
    assert smallest_p(n) == min(1.0, float(Fraction(2, 2**n)))  # exact, rounded once
    assert 0.0 <= smallest_p(n) <= 1.0
