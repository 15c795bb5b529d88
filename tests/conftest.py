"""Settings for the whole suite.

* Hypothesis runs without deadlines: no test depends on wall time, so a loaded machine
  gives the same verdicts as an idle one.
* The `slow` marker (registered in pyproject.toml, with --strict-markers) holds tests
  that take more than about 10 s; `make test` deselects them (`-m "not slow"` in the
  pytest options), `make validate` runs them (`pytest -m slow`).
"""

from hypothesis import settings

settings.register_profile("blocksim", deadline=None)
settings.load_profile("blocksim")
