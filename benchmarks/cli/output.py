"""Keep a planner's own printing off antbench's stdout (`--json` must be one JSON object)."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def planner_output_to_stderr() -> Iterator[None]:
    """Everything a planner prints (Python or C code) goes to stderr, so that stdout carries
    antbench's own output only (`--json`: exactly one JSON object)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        sys.stdout.flush()
        _flush_c_stdio()  # C code's buffered output belongs before the switch back
        os.dup2(saved, 1)
        os.close(saved)


def _flush_c_stdio() -> None:
    with contextlib.suppress(Exception):
        import ctypes

        ctypes.CDLL(None).fflush(None)
