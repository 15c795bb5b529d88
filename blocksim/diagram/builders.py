"""Diagram and Subsystem: the builders users wire blocks with.

A Diagram holds named blocks (or subsystems) and wires from output ports to input
ports, in a networkx multigraph. `connect` refuses an unknown block or port where the
mistake is made (a subsystem's ports, which may be exported later, excepted);
`compile()` checks the rest with the whole picture in view.
"""

from __future__ import annotations

import re
from types import MappingProxyType
from typing import NamedTuple

from ..block import Block
from ..errors import DiagramError

# \Z, not $: '$' also matches before a final line break, which let 'c\n' through
NAME_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


class Wire(NamedTuple):
    """One connection as written: source block/port, destination block/port, origin."""
    src: str
    src_port: str | None
    dst: str
    dst_port: str | None
    origin: str | None = None  # "file:line" for wires read from a diagram file


def check_name(name: str, what: str = "block") -> str:
    if not isinstance(name, str) or not NAME_PATTERN.match(name):
        raise DiagramError(f"invalid {what} name {name!r}: use letters, digits and '_', "
                           f"starting with a letter or '_'")
    return name


def split_endpoint(text: str) -> tuple[str, str | None]:
    """'block.port' → ('block', 'port'); 'block' → ('block', None)."""
    if not isinstance(text, str) or not text.strip():
        raise DiagramError(f"a connection end must be 'block' or 'block.port', got {text!r}")
    text = text.strip()
    block, dot, port = text.partition(".")
    if dot and (not port or "." in port):
        raise DiagramError(f"a connection end must be 'block' or 'block.port', got {text!r}")
    return block, (port if dot else None)


_compiler: list = []   # the compiler's entry: blocksim/compiler/__init__.py registers it


def register_compiler(compile_diagram) -> None:
    """The function `Diagram.compile()` calls. The compiler is the stage above this one,
    so it plugs itself in here (when blocksim is imported) rather than being imported."""
    _compiler[:] = [compile_diagram]


class Diagram:
    """A block diagram: `add` blocks, `connect` ports, `compile` to a Model."""

    def __init__(self, name: str = "diagram", description: str = ""):
        import networkx as nx

        self.name = name
        self.description = description
        self.graph = nx.MultiDiGraph()
        self.wires: list[Wire] = []
        self.parameters: dict = {}     # the parameters a diagram file was built from
        self.expressions: dict = {}    # name -> (text, value): a parameter's text in the file
        self.simulation: dict = {}     # default simulate() options (t_final, solver, ...)
        self.simulation_expressions: dict = {}   # option -> (text, value), as `expressions`
        self.log: list[str] = []       # default signals to log
        self.plots: dict = {}          # named plot layouts (blocksim plot --preset)
        self.origin: dict = {}         # name -> "file:line" where it was declared
        self._blocks: dict = {}        # kept beside the graph: a lookup per wire stays O(1)

    @property
    def blocks(self):
        """Blocks and subsystems by name, in the order they were added (read-only)."""
        return MappingProxyType(self._blocks)

    def add(self, name: str, block, origin: str | None = None, zero_crossings: bool = True):
        """Add a Block or Subsystem under `name`; returns it.

        zero_crossings=False: the block's modes are decided at every evaluation and its
        crossings are seen at major steps only, unlocated (Simulink's per-block switch)."""
        check_name(name)
        if not isinstance(block, (Block, Diagram)):
            raise DiagramError(f"{self.name}: '{name}' must be a Block or a Subsystem, "
                               f"got {type(block).__name__}")
        if isinstance(block, Diagram) and not isinstance(block, Subsystem):
            raise DiagramError(f"{self.name}: '{name}' is a Diagram; wrap it as a Subsystem "
                               f"with exported inputs and outputs to use it as a block")
        if name in self._blocks:
            raise DiagramError(f"{self.name}: duplicate block name '{name}'")
        self.graph.add_node(name, block=block)
        self._blocks[name] = block
        if not zero_crossings:
            if not isinstance(block, Block):
                raise DiagramError(f"{self.name}: zero_crossings=False is a block setting; "
                                   f"'{name}' is a subsystem")
            block.zero_crossings_enabled = False
        if origin:
            self.origin[name] = origin
        return block

    def connect(self, source: str, *destinations: str, origin: str | None = None):
        """Wire output `source` ('block.port' or a single-output 'block') to inputs.

        `origin` ("file:line") is for loaders, so errors can point into the file."""
        if not destinations:
            raise DiagramError(f"{self.name}: connect({source!r}) needs at least one destination")
        src_block, src_port = split_endpoint(source)
        self._check_end(source, "from", origin)
        for dst in destinations:
            self._check_end(dst, "to", origin)
        for dst in destinations:
            dst_block, dst_port = split_endpoint(dst)
            self.wires.append(Wire(src_block, src_port, dst_block, dst_port, origin))
            self.graph.add_edge(src_block, dst_block, src_port=src_port, dst_port=dst_port)
        return self

    def _check_end(self, text: str, role: str, origin: str | None):
        """Refuse an unknown block or port here, where the mistake is made, with the
        message compile() would give; a subsystem's ports may still be declared later,
        so those are left to compile()."""
        from .flatten import find_endpoint, subsystem_at
        if isinstance(subsystem_at(self, text, role), Subsystem):
            return
        try:
            find_endpoint(self, text, role)
        except DiagramError as exc:
            place = "subsystem" if isinstance(self, Subsystem) else "diagram"
            where = f"in {place} '{self.name}'"
            raise DiagramError(f"{origin}: {where}: {exc}" if origin else f"{where}: {exc}") \
                from None

    def compile(self, algebraic_loops: str | None = None, zero_crossings: bool | None = None):
        """Flatten, check and schedule the diagram into a `Model` (see compile.py).

        algebraic_loops: 'error' or 'solve'; default the diagram's `simulation` setting,
        else 'error'. zero_crossings=False turns zero-crossing location off for every
        block (default: the diagram's `simulation` setting `zero_crossings`, else on)."""
        return _compiler[0](self, algebraic_loops=algebraic_loops,
                            zero_crossings=zero_crossings)

    def __repr__(self):
        return (f"{type(self).__name__}({self.name!r}, {len(self.blocks)} blocks, "
                f"{len(self.wires)} wires)")


