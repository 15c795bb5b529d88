"""Conditional subsystems (Simulink's enabled, triggered, resettable and action subsystems):
their settings, and the engine block that controls one.

A `Subsystem` made with `enable=True`, `trigger="rising"`, `reset="level"` or
`action=True` gets an input port of that name; flattening puts a `SubsystemControl`
under the subsystem's own path, which that port feeds. The control block has no
outputs: it watches its inputs with zero-crossing signals (located like any other) and,
at the events they cause, sets the flags in its discrete state that the compiled passes
read to decide whether the blocks inside run (blocksim/compiler/contexts.py). Its
discrete state is the run's, like every state: nothing is kept in the Model.

Semantics, from MathWorks' pages "Using Enabled Subsystems", "Using Triggered
Subsystems", "Using Resettable Subsystems", "If Action Subsystem" and "Merge"
(docs/diagram-format.md, "Conditional subsystems"):

- enable: the contents run while enable > 0; the sign change is an event.
- trigger: the contents run once at each edge; rising is a change from < 0 to >= 0 or
  from 0 to > 0 (falling the mirror image), located as a zero crossing.
- enable and trigger: an edge runs the contents only while enable > 0.
- reset: an edge (or, for `level`, the time while reset > 0) returns every state inside
  to its initial value; the contents always run.
- action: the contents run while their If or SwitchCase output is the active one (> 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from ..block import Block
from ..errors import DiagramError
from ..params import Flag, Param, Text

EDGES = ("rising", "falling", "either")
RESET_KINDS = EDGES + ("level",)
HOLD_OR_RESET = ("held", "reset")
CONTROL_PORTS = ("enable", "trigger", "reset", "action")
CONDITION_KEYS = ("enable", "trigger", "reset", "action", "states_when_enabling",
                  "outputs_when_disabled", "initial_outputs")

# the control block's discrete state: the flags the compiled passes and the loop read
RUNS = 0       # 1.0 while (enabled, action) or just when (triggered) the contents run
ENABLED = 1    # 1.0 while enable > 0 (or the action is active)
HELD = 2       # 1.0 while a `level` reset holds the states at their initial values
PENDING = 3    # 1.0 from a reset edge until the loop has reset the states


@dataclass(frozen=True)
class Conditions:
    """How a subsystem executes: the keys of docs/diagram-format.md's "Conditional
    subsystems" (`Subsystem(..., enable=True, ...)` takes the same names)."""

    enable: bool = False
    trigger: str | None = None
    reset: str | None = None
    action: bool = False
    states_when_enabling: str = "held"
    outputs_when_disabled: Mapping[str, str] = field(default_factory=dict)
    initial_outputs: Mapping[str, Any] = field(default_factory=dict)

    @property
    def ports(self) -> list[str]:
        """The control input ports, in the order the control block has them."""
        return [p for p, on in zip(CONTROL_PORTS, (self.enable, self.trigger, self.reset,
                                                   self.action)) if on]

    @property
    def conditional(self) -> bool:
        """Whether the contents run only sometimes (a resettable one always runs)."""
        return bool(self.enable or self.trigger or self.action)

    @property
    def kind(self) -> str:
        """'enabled', 'triggered', 'enabled and triggered', 'resettable' or 'action'."""
        if self.action:
            return "action"
        if self.enable and self.trigger:
            return "enabled and triggered"
        if self.trigger:
            return "triggered"
        return "enabled" if self.enable else "resettable"

    def settings(self) -> dict:
        """The keys that differ from the defaults, as a file writes them."""
        out = {}
        for key in CONDITION_KEYS:
            value = getattr(self, key)
            default = Conditions.__dataclass_fields__[key]
            default = default.default_factory() if callable(default.default_factory) \
                else default.default
            if value != default:
                out[key] = dict(value) if isinstance(value, Mapping) else value
        return out


def make_conditions(name: str, enable=False, trigger=None, reset=None, action=False,
                    states_when_enabling="held", outputs_when_disabled=None,
                    initial_outputs=None) -> Conditions | None:
    """The checked Conditions of subsystem `name` (None if it always runs); a DiagramError
    says which setting is wrong."""
    where = f"subsystem '{name}'"
    enable = _flag(where, "enable", enable)
    action = _flag(where, "action", action)
    trigger = _choice(where, "trigger", trigger, EDGES)
    reset = _choice(where, "reset", reset, RESET_KINDS)
    states = _choice(where, "states_when_enabling", states_when_enabling, HOLD_OR_RESET)
    outputs = _mapping(where, "outputs_when_disabled", outputs_when_disabled)
    for port, value in outputs.items():
        _choice(where, f"outputs_when_disabled: {port}", value, HOLD_OR_RESET)
    initial = {}
    for port, value in _mapping(where, "initial_outputs", initial_outputs).items():
        try:
            initial[port] = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise DiagramError(f"{where}: initial_outputs: {port} must be a number or an "
                               f"array of numbers, got {value!r}") from None
        if not np.all(np.isfinite(initial[port])):
            raise DiagramError(f"{where}: initial_outputs: {port} must be finite, got {value!r}")
    if action and (enable or trigger):
        raise DiagramError(f"{where}: an action subsystem cannot also have an enable or a "
                           f"trigger (as in Simulink); use one of them")
    if reset and (enable or trigger or action):
        raise DiagramError(f"{where}: a resettable subsystem (reset: {reset}) cannot also be "
                           f"enabled, triggered or an action subsystem (as in Simulink)")
    if not (enable or trigger or reset or action):
        if states != "held" or outputs or initial:
            given = [k for k, v in (("states_when_enabling", states != "held"),
                                    ("outputs_when_disabled", outputs),
                                    ("initial_outputs", initial)) if v]
            raise DiagramError(f"{where}: {', '.join(given)} applies to a conditional "
                               f"subsystem; give enable, trigger, reset or action too")
        return None
    if not (enable or action):
        if states != "held":
            raise DiagramError(f"{where}: states_when_enabling applies to an enabled or an "
                               f"action subsystem; a triggered one keeps its states between "
                               f"edges and a resettable one resets them on its reset")
        reset_outputs = [p for p, v in outputs.items() if v == "reset"]
        if reset_outputs:
            raise DiagramError(f"{where}: outputs_when_disabled: {reset_outputs[0]}: reset "
                               f"applies to an enabled or an action subsystem; a "
                               f"{'triggered' if trigger else 'resettable'} one holds its "
                               f"outputs (as in Simulink)")
    return Conditions(enable, trigger, reset, action, states,
                      MappingProxyType(dict(outputs)), MappingProxyType(initial))


