"""The workers' fork server started before the suite is read (`antbench run`), and ended when the
run never begins: bad input leaves no process behind preloading for nobody."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

PROBE = """
import sys
from multiprocessing import forkserver
from antbench.benchmarks.cli import main
try:
    status = main(sys.argv[1:])
except SystemExit as stop:
    status = stop.code
print(status, forkserver._forkserver._forkserver_pid)
"""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.skipif(sys.platform == "win32", reason="no fork server on Windows")
def test_start_early_runs_the_server_and_stop_ends_it():
    from multiprocessing import forkserver

    from antbench.benchmarks import fork_server

    assert fork_server.start_early()
    pid = forkserver._forkserver._forkserver_pid
    assert pid is not None and _alive(pid)
    fork_server.stop()
    assert forkserver._forkserver._forkserver_pid is None
    assert not _alive(pid)


def test_a_bad_suite_leaves_no_fork_server(tmp_path):
    suite = tmp_path / "bad.toml"
    suite.write_text('name = "bad"\n[[maps]]\npreset = "nope"\n[[planners]]\nplanner = "astar"\n')
    done = subprocess.run(
        [sys.executable, "-c", PROBE, "run", str(suite), "-o", str(tmp_path / "r.db")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["2", "None"]  # exit status 2, and no server left running
    assert "maps[0].preset = 'nope'" in done.stderr
    assert "Traceback" not in done.stderr
