"""dask.distributed: the same trials and the same isolation on a real LocalCluster (2 processes)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import (
    OPEN_MAP,
    WALL_MAP,
    flat,
    parse_trusted,
    plugin_env,
    rows,
    use_plugins,
    write_suite,
)

from antbench.benchmarks.distributed import local_cluster, run_dask
from antbench.benchmarks.pool import run_local

use_plugins()  # before the cluster starts: its worker processes inherit PYTHONPATH
BODY = (
    "seeds = 2\ntimeout = 2\n"
    + WALL_MAP
    + OPEN_MAP
    + "".join(
        f'[[planners]]\nplanner = "misbehaving:{cls}"\nlabel = "{label}"\n'
        for cls, label in [
            ("SeededGood", "good"),
            ("Raiser", "raiser"),
            ("Hanger", "hanger"),
            ("Suicide", "suicide"),
            ("WallWalker", "walker"),
        ]
    )
)
SAME = ("trial_key", "status", "success", "valid", "length", "path", "turns", "gap")


@pytest.fixture(scope="module")
def cluster():
    cluster = local_cluster(2)
    yield cluster
    cluster.close()


def test_dask_rows_match_local_rows_and_failures_are_isolated(cluster):
    suite = parse_trusted('name = "d"\n' + BODY)
    on_dask: list[dict] = []
    run_dask(suite.trials(), on_dask.append, address=cluster.scheduler_address)
    local: list[dict] = []
    run_local(suite.trials(), local.append, workers=2)
    assert len(on_dask) == len(suite.trials()) == 20
    pick = lambda rs: sorted(tuple(flat(r).get(k) for k in SAME) for r in rs)  # noqa: E731
    assert pick(on_dask) == pick(local)
    status = {r["planner_label"]: r["status"] for r in on_dask}
    assert status == {
        "good": "solved",
        "raiser": "error",
        "hanger": "timeout",
        "suicide": "crashed",
        "walker": "solved",
    }
    # the dask workers survived every failure: both still serve the cluster
    assert len(cluster.scheduler_info["workers"]) == 2


def test_run_cli_with_dask_address(cluster, tmp_path):
    suite = write_suite(
        tmp_path, BODY.replace("timeout = 2", "timeout = 2\nseeds = 1").replace("seeds = 2\n", "")
    )
    db = tmp_path / "r.db"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "antbench.benchmarks.cli",
            "run",
            "--allow-module-targets",
            str(suite),
            "-o",
            str(db),
            "--dask",
            cluster.scheduler_address,
        ],
        env=plugin_env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    stored = rows(db)
    assert len(stored) == 10
    assert rows(db, "SELECT backend FROM suite_runs")[0]["backend"] == "dask"
    assert {r["status"] for r in stored} == {"solved", "error", "timeout", "crashed"}


def test_run_cli_dask_local(tmp_path):
    suite = write_suite(
        tmp_path,
        "seeds = 3\n"
        + OPEN_MAP
        + '[[planners]]\nplanner = "misbehaving:SeededGood"\nlabel = "good"\n',
    )
    db = tmp_path / "r.db"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "antbench.benchmarks.cli",
            "run",
            "--allow-module-targets",
            str(suite),
            "-o",
            str(db),
            "--dask-local",
            "--workers",
            "2",
        ],
        env=plugin_env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    stored = rows(db)
    assert len(stored) == 3 and all(r["success"] == 1 for r in stored)
    assert rows(db, "SELECT backend FROM suite_runs")[0]["backend"] == "dask-local"
