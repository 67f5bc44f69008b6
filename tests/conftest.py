"""Shared fixtures. ../shared exists on CI and the developers' machines, not in a user's clone."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# Tests read suites without the map cache (benchmarks/map_cache.py): a test's own generator or a
# patched one must run, and nothing is left in the user's cache folder. tests/test_map_cache.py
# gives the cache a folder of its own. Subprocesses (`antbench run`) inherit this.
os.environ["ANTBENCH_CACHE_DIR"] = "off"


def shared_dir() -> Path | None:
    """The ../shared folder beside the repository (or $ANTBENCH_SHARED), if present."""
    candidate = Path(os.environ.get("ANTBENCH_SHARED", REPO.parent / "shared"))
    return candidate if (candidate / "maps").is_dir() else None


@pytest.fixture(scope="session")
def shared() -> Path:
    """Path to ../shared; skips the test with the reason when it is absent."""
    found = shared_dir()
    if found is None:
        pytest.skip("../shared (MovingAI and literature maps) is not beside this clone")
    return found
