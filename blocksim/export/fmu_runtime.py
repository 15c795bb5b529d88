"""What runs inside an FMU that `blocksim export-fmu` wrote: the diagram, step by step.

`DiagramStepper(file, inputs, outputs, parameters, t0)` builds the diagram file (a
file with exported `inputs`/`outputs`) with its parameters overridden, feeds each
exported input from a HeldInput block whose value lives in the run's discrete state,
and `step(t, h, inputs)` runs the diagram from t to t + h with the inputs held,
continuing from the state the last step left: the integrator restarts at each
communication point, so on a fixed-step solver whose step divides h the values equal
one `blocksim run` of the file. The defaults a run takes from its span (a variable-step
solver's max_step, a fixed step's dt without sample times: (t_final − t_start)/50) are
the file's own run's, not a communication step's.
"""

from __future__ import annotations

import numpy as np

from ..block import Block
from ..diagram.builders import Diagram
from ..params import Number, Param
from ..sample_time import CONTINUOUS

_RUN_KEYS = ("t_start", "t_final", "output_step", "output_times", "log", "progress")


class HeldInput(Block):
    """An exported input of the FMU: its value (held between communication points)
    is the block's discrete state, set by the stepper before each step."""

    value = Param(Number(), 0.0, "the input's value at the start (the input's unit)")

    def setup(self):
        self.add_output("out", shape=())
        self.add_discrete_state(self.value)
        self.set_sample_time(CONTINUOUS)

    def outputs(self, t, u, x, d):
        return float(d)


class DiagramStepper:
    """A diagram file run one communication step at a time (see the module docstring)."""

    def __init__(self, path: str, inputs: list[str], outputs: list[str],
                 parameters: dict[str, float], start_inputs: dict[str, float], t0: float) -> None:
        from ..files.loader import load
        self.path, self.inputs, self.outputs = path, list(inputs), list(outputs)
        self.file_model = load(path, dict(parameters))
        self.options = {k: v for k, v in (self.file_model.simulation or {}).items()
                        if k not in _RUN_KEYS and v is not None}
        self.log = [f"model.{name}" for name in outputs]
        self._compile(start_inputs)
        self._span_defaults()
        self.state = None
        r = self._run(t0, t0 + 1e-9 * max(1.0, abs(t0)), None)
        self.values = {name: float(np.ravel(r[f"model.{name}"])[0]) for name in outputs}

    def _compile(self, inputs):
        wrapper = Diagram(f"{self.file_model.name}_fmu")
        wrapper.add("model", self.file_model)
        for name in self.inputs:
            wrapper.add(f"input_{name}", HeldInput(float(inputs.get(name, 0.0))))
            wrapper.connect(f"input_{name}", f"model.{name}")
        self.model = wrapper.compile()
        self.start_inputs = dict(inputs)
        self.slots = {cb.path[len("input_"):]: cb.d_start for cb in self.model.blocks
                      if cb.path.startswith("input_")}

    def _span_defaults(self):
        sim, o = self.file_model.simulation or {}, self.options
        if sim.get("t_final") is None:
            return
        span = float(sim["t_final"]) - float(sim.get("t_start") or 0.0)
        from ..solvers import get_solver
        if get_solver(o.get("solver") or ("rk4" if o.get("dt") else "rk45")).fixed_step:
            if o.get("dt") is None and not self.model.rates:
                o["dt"] = span / 50
        elif o.get("max_step") is None:
            o["max_step"] = span / 50

    def _run(self, t0, t1, state):
        from ..run.simulate import simulate
        return simulate(self.model, t_start=t0, t_final=t1, initial_state=state, log=self.log,
                        **self.options)

    def step(self, t: float, h: float, inputs: dict[str, float]) -> dict[str, float]:
        """The outputs at t + h, the inputs held from t."""
        if self.state is None:
            if inputs != self.start_inputs:   # set again after initialisation
                self._compile(inputs)
            state = None
        else:
            state = self.state.copy()
            state.t = t
            for name, value in inputs.items():
                state.d[self.slots[name]] = value
        r = self._run(t, t + h, state)
        self.state = r.final_state
        self.values = {name: float(np.ravel(r[f"model.{name}"])[-1]) for name in self.outputs}
        return self.values
