"""The distributed map's wait for rows (stages.map_rows._finished) gives up with
WorkersLost when the cluster has had no worker for the timeout, instead of waiting for
ever; loopback scheduler in this process, no workers."""
import time

import pytest

from lco_continuation.stages.map_rows import WorkersLost, _finished


def test_no_worker_for_the_timeout_ends_the_wait():
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
        futures = {client.submit(sum, [1, 2], pure=False): 0,
                   client.submit(sum, [3, 4], pure=False): 1}
        t0 = time.perf_counter()
        with pytest.raises(WorkersLost, match="the cluster has had no worker for 1 s") as e:
            list(_finished(client, futures, no_worker_timeout=1.0))
        assert 1.0 < time.perf_counter() - t0 < 5.0
        assert (e.value.finished, e.value.total) == (0, 2)


def test_rows_finish_while_a_worker_is_there():
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://",
                      host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster, \
            Client(cluster) as client:
        futures = {client.submit(sum, [i, 1], pure=False): i for i in range(5)}
        done = sorted(futures[f] for f in _finished(client, futures, no_worker_timeout=1.0))
        assert done == list(range(5))
        assert sorted(f.result() for f in futures) == [1, 2, 3, 4, 5]
