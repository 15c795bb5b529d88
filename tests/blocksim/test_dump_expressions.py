"""dump keeps a file's expressions: load → dump → load with overrides equals load with
the same overrides on the original file (the overrides as `--set` gives them)."""

import os

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram, simulate
from blocksim.files.dumper import dumps
from blocksim.files.loader import parse_overrides

DIAGRAMS = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "diagrams"))


def values(d, prefix=""):
    """Every parameter value of a diagram, its subsystems and its blocks, by path; a
    shared object (a SerialArm) by its data."""
    out = {f"{prefix}{k}": v for k, v in d.parameters.items()}
    for name, item in d.blocks.items():
        if isinstance(item, Diagram):
            out.update(values(item, f"{prefix}{name}/"))
        else:
            out.update({f"{prefix}{name}.{k}": data(v) for k, v in item.params().items()})
    return out


def data(value):
    if hasattr(value, "to_config"):
        value = value.to_config()
    if isinstance(value, dict):
        return {k: data(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [data(v) for v in value]
    return value.tolist() if isinstance(value, np.ndarray) else value


def assert_same_values(a, b):
    assert a.keys() == b.keys()
    for key in a:
        if isinstance(a[key], dict):
            assert a[key] == b[key], key
        elif isinstance(a[key], (np.ndarray, float, int, list)) and not isinstance(a[key], bool):
            np.testing.assert_array_equal(np.asarray(a[key]), np.asarray(b[key]), err_msg=key)
        else:
            assert a[key] == b[key], key


# Overrides that reach blocks only through expressions: k feeds the k gain and wn; m
# the acc gain 1 / m; J_rotor the included motor's J and through it inv_J's 1 / J.
CASES = [
    ("msd.yaml", ["k=8", "m=2"]),
    ("msd.yaml", ["acc.gain=2/m", "c=1.5"]),
    ("motor_pi.yaml", ["J_rotor=0.05", "Kp=20"]),
    ("motor_pi.yaml", ["motor.L=0.25"]),
    ("two_lags.yaml", ["tau1=0.25", "t_step=2"]),
    ("sampled_p.yaml", ["Ts=0.1", "Kp=3"]),
    ("dc_motor.yaml", ["J=0.5", "R=2"]),
    ("one_dof_platform.yaml", ["M=9", "L=1.5"]),      # through the arm object's links
]


@pytest.mark.parametrize("name, sets", CASES, ids=lambda v: v if isinstance(v, str) else " ".join(v))
def test_overrides_on_a_dumped_file_act_as_on_the_original(name, sets, tmp_path):
    original = os.path.join(DIAGRAMS, name)
    copy = tmp_path / name
    blocksim.dump(blocksim.load(original), copy)
    overrides = parse_overrides(sets)
    direct = blocksim.load(original, overrides)
    through_dump = blocksim.load(str(copy), overrides)
    assert_same_values(values(through_dump), values(direct))
    # the overrides changed more than themselves, else the test would be trivial
    plain = values(blocksim.load(original))
    changed = [k for k, v in values(direct).items()
               if not np.array_equal(np.asarray(v), np.asarray(plain[k]))]
    assert len(changed) > len(sets)          # each override moved what depends on it too


def test_msd_with_set_k_runs_the_same_from_the_dumped_file(tmp_path):
    """The issue's case: `--set k=8` on a dumped msd.yaml. The stiffer spring's result
    must equal the original's with the same override (and differ from k = 4)."""
    copy = tmp_path / "msd.yaml"
    blocksim.dump(blocksim.load(os.path.join(DIAGRAMS, "msd.yaml")), copy)
    direct = simulate(blocksim.load(os.path.join(DIAGRAMS, "msd.yaml"), {"k": 8}))
    dumped = simulate(blocksim.load(str(copy), {"k": 8}))
    np.testing.assert_array_equal(dumped.values, direct.values)
    assert blocksim.load(str(copy), {"k": 8}).parameters["wn"] == pytest.approx(8 ** 0.5)
    text = copy.read_text()
    assert "wn: sqrt(k / m)" in text and "gain: 1 / m" in text and "gain: k" in text


def test_simulation_settings_keep_their_expressions(tmp_path):
    """t_final: 10 * tau follows --set tau=3 on the dumped file as on the original (30 s)."""
    (tmp_path / "lag.yaml").write_text(
        "parameters: {tau: 0.5}\n"
        "blocks: {c: {type: Constant, value: 1.0}, x: {type: Integrator}}\n"
        "connections: [c -> x]\n"
        "simulation: {t_final: 10 * tau, solver: rk4, dt: tau / 100}\n")
    blocksim.dump(blocksim.load(str(tmp_path / "lag.yaml")), tmp_path / "copy.yaml")
    for path in ("lag.yaml", "copy.yaml"):
        assert blocksim.load(str(tmp_path / path), {"tau": 3}).simulation == {
            "t_final": 30.0, "solver": "rk4", "dt": 0.03}


def test_a_value_changed_after_loading_is_written_as_the_value():
    d = blocksim.load(os.path.join(DIAGRAMS, "msd.yaml"))
    d.parameters["wn"] = 3.0                        # no longer sqrt(k / m)
    d.blocks["acc"].gain = 0.25                     # no longer 1 / m
    text = dumps(d)
    assert "wn: 3.0" in text and "acc: {type: Gain, gain: 0.25}" in text
    assert "k: {type: Gain, gain: k}" in text       # unchanged: still the expression


def test_an_expression_that_gives_the_default_is_kept():
    """gain: k / 4 gives 1.0, Gain's default; dropping it would lose --set k=8."""
    d = Diagram("d")
    d.parameters = {"k": 4.0}
    d.add("g", blocks.Gain(1.0))
    d.blocks["g"]._expressions = {"gain": ("k / 4", 1.0)}
    assert "g: {type: Gain, gain: k / 4}" in dumps(d)


def test_an_include_passing_a_shadowed_name_is_written_evaluated(tmp_path):
    """An included file's inline copy evaluates what the include passes among the file's
    own parameters: where a text would mean something else there, its value is written."""
    (tmp_path / "inner.yaml").write_text(
        "parameters: {K: 1.0, J: 2.0}\n"
        "inputs: {u: [g.in]}\noutputs: {y: g}\n"
        "blocks: {g: {type: Gain, gain: J}}\n")
    (tmp_path / "outer.yaml").write_text(
        "parameters: {K: 10.0}\n"
        "blocks:\n"
        "  c: {type: Constant, value: 1.0}\n"
        "  sub: {include: inner.yaml, parameters: {J: K * 2}}\n"
        "connections: [c -> sub.u]\n")
    d = blocksim.load(str(tmp_path / "outer.yaml"))
    assert d.blocks["sub"].parameters["J"] == 20.0          # the outer K
    text = dumps(d)
    assert "parameters: {K: 1.0, J: 20.0}" in text           # not 'K * 2' (= 2 inside)
    blocksim.dump(d, tmp_path / "copy.yaml")
    assert values(blocksim.load(str(tmp_path / "copy.yaml"))) == values(d)
