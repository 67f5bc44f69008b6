"""A plugin colony of standing "standard" (tests/test_report_strongest.py): MAX-MIN Ant System
that steps back, under a name and class of its own, loaded as `standard_colony:SteppingMaxMin`
with this folder on sys.path."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from antbench.planners.aco.configs import MaxMinACO


@dataclass(frozen=True)
class SteppingMaxMin(MaxMinACO):
    """MAX-MIN Ant System whose ants step back at a dead end instead of dying."""

    name: ClassVar[str] = "test-stepping-max-min"
    family: ClassVar[str] = "ant colony"
    standing: ClassVar[str] = "standard"

    dead_end: str = "backtrack"
