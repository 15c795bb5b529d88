"""Conditional execution (Simulink's Ports & Subsystems): If, SwitchCase and Merge.

An If or a SwitchCase chooses, at major steps, which of its action outputs is active
(1.0; the others 0.0); an action subsystem (`Subsystem(..., action=True)`, `action: true`
in a file) runs while the output driving its `action` port is active. The choice is the
block's mode: decided at major steps and held through solver steps, each condition's
change a zero crossing, so a switch of branch is located exactly. A Merge gives the
output of whichever of its driving conditional subsystems ran most recently; the engine
decides that (blocksim/compiler/contexts.py), so a Merge accepts only outputs of
conditional subsystems whose outputs are held.

From MathWorks' pages "If", "Switch Case", "If Action Subsystem" and "Merge".
"""

from __future__ import annotations

import re

import numpy as np

from blocksim import REQUIRED, Array, Block, Data, Flag, Kernel, Number, Param
from blocksim.errors import ExpressionError
from blocksim.files.expressions import Expression

from ._if_kernel import evaluate_truth, if_functions
from ._util import shape_error

INPUT_NAME = re.compile(r"u([0-9]+)\Z")


def action_output(t, u, x, d, m, index):
    """Kernel: an action output, 1.0 while the block's choice (its mode) is `index`."""
    return 1.0 if m == index else 0.0


def _condition_list(value):
    if isinstance(value, str) or not isinstance(value, (list, tuple)) or not value or \
            not all(isinstance(v, (str, int, float)) and not isinstance(v, bool) for v in value):
        raise ValueError(f"expected a non-empty list of conditions such as ['u1 > 0'], got "
                         f"{value!r}")
    return [str(v) for v in value]


class If(Block):
    """Activates the action output of the first condition that holds (Simulink's If).

    `conditions` are expressions of the inputs u1..un (and t), read by blocksim's
    restricted evaluator: ["u1 > 0", "u2 < -1"] gives outputs if1, if2 and, unless
    `show_else` is false, else. At each major step exactly one output is 1.0 (none when
    no condition holds and there is no else), the others 0.0; an output drives an action
    subsystem's `action` port. Each condition's change of truth is a zero crossing."""

    conditions = Param(Data(check=_condition_list, description="list of expressions"),
                       REQUIRED, "the conditions of u1..un, tried in order (if, elseif, ...)")
    inputs = Param(Number(min=1, max=64, integer=True), 1, "number of inputs in1..inn")
    show_else = Param(Flag(), True, "an `else` output, active when no condition holds")

    example = {"conditions": ["u1 > 0"]}
    action_outputs = True   # its outputs may drive action subsystems (contexts.py)

    def check(self):
        names = {f"u{k}" for k in range(1, self.inputs + 1)} | {"t"}
        self._expressions = []
        for j, text in enumerate(self.conditions):
            try:
                expression = Expression(text, allowed=names)
            except ExpressionError as exc:
                missing = sorted(n for n in _names(text) - names if INPUT_NAME.match(n))
                if missing:
                    self.fail("conditions", f"entry {j + 1} {text!r} reads {missing[0]}, but "
                                            f"the block has inputs in1..in{self.inputs} (u1.."
                                            f"u{self.inputs}); raise `inputs` or fix the name")
                self.fail("conditions", f"entry {j + 1} is not valid: {exc}")
            self._expressions.append(expression)

    def setup(self):
        for k in range(1, self.inputs + 1):
            self.add_input(f"in{k}", shape=(), doc=f"u{k} of the conditions")
        names = [f"if{j + 1}" for j in range(len(self.conditions))]
        if self.show_else:
            names.append("else")
        for j, name in enumerate(names):
            self.add_output(name, shape=(), calc=Kernel(action_output, float(j)),
                            doc="1.0 while active, else 0.0 (an action signal)")
        self.add_modes(-1.0)
        self.add_zero_crossings(len(self.conditions), "either")
        self._otherwise = float(len(self.conditions)) if self.show_else else -1.0
        made = if_functions(self._expressions, self.inputs)
        if made is not None:
            modes, crossings = made
            self.add_kernel("modes", modes, self._otherwise)
            self.add_kernel("zero_crossings", crossings)

    def _truth(self, t, u):
        return evaluate_truth(self._expressions, self.inputs, t, u)

    def modes(self, t, u, x, d, m):
        """The index of the first condition that holds (else the else output, or −1)."""
        if "modes" in self.kernels:
            return self.kernels["modes"](t, u, x, d, m)
        g = self._truth(t, u)
        true = np.nonzero(g > 0)[0]
        return float(true[0]) if true.size else self._otherwise

    def zero_crossings(self, t, u, x, d, m):
        if "zero_crossings" in self.kernels:
            return self.kernels["zero_crossings"](t, u, x, d, m)
        return self._truth(t, u)


def _names(text) -> set:
    import ast
    try:
        return {n.id for n in ast.walk(ast.parse(text.strip(), mode="eval"))
                if isinstance(n, ast.Name)}
    except (SyntaxError, RecursionError, ValueError):
        return set()


