"""FMUs refused in one line naming the file, and the FMU block's names checked."""

import os
import stat
import zipfile

import pytest

import blocks
import blocksim
from blocksim.errors import BlocksimError, ParameterError


def _rezip(source, target, change):
    """A copy of the FMU `source` at `target` with members changed by change(name, data)
    (returning (name, data), or None to drop it), plus any it returns for name None."""
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(target, "w") as dst:
        for info in src.infolist():
            changed = change(info.filename, src.read(info))
            if changed is not None:
                dst.writestr(changed[0], changed[1])
        extra = change(None, None)
        if extra is not None:
            dst.writestr(*extra)
    return str(target)


def _refusal(path):
    with pytest.raises(ParameterError) as info:
        blocks.FMU(path)
    return str(info.value)


def test_no_binary_for_this_platform(fmu, tmp_path):
    def change(name, data):
        if name is None:
            return None
        return (name.replace("x86_64-linux", "aarch64-darwin").replace(".so", ".dylib"), data)
    path = _rezip(fmu("msd", 3, ("me", "cs")), tmp_path / "mac.fmu", change)
    assert _refusal(path) == (f"FMU: parameter 'path' refused: {path}: no binary for this "
                              f"platform (binaries/x86_64-linux/); it ships aarch64-darwin")


def test_damaged_zip(tmp_path):
    path = tmp_path / "damaged.fmu"
    path.write_bytes(b"PK\x03\x04 this is not a zip archive")
    assert _refusal(str(path)) == (f"FMU: parameter 'path' refused: {path}: not an FMU (a "
                                   f"damaged or non-zip file: File is not a zip file)")


def test_model_description_not_valid_xml(fmu, tmp_path):
    def change(name, data):
        if name == "modelDescription.xml":
            return name, data[:200]
        return None if name is None else (name, data)
    path = _rezip(fmu("msd", 2, ("me", "cs")), tmp_path / "bad_xml.fmu", change)
    message = _refusal(path)
    assert message.startswith(f"FMU: parameter 'path' refused: {path}: modelDescription.xml "
                              f"is not valid XML (")
    assert "\n" not in message


def test_unsupported_fmi_version(fmu, tmp_path):
    def change(name, data):
        if name == "modelDescription.xml":
            return name, data.replace(b'fmiVersion="2.0"', b'fmiVersion="1.0"')
        return None if name is None else (name, data)
    path = _rezip(fmu("msd", 2, ("me", "cs")), tmp_path / "fmi1.fmu", change)
    assert _refusal(path) == (f"FMU: parameter 'path' refused: {path}: FMI version 1.0 is "
                              f"not supported (blocksim loads FMI 2.0 and 3.0)")


def test_member_leading_outside_the_archive(fmu, tmp_path):
    def change(name, data):
        return ("../escaped.txt", b"outside") if name is None else (name, data)
    path = _rezip(fmu("msd", 3, ("me", "cs")), tmp_path / "evil.fmu", change)
    assert _refusal(path) == (f"FMU: parameter 'path' refused: {path}: member "
                              f"'../escaped.txt' leads outside the archive; refused")
    assert not (tmp_path.parent / "escaped.txt").exists()


def test_unpacked_into_a_private_folder(fmu):
    block = blocks.FMU(fmu("msd", 3, ("me", "cs")))
    assert stat.S_IMODE(os.stat(block.spec.folder).st_mode) == 0o700
    # a second block of the same file, other parameters: the same unpacked copy
    other = blocks.FMU(fmu("msd", 3, ("me", "cs")), parameters={"m": 3.0})
    assert other.spec.folder == block.spec.folder


def test_unknown_parameter_gets_did_you_mean(fmu):
    path = fmu("msd", 3, ("me", "cs"))
    with pytest.raises(ParameterError) as info:
        blocks.FMU(path, parameters={"mm": 2.0})
    assert str(info.value) == (f"FMU: parameter 'parameters' refused: {path} has no parameter "
                               f"'mm'. Did you mean 'm'?")


