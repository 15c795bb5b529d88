"""Load and compile do work linear in the number of blocks, counted, not timed.

The count is the number of lines of blocksim's own code executed (sys.settrace, limited
to the package's files, so numpy, networkx, yaml and the generated code are left out).
Four times the blocks must cost about four times the lines: the bound 6 sits between
linear (4) and what the quadratic code this replaced did (about 15 on both diagrams).
Wall times are in benchmarks/scale.py.
"""

import os
import sys

import blocksim
from blocksim import load

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "examples"))
from lag_chain import build as lag_chain  # noqa: E402

PACKAGE = os.path.dirname(blocksim.__file__) + os.sep


def executed_lines(fn) -> int:
    count = 0

    def local(frame, event, arg):
        nonlocal count
        if event == "line":
            count += 1
        return local

    def calls(frame, event, arg):
        return local if frame.f_code.co_filename.startswith(PACKAGE) else None

    old = sys.gettrace()
    sys.settrace(calls)
    try:
        fn()
    finally:
        sys.settrace(old)
    return count


def reversed_chain_file(tmp_path, n) -> str:
    """Sine → Gain → ... → Gain, declared downstream first (the worst order for passes
    over the block list)."""
    lines = ["blocks:"] + [f"  g{i}: {{type: Gain, gain: 1.0}}" for i in reversed(range(1, n))]
    lines += ["  g0: {type: Sine}", "connections:"]
    lines += [f"  - g{i - 1} -> g{i}" for i in range(1, n)]
    path = tmp_path / f"chain_{n}.yaml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_loading_and_compiling_a_file_is_linear_in_its_blocks(tmp_path):
    small, large = (reversed_chain_file(tmp_path, n) for n in (100, 400))
    ratio = executed_lines(lambda: load(large).compile()) / executed_lines(
        lambda: load(small).compile())
    assert 3.0 < ratio < 6.0


def test_compiling_many_loops_is_linear_in_their_number():
    ratio = (executed_lines(lambda: lag_chain(200).compile())
             / executed_lines(lambda: lag_chain(50).compile()))
    assert 3.0 < ratio < 6.0
