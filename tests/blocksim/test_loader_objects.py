"""The `objects:` section: shared non-block things built once and referenced by name."""

import textwrap

import numpy as np
import pytest

import blocksim
from blocksim import Block, Param, Ref, simulate
from blocksim.files.loader import (DiagramFileError, get_object_type, object_types,
                                   register_object_type)
from blocksim.registry import register


@register_object_type
class LoaderTestSpring:
    """A linear spring: stiffness k (N/m) and rest length (m); built by from_config."""

    def __init__(self, k, rest):
        self.k, self.rest = float(k), float(rest)

    @classmethod
    def from_config(cls, data, evaluate):
        if set(data) != {"k", "rest"}:
            raise ValueError(f"a spring needs k and rest, got {sorted(data)}")
        return cls(evaluate(data["k"]), evaluate(data["rest"]))

    def to_config(self):
        return {"k": self.k, "rest": self.rest}


@register_object_type
class LoaderTestPoint:
    """A point mass (kg) at a position (m): built from keyword arguments (no from_config)."""

    def __init__(self, mass, position):
        self.mass, self.position = mass, np.asarray(position)


@register
class LoaderTestSpringForce(Block):
    """out = -k (in - rest): the force of a shared spring at extension `in` (N)."""

    spring = Param(Ref(LoaderTestSpring), doc="the spring")

    def setup(self):
        self.add_input("in")
        self.add_output("out")

    def outputs(self, t, u, x, d):
        return -self.spring.k * (u[0] - self.spring.rest)


FILE = textwrap.dedent("""\
    parameters: {k0: 2.0}
    objects:
      spring: {type: LoaderTestSpring, k: 2 * k0, rest: 0.5}
      point: {type: LoaderTestPoint, mass: 3, position: [0, "k0", 1]}
    blocks:
      pos: {type: Constant, value: 1.5}
      f1: {type: LoaderTestSpringForce, spring: spring}
      f2: {type: LoaderTestSpringForce, spring: spring}
      end1: {type: Terminator}
      end2: {type: Terminator}
    connections:
      - pos -> f1 -> end1
      - pos -> f2 -> end2
    """)


def test_objects_are_built_once_shared_and_evaluated(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(FILE)
    d = blocksim.load(str(path))
    assert d.blocks["f1"].spring is d.blocks["f2"].spring        # one object, two users
    assert d.blocks["f1"].spring.k == 4.0                          # 2 * k0
    point = d.objects["point"]
    assert point.mass == 3.0 and point.position.tolist() == [0.0, 2.0, 1.0]
    r = simulate(d, t_final=1.0, solver="rk4", dt=0.5)
    assert r["f1.out"][-1] == pytest.approx(-4.0 * (1.5 - 0.5))   # -k (x - rest)
    # a changed parameter rebuilds the objects that depend on it
    assert blocksim.load(str(path), {"k0": 5.0}).blocks["f1"].spring.k == 10.0


def test_object_types_come_from_the_registry():
    assert object_types()["LoaderTestSpring"] is LoaderTestSpring
    with pytest.raises(blocksim.BlocksimError, match="Did you mean 'LoaderTestSpring'"):
        get_object_type("LoaderTestSprng")


def test_dump_writes_objects_with_to_config(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(FILE.replace("  point: {type: LoaderTestPoint, mass: 3, position: [0, \"k0\", 1]}\n", ""))
    d = blocksim.load(str(path))
    out = tmp_path / "copy.yaml"
    blocksim.dump(d, out)
    again = blocksim.load(str(out))
    assert again.blocks["f1"].spring is again.blocks["f2"].spring
    assert again.blocks["f1"].spring.k == 4.0 and again.blocks["f1"].spring.rest == 0.5


def test_object_errors_name_the_line(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(FILE.replace("spring: spring}\n  f2", "spring: sprung}\n  f2"))
    with pytest.raises(DiagramFileError) as info:
        blocksim.load(str(path))
    assert info.value.line == 7
    assert info.value.reason == ("block 'f1' (LoaderTestSpringForce) parameter 'spring': no "
                                 "object 'sprung' in 'objects'. Did you mean 'spring'?")
    path.write_text(FILE.replace("rest: 0.5", "rset: 0.5"))
    with pytest.raises(DiagramFileError) as info:
        blocksim.load(str(path))
    assert info.value.line == 3
    assert info.value.reason == ("object 'spring' (LoaderTestSpring) could not be built: "
                                 "ValueError: a spring needs k and rest, got ['k', 'rset']")


def test_object_types_are_found_in_entry_point_modules(monkeypatch):
    """A library module lists its object classes in `__objects__`, like blocks in __all__."""
    import types

    from blocksim import registry

    class LoaderTestTable:
        def __init__(self, values):
            self.values = values

    module = types.SimpleNamespace(__objects__=[LoaderTestTable])

    class EntryPoint:
        name, value = "fake", "fake_library"

        def load(self):
            return module

    monkeypatch.setattr(registry, "_objects", {})
    monkeypatch.setattr(registry, "_registry", {})
    monkeypatch.setattr(registry, "_loaded", False)
    monkeypatch.setattr(registry, "entry_points", lambda group: [EntryPoint()])
    assert registry.object_types() == {"LoaderTestTable": LoaderTestTable}
    assert registry.get_object_type("LoaderTestTable") is LoaderTestTable
