"""The unit of every signal of a compiled model, for plot axes.

A signal's unit is, first, the one a diagram file gives its block's output (`unit:`,
kept in `block.output_units`); else its port's declared unit when that is absolute SI
text ('m', 'Pa'); else the port's rule over its inputs' units, which a block declares
as the port's unit:

- `in` (or another input's name): that input's unit (a delay, a hold, a saturation);
- `inputs`: the unit the inputs with a known unit share (a Sum, a Switch); none if they
  differ;
- `∫in·dt`: the input's unit times s, `m/s` giving `m` (an Integrator);
- `in/s`: the input's unit per s, `m` giving `m/s` (a Derivative).

Anything else (a Gain, whose gain has a unit of its own) gives no unit. Rules are
followed through the wiring with a work list, so a chain of any length costs one visit
per signal and rule (and a loop whose rule would grow for ever is cut off).
"""

from __future__ import annotations

import re
from collections import deque

RULES = ("inputs", "∫in·dt", "in/s")
_RELATIVE = re.compile(r"(?<![A-Za-z])(in\d*|out|any|inputs)(?![A-Za-z])|∫")


def is_absolute(unit) -> bool:
    """Whether `unit` is SI text fit for an axis, not a rule or a unit relative to a signal."""
    return isinstance(unit, str) and bool(unit.strip()) and not _RELATIVE.search(unit)


def integrated(unit: str) -> str:
    """The unit of ∫ x dt for x in `unit`: one '/s' less, else '·s' more."""
    for per, less in (("/s²", "/s"), ("/s^2", "/s"), ("/s", "")):
        if unit.endswith(per):
            return unit[: -len(per)] + less or "1"
    return "s" if unit == "1" else f"{unit}·s"


def differentiated(unit: str) -> str:
    """The unit of dx/dt for x in `unit`: one '·s' less, else '/s' more."""
    if unit == "s":
        return "1"
    if unit.endswith("·s"):
        return unit[:-2]
    if unit.endswith("/s"):
        return unit + "²"
    return "1/s" if unit == "1" else f"{unit}/s"


def signal_units(model) -> dict[str, str]:
    """{signal name: unit, '' where none is known} of a compiled model."""
    units = [""] * len(model.signals)
    rules = {}                       # signal id -> (rule, the block's input signal ids by port)
    readers = {}                     # signal id -> the signal ids whose rule reads it
    for sig in model.signals:
        cb = model.blocks[sig.block]
        port = cb.block.output_ports[sig.port]
        given = (getattr(cb.block, "output_units", None) or {}).get(port.name)
        if given:
            units[sig.id] = given
        elif is_absolute(port.unit):
            units[sig.id] = port.unit
        elif port.unit:
            inputs = dict(zip(cb.block.input_names(), cb.inputs))
            rules[sig.id] = (port.unit, inputs)
            for sid in inputs.values():
                if sid is not None:
                    readers.setdefault(sid, []).append(sig.id)
    todo = deque(rules)
    budget = 4 * len(rules) + 4   # a rule round a loop (∫ of a sum of itself) must end
    while todo and budget:
        budget -= 1
        sid = todo.popleft()
        new = _apply(*rules[sid], units)
        if new and new != units[sid]:
            units[sid] = new
            todo.extend(r for r in readers.get(sid, ()) if not units[r] or r in rules)
    return {sig.name: units[sig.id] for sig in model.signals}


def _apply(rule: str, inputs: dict, units: list) -> str:
    known = {name: units[sid] for name, sid in inputs.items() if sid is not None and units[sid]}
    if rule == "inputs":
        shared = set(known.values())
        return shared.pop() if len(shared) == 1 else ""
    if rule == "∫in·dt":
        return integrated(known["in"]) if "in" in known else ""
    if rule == "in/s":
        return differentiated(known["in"]) if "in" in known else ""
    return known.get(rule, "")
