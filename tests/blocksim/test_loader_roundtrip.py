"""load → dump → load gives the same diagram and the same results, on every example file."""

import glob
import os

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram, Subsystem, simulate
from blocksim.files.dumper import DumpError, dumps

DIAGRAMS = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "diagrams"))
EXAMPLES = sorted(glob.glob(os.path.join(DIAGRAMS, "*.yaml")))


def structure(d):
    """Everything that defines a diagram, as comparable plain data."""
    out = {"name": d.name, "parameters": {k: np.asarray(v).tolist() for k, v in d.parameters.items()},
           "simulation": d.simulation, "log": d.log,
           "wires": [(w.src, w.src_port, w.dst, w.dst_port) for w in d.wires], "blocks": {}}
    if isinstance(d, Subsystem):
        out["exports"] = (d.exported_inputs, d.exported_outputs)
    for name, item in d.blocks.items():
        if isinstance(item, Diagram):
            out["blocks"][name] = structure(item)
        else:
            out["blocks"][name] = (type(item).__name__, {
                k: _comparable(v) for k, v in item.params().items()})
    return out


def _comparable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if hasattr(value, "to_config"):      # a shared object (a SerialArm): by its data
        return value.to_config()
    return value


def test_there_are_example_files():
    names = {os.path.basename(p) for p in EXAMPLES}
    assert {"msd.yaml", "two_lags.yaml", "dc_motor.yaml", "motor_pi.yaml",
            "sampled_p.yaml"} <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=os.path.basename)
def test_round_trip(path, tmp_path):
    first = blocksim.load(path)
    copy = tmp_path / os.path.basename(path)
    try:
        blocksim.dump(first, copy)
    except DumpError as exc:
        if "has no to_config()" in str(exc):   # a library object not yet writable
            pytest.xfail(str(exc))
        raise
    second = blocksim.load(str(copy))
    assert structure(second) == structure(first)
    if not first.simulation:
        return      # a subsystem file (inputs to be fed by an includer) does not run alone
    # every parameter is compared above; the results add the file's settings, over at
    # most 5 s of simulated time (the flagship files ask for 120 s)
    t_final = min(float(first.simulation.get("t_final", 5.0)), 5.0)
    r1, r2 = simulate(first, t_final=t_final), simulate(second, t_final=t_final)
    np.testing.assert_array_equal(r1.t, r2.t)
    np.testing.assert_array_equal(r1.values, r2.values)


def test_dump_refuses_a_callable():
    d = Diagram("f")
    d.add("s", blocks.SFunction(output=lambda t, u, x, d: 2 * u[0]))
    with pytest.raises(DumpError) as info:
        dumps(d)
    assert str(info.value) == ("block 's' (SFunction): parameter 'output' holds a Python "
                               "callable, which a diagram file cannot hold")


def test_dump_writes_only_changed_parameters_and_arrays_as_lists():
    d = Diagram("g")
    d.add("c", blocks.Constant([1.0, 2.0]))
    d.add("g", blocks.Gain(3.0))
    d.add("z", blocks.ZeroOrderHold(sample_time=[0.5, 0.25]))
    d.connect("c", "g")
    d.connect("g", "z")
    text = dumps(d)
    assert "c: {type: Constant, value: [1.0, 2.0]}" in text
    assert "g: {type: Gain, gain: 3.0}" in text          # multiplication is the default
    assert "z: {type: ZeroOrderHold, sample_time: [0.5, 0.25]}" in text
    assert "- c -> g\n- g -> z\n" in text
