"""Helpers for the harness tests: put the test planners on every worker's path, write suites."""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
from pathlib import Path
from typing import Any

PLUGINS = Path(__file__).resolve().parent
REPO = PLUGINS.parents[1]


def plugin_env() -> dict[str, str]:
    """Environment for subprocesses (CLI runs, dask workers) that must import `misbehaving`."""
    env = dict(os.environ)
    parts = [str(PLUGINS), env.get("PYTHONPATH", "")]
    env["PYTHONPATH"] = os.pathsep.join(p for p in parts if p)
    return env


# `antbench ...` as a child whose SIGINT is at its default whatever this process inherited: a
# background job of a non-interactive shell (`cmd &`, as CI runners and `nohup` start the tests)
# starts with SIGINT ignored, its children inherit that across exec, and a run that ignores
# SIGINT rightly stays running when sent one, as a terminal's Ctrl-C never reaches it. The
# wrapper resets SIGINT and execs the command in the same process (same pid).
INTERRUPTIBLE_ANTBENCH = [
    sys.executable,
    "-c",
    "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
    "os.execv(sys.executable, [sys.executable, '-m', 'antbench.benchmarks.cli', *sys.argv[1:]])",
]


def start_interruptible_run(suite: Path, db: Path, workers: int, stderr: Any) -> subprocess.Popen:
    """`antbench run` of a suite of test planners, to be interrupted by the test (its SIGINT at
    the default, see INTERRUPTIBLE_ANTBENCH); `stderr` as subprocess.Popen takes it."""
    command = [*INTERRUPTIBLE_ANTBENCH, "run", "--allow-module-targets", str(suite), "-o", str(db)]
    return subprocess.Popen(
        [*command, "--workers", str(workers)],
        env=plugin_env(),
        stderr=stderr,
        text=True,
    )


def use_plugins() -> None:
    """Make `misbehaving:...` importable here and in child processes started from here."""
    if str(PLUGINS) not in sys.path:
        sys.path.insert(0, str(PLUGINS))
    os.environ["PYTHONPATH"] = plugin_env()["PYTHONPATH"]


WALL_MAP = """
[[maps]]
grid = ["......", ".####.", "......"]
name = "wall"
start = [0, 0]
goal = [2, 5]
"""

OPEN_MAP = """
[[maps]]
grid = ["........", "........", "........", "........"]
name = "open"
start = [0, 0]
goal = [3, 7]
"""


def trusted():
    """Suite options for the test planners: they are `misbehaving:Class` targets, which a suite
    may name only with --allow-module-targets (docs/suites.md)."""
    from antbench.benchmarks.suite import ReadOptions

    return ReadOptions(allow_module_targets=True)


def parse_trusted(text: str, **kwargs):
    from antbench.benchmarks.suite import parse_suite

    return parse_suite(text, options=trusted(), **kwargs)


def load_trusted(path: Path):
    from antbench.benchmarks.suite import load_suite

    return load_suite(path, trusted())


def store_suite_run(path: Path, text: str, *, workers: int = 1) -> Path:
    """Run every trial of a trusted suite's TOML `text` locally into a new store at `path`, as
    one finished run."""
    from antbench.benchmarks.pool import run_local
    from antbench.results.store import ResultStore

    suite = parse_trusted(text)
    trials = suite.trials()
    env = {"antbench_version": "9.9", "host": "testhost", "cpu": "cpu x 2"}
    with ResultStore(path) as store:
        run_id = store.begin_run(
            suite, env, backend="local", workers=workers, planned=len(trials), skipped=0
        )
        run_local(trials, lambda row: store.add_trial(run_id, row), workers=workers)
        store.end_run(run_id, "finished")
    return path


def write_suite(folder: Path, body: str, name: str = "t") -> Path:
    path = folder / f"{name}.toml"
    path.write_text(f'name = "{name}"\n' + body)
    return path


def flat(row: dict) -> dict:
    """A worker's row with its metrics as top-level keys (as the store's trials_wide view has)."""
    return {k: v for k, v in row.items() if k != "metrics"} | dict(row.get("metrics") or {})


def rows(db: Path, query: str = "SELECT * FROM trials_wide ORDER BY trial_key") -> list[dict]:
    conn = sqlite3.connect(db)
    conn.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in conn.execute(query)]
    finally:
        conn.close()
