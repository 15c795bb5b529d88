"""Settings for the whole suite.

* Hypothesis runs without deadlines: no test depends on wall time, so a loaded machine
  gives the same verdicts as an idle one.
* The `slow` marker (registered in pyproject.toml, with --strict-markers) holds tests
  that take more than about 10 s; `make test` deselects them (`-m "not slow"` in the
  pytest options), `make validate` runs them (`pytest -m slow`).
* The code cache (BLOCKSIM_CACHE: the robotics modules, the accelerated mode's modules
  and numba's machine code, kernel_check's compiled kernels, all in blocksim's checked
  folders, never numba's own cache: blocksim/accelerated/disk_cache.py) is one folder
  for the whole session, subprocesses and parallel workers included (every file is
  written by an atomic rename, so concurrent writers of one entry are safe), and never
  ~/.cache: pytest's own cache folder
  (`.pytest_cache/d/blocksim-code-cache`, kept between runs, so a second `make test`
  loads what the first compiled; `pytest --cache-clear` empties it), or a temporary
  folder removed at the end under `-p no:cacheprovider`. Every entry is keyed by the
  sha256 of its source (blocksim/compiler/code_cache.py), so a change recompiles.
  Tests of the cache's own rules point BLOCKSIM_CACHE at their tmp_path.
* Under pytest-xdist (`make test`: -n 2) the workers use the controller's folder: it sets
  BLOCKSIM_CACHE before it starts them and they inherit it. Two workers compiling the
  same entry at once each write it through a temporary file and an atomic rename
  (code_cache.write_atomic / replace_atomic, numba's machine code one file per
  signature), so a reader sees one whole file or none.
"""

import os
import shutil
import tempfile

from hypothesis import settings

settings.register_profile("blocksim", deadline=None)
settings.load_profile("blocksim")

_saved_cache_env: list = []


def pytest_configure(config):
    if os.environ.get("PYTEST_XDIST_WORKER") and os.environ.get("BLOCKSIM_CACHE"):
        # an xdist worker: the controller's folder, set before it started the workers.
        # The worker's own --cache-clear (it gets the controller's options) may have just
        # emptied pytest's cache, before any test runs (xdist schedules tests once every
        # worker has collected); recreate the folder, which is the same path.
        os.makedirs(os.environ["BLOCKSIM_CACHE"], mode=0o700, exist_ok=True)
        return
    cache = getattr(config, "cache", None)
    if cache is not None:
        folder, temporary = str(cache.mkdir("blocksim-code-cache")), False
    else:
        folder, temporary = tempfile.mkdtemp(prefix="blocksim-test-cache-"), True
    os.chmod(folder, 0o700)          # the code cache trusts only a folder no one else writes
    _saved_cache_env.append((os.environ.get("BLOCKSIM_CACHE"), folder if temporary else None))
    os.environ["BLOCKSIM_CACHE"] = folder


def pytest_unconfigure(config):
    if not _saved_cache_env:
        return
    previous, temporary = _saved_cache_env.pop()
    if previous is None:
        os.environ.pop("BLOCKSIM_CACHE", None)
    else:
        os.environ["BLOCKSIM_CACHE"] = previous
    if temporary:
        shutil.rmtree(temporary, ignore_errors=True)