def test_unknown_port_gets_the_usual_message(fmu):
    d = blocksim.Diagram("d")
    d.add("f", blocks.Constant(1.0))
    d.add("plant", blocks.FMU(fmu("msd", 3, ("me", "cs"))))
    d.add("show", blocks.Terminator())
    with pytest.raises(BlocksimError) as info:   # at connect(), where the mistake is made
        d.connect("f", "plant.G")
    assert str(info.value) == ("in diagram 'd': block 'plant' (FMU) has no input 'G'. "
                               "Valid names: 'F'.")
    d2 = blocksim.Diagram("d2")
    d2.add("plant", blocks.FMU(fmu("msd", 3, ("me", "cs"))))
    d2.add("show", blocks.Terminator())
    with pytest.raises(BlocksimError, match=r"has no output 'yy'\. Did you mean 'y'\?"):
        d2.connect("plant.yy", "show")


def test_describe_lists_the_ports_with_units(fmu):
    path = fmu("msd", 2, ("me", "cs"))
    assert blocks.FMU(path).describe() == "\n".join([
        f"FMU {path}: FMI 2.0, model-exchange, 2 states, 0 event indicators",
        "  input  F [N]", "  output y [m]", "  output a [m/s2]",
        "  parameter m", "  parameter k", "  parameter c", "  parameter F_max"])


def test_a_diagram_file_names_its_fmu_relative_to_itself(fmu, tmp_path):
    import shutil
    (tmp_path / "models").mkdir()
    shutil.copy(fmu("msd", 3, ("me", "cs")), tmp_path / "models" / "plant.fmu")
    (tmp_path / "d.yaml").write_text(
        "blocks:\n  plant: {type: FMU, path: models/plant.fmu, parameters: {k: 10.0}}\n")
    block = blocksim.load(tmp_path / "d.yaml").blocks["plant"]
    assert block.path == str(tmp_path / "models" / "plant.fmu")
    assert block.spec.start_values == [(1, 10.0)]   # k's value reference in msd.c
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "e.yaml").write_text(
        "blocks:\n  plant: {type: FMU, path: ../models/plant.fmu}\n")
    with pytest.raises(BlocksimError) as info:
        blocksim.load(tmp_path / "sub" / "e.yaml")
    assert str(info.value) == (f"{tmp_path / 'sub' / 'e.yaml'}:2: '../models/plant.fmu' leads "
                               f"outside the diagram's folder {tmp_path / 'sub'} (allow it "
                               f"with --allow-outside / allow_outside=True)")


def test_model_description_with_a_doctype_is_refused(fmu, tmp_path):
    # an entity could read a local file into the description: FMI needs no DOCTYPE
    def change(name, data):
        if name == "modelDescription.xml":
            return name, data.replace(b"?>\n", b'?>\n<!DOCTYPE x [<!ENTITY e SYSTEM '
                                      b'"file:///etc/passwd">]>\n', 1)
        return None if name is None else (name, data)
    path = _rezip(fmu("msd", 3, ("me", "cs")), tmp_path / "doctype.fmu", change)
    assert _refusal(path) == (f"FMU: parameter 'path' refused: {path}: modelDescription.xml "
                              f"declares a DOCTYPE; refused")


