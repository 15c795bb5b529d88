"""The Python snippets of docs/index.md say what the page claims (that every block runs as
pasted is tests/blocksim/test_doc_blocks.py's)."""

import os
import shutil

import doc_blocks
import pytest

ROOT = doc_blocks.ROOT


def snippets():
    return [b.text for b in doc_blocks.blocks("docs/index.md") if b.lang == "python"]


def test_the_tutorial_has_snippets():
    assert len(snippets()) >= 5


@pytest.mark.parametrize("index", range(len(snippets())))
def test_snippet_runs(index, tmp_path, monkeypatch):
    shutil.copytree(os.path.join(ROOT, "diagrams"), tmp_path / "diagrams")
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(snippets()[index], f"docs/index.md snippet {index + 1}", "exec"), namespace)
    if "vdp" in namespace:
        # the Van der Pol limit cycle for mu = 1 has amplitude 2.0086 (a classical value)
        assert namespace["r"]["position"].max() == pytest.approx(2.0086, abs=2e-3)
    if "stiff" in namespace:
        assert namespace["stiff"].parameters["wn"] == pytest.approx(8 ** 0.5)
        assert set(namespace["finals"]) == {2.0, 4.0, 8.0}
    if "lag" in namespace:
        import numpy as np
        r = namespace["r"]
        s = max(r.t[-1] - 1.0, 0.0)    # two lags in cascade, as in test_loader
        y2 = 1 - (0.5 * np.exp(-s / 0.5) - 2.0 * np.exp(-s / 2.0)) / (0.5 - 2.0)
        assert r["lag2.y"][-1] == pytest.approx(y2, abs=1e-6)
