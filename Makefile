# The README's two commands. Each sets up .venv itself, so a fresh clone needs nothing else.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint validate study bench clean

# pytest-xdist: two worker processes, each test file in one of them (a file's fixtures,
# such as a Dask cluster or a compiled model, are made once); they share the code cache
# (tests/conftest.py)
TEST_PARALLEL := -n 2 --dist loadfile

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python pyproject.toml
	@echo "Setting up $(VENV) (once, a few minutes): blocksim and its dependencies numpy, scipy,"
	@echo "matplotlib, networkx, sympy, pyyaml, tqdm, numba; dask, pandas and pyarrow for studies; and"
	@echo "pytest, hypothesis, ruff and python-control for the tests."
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --progress-bar on -e '.[test]'
	touch $(STAMP)

# the view's browser tests drive Debian's chromium; as root (CI) it is installed here,
# elsewhere they skip with a one-line reason when it is missing
CHROMIUM := /usr/bin/chromium
.PHONY: chromium
chromium:
	@if [ ! -x $(CHROMIUM) ] && [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
		apt-get update && apt-get install -y chromium; fi

test: $(STAMP) chromium
	@echo "Running the fast tests on 2 cores: about 4 minutes in a fresh clone on 2 idle cores (7 min of CPU: it compiles), 5.5 to 6 with one other busy process, longer on a busier machine ('make validate' adds the slow ones)."
	$(BIN)/python -m pytest $(TEST_PARALLEL) --durations=15

lint: $(STAMP)
	$(BIN)/ruff check blocksim blocks
	$(BIN)/lint-imports --no-cache

demo: $(STAMP)
	$(BIN)/python examples/demo.py

validate: $(STAMP)
	$(BIN)/python -m pytest -m slow
	$(BIN)/python examples/validate_hat.py
	$(BIN)/python examples/linearize_hat.py

study: $(STAMP)
	$(BIN)/python examples/study_hat.py

# PathSim (benchmarks/vs_pathsim.py) and numbalsoda (benchmarks/sweep.py's anchor): the
# optional extra `bench`, not a test dependency. numbalsoda builds from source where no
# wheel fits and needs a Fortran compiler (apt-get install gfortran): without it, PathSim
# alone, and benchmarks/sweep.py says the numbalsoda column is missing
BENCH_STAMP := $(VENV)/.bench-installed
$(BENCH_STAMP): $(STAMP)
	$(BIN)/python -m pip install --progress-bar on -e '.[bench]' || \
		$(BIN)/python -m pip install --progress-bar on 'pathsim>=0.27'
	touch $(BENCH_STAMP)

bench: $(BENCH_STAMP)
	for f in benchmarks/*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) build *.egg-info out
