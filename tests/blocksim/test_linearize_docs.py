"""docs/linearize.md: its Python snippets say what the page claims (that they run as
pasted, and that its console example is what the command prints, is
tests/blocksim/test_doc_blocks.py's)."""

import os
import shutil

import doc_blocks
import numpy as np
import pytest

ROOT = doc_blocks.ROOT


def snippets():
    return [b.text for b in doc_blocks.blocks("docs/linearize.md") if b.lang == "python"]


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

