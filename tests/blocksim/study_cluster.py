"""One local Dask cluster of two worker processes on 127.0.0.1, shared by a test file's
studies: plain TCP, so that test_study.py can reach it by address too (blocksim's own
clusters are TLS: test_study_security.py)."""

import pytest


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    # no dashboard (None would mean distributed's default, port 8787: two test files'
    # clusters then clash, and one moves to another port with a warning)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                       scheduler_kwargs={"dashboard": False})
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()
