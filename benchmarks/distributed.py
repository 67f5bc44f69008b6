"""Run the same trials on a dask.distributed cluster, with the same isolation as locally.

Each dask task hands its trial to an `IsolatedRunner` (one per dask worker thread): the trial runs
in a child process of the dask worker with its timeout and memory limit, so a planner that hangs,
crashes or eats memory costs one recorded row and a new child, never the dask worker. Rows stream
back to the parent as they finish and the parent's single writer stores them.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import threading
from collections.abc import Callable, Iterable
from typing import Any

from antbench.benchmarks.errors import HarnessError
from antbench.benchmarks.trials import Trial

_local = threading.local()

INSTALL_HINT = "pip install 'antbench[distributed]'"


def require_dask() -> None:
    """Fail with one line naming the extra to install when dask.distributed is missing."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError as error:
        raise HarnessError(
            f"--dask and --dask-local need dask.distributed ({error}); install it with "
            f"{INSTALL_HINT}"
        ) from None


def run_isolated(trial: Trial) -> dict[str, Any]:
    """The dask task: run one trial in this worker thread's isolated child process."""
    from antbench.benchmarks.pool import IsolatedRunner

    runner = getattr(_local, "runner", None)
    if runner is None:
        # dask runs workers as daemonic processes by default; multiprocessing refuses children of
        # a daemon. Our children are daemons themselves and exit when their pipe closes.
        current = multiprocessing.current_process()
        if current._config.get("daemon"):  # type: ignore[attr-defined]
            current._config["daemon"] = False  # type: ignore[attr-defined]
        runner = _local.runner = IsolatedRunner()
    return runner.run(trial)


def _fields(trial: Trial) -> dict[str, Any]:
    """A trial without its map (the map travels once per worker, scattered), its planner sealed:
    the dask worker never imports a planner's module, only the isolated child that runs it."""
    from antbench.benchmarks.pool import sealed

    trial = sealed(trial)
    return {
        f.name: getattr(trial, f.name)
        for f in dataclasses.fields(trial)
        if f.init and f.name != "map"
    }


def run_isolated_on(fields: dict[str, Any], grid: Any) -> dict[str, Any]:
    """The dask task: rebuild the trial around its (scattered) map and run it isolated."""
    return run_isolated(Trial(map=grid, **fields))


def local_cluster(workers: int) -> Any:
    """A LocalCluster of `workers` single-threaded worker processes."""
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set({"distributed.worker.daemon": False}):
        return LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )


def run_dask(
    trials: Iterable[Trial],
    on_row: Callable[[dict[str, Any]], None],
    *,
    address: str | None = None,
    local_workers: int | None = None,
) -> None:
    """Submit every trial to the cluster at `address` (or a new local one with `local_workers`)
    and hand each finished row to `on_row`, in this thread, as it arrives."""
    require_dask()
    from dask.distributed import Client, as_completed

    items = list(trials)
    cluster = None
    try:
        if address is None:
            cluster = local_cluster(local_workers or 2)
            client = Client(cluster)
        else:
            try:
                client = Client(address, timeout=30)
            except (OSError, TimeoutError) as error:
                raise HarnessError(
                    f"cannot reach the dask scheduler at {address}: {error}"
                ) from None
    except BaseException:
        if cluster is not None:
            cluster.close()
        raise
    futures = []
    try:
        if items:
            # each distinct map is sent to the cluster once, not once per trial (a 512x512 map is
            # 256 KB; a MovingAI suite has thousands of trials per map)
            grids: dict[str, Any] = {}
            for trial in items:
                if trial.map_key not in grids:
                    grids[trial.map_key] = client.scatter(trial.map, hash=False)
            futures = client.map(
                run_isolated_on,
                [_fields(t) for t in items],
                [grids[t.map_key] for t in items],
                key=[f"antbench-{t.key}" for t in items],
                pure=False,
                retries=0,
            )
        by_key = {f"antbench-{t.key}": t for t in items}
        for future in as_completed(futures):
            try:
                row = future.result()
            except Exception as error:  # the dask worker itself died (KilledWorker) or similar
                from antbench.benchmarks.execute import CRASHED, failure_row

                row = failure_row(by_key[future.key], CRASHED, f"dask task failed: {error!r}")
            on_row(row)
            future.release()
    finally:
        if futures:
            client.cancel(futures)
        client.close()
        if cluster is not None:
            cluster.close()
