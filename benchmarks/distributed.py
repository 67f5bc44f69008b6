"""Run the same trials on a dask.distributed cluster, with the same isolation as locally.

Each dask task hands its trial to an `IsolatedRunner` (one per dask worker thread): the trial runs
in a child process of the dask worker with its timeout and memory limit, so a planner that hangs,
crashes or eats memory costs one recorded row and a new child, never the dask worker. Rows stream
back to the parent as they finish and the parent's single writer stores them.

What the cluster may lose costs no trial (docs/running.md, "What survives what"): each map is a
small task of its own whose packed cells the scheduler holds, so a dead worker's maps are computed
again elsewhere, and its running trials are rescheduled by dask. A lost scheduler stops the run
(`SchedulerLost`): the rows stored so far are kept and `--resume` runs the rest.
"""

from __future__ import annotations

import contextlib
import dataclasses
import multiprocessing
import threading
import warnings
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any

from antbench.benchmarks.errors import HarnessError, SchedulerLost
from antbench.benchmarks.trials import Trial
from antbench.results.schema import INFRASTRUCTURE_CRASH

if TYPE_CHECKING:
    from antbench.maps.grid import GridMap, MotionModel

_local = threading.local()

INSTALL_HINT = "pip install 'antbench[distributed]'"
# a task that raised (not a trial's fault: the runner catches those) is run again this many times
# before its trial is stored as crashed by the infrastructure
TASK_RETRIES = 2
# the reason dask gives every future when the client loses its scheduler
CONNECTION_LOST = "scheduler-connection-lost"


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
    """A trial without its map (the map is a task of its own, see `map_task`), its planner sealed:
    the dask worker never imports a planner's module, only the isolated child that runs it."""
    from antbench.benchmarks.pool import sealed

    trial = sealed(trial)
    return {
        f.name: getattr(trial, f.name)
        for f in dataclasses.fields(trial)
        if f.init and f.name != "map"
    }


def run_isolated_on(fields: dict[str, Any], grid: Any) -> dict[str, Any]:
    """The dask task: rebuild the trial around its map (a dependency) and run it isolated."""
    return run_isolated(Trial(map=grid, **fields))


def unpack_map(packed: bytes, shape: tuple[int, int], motion: MotionModel, name: str) -> GridMap:
    """The dask task that makes a map on a worker from its packed cells (see `map_task`)."""
    import numpy as np

    from antbench.maps.grid import GridMap

    count = shape[0] * shape[1]
    cells = np.unpackbits(np.frombuffer(packed, dtype=np.uint8), count=count).astype(bool)
    return GridMap(cells.reshape(shape), name=name, motion=motion)


def map_task(grid: GridMap) -> tuple[Any, ...]:
    """The arguments of `unpack_map` for `grid`: its cells packed 8 to a byte (32 KB for
    512x512). The scheduler keeps them with the task, so when the workers that hold a map die,
    dask computes it again on another worker; a scattered map would be lost with them, and every
    trial waiting for it cancelled."""
    import numpy as np

    packed = np.packbits(grid.blocked.ravel()).tobytes()
    return packed, grid.shape, grid.motion, grid.name


def infrastructure_row(trial: Trial, error: BaseException) -> dict[str, Any]:
    """The `crashed` row of a trial the cluster could not run (its task failed, not its planner:
    e.g. dask's KilledWorker after several workers died under it). `--resume` runs it again."""
    from antbench.benchmarks.execute import CRASHED, failure_row

    return failure_row(trial, CRASHED, f"{INFRASTRUCTURE_CRASH}{error!r}")


def scheduler_lost(client: Any, error: BaseException) -> bool:
    """Whether a failed future means the client lost its scheduler (not that its task failed)."""
    return getattr(error, "reason", None) == CONNECTION_LOST or client.status != "running"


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
    on_workers: Callable[[int], None] | None = None,
) -> None:
    """Submit every trial to the cluster at `address` (or a new local one with `local_workers`)
    and hand each finished row to `on_row`, in this thread, as it arrives; `on_workers` hears
    how many trials the cluster runs at once (its threads) when it is reached. Raises
    SchedulerLost when the scheduler goes away mid-run (the rows handed over until then are the
    run's)."""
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
    where = address or client.scheduler.address
    if on_workers is not None:
        on_workers(sum(client.nthreads().values()))
    futures = []
    lost = False
    try:
        if items:
            # each distinct map is one task, sent once (not once per trial: a MovingAI suite has
            # thousands of trials per map) and computed again elsewhere if its workers die
            grids: dict[str, Any] = {}
            for trial in items:
                if trial.map_key not in grids:
                    grids[trial.map_key] = client.submit(
                        unpack_map, *map_task(trial.map), key=f"antbench-map-{trial.map_key}"
                    )
            with warnings.catch_warnings():
                # the graph is the trials' own fields (about 1.5 KB each, 15 MB for the
                # 10,080 trials of movingai-scale), which every task needs: dask's advice past
                # 10 MB, to load the data inside the tasks, does not apply
                warnings.filterwarnings("ignore", "Sending large graph", UserWarning)
                futures = client.map(
                    run_isolated_on,
                    [_fields(t) for t in items],
                    [grids[t.map_key] for t in items],
                    key=[f"antbench-{t.key}" for t in items],
                    pure=False,
                    retries=TASK_RETRIES,
                )
            del grids  # the trials hold their maps; a map is released with its last trial
        by_key = {f"antbench-{t.key}": t for t in items}
        for future in as_completed(futures):
            try:
                row = future.result()
            except Exception as error:  # the task failed, or the cluster lost it
                if scheduler_lost(client, error):
                    lost = True
                    raise SchedulerLost(where) from None
                row = infrastructure_row(by_key[future.key], error)
            on_row(row)
            future.release()
    finally:
        if lost:  # nothing to cancel on a scheduler that is gone; do not wait for it
            with contextlib.suppress(Exception):
                client.close(timeout=5)
        else:
            if futures:
                client.cancel(futures)
            client.close()
        if cluster is not None:
            cluster.close()
