"""The progress bar: done, failed and remaining trials with an ETA; silent off a terminal."""

from __future__ import annotations

import sys
from typing import Any, TextIO

from tqdm import tqdm

# statuses that count as "failed" on the bar (the planner or the harness could not finish)
FAILED = frozenset({"failed", "error", "timeout", "crashed", "memory"})


class Progress:
    """Counts finished rows; draws a tqdm bar on stderr only when stderr is a terminal."""

    def __init__(self, total: int, *, stream: TextIO | None = None, enabled: bool | None = None):
        stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = bool(getattr(stream, "isatty", lambda: False)())
        self.total = total
        self.done = 0
        self.failed = 0
        self.invalid = 0
        self._bar = tqdm(
            total=total,
            file=stream,
            disable=not enabled,
            unit="trial",
            dynamic_ncols=True,
            smoothing=0.1,
        )

    def update(self, row: dict[str, Any]) -> None:
        self.done += 1
        if row.get("status") in FAILED:
            self.failed += 1
        if row.get("valid") == 0:
            self.invalid += 1
        self._bar.set_postfix_str(
            f"done={self.done} failed={self.failed} invalid={self.invalid} "
            f"left={self.total - self.done}",
            refresh=False,
        )
        self._bar.update(1)

    def close(self) -> None:
        self._bar.close()