def _flag(where, key, value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise DiagramError(f"{where}: {key} must be true or false, got {value!r}")


def _choice(where, key, value, choices):
    if value is None or value is False:
        return None if key in ("trigger", "reset") else "held"
    if value not in choices:
        raise DiagramError(f"{where}: {key} must be one of {', '.join(choices)}, got {value!r}")
    return value


def _mapping(where, key, value):
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise DiagramError(f"{where}: {key} must map output names to values, got {value!r}")
    return dict(value)


# ---- the control block's kernels (accelerated mode: block contract point 11) ------------

def control_crossings(t, u, x, d, signal_kinds):
    """The control inputs' zero-crossing signals: for an enable, an action or a `level`
    reset ±1 by whether it is > 0 (its sign change is the event; bisection locates it);
    for a trigger or an edge reset the signal itself, so an edge is exactly the engine's
    crossing in that direction (Simulink's: from < 0 to >= 0, or from 0 to > 0)."""
    g = np.empty(signal_kinds.size)
    for i in range(signal_kinds.size):
        v = u[i]
        if signal_kinds[i] > 0.5:
            g[i] = v
        else:
            g[i] = 1.0 if v > 0.0 else -1.0
    return g


def control_update(t, u, x, d):
    """After the updates of a major step: a triggered subsystem's run is over."""
    new = d.copy()
    new[RUNS] = 0.0
    return new


class SubsystemControl(Block):
    """The engine block under a conditional subsystem's path that decides when its
    contents run (made by flattening; see the module docstring)."""

    enable = Param(Flag(), False, "an enable input: the contents run while it is > 0")
    trigger = Param(Text(("", *EDGES)), "", "a trigger input and its edge, or '' for none")
    reset = Param(Text(("", *RESET_KINDS)), "", "a reset input and its kind, or '' for none")
    action = Param(Flag(), False, "an action input (an If or SwitchCase output)")

    def setup(self):
        ports = [p for p, on in zip(CONTROL_PORTS, (self.enable, self.trigger, self.reset,
                                                    self.action)) if on]
        for port in ports:
            self.add_input(port, shape=())
        self.add_discrete_state(np.zeros(4))
        kinds, directions = [], []
        for port in ports:
            edge = {"trigger": self.trigger, "reset": self.reset}.get(port)
            located = edge in EDGES
            kinds.append(1.0 if located else 0.0)
            directions.append(edge if located else "either")
        self.add_zero_crossings(len(ports), directions)
        self.add_kernel("zero_crossings", control_crossings, np.array(kinds))
        if self.trigger:
            self.add_kernel("update", control_update)

    @classmethod
    def of(cls, conditions: Conditions) -> SubsystemControl:
        return cls(enable=conditions.enable, trigger=conditions.trigger or "",
                   reset=conditions.reset or "", action=conditions.action)

    def _values(self, u):
        return dict(zip(self.input_names(), (float(v) for v in u)))

    def initial_conditions(self, t, u, x, d):
        """The flags at the start of a run, from the control inputs then: enabled (or
        active) if > 0; a triggered subsystem has not run; a `level` reset > 0 holds."""
        values, new = self._values(u), np.zeros(4)
        if self.enable or self.action:
            new[ENABLED] = 1.0 if values["enable" if self.enable else "action"] > 0 else 0.0
            new[RUNS] = 0.0 if self.trigger else new[ENABLED]
        if self.reset == "level":
            new[HELD] = 1.0 if values["reset"] > 0 else 0.0
        return None, new

    def event(self, t, u, x, d, fired):
        """The flags after the control inputs' crossings `fired` (in input order)."""
        values = self._values(u)
        hit = dict(zip(self.input_names(), (bool(f) for f in fired)))
        new = np.array(d, dtype=float)
        if self.enable or self.action:
            new[ENABLED] = 1.0 if values["enable" if self.enable else "action"] > 0 else 0.0
            if not self.trigger:
                new[RUNS] = new[ENABLED]
        if self.trigger and hit["trigger"] and (not self.enable or new[ENABLED] > 0.5):
            new[RUNS] = 1.0
        if self.reset == "level":
            held = 1.0 if values["reset"] > 0 else 0.0
            if held > new[HELD]:
                new[PENDING] = 1.0
            new[HELD] = held
        elif self.reset and hit["reset"]:
            new[PENDING] = 1.0
        return None, new

    def has_update(self) -> bool:
        return bool(self.trigger)