def test_fmu_parameters_in_a_file_are_expressions_of_its_parameters(fmu, tmp_path):
    import shutil
    shutil.copy(fmu("msd", 3, ("me", "cs")), tmp_path / "msd.fmu")
    (tmp_path / "d.yaml").write_text(
        "parameters: {k0: 10.0}\n"
        "blocks:\n  plant: {type: FMU, path: msd.fmu, parameters: {k: 2 * k0, m: 3}}\n")
    d = blocksim.load(tmp_path / "d.yaml", {"k0": 7.0})
    assert d.blocks["plant"].spec.start_values == [(1, 14.0), (0, 3.0)]   # k, m (msd.c)
    blocksim.dump(d, tmp_path / "again.yaml")   # the text is kept, and gives the same
    assert "parameters: {k: 2 * k0, m: 3}" in (tmp_path / "again.yaml").read_text()
    again = blocksim.load(tmp_path / "again.yaml", {"k0": 7.0})
    assert again.blocks["plant"].spec.start_values == [(1, 14.0), (0, 3.0)]
    (tmp_path / "bad.yaml").write_text(
        "parameters: {k0: 10.0}\n"
        "blocks:\n  plant: {type: FMU, path: msd.fmu, parameters: {k: 2 * k1}}\n")
    with pytest.raises(BlocksimError) as info:
        blocksim.load(tmp_path / "bad.yaml")
    assert str(info.value) == (f"{tmp_path / 'bad.yaml'}:3: block 'plant' (FMU) parameter "
                               f"'parameters': unknown name 'k1' in expression '2 * k1'. Did "
                               f"you mean 'k0'?")


# the MSD's variables retyped as strings in its model description: {(FMI, variable): (its
# XML, retyped)}
RETYPED = {
    (2, "a"): ('variability="continuous" initial="calculated"><Real unit="m/s2"/>',
               'variability="discrete" initial="calculated"><String/>'),
    (2, "F"): ('causality="input" variability="continuous"><Real unit="N" start="0.0"/>',
               'causality="input" variability="discrete"><String start=""/>'),
    (2, "k"): ('<Real unit="N/m" start="40.0"/>', '<String start="40"/>'),
    (3, "a"): ('<Float64 name="a" valueReference="9" causality="output" variability='
               '"continuous" initial="calculated" unit="m/s2"/>',
               '<String name="a" valueReference="9" causality="output" variability="discrete" '
               'initial="calculated"/>'),
    (3, "F"): ('<Float64 name="F" valueReference="3" causality="input" variability='
               '"continuous" unit="N" start="0.0"/>',
               '<String name="F" valueReference="3" causality="input" variability="discrete">'
               '<Start value=""/></String>'),
    (3, "k"): ('<Float64 name="k" valueReference="1" causality="parameter" variability="fixed" '
               'initial="exact" unit="N/m" start="40.0"/>',
               '<String name="k" valueReference="1" causality="parameter" variability="fixed" '
               'initial="exact"><Start value="40"/></String>'),
}


def _retyped(fmu, tmp_path, fmi, name):
    old, new = RETYPED[fmi, name]

    def change(member, data):
        if member == "modelDescription.xml":
            assert old.encode() in data
            return member, data.replace(old.encode(), new.encode())
        return None if member is None else (member, data)
    return _rezip(fmu("msd", fmi, ("me", "cs")), tmp_path / f"{name}{fmi}.fmu", change)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name,causality", [("a", "output"), ("F", "input")])
def test_string_ports_are_refused_naming_the_variable(fmu, tmp_path, fmi, name, causality):
    # integer and boolean ports are connected (test_fmu_ports.py); strings are not
    path = _retyped(fmu, tmp_path, fmi, name)
    assert _refusal(path) == (f"FMU: parameter 'path' refused: {path}: {causality} '{name}' is "
                              f"of type String; blocksim connects real, integer and boolean "
                              f"ports only")


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_string_parameter_given_is_refused_naming_it(fmu, tmp_path, fmi):
    path = _retyped(fmu, tmp_path, fmi, "k")
    blocks.FMU(path, parameters={"m": 2.0})   # the others are set as before
    with pytest.raises(ParameterError) as info:
        blocks.FMU(path, parameters={"k": 20.0})
    assert str(info.value) == (f"FMU: parameter 'parameters' refused: {path}: parameter 'k' "
                               f"is of type String; blocksim sets real, integer and boolean "
                               f"parameters only")
