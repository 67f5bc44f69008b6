"""The studies (studies/) run from a checkout's root as the docs say, `python -m studies.NAME`."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPTS = (
    "aco_quality", "trap_difficulty", "ompl_range", "doc_facts", "parameter_tables", "aco_heldout",
)  # fmt: skip


@pytest.mark.parametrize("name", SCRIPTS)
def test_each_study_runs_from_the_checkout_root(name):
    done = subprocess.run(
        [sys.executable, "-m", f"studies.{name}", "--help"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"usage: python -m studies.{name}")


def test_the_docs_name_the_studies_as_they_run():
    """Every doc that names a study names it as `python -m studies.NAME` or `studies/NAME.py`,
    never by its old place in the installed package."""
    texts = {p: p.read_text() for p in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]}
    old = re.compile(r"antbench\.benchmarks\.(%s)|benchmarks/(%s)\.py" % (("|".join(SCRIPTS),) * 2))
    assert [str(p.relative_to(REPO)) for p, text in texts.items() if old.search(text)] == []
    named = {name for text in texts.values() for name in SCRIPTS if f"studies.{name}" in text}
    assert named == set(SCRIPTS)
