"""How values are written into a results store: canonical JSON, timestamps and capped texts.

One rule for each, so that a trial key, a stored declaration, a row's time and its texts read the
same wherever they were made (the harness's worker, the store's writer, an export).
"""

from __future__ import annotations

import json
from datetime import UTC, datetime
from typing import Any


def canonical_json(value: Any) -> str:
    """JSON with sorted keys and no spaces: the same value always gives the same text."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False, default=str)


def now_iso() -> str:
    """The current UTC time, ISO 8601 to the millisecond (every stored timestamp)."""
    return datetime.now(UTC).isoformat(timespec="milliseconds")


# A planner's message (and a failed trial's error text) keeps at most this many characters: a
# message of hundreds of megabytes would fill the store and every export, or overflow the pipe
# from the worker (it then read as garbage). The cut is said at the end of the text.
MAX_MESSAGE_CHARS = 20_000


def capped(text: str) -> str:
    """`text`, or its first MAX_MESSAGE_CHARS characters and a line saying it was cut."""
    if len(text) <= MAX_MESSAGE_CHARS:
        return text
    return (
        text[:MAX_MESSAGE_CHARS] + f"\n[cut by the harness: {len(text):,} characters, of which "
        f"the first {MAX_MESSAGE_CHARS:,} are kept]"
    )
