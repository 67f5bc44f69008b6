"""Ctrl-C and SIGTERM during a local run, taken where the run can stop cleanly.

Python raises KeyboardInterrupt (and `antbench run`'s SIGTERM handler its twin) at whatever
bytecode the main thread is at: between a lock's acquire and the `with` block that would release
it (a `queue.Queue` mutex the shutdown then waits on for ever), in the middle of storing a row
(stored but not counted). So while a local run is in progress the first signal is only noted,
and the run's loop raises it at its next look (`check`, a few times a second); the run then
shuts down within `SHUTDOWN_S` of its own. A second signal while it shuts down ends its waiting
for the workers at once (they were sent SIGKILL already; the finished rows are still stored and
the run recorded); a third calls the previous handler at once, wherever the run is. Only
handlers that raise (Python callables: the default SIGINT handler, `antbench run`'s SIGTERM) are
deferred; an ignored or default-action signal keeps its disposition. This module imports only
the standard library.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator
from typing import Any

SHUTDOWN_S = 5.0  # after an interrupt: the harness's bound on ending and reaping every worker
_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupts:
    """The signals noted during a run, and the events its shutdown waits on."""

    def __init__(self) -> None:
        self._previous: dict[int, Callable[[int, Any], Any]] = {}
        self.taken: list[int] = []  # the signals received, in order
        self.raised = False
        self.hurry = threading.Event()  # a second signal: stop waiting for workers

    def _on_signal(self, signum: int, frame: Any) -> None:
        self.taken.append(signum)
        if len(self.taken) == 2:
            self.hurry.set()
        elif len(self.taken) > 2:
            self._raise(signum, frame)

    def _raise(self, signum: int, frame: Any = None) -> None:
        self.raised = True
        self._previous[signum](signum, frame)
        raise KeyboardInterrupt  # the previous handler returned: a signal is still a stop

    def check(self) -> None:
        """Raise the first signal received (as its previous handler does), if there was one."""
        if self.taken and not self.raised:
            self._raise(self.taken[0])


_active: Interrupts | None = None


@contextlib.contextmanager
def deferred() -> Iterator[Interrupts]:
    """Defer SIGINT and SIGTERM (see the module's docstring) until `check`; inside an active
    deferral, or off the main thread (where no handler can be set), the one in force (or an
    inert one) is used. A signal still pending when the block ends without an error is raised
    then."""
    global _active
    if _active is not None:
        yield _active
        return
    interrupts = Interrupts()
    if threading.current_thread() is not threading.main_thread():
        yield interrupts
        return
    for signum in _SIGNALS:
        handler = signal.getsignal(signum)
        if callable(handler):
            interrupts._previous[signum] = handler
            signal.signal(signum, interrupts._on_signal)
    _active = interrupts
    try:
        yield interrupts
    finally:
        _active = None
        for signum, handler in interrupts._previous.items():
            with contextlib.suppress(ValueError, TypeError):
                signal.signal(signum, handler)
    interrupts.check()
