"""Found while testing diagram files: compile's 'unconnected input' error does not say
where the block was declared, although the block's origin ('file:line') is known
(CompiledBlock.origin); DESIGN.md asks every error to name the YAML file and line.
Fixed: compile names a block with its origin wherever it names the block."""

import pytest

import blocksim


def test_unconnected_input_error_names_the_file_and_line(tmp_path):
    path = tmp_path / "open.yaml"
    path.write_text("blocks:\n  g: {type: Gain}\n")
    with pytest.raises(blocksim.DiagramError) as info:
        blocksim.load(str(path)).compile()
    assert f"{path}:2" in str(info.value)
