"""docs/linearize.md: its Python snippets run and say what the page claims; its console
example is what the command prints."""

import os
import re
import shutil

import numpy as np
import pytest

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
PAGE = os.path.join(ROOT, "docs", "linearize.md")


def _text():
    return open(PAGE, encoding="utf-8").read()


def snippets():
    return re.findall(r"```python\n(.*?)```", _text(), flags=re.S)


@pytest.fixture
def in_copy(tmp_path, monkeypatch):
    shutil.copytree(os.path.join(ROOT, "diagrams"), tmp_path / "diagrams")
    monkeypatch.chdir(tmp_path)


def test_the_api_snippet_says_what_the_page_claims(in_copy):
    ns = {}
    exec(compile(snippets()[0], "docs/linearize.md snippet 1", "exec"), ns)
    lin = ns["lin"]
    # m = 1, c = 0.5, k = 4: poles −0.25 ± j·sqrt(4 − 0.0625), DC gain 1/k
    np.testing.assert_allclose(sorted(lin.poles(), key=lambda p: p.imag),
                               [-0.25 - 1.984313483298443j, -0.25 + 1.984313483298443j])
    np.testing.assert_allclose(lin.dcgain(), [[0.25]])


def test_the_python_control_snippet(in_copy):
    pytest.importorskip("control")
    ns = {}
    exec(compile(snippets()[1], "docs/linearize.md snippet 2", "exec"), ns)
    # motor_pi's PI loop around the DC motor: stable with positive margins
    assert ns["pm"] > 0 and ns["gm"] > 1
    assert ns["sys"].nstates == 3


def test_a_block_with_its_own_jacobian(in_copy):
    ns = {}
    exec(compile(snippets()[2], "docs/linearize.md snippet 3", "exec"), ns)
    import blocks
    from blocksim import Diagram, linearize
    d = Diagram("spring")
    d.add("x", blocks.Integrator(x0=0.0))
    d.add("f", ns["Spring"](k=7.0))
    d.add("one", blocks.Constant(0.0))
    d.connect("one", "x")
    d.connect("x", "f")
    lin = linearize(d, ["one.out"], ["f.out"])
    assert lin.report["f"] == "exact"
    np.testing.assert_allclose(lin.C, [[7.0]])


def test_the_console_example_is_what_the_command_prints(in_copy, capsys):
    from blocksim.cli import main
    block = re.search(r"```console\n\$ blocksim (.*?)\n(.*?)```", _text(), flags=re.S)
    assert main(block.group(1).split()) == 0
    assert capsys.readouterr().out == block.group(2)
