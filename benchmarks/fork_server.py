"""The worker pool's fork server, which can be started before the parent reads the suite.

Workers fork from one clean, single-threaded server process (the parent has threads: the pool's
own, tqdm's, dask's) that has already imported `PRELOAD`: numpy, networkx, the compiled kernels
(`antbench.benchmarks.warm`, about half a second on two quiet cores). Starting the server is
cheap and its preload runs in its own process, so `antbench run` starts it first and reads the
suite (imports, optima) meanwhile, instead of paying the preload when the first worker starts.
This module imports only the standard library, so starting early costs the parent nothing.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.context
import os
import signal

PRELOAD = ["antbench.benchmarks.warm"]


def context() -> multiprocessing.context.BaseContext:
    """The forkserver context with `PRELOAD` set (spawn where the system has no fork)."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    forkserver = multiprocessing.get_context("forkserver")
    forkserver.set_forkserver_preload(PRELOAD)
    return forkserver


def start_early() -> bool:
    """Start the server now, its preload running beside the caller; False where there is none."""
    if context().get_start_method() != "forkserver":
        return False
    from multiprocessing import forkserver

    forkserver.ensure_running()
    return True


def stop() -> None:
    """End a server started early whose run never began (bad input), rather than leave it to
    finish a preload (or a first compile) nobody will use."""
    from multiprocessing import forkserver

    server = forkserver._forkserver
    pid = getattr(server, "_forkserver_pid", None)
    if pid is None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(OSError, ChildProcessError):
        server._stop()
