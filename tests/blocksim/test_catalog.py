"""The block catalogue: complete for every registered block, and docs/blocks.md current."""

from pathlib import Path

import pytest

import blocks
from blocksim import BlocksimError
from blocksim.present.catalog import catalog, describe, main, markdown
from blocksim.registry import block_types

DOCS = Path(__file__).resolve().parents[2] / "docs" / "blocks.md"


def test_docs_blocks_md_is_the_generated_reference():
    # regenerate with: python -m blocksim.present.catalog > docs/blocks.md
    assert DOCS.read_text(encoding="utf-8") == markdown()


def library_blocks():
    """The blocks registered by a library's entry point (what docs/blocks.md lists); test
    blocks that other test files register at run time are left out, whatever the order."""
    from blocksim import registry
    return sorted(n for n in block_types() if registry._sources.get(n, "").startswith("library '"))


@pytest.mark.parametrize("name", library_blocks())
def test_every_registered_block_is_documented(name):
    e = catalog()[name]
    assert e["description"], f"{name}: no docstring"
    assert e["error"] is None, e["error"]
    assert e["inputs"] or e["outputs"], f"{name}: no ports"
    for p in e["parameters"]:
        assert p["doc"], f"{name}: parameter '{p['name']}' has no doc"
        if p["physical"]:
            assert p["unit"], f"{name}: parameter '{p['name']}' ({p['kind']}) has no unit " \
                              f"(use '1' for a dimensionless number)"


def test_standard_library_is_registered_under_class_names():
    lib = catalog("blocks")
    assert set(lib) == {n for n in blocks.__all__ if n not in ("from_function", "catalog")}
    assert blocks.catalog is catalog


def test_entry_lists_parameters_ports_and_feedthrough():
    gain = catalog("blocks")["Gain"]
    assert [p["name"] for p in gain["parameters"]] == ["gain", "multiplication"]
    assert gain["parameters"][0]["unit"] == "out/in"
    assert gain["inputs"][0]["name"] == "in"
    assert gain["outputs"] == [{"name": "out", "shape": "from the inputs", "feedthrough": ["in"],
                                "doc": "", "unit": ""}]
    delay = catalog("blocks")["UnitDelay"]
    assert delay["outputs"][0]["feedthrough"] == []
    assert delay["work_state"] and delay["sample_time"] == "discrete 1 s"
    # a block with required parameters is built from its example
    ss = catalog("blocks")["StateSpace"]
    assert ss["example"]["A"] == [[0.0, 1.0], [-1.0, -0.5]]
    assert ss["continuous_state"]


def test_describe_gives_the_full_text():
    text = describe("PID")
    assert text.startswith("PID — A parallel PID controller")
    assert "  Kp: number or array [out/in] (default 1.0) — proportional gain" in text
    assert "  out: shape from the inputs; direct feedthrough from: in" in text
    with pytest.raises(BlocksimError, match=r"unknown block type 'Gian'. Did you mean 'Gain'"):
        describe("Gian")


def test_command_line(capsys):
    main(["Step"])
    assert capsys.readouterr().out.startswith("Step — A step from")
    main(["--library", "blocks"])
    assert capsys.readouterr().out == markdown("blocks")


@pytest.mark.parametrize("name", library_blocks())
def test_a_description_is_a_whole_sentence_of_the_docstring(name):
    # `blocksim blocks` once cut a first sentence that ran over two docstring lines
    cls = block_types()[name]
    text = cls.description()
    paragraph = " ".join(cls.__doc__.strip().split("\n\n")[0].split())
    assert paragraph.startswith(text) and text[-1] in ".!?)", text
    rest = paragraph[len(text):]
    assert rest == "" or rest.startswith(" "), f"cut inside a word: {text!r}"


def test_a_sentence_over_two_lines_is_kept_whole():
    class Wrapped(blocks.Gain):
        """out = |in|, element-wise; the sign is a mode, so within a step
        the output is ±in. A second sentence."""
    assert Wrapped.description() == ("out = |in|, element-wise; the sign is a mode, so within "
                                     "a step the output is ±in.")