class Subsystem(Diagram):
    """A diagram with exported ports, usable as a block; nests to any depth.

    Conditional execution (Simulink's enabled, triggered, resettable and action
    subsystems; docs/diagram-format.md, "Conditional subsystems"): `enable=True`,
    `trigger="rising" | "falling" | "either"`, `reset="rising" | "falling" | "either" |
    "level"` or `action=True` each add an input port of that name; `states_when_enabling`
    ("held" or "reset"), `outputs_when_disabled` ({output: "held" | "reset"}) and
    `initial_outputs` ({output: value}) say what the states and outputs do meanwhile."""

    def __init__(self, name: str = "subsystem", description: str = "", *,
                 enable: bool = False, trigger: str | None = None, reset: str | None = None,
                 action: bool = False, states_when_enabling: str = "held",
                 outputs_when_disabled: dict | None = None,
                 initial_outputs: dict | None = None):
        from .conditional import make_conditions
        super().__init__(name, description)
        self.exported_inputs: dict[str, list[str]] = {}
        self.exported_outputs: dict[str, str] = {}
        self.conditions = make_conditions(name, enable, trigger, reset, action,
                                          states_when_enabling, outputs_when_disabled,
                                          initial_outputs)

    def add_input(self, name: str, *destinations: str):
        """Export an input port `name` that feeds the inner inputs `destinations`."""
        check_name(name, "port")
        if name in self.exported_inputs or name in self.exported_outputs \
                or name in self.control_ports():
            raise DiagramError(f"{self.name}: port '{name}' declared twice")
        self.exported_inputs[name] = list(destinations)
        return self

    def add_output(self, name: str, source: str):
        """Export an output port `name` driven by the inner output `source`."""
        check_name(name, "port")
        if name in self.exported_inputs or name in self.exported_outputs:
            raise DiagramError(f"{self.name}: port '{name}' declared twice")
        self.exported_outputs[name] = source
        return self

    def control_ports(self) -> list[str]:
        """The inputs its conditional execution adds (enable, trigger, reset, action)."""
        return self.conditions.ports if self.conditions is not None else []

    def input_names(self) -> list[str]:
        return list(self.exported_inputs) + self.control_ports()

    def output_names(self) -> list[str]:
        return list(self.exported_outputs)
