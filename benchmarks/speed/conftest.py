"""Fixtures of the speed suite (pytest-benchmark; run `pytest benchmarks/speed`, not collected by
plain `pytest`). Data under ../shared exists on CI and the developers' machines, not in a clone."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def shared() -> Path:
    """Path to ../shared (or $ANTBENCH_SHARED); skips the benchmark with the reason when absent."""
    candidate = Path(os.environ.get("ANTBENCH_SHARED", REPO.parent / "shared"))
    if not (candidate / "maps").is_dir():
        pytest.skip("../shared (MovingAI and literature maps) is not beside this clone")
    return candidate
