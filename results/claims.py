"""The paper's claims as a suite and a report name them: each claim's key, its metric and the map
families that test it by default.

Zhang, Chen and Liu claim that their modified colony, against the classic one, finds shorter
paths, with fewer turns, escapes concave traps, and converges faster. Which maps test a claim is
decided before any result is read: by map family, the defaults below or the suite's
`[report] claims` table (`claim key = [families]`, docs/suites.md), never by where a planner
failed. Declared here, under the store's contract, because both the suite reader (which checks a
suite's `[report] claims`) and the report (which judges the claims) read them.
"""

from __future__ import annotations

from dataclasses import dataclass

EVERY_FAMILY = "*"  # a claim tested on every map of the suite


@dataclass(frozen=True)
class ClaimSpec:
    """One claim of the paper: its key (in a suite's `[report] claims`), its name and statement,
    the metric that tests it and the map families that test it unless the suite says otherwise."""

    key: str
    name: str
    statement: str
    metric: str
    families: tuple[str, ...] = (EVERY_FAMILY,)


CLAIMS: tuple[ClaimSpec, ...] = (
    ClaimSpec(
        "shorter-paths", "shorter paths", "the modified colony finds shorter paths", "length"
    ),
    ClaimSpec("fewer-turns", "fewer turns", "its paths turn fewer times", "turns"),
    ClaimSpec(
        "trap-escape",
        "escape from concave traps",
        "it escapes concave traps that catch the classic colony",
        "success",
        ("trap",),
    ),
    ClaimSpec(
        "faster-convergence",
        "faster convergence",
        "it converges to its best path in fewer iterations",
        "iter_best",
    ),
)
CLAIM_KEYS = tuple(claim.key for claim in CLAIMS)
