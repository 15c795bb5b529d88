"""`Block.parameter_specs()`: the declared parameters, the one public reader of them."""

import pytest

from blocksim import Array, Block, Number, Param


class Base(Block):
    gain = Param(Array(), 1.0, "multiplier", unit="1")
    tau = Param(Number(min=0), 0.1, "time constant", unit="s")


class Derived(Base):
    tau = Param(Number(min=0), 0.5, "slower time constant", unit="s")   # redeclared
    offset = Param(Number(), 0.0, "bias", unit="1")


def test_specs_in_declaration_order_with_inherited_ones_first():
    # Expected: the classes above, read by hand (a base's parameters, then the subclass's
    # new ones; a redeclared one keeps its place and takes the subclass's declaration).
    assert list(Base.parameter_specs()) == ["gain", "tau"]
    assert list(Derived.parameter_specs()) == ["gain", "tau", "offset"]
    assert Derived.parameter_specs()["tau"].default == 0.5
    assert Derived.parameter_specs()["tau"].unit == "s"


def test_specs_are_the_same_from_an_instance_and_read_only():
    block = Derived(tau=2.0)
    assert block.parameter_specs() == Derived.parameter_specs()
    assert list(block.params()) == list(Derived.parameter_specs())
    with pytest.raises(TypeError):
        Derived.parameter_specs()["new"] = Param(Number(), 0.0, "x")
    assert "new" not in Derived.parameter_specs()
