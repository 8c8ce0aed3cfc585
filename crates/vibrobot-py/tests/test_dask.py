"""A sweep on a Dask LocalCluster of two worker processes, split into chunks of grid
points (client.map), gives the same table as the single-machine sweep."""

import numpy as np
import pytest
from conftest import SCENARIOS, same_column

import vibrobot
import vibrobot.distributed

distributed = pytest.importorskip("distributed")


def test_a_dask_sweep_equals_the_single_machine_sweep():
    s = vibrobot.Scenario.load(SCENARIOS / "fig5_solenoid_6hz_1s.toml", set=["simulation.t_end_s=3"])
    vary = {"excitation.frequency_hz": np.linspace(3, 9, 7), "robot.m1": [0.9, 1.05, 1.2]}
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        table = vibrobot.distributed.sweep(client, s, vary, chunks_per_worker=3, threads=1)
    alone = vibrobot.sweep(s, vary)
    assert table.rows == alone.rows == 21
    assert list(table) == list(alone)
    for k in alone:
        assert same_column(table[k], alone[k]), k


def test_chunks_cover_the_grid_once_in_order():
    assert vibrobot.distributed.chunks(7, 3) == [[0, 1, 2], [3, 4], [5, 6]]
    assert vibrobot.distributed.chunks(2, 5) == [[0], [1]]


def test_a_chunk_takes_the_workers_threads_and_submit_returns_futures():
    s = vibrobot.Scenario.load(SCENARIOS / "fig6_centrifugal_6hz_1s.toml")
    vary = {"excitation.frequency_hz": np.linspace(3, 9, 5)}
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        # threads=None: the worker's own count (2 here), not every core of the machine.
        assert client.submit(vibrobot.distributed._worker_threads).result() == 2
        futures = vibrobot.distributed.submit(client, s, vary, chunks_per_worker=2)
        assert len(futures) == 2 and all(isinstance(f, distributed.Future) for f in futures)
        distributed.wait(futures)
        table = vibrobot.Table.concat(client.gather(futures))
    alone = vibrobot.sweep(s, vary)
    for k in alone:
        assert same_column(table[k], alone[k]), k
    assert vibrobot.distributed._worker_threads() is None, "outside a worker: no count"
