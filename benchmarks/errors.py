"""Errors of the harness side. The CLI turns any `HarnessError` into one line on stderr, exit 2."""

from __future__ import annotations

from pathlib import Path
from typing import Any


class HarnessError(Exception):
    """Base of every harness error a user should see as one clear line."""


class SuiteError(HarnessError, ValueError):
    """A suite file is wrong: the message names the file, the key and the offending value."""

    def __init__(self, path: str | Path | None, key: str, value: Any, problem: str) -> None:
        self.path = str(path) if path is not None else "<suite>"
        self.key = key
        self.value = value
        self.problem = problem
        shown = repr(value)
        if len(shown) > 120:
            shown = shown[:117] + "..."
        super().__init__(f"{self.path}: {key} = {shown}: {problem}")


class StoreError(HarnessError):
    """A results file cannot be used as asked (another schema, rows present without --resume)."""
