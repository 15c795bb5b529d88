"""Units on plot axes for generic blocks: a file's `unit:` on a block's output, followed
through unit-preserving wiring by the rules of blocksim/present/units.py (an Integrator
of m/s is m, a hold keeps its input's unit, a Gain loses it). Expected units are those
rules applied by hand to each diagram."""

import textwrap

import pytest

import blocksim
from blocksim.cli import main
from blocksim.run.result import Result
from blocksim.files.dumper import dumps
from blocksim.files.loader import DiagramFileError
from blocksim.present.plotting import plot_result
from blocksim.present.units import differentiated, integrated, signal_units

CHAIN = """\
    name: units
    blocks:
      acc: {type: Constant, value: 2.0, unit: m/s²}
      v: {type: Integrator}
      x: {type: Integrator}
      held: {type: ZeroOrderHold, sample_time: 0.1}
      force: {type: Constant, value: 1.0, unit: N}
      inv_m: {type: Gain, gain: 0.5}
      total: {type: Sum, signs: "+-"}
      mixed: {type: Sum, signs: "++"}
      one: {type: Constant, value: 1.0}
    connections:
      - acc -> v -> x -> held
      - force -> inv_m
      - x -> total.in1
      - one -> total.in2
      - x -> mixed.in1
      - v -> mixed.in2
    simulation: {t_final: 1.0, solver: rk4, dt: 0.1}
    """


def _load(tmp_path, text=CHAIN):
    path = tmp_path / "units.yaml"
    path.write_text(textwrap.dedent(text))
    return blocksim.load(str(path))


def test_units_follow_the_wiring(tmp_path):
    units = signal_units(_load(tmp_path).compile())
    assert units == {
        "acc.out": "m/s²", "v.out": "m/s", "x.out": "m",   # ∫ m/s² dt = m/s, ∫ m/s dt = m
        "held.out": "m",                                   # a hold keeps its input's unit
        "force.out": "N", "inv_m.out": "",                 # a Gain's gain has its own unit
        "total.out": "m",          # m − (a Constant of no unit): the unit the known share
        "mixed.out": "",           # m + m/s: no unit
        "one.out": ""}


@pytest.mark.parametrize("unit, integral", [("m/s²", "m/s"), ("m/s", "m"), ("N", "N·s"),
                                            ("1/s", "1")])
def test_integrating_and_differentiating_a_unit(unit, integral):
    assert integrated(unit) == integral
    assert differentiated(integral) == (unit if unit != "m/s²" else "m/s²")


def test_the_plot_labels_the_known_units_and_says_once_where_none_is_known(tmp_path):
    _load(tmp_path)
    out = tmp_path / "r.npz"       # `blocksim run` stores each signal's unit with the result
    assert main(["run", str(tmp_path / "units.yaml"), "--out", str(out), "--quiet"]) == 0
    fig = plot_result(Result.load(str(out)), signals=["x.out", "inv_m.out"])
    axes = fig.axes
    assert [ax.get_ylabel() for ax in axes] == ["[m]", ""]
    assert axes[-1].get_xlabel() == ("time [s]\nno unit known for inv_m (a block's `unit:` "
                                     "in the file gives one)")
    assert "[any]" not in "".join(ax.get_ylabel() for ax in axes)


def test_unit_round_trips_through_dump(tmp_path):
    text = dumps(_load(tmp_path))
    assert "unit: m/s²" in text and "unit: N" in text
    again = tmp_path / "again.yaml"
    again.write_text(text)
    assert signal_units(blocksim.load(str(again)).compile())["x.out"] == "m"


@pytest.mark.parametrize("entry, reason", [
    ("{type: Constant, value: 1.0, unit: 3}",
     "block 'acc' (Constant): 'unit' must be a unit like 'm/s' or {port: unit}, got 3"),
    ("{type: Constant, value: 1.0, unit: {ot: m}}",
     "block 'acc' (Constant): 'unit': no output 'ot'. Did you mean 'out'?"),
    ("{type: Constant, value: 1.0, unit: ''}",
     "block 'acc' (Constant): 'unit' of 'out' must be a unit's text (at most 40 characters), "
     "got ''"),
])
def test_a_bad_unit_names_the_block_and_line(tmp_path, entry, reason):
    text = CHAIN.replace("{type: Constant, value: 2.0, unit: m/s²}", entry)
    with pytest.raises(DiagramFileError) as err:
        _load(tmp_path, text)
    assert err.value.line == 3 and err.value.reason == reason
