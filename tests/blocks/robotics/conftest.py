"""Shared set-up for the robotics tests.

* Every robotics test runs with BLOCKSIM_CACHE pointing at one temporary directory
  per session: the HAT arm is derived once, and nothing is written to ~/.cache.
"""

import numpy as np
import pytest


@pytest.fixture(scope="session", autouse=True)
def robotics_cache(tmp_path_factory):
    path = tmp_path_factory.mktemp("blocksim_cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("BLOCKSIM_CACHE", str(path))
        yield path


@pytest.fixture(scope="session")
def hat_pair():
    """(symbolic, numeric) HAT arms, mounted 5 m forward and 3 m up on the ship."""
    from blocks.robotics import hat_arm
    return hat_arm(method="symbolic"), hat_arm(method="numeric")


@pytest.fixture
def rng():
    return np.random.default_rng(20240601)
