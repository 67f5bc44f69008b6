"""What this machine can give a search over a map, and the one-line refusal when it cannot.

The exact optima (`antbench.maps.shortest`, `antbench.maps.anyangle`) and the generators know how
many bytes per cell they take; `require` compares that with the memory available now (the
kernel's `MemAvailable`, and the process's address-space limit when one is set) before anything
is allocated, so a map too large for the machine is one clear error naming its size, not a
MemoryError or the kernel's out-of-memory killer minutes later.
"""

from __future__ import annotations

import contextlib
import os
import resource
from collections.abc import Iterator

from antbench.maps.errors import MapError


def _meminfo(field: str) -> int | None:
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _address_space_left() -> int | None:
    """What the address-space limit (RLIMIT_AS) leaves this process, or None without one."""
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return None
    used = 0
    try:
        with open("/proc/self/status") as handle:
            for line in handle:
                if line.startswith("VmSize:"):
                    used = int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return max(0, soft - used)


# what `available_bytes` said when the innermost `read_once` began (empty outside one)
_held: list[int | None] = []


@contextlib.contextmanager
def read_once() -> Iterator[None]:
    """Within it, `available_bytes` asks the system once: reading a suite asks it four times a
    map (about 14% of reading a suite of small maps), and the maps it makes are small beside it."""
    _held.append(_measured())
    try:
        yield
    finally:
        _held.pop()


def available_bytes() -> int | None:
    """Memory a new allocation can have now (inside `read_once`: when it began), or None when the
    system does not say."""
    return _held[-1] if _held else _measured()


def _measured() -> int | None:
    found = [_meminfo("MemAvailable"), _address_space_left()]
    if found[0] is None:
        try:
            found[0] = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError):
            found[0] = None
    known = [value for value in found if value is not None]
    return min(known) if known else None


def shown(size: float) -> str:
    """Bytes as people read them: 6.7 GB, 310 MB, 12 kB."""
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if size >= scale:
            digits = ".2g" if size < 10 * scale else ".0f"
            return f"{size / scale:{digits}} {unit}"
    return f"{size:.0f} B"


def require(what: str, need: float, hint: str = "use a smaller map") -> None:
    """Raise MapError naming `what` and its size when `need` bytes exceed what is available."""
    available = available_bytes()
    if available is not None and need > available:
        raise MapError(
            f"{what} needs about {shown(need)} of memory, more than this machine has available "
            f"now ({shown(available)}); {hint}"
        )