def _case_list(value):
    if isinstance(value, (str, bool)) or not isinstance(value, (list, tuple)) or not value:
        raise ValueError(f"expected a non-empty list of cases such as [1, [2, 3]], got {value!r}")
    cases = []
    for entry in value:
        items = entry if isinstance(entry, (list, tuple)) else [entry]
        if not items or any(isinstance(v, bool) or not isinstance(v, (int, float)) or
                            float(v) != int(v) for v in items):
            raise ValueError(f"each case must be an integer or a list of integers, got "
                             f"{entry!r}")
        cases.append([int(v) for v in items])
    return cases


def switch_case_modes(t, u, x, d, m, values, owners, otherwise):
    """Kernel: the case whose values hold the input rounded toward zero, else `otherwise`."""
    v = np.trunc(u[0])
    for j in range(values.size):
        if values[j] == v:
            return owners[j]
    return otherwise


def switch_case_crossings(t, u, x, d, m, values, owners, n_cases):
    """Kernel: per case +1.0 while the input (rounded toward zero) is one of its values,
    else −1.0: a change of case is a sign change, located by bisection."""
    g = np.full(int(n_cases), -1.0)
    v = np.trunc(u[0])
    for j in range(values.size):
        if values[j] == v:
            g[int(owners[j])] = 1.0
    return g


class SwitchCase(Block):
    """Activates the action output of the case that holds the input (Simulink's Switch
    Case): the input rounded toward zero is looked up in `cases`, a list whose entries are
    an integer or a list of integers, giving outputs case1..casek and, unless
    `show_default` is false, default (active when no case holds)."""

    cases = Param(Data(check=_case_list, description="list of integers or lists of integers"),
                  REQUIRED, "the integer values of each case, in order")
    show_default = Param(Flag(), True, "a `default` output, active when no case holds")

    example = {"cases": [1, [2, 3]]}
    action_outputs = True

    def check(self):
        seen = {}
        for j, case in enumerate(self.cases):
            for v in case:
                if v in seen:
                    self.fail("cases", f"lists {v} in case {seen[v] + 1} and case {j + 1}")
                seen[v] = j

    def setup(self):
        self.add_input("in", shape=(), doc="rounded toward zero to an integer")
        names = [f"case{j + 1}" for j in range(len(self.cases))]
        if self.show_default:
            names.append("default")
        for j, name in enumerate(names):
            self.add_output(name, shape=(), calc=Kernel(action_output, float(j)),
                            doc="1.0 while active, else 0.0 (an action signal)")
        self.add_modes(-1.0)
        values = np.array([v for case in self.cases for v in case], dtype=float)
        owners = np.array([j for j, case in enumerate(self.cases) for _ in case], dtype=float)
        otherwise = float(len(self.cases)) if self.show_default else -1.0
        self.add_zero_crossings(len(self.cases), "either")
        self.add_kernel("modes", switch_case_modes, values, owners, otherwise)
        self.add_kernel("zero_crossings", switch_case_crossings, values, owners,
                        float(len(self.cases)))


def merge_output(t, u, x, d, m, initial):
    """Kernel: the input whose driving subsystem ran most recently (the mode), else
    `initial` before any ran."""
    if m < 0.0:
        return initial
    return u[int(m)]


class Merge(Block):
    """out = the input whose driving conditional subsystem ran most recently (Simulink's
    Merge): for If/SwitchCase action subsystems, the active branch's output. Its inputs
    must be outputs of conditionally executed subsystems that hold their outputs when
    disabled; anything else is refused when the diagram compiles. Where several run at
    one instant, the last input in port order wins."""

    inputs = Param(Number(min=1, max=64, integer=True), 2, "number of inputs in1..inn")
    initial = Param(Array(), 0.0, "the output before any driving subsystem has run "
                                  "(broadcast to the inputs' shape)", unit="in")

    merge_inputs = True   # the engine decides its mode: the input that ran last

    def setup(self):
        for k in range(1, self.inputs + 1):
            self.add_input(f"in{k}")
        self.add_output("out", shape=self._shape)
        self.add_modes(-1.0)

    def _shape(self, shapes):
        first = shapes["in1"]
        for k in range(2, self.inputs + 1):
            if shapes[f"in{k}"] != first:
                raise shape_error(self, f"all inputs must have one shape; in1 has {first}, "
                                        f"in{k} has {shapes[f'in{k}']}")
        try:
            np.broadcast_to(self.initial, first)
        except ValueError:
            raise shape_error(self, f"initial of shape {self.initial.shape} does not fit "
                                    f"the inputs' shape {first}") from None
        return first

    def shape_kernels(self, input_shapes):
        shape = input_shapes[0]
        initial = (float(self.initial) if shape == () else
                   np.ascontiguousarray(np.broadcast_to(self.initial, shape), dtype=float))
        return {"outputs": Kernel(merge_output, initial)}
