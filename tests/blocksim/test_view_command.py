"""`blocksim view` and `blocksim.view()` without a browser: where the page goes, what the
command prints, refused names and options, the page's inlined data, Jupyter's inline
display. The expected values are the diagram's own name and blocks and the result
file's arrays."""

from __future__ import annotations

import base64
import html
import json
import os
import re

import numpy as np
import pytest

import blocksim
from blocksim.cli import main

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
MSD = os.path.join(ROOT, "diagrams", "msd.yaml")


def page_json(path):
    text = open(path, encoding="utf-8").read()
    body = re.search(r'<script type="application/json" id="blocksim-data">(.*?)</script>',
                     text, flags=re.S).group(1)
    return text, json.loads(body.replace("<\\/", "</"))


def test_default_name_printed_and_data_exact(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    result = blocksim.simulate(blocksim.load(MSD), t_final=1.0)
    result.save("msd.npz")
    assert main(["view", MSD, "--result", "msd.npz"]) == 0
    assert capsys.readouterr().out.strip() == "mass_spring_damper.html"   # the diagram's name
    text, data = page_json(tmp_path / "mass_spring_damper.html")
    # nothing loaded from elsewhere (the browser test checks that no request is made)
    assert not re.search(r'<script[^>]* src=|<link[^>]* rel="stylesheet"|(src|href)="https?:', text)
    assert set(data["levels"][""]["info"]) == set(blocksim.load(MSD).blocks)
    sig = data["result"]["signals"]["x.out"]
    y = np.frombuffer(base64.b64decode(sig["y"][0]), dtype="<f8")
    t = np.frombuffer(base64.b64decode(data["result"]["times"][sig["time"]]), dtype="<f8")
    saved = blocksim.Result.load("msd.npz")
    assert np.array_equal(y, saved["x.out"]) and np.array_equal(t, saved.t)


def test_refused_names_and_options(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["view", MSD, "-o", "page.txt"]) == 1
    assert capsys.readouterr().err.strip() == (
        "blocksim view: error: -o page.txt: '.txt' is not a known format; use .html, .htm")
    assert main(["view", MSD, "--study", "nowhere"]) == 1
    assert capsys.readouterr().err.strip() == (
        "blocksim view: error: --study nowhere: not a study folder (blocksim sweep --out DIR)")
    with pytest.raises(SystemExit) as exc:          # argparse: one or the other
        main(["view", MSD, "--result", "a.npz", "--study", "d"])
    assert exc.value.code == 2
    assert not os.listdir(tmp_path)


def test_python_api_returns_the_path_and_shows_inline_in_jupyter(tmp_path):
    path = blocksim.view(MSD, path=str(tmp_path / "p.html"))
    assert path == str(tmp_path / "p.html")
    frame = path._repr_html_()
    srcdoc = re.match(r'<iframe srcdoc="(.*?)" ', frame, flags=re.S).group(1)
    assert html.unescape(srcdoc) == open(path, encoding="utf-8").read()
