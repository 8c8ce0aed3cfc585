"""Sweeps on a Dask cluster: the grid is cut into chunks of point indices, each chunk is a
:func:`vibrobot.sweep` on a worker (``client.map``), and the rows come back in grid order,
the same table as the single-machine sweep.

On one machine::

    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        table = vibrobot.distributed.sweep(client, scenario, vary={...})

On a Slurm cluster, the same call with a ``dask_jobqueue.SLURMCluster`` (see the user guide, docs/src/clusters.md).
"""

from typing import Any, Iterable, List, Mapping, Optional

import numpy as np

from . import sweep as _sweep
from .results import Table


def _worker_threads() -> Optional[int]:
    """The thread count of the Dask worker this runs on (None outside a worker)."""
    try:
        from distributed import get_worker

        return int(get_worker().state.nthreads)
    except (ImportError, ValueError, AttributeError):
        return None


def _chunk(scenario: Any, vary: Mapping[str, np.ndarray], points: List[int], threads: Optional[int],
           options: Mapping[str, Any]) -> Table:
    # threads=None takes the worker's own thread count, not every core of its machine: a
    # worker's threads are what the cluster gave it (Slurm's cpus-per-task, nthreads=).
    return _sweep(scenario, vary, threads if threads is not None else _worker_threads(), points=points, **options)


def chunks(points: int, n: int) -> List[List[int]]:
    """The indices ``0 .. points-1`` cut into ``n`` contiguous chunks (fewer when
    ``points < n``)."""
    return [list(map(int, c)) for c in np.array_split(np.arange(points), max(1, min(n, points)))]


def submit(
    client: Any,
    scenario: Any,
    vary: Mapping[str, Iterable[float]],
    *,
    chunks_per_worker: int = 4,
    threads: Optional[int] = None,
    **options: Any,
) -> List[Any]:
    """The chunks of a :func:`sweep` submitted to ``client``, without waiting: a list of
    futures, one :class:`vibrobot.Table` each (some rows of the grid). Watch them with
    ``dask.distributed.progress(futures)``, gather them with ``client.gather`` and join the
    parts with :meth:`vibrobot.Table.concat`."""
    axes = {k: np.ascontiguousarray(v, dtype=np.float64) for k, v in vary.items()}
    total = int(np.prod([len(v) for v in axes.values()]))
    workers = max(1, len(client.scheduler_info().get("workers", {})))
    parts = chunks(total, workers * chunks_per_worker)
    n = len(parts)
    return client.map(_chunk, [scenario] * n, [axes] * n, parts, [threads] * n, [options] * n, pure=False)


def sweep(
    client: Any,
    scenario: Any,
    vary: Mapping[str, Iterable[float]],
    *,
    chunks_per_worker: int = 4,
    threads: Optional[int] = None,
    **options: Any,
) -> Table:
    """A :func:`vibrobot.sweep` whose grid runs on the workers of ``client`` (a
    ``dask.distributed.Client``), ``chunks_per_worker`` chunks per worker, each on
    ``threads`` threads (None: the worker's own thread count). ``options`` are those of
    :func:`vibrobot.sweep` (``tol``, ``periods``, ...). :func:`submit` is the same without
    waiting."""
    futures = submit(client, scenario, vary, chunks_per_worker=chunks_per_worker, threads=threads, **options)
    return Table.concat(client.gather(futures))
