"""Shared set-up for the robotics tests.

* The HAT arm is derived once: BLOCKSIM_CACHE is the suite's one code-cache folder
  (tests/conftest.py), never ~/.cache.
"""

import numpy as np
import pytest


@pytest.fixture(scope="session")
def hat_pair():
    """(symbolic, numeric) HAT arms, mounted 5 m forward and 3 m up on the ship."""
    from blocks.robotics import hat_arm
    return hat_arm(method="symbolic"), hat_arm(method="numeric")


@pytest.fixture
def rng():
    return np.random.default_rng(20240601)
