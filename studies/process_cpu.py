"""Run one command and say the CPU time of it and of every process it started, even those whose
parent died first (the MovingAI-scale run's cost, docs/running.md).

    python -m studies.process_cpu --out worker-a.json -- dask worker tcp://HOST:8786 --nworkers 3

A process's CPU time reaches its parent only when the parent reaps it; a trial process orphaned by
a killed dask worker would be reaped by init and its time lost. This process makes itself the
child subreaper (Linux `PR_SET_CHILD_SUBREAPER`), so orphans below it are re-parented to it, and
it reaps every one until none is left; `os.times()` then holds them all. SIGINT and SIGTERM are
passed on to the command, which gets SIGINT's default action even when this process was
started with it ignored. Writes wall, user and system seconds (and the exit status) as JSON.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

PR_SET_CHILD_SUBREAPER = 36


def become_subreaper() -> None:
    """Orphaned descendants are re-parented to this process instead of init."""
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_CHILD_SUBREAPER) failed")


def run(command: list[str]) -> dict[str, float | int]:
    """Run `command`, reap it and every orphan below it, and return the CPU they used."""
    become_subreaper()
    started: list[subprocess.Popen] = []
    # Installed before the command starts: a caught signal is reset to its default in the
    # child at exec, so the command gets Ctrl-C even when this runs as a background job (whose
    # shell started it with SIGINT ignored, which the child would otherwise inherit).
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, _frame: [c.send_signal(signum) for c in started])
    start = time.perf_counter()
    child = subprocess.Popen(command)
    started.append(child)
    status = None
    while True:
        try:
            pid, wait_status = os.wait()
        except ChildProcessError:
            break  # nothing left to reap
        except InterruptedError:
            continue
        if pid == child.pid:
            status = os.waitstatus_to_exitcode(wait_status)
    times = os.times()
    return {
        "wall_s": time.perf_counter() - start,
        "user_s": times.children_user,
        "system_s": times.children_system,
        "exit": status if status is not None else -1,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="JSON file for the figures")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- then the command")
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("give the command after --")
    figures = run(command)
    args.out.write_text(json.dumps({"command": command, **figures}, indent=1) + "\n")
    sys.stderr.write(f"studies.process_cpu: {json.dumps(figures)}\n")
    return int(figures["exit"])


if __name__ == "__main__":
    raise SystemExit(main())
