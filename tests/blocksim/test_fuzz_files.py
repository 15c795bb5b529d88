"""Fuzz: mutated diagram files load (and compile) or fail with blocksim's own error.

Valid example files are mutated — keys deleted or renamed, values replaced by other
types, random text, huge numbers, hostile expressions, deep nesting, broken lines —
and each result must be a Diagram (and a Model or a BlocksimError from compile) or a
BlocksimError; never another exception, and never a hang (a generous alarm turns one
into a failure; the work itself is bounded by blocksim/limits.py, not by clocks).

The second fuzz mutates every real file in diagrams/ (the flagship's subsystem files
among them) in a copy of the whole folder, so that includes still resolve. numpy's
RuntimeWarnings are errors here: the evaluator must turn them into BlocksimErrors.
"""

import os
import shutil
import signal
import tempfile
import warnings

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import blocksim
from blocksim.files.loader import DiagramFileError

DIAGRAMS = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "diagrams"))
BASES = ["msd.yaml", "two_lags.yaml", "motor_pi.yaml", "sampled_p.yaml", "dc_motor.yaml"]
REAL = sorted(os.path.relpath(os.path.join(d, f), DIAGRAMS) for d, _, fs in os.walk(DIAGRAMS)
              for f in fs if f.endswith(".yaml"))
FLAGSHIPS = ("hat.yaml", "hat_ideal_actuators.yaml")     # seconds to compile: slow tier only


def _text(name):
    with open(os.path.join(DIAGRAMS, name), encoding="utf-8") as f:
        return f.read()


TEXTS = {name: _text(name) for name in REAL}

HOSTILE = ["__import__('os').system('true')", "m.__class__", "1/0", "10**10**10",
           "zeros(10**9)", "linspace(0, 1, 1e12)", "(" * 200 + "1" + ")" * 200, "a -> b",
           "-> ->", "x.out", "u/v.out", "lag1/", "/abs", "Subsystem", "dc_motor.yaml",
           "two_lags.yaml", "../x.yaml", "nan", "inf", "-inf", "1e308 * 10", "[1, [2, 3]]",
           "sum(", "", " ", "Gain", "rk45", "ode45", "x" * 300]

junk = st.one_of(
    st.none(), st.booleans(), st.integers(-10, 10), st.integers(10 ** 300, 10 ** 400),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=20),
    st.sampled_from(HOSTILE), st.lists(st.integers(-3, 3), max_size=4),
    st.dictionaries(st.sampled_from(["type", "include", "blocks", "in", "x"]),
                    st.sampled_from([1, "Gain", None, [], {}]), max_size=3))


def slots(node, out=None):
    """Every (container, key) in a parsed document."""
    out = [] if out is None else out
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, value in list(items):
        out.append((node, key))
        slots(value, out)
    return out


def nested(value, depth, kind):
    for _ in range(depth):
        value = [value] if kind == "list" else {"x": value}
    return value


@st.composite
def mutated_file(draw, bases=tuple(BASES)):
    name = draw(st.sampled_from(bases))
    if draw(st.integers(0, 9)) == 0:        # text-level damage
        text = TEXTS[name]
        lines = text.splitlines()
        op = draw(st.sampled_from(["delete", "duplicate", "insert", "truncate", "deep"]))
        i = draw(st.integers(0, len(lines) - 1))
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "insert":
            lines.insert(i, draw(st.text(max_size=30)))
        elif op == "truncate":
            return name, "\n".join(lines)[:draw(st.integers(0, len(text)))]
        else:
            lines.insert(i, "deep: " + "[" * 3000 + "]" * 3000)
        return name, "\n".join(lines)
    doc = yaml.safe_load(TEXTS[name])
    for _ in range(draw(st.integers(1, 4))):
        places = slots(doc)
        if not places:
            break
        container, key = places[draw(st.integers(0, len(places) - 1))]
        op = draw(st.sampled_from(["delete", "replace", "replace", "rename", "nest"]))
        if op == "delete":
            del container[key]
        elif op == "replace":
            container[key] = draw(junk)
        elif op == "rename" and isinstance(container, dict):
            new = draw(st.one_of(st.text(max_size=12), st.sampled_from(list(container))))
            container[new] = container.pop(key)
        elif op == "nest":
            container[key] = nested(container[key], draw(st.integers(1, 80)),
                                    draw(st.sampled_from(["list", "dict"])))
    return name, yaml.safe_dump(doc, sort_keys=False)


@pytest.fixture(scope="module")
def folder():
    path = tempfile.mkdtemp(prefix="blocksim-fuzz-")
    shutil.copy(os.path.join(DIAGRAMS, "dc_motor.yaml"), path)   # what motor_pi includes
    yield path
    shutil.rmtree(path, ignore_errors=True)


class Hang(Exception):
    pass


HANG_SECONDS = 120


def _alarm(signum, frame):
    raise Hang(f"a load or compile took more than {OUTER_TIMEOUT} s")


OUTER_TIMEOUT = 60     # s; only turns a hang into a failure, asserts nothing about speed
HEALTH = [HealthCheck.too_slow, HealthCheck.function_scoped_fixture, HealthCheck.data_too_large]


def _fuzz_examples(folder, case):
    name, text = case
    _check_outcome(os.path.join(folder, "mutated_" + name), text)


@settings(max_examples=60, deadline=None, suppress_health_check=HEALTH)
@given(case=mutated_file())
def test_mutated_files_load_or_fail_with_blocksim_errors(folder, case):
    _fuzz_examples(folder, case)


@pytest.mark.slow
@settings(max_examples=1000, deadline=None, suppress_health_check=HEALTH)
@given(case=mutated_file())
def test_many_mutated_files_load_or_fail_with_blocksim_errors(folder, case):
    _fuzz_examples(folder, case)


@pytest.fixture(scope="module")
def tree():
    """A copy of diagrams/, where each mutated file is written beside its original."""
    path = tempfile.mkdtemp(prefix="blocksim-fuzz-real-")
    shutil.copytree(DIAGRAMS, os.path.join(path, "diagrams"))
    yield os.path.join(path, "diagrams")
    shutil.rmtree(path, ignore_errors=True)


def _fuzz_real(tree, case):
    name, text = case
    folder, base = os.path.split(os.path.join(tree, name))
    _check_outcome(os.path.join(folder, "mutated_" + base), text)


@settings(max_examples=30, deadline=None, suppress_health_check=HEALTH)
@given(case=mutated_file(tuple(n for n in REAL if n not in FLAGSHIPS)))
def test_mutated_real_files_load_or_fail_with_blocksim_errors(tree, case):
    _fuzz_real(tree, case)


@pytest.mark.slow
@settings(max_examples=1500, deadline=None, suppress_health_check=HEALTH)
@given(case=mutated_file(tuple(REAL)))
def test_many_mutated_real_files_load_or_fail_with_blocksim_errors(tree, case):
    _fuzz_real(tree, case)


def _check_outcome(path, text):
    """Load and compile `path` holding `text`: a Diagram/Model or a BlocksimError."""
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(OUTER_TIMEOUT)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            _load_and_compile(path)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _load_and_compile(path):
    try:
        diagram = blocksim.load(path)
    except DiagramFileError as exc:
        assert exc.file is not None and exc.line is None or exc.line >= 1
        return
    except blocksim.BlocksimError:
        return
    assert isinstance(diagram, blocksim.Diagram)
    try:
        diagram.compile()
    except blocksim.BlocksimError:
        pass
