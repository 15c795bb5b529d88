"""Bitwise determinism: the same diagram gives the same bytes whatever BLAS's thread count."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import lu_factor, lu_solve

from blocksim.solvers.plain_lu import solve_lu_plain

ROOT = Path(__file__).resolve().parents[2]

RUN = """
import sys
from blocksim import load, simulate
simulate(load("diagrams/hat.yaml"), t_final=0.2).save(sys.argv[1])
"""


def test_flagship_bytes_do_not_depend_on_the_blas_thread_count(tmp_path):
    # Before the plain solves, OpenBLAS's one- and two-thread complex solves differed in
    # the last bits and the flagship's radau steps, and so its results, diverged from
    # the first step on. 0.2 s of the flagship is 50 radau steps.
    files = []
    for threads in ("1", "2"):
        out = tmp_path / f"hat_{threads}.npz"
        env = {**os.environ, "OPENBLAS_NUM_THREADS": threads, "OMP_NUM_THREADS": threads}
        subprocess.run([sys.executable, "-c", RUN, str(out)], cwd=ROOT, env=env, check=True,
                       timeout=300)
        files.append(out.read_bytes())
    assert files[0] == files[1]


@pytest.mark.parametrize("dtype", [float, complex])
def test_plain_solve_agrees_with_lapack(dtype):
    # LAPACK's getrs is the independent implementation: same factors, same answer to
    # rounding (a well-conditioned 24 x 24 system, as in the flagship's Newton steps)
    rng = np.random.default_rng(3)
    a = rng.standard_normal((24, 24)) + 8 * np.eye(24)
    b = rng.standard_normal(24)
    if dtype is complex:
        a = a + 1j * rng.standard_normal((24, 24))
        b = b + 1j * rng.standard_normal(24)
    factors = lu_factor(a)
    x = solve_lu_plain(factors, b)
    assert x.dtype == np.dtype(dtype)
    np.testing.assert_allclose(x, lu_solve(factors, b), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(a @ x, b, rtol=1e-12, atol=1e-12)
