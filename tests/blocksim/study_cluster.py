"""One local Dask cluster of two worker processes on 127.0.0.1, shared by a test file's
studies: plain TCP, so that test_study.py can reach it by address too (blocksim's own
clusters are TLS: test_study_security.py)."""

import pytest


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()
