"""A per-process LRU cache bounded by entry count and by bytes, for what planners derive from a map.

Planners key it on the map's content hash (`GridMap.key`), never on object identity: the harness
hands every trial a fresh read-only copy of the map, so two trials on one map share an entry while
two maps with equal cells share one too. The caller says how many bytes a value holds (numpy's
`nbytes`, or an estimate for a networkx graph); an entry larger than the whole byte bound is built
and returned but not kept. Values must be immutable or read-only: every caller gets the same one.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import Generic, TypeVar

V = TypeVar("V")


@dataclass(frozen=True)
class CacheInfo:
    """What a cache holds now and how it has been used (for tests and the speed suite)."""

    entries: int
    bytes: int
    hits: int
    misses: int


class BoundedCache(Generic[V]):
    """Least recently used entries are dropped first once either bound is passed; thread-safe."""

    def __init__(self, max_entries: int, max_bytes: int) -> None:
        if max_entries < 1 or max_bytes < 1:
            raise ValueError(f"bounds must be >= 1, got {max_entries} entries, {max_bytes} bytes")
        self.max_entries = max_entries
        self.max_bytes = max_bytes
        self._entries: OrderedDict[Hashable, tuple[V, int]] = OrderedDict()
        self._bytes = 0
        self._hits = 0
        self._misses = 0
        self._lock = threading.Lock()

    def get(self, key: Hashable) -> V | None:
        with self._lock:
            found = self._entries.get(key)
            if found is None:
                return None
            self._entries.move_to_end(key)
            self._hits += 1
            return found[0]

    def get_or_build(
        self, key: Hashable, build: Callable[[], V], size_of: Callable[[V], int]
    ) -> tuple[V, bool]:
        """(value, True when it came from the cache); `build` runs outside the lock."""
        value = self.get(key)
        if value is not None:
            return value, True
        value = build()
        self.put(key, value, size_of(value))
        return value, False

    def put(self, key: Hashable, value: V, size: int) -> None:
        with self._lock:
            self._misses += 1
            old = self._entries.pop(key, None)
            if old is not None:
                self._bytes -= old[1]
            if size > self.max_bytes:
                return  # larger than the whole bound: the caller uses it once
            self._entries[key] = (value, size)
            self._bytes += size
            while len(self._entries) > self.max_entries or self._bytes > self.max_bytes:
                _key, (_value, dropped) = self._entries.popitem(last=False)
                self._bytes -= dropped

    def held(self) -> list[Hashable]:
        """Keys held, least recently used first."""
        with self._lock:
            return list(self._entries)

    def __contains__(self, key: Hashable) -> bool:
        with self._lock:
            return key in self._entries

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()
            self._bytes = 0

    def info(self) -> CacheInfo:
        with self._lock:
            return CacheInfo(len(self._entries), self._bytes, self._hits, self._misses)
