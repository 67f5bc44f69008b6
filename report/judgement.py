"""What one metric's tests say about one pair: pooled over problems if that test can decide at
all, map by map always (docs/statistics.md, "Too few units").

The summary's sentences and the paper's claims both read a comparison through `judge`, so that a
sentence never says more than its tests can: a pooled test over n problems cannot fall below
p = 2 / 2^n, and when that is not below alpha its verdict is "too few problems to test" and the
maps' own tests are what is reported. A judgement knows nothing of who the two labels are, so a
claim can be judged for any pair (a planner against its reference, or a mechanism switched off).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from antbench.report.compare import ALL_MAPS, Row
from antbench.report.stats import smallest_p

BETTER = "better"
WORSE = "worse"
NO_DIFFERENCE = "no detectable difference"
TOO_FEW = "too few problems to test"
NOT_TESTED = "not tested"
DIRECTIONS = (BETTER, WORSE, NO_DIFFERENCE, TOO_FEW, NOT_TESTED)
# how a sentence says NO_DIFFERENCE when the test is significant but the difference (a median,
# often 0 when most problems tie) is within the metric's threshold: "no detectable difference"
# beside "Holm p < 0.001" would contradict its own numbers
MEDIAN_ONLY = "no difference at the median"
SHIFT_NOTE = "the test finds a shift, the median difference is within the metric's threshold"


@dataclass(frozen=True)
class Judgement:
    """One metric of one comparison: the deciding test, its unit count and floor, the maps."""

    metric: str
    alpha: float
    test: Row | None  # the pooled row; the only map's row when the comparison has one map
    units: int  # what the test's n counts: problems (pooled) or pairs (one map)
    unit: str  # "problems" or "pairs"
    maps: tuple[Row, ...]  # every map's own test

    @property
    def floor(self) -> float:
        """The smallest p the deciding test can reach with its units."""
        return smallest_p(self.units)

    @property
    def testable(self) -> bool:
        return self.test is not None and self.units > 0 and self.floor < self.alpha

    @property
    def pooled(self) -> bool:
        return self.test is not None and self.test.map == ALL_MAPS

    @property
    def better_maps(self) -> tuple[Row, ...]:
        return tuple(r for r in self.maps if r.better)

    @property
    def worse_maps(self) -> tuple[Row, ...]:
        return tuple(r for r in self.maps if r.worse)

    @property
    def tested_maps(self) -> tuple[Row, ...]:
        return tuple(r for r in self.maps if r.n_pairs)

    @property
    def direction(self) -> str:
        """better, worse, no detectable difference, too few problems to test, not tested."""
        if self.test is None or self.test.n_pairs == 0:
            return NOT_TESTED
        if not self.testable:
            return TOO_FEW
        return WORSE if self.test.worse else BETTER if self.test.better else NO_DIFFERENCE

    @property
    def shift_only(self) -> bool:
        """No difference counted, yet the deciding test is significant (see MEDIAN_ONLY)."""
        test = self.test
        return self.direction == NO_DIFFERENCE and test is not None and test.p_holm < self.alpha

    @property
    def direction_text(self) -> str:
        """The direction as a sentence says it."""
        return MEDIAN_ONLY if self.shift_only else self.direction


def judge(rows: Sequence[Row], metric: str, alpha: float) -> Judgement:
    """The judgement of `metric` from a comparison's rows (its maps and the pooled row)."""
    chosen = [r for r in rows if r.metric == metric]
    maps = tuple(r for r in chosen if r.map != ALL_MAPS)
    pooled = next((r for r in chosen if r.map == ALL_MAPS), None)
    if pooled is not None:
        return Judgement(metric, alpha, pooled, pooled.n_problems, "problems", maps)
    if len(maps) == 1:
        return Judgement(metric, alpha, maps[0], maps[0].n_pairs, "pairs", maps)
    return Judgement(metric, alpha, None, 0, "problems", maps)
