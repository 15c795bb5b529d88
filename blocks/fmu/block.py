"""The FMU block: a Functional Mock-up Unit (FMI 2.0 or 3.0) in a diagram, through FMPy.

Model exchange: the FMU's continuous states are the block's continuous state, so every
solver integrates them. Its event indicators are zero crossings, plus one last signal:
`t_next − t` for the FMU's next time event, negative when `completedIntegratorStep`
(called at each major step, in `update`) asks for event mode, so that step event fires
at the start of the next step. A state, time or step event re-initialises through event
mode (`event`). Each output's feedthrough comes from the model description's
ModelStructure. Co-simulation: a discrete block at the communication step whose
`update` calls `doStep`; its outputs are held (no feedthrough). The live instance is
per run (instance.py).
"""

from __future__ import annotations

from functools import partial

import numpy as np

from blocksim import Block, Data, FilePath, Number, Param, Text
from blocksim.block import Unavailable
from blocksim.sample_time import CONTINUOUS
from blocksim.errors import BlocksimError, StopSimulation

from .archive import FmuRefused
from .instance import FmuCallError, instance, new_instance
from .spec import FmuSpec

INTERFACES = ("auto", "co-simulation", "model-exchange")


class FmuError(BlocksimError):
    """An FMU's call failed during a run (the engine adds the block and the time)."""


def _parameters(value):
    if value is None:
        return {}
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise ValueError(f"expected a mapping of FMU parameter names to numbers, got {value!r}")
    for name, v in value.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"expected a number for FMU parameter '{name}', got {v!r}")
    return dict(value)


class FMU(Block):
    """A Functional Mock-up Unit (FMI 2.0/3.0, model exchange or co-simulation) as a block.

    Ports are the FMU's causality input and output variables, by name, with their units.
    Its shared library is foreign code: blocksim runs it because the diagram names the file.
    """

    ports_from_file = True   # the block reference's instance (no file) has no ports

    path = Param(FilePath(optional=True), None,
                 "the .fmu file (relative to the diagram file when loaded from one); "
                 "without one (the block reference's instance) the block has no ports")
    interface = Param(Text(INTERFACES), "auto",
                      "auto (model exchange if offered), co-simulation or model-exchange")
    parameters = Param(Data(_parameters, "mapping of FMU parameter names to numbers",
                            values_evaluated=True), None,
                       "start values of the FMU's parameters, by name (in a file, numbers "
                       "or expressions of its parameters)")
    step = Param(Number(min=0, min_exclusive=True, optional=True), None,
                 "co-simulation communication step (s); default: the FMU's own", unit="s")

    def check(self):
        self.spec = None
        if self.path is None:
            return
        try:
            self.spec = FmuSpec(self.path, self.interface, self.parameters or {}, self.step)
        except FileNotFoundError:
            self.fail("path", f"names no file: {self.path}")
        except OSError as exc:
            self.fail("path", f"could not be read: {exc.strerror or exc}: {self.path}")
        except FmuRefused as exc:
            self.fail("path" if "parameter '" not in str(exc) else "parameters",
                      f"refused: {exc}")

    def setup(self):
        spec = self.spec
        if spec is None:
            return
        self.in_ports = spec.inputs
        for p in spec.inputs:
            self.add_input(p.name, shape=p.shape, doc=p.doc, unit=p.unit)
        cs = spec.interface == "co-simulation"
        for k, p in enumerate(spec.outputs):
            feeds = False if cs else (list(p.depends_on) if p.depends_on is not None else True)
            # each port its own calc: the engine then judges loops per port
            calc = None if cs else partial(self._output, k)
            self.add_output(p.name, shape=p.shape, feedthrough=feeds, calc=calc, doc=p.doc,
                            unit=p.unit)
        sizes = [p.size for p in spec.outputs]
        self.out_slices = np.cumsum([0] + sizes)
        if cs:
            self.add_discrete_state(np.zeros(1 + sum(sizes)))
            self.set_sample_time(spec.step, name="step")
        else:
            if spec.n_states:
                self.add_continuous_state(np.array(spec.x0, dtype=float), shape=(spec.n_states,))
            else:   # an FMU of outputs only: still evaluated at every instant
                self.set_sample_time(CONTINUOUS)
            self.add_discrete_state(np.zeros(1))
            self.add_zero_crossings(spec.n_indicators + 1, "either")

    def has_update(self) -> bool:
        return self.spec is not None   # doStep / completedIntegratorStep; none without a file

    def describe(self) -> str:
        """The FMU's ports, parameters and interface, one per line."""
        spec = self.spec
        if spec is None:
            return "FMU without a file"
        lines = [f"FMU {spec.path}: FMI {spec.version}, {spec.interface}"
                 + (f", step {spec.step:g} s" if spec.interface == "co-simulation" else
                    f", {spec.n_states} states, {spec.n_indicators} event indicators")]
        lines += [f"  input  {p.name} [{p.unit or '-'}] {p.doc}".rstrip() for p in spec.inputs]
        lines += [f"  output {p.name} [{p.unit or '-'}] {p.doc}".rstrip() for p in spec.outputs]
        lines += [f"  parameter {name}" for name in spec.parameter_names]
        return "\n".join(lines)

    # ---- the run ---------------------------------------------------------------------
    def _instance(self, t, d):
        found = instance(int(np.ravel(d)[0]), self.spec, t)
        if found is None:
            raise FmuError(f"the FMU {self.spec.path}'s co-simulation instance is gone "
                                  f"(a run continued from a saved state in another process); "
                                  f"rerun from the start")
        return found

    def _call(self, what, t, function, *args):
        try:
            return function(*args)
        except FmuCallError as exc:
            raise FmuError(f"the FMU {self.spec.path} failed {what}: {exc}") from None

    def initial_conditions(self, t, u, x, d):
        key = self._call("to initialise", t, new_instance, self.spec, t)
        if self.spec.interface == "co-simulation":
            fmu = self._instance(t, [key])
            return None, np.concatenate([[key], self._read_outputs(t, fmu)])
        fmu = self._instance(t, [key])
        if not self.spec.n_states:
            return None, np.array([key])
        return self._call("to initialise", t, fmu.states, self.spec.n_states), np.array([key])

    def _read_outputs(self, t, fmu):
        return self._call("to give its outputs", t, fmu.get, self.spec.outputs)

    def _split(self, values):
        outs = [np.asarray(values[a:b]).reshape(p.shape) if p.shape else float(values[a])
                for p, a, b in zip(self.spec.outputs, self.out_slices, self.out_slices[1:])]
        return outs[0] if len(outs) == 1 else tuple(outs)

    def _at(self, t, u, x, d, what):
        fmu = self._instance(t, d)
        ports = [None if isinstance(v, Unavailable) else p for v, p in zip(u, self.in_ports)]
        self._call(what, t, fmu.set_point, t, u, ports, x)
        return fmu

    def outputs(self, t, u, x, d):
        return self._split(np.ravel(d)[1:])   # co-simulation: the held outputs

    def _output(self, k, t, u, x, d):
        """Model exchange: output port k at the point (its own feedthrough)."""
        fmu = self._at(t, u, x, d, "to give its outputs")
        p = self.spec.outputs[k]
        value = self._call("to give its outputs", t, fmu.get, [p])
        return value.reshape(p.shape) if p.shape else float(value[0])

    def derivatives(self, t, u, x, d):
        fmu = self._at(t, u, x, d, "to give its derivatives")
        return self._call("to give its derivatives", t, fmu.derivatives, self.spec.n_states)

    def zero_crossings(self, t, u, x, d):
        fmu = self._at(t, u, x, d, "to give its event indicators")
        z = self._call("to give its event indicators", t, fmu.event_indicators,
                       self.spec.n_indicators)
        if fmu.step_event:   # completedIntegratorStep asked for event mode: fire now
            return np.append(z, -1.0)
        return np.append(z, fmu.next_event - t if np.isfinite(fmu.next_event) else 1.0)

    def solver_jacobian(self) -> bool:
        """The implicit solvers take the FMU's directional derivatives where it has them."""
        spec = self.spec
        return (spec is not None and spec.directional
                and all(p.real and not p.shape for p in spec.inputs + spec.outputs))

    def jacobian(self, t, u, x, d):
        """(A, B, C, D) from the FMU's directional derivatives where it provides them (for
        real scalar ports), else None: the engine differentiates the callbacks."""
        spec = self.spec
        if not self.solver_jacobian():
            return None
        fmu = self._at(t, u, x, d, "to give its directional derivatives")
        xs, ins = spec.state_vrs, [p.vr for p in spec.inputs]
        outs = [p.vr for p in spec.outputs]
        get = fmu.directional
        return tuple(self._call("to give its directional derivatives", t, get, rows, cols)
                     for rows, cols in ((spec.derivative_vrs, xs), (spec.derivative_vrs, ins),
                                        (outs, xs), (outs, ins)))

    def event(self, t, u, x, d, fired):
        fmu = self._at(t, u, x, d, "in event mode")
        fmu.step_event = False
        if self._call("in event mode", t, fmu.event):
            raise StopSimulation(f"the FMU {self.spec.path} asked to terminate at t = {t:.9g} s")
        if not self.spec.n_states:
            return None, None
        return self._call("in event mode", t, fmu.states, self.spec.n_states), None

    def update(self, t, u, x, d):
        if self.spec.interface == "co-simulation":
            fmu = self._instance(t, d)
            if abs(fmu.time - t) > 1e-9 * max(1.0, abs(t)):
                raise FmuError(f"the FMU {self.spec.path}'s co-simulation instance is at "
                               f"t = {fmu.time:.9g} s, not at the run's time: a saved state "
                               f"is continued once, from the end of the run that made it")
            self._call("to take its inputs", t, fmu.set_inputs, u, self.in_ports)
            self._call("its step", t, fmu.do_step, t, self.spec.step)
            return np.concatenate([np.ravel(d)[:1], self._read_outputs(t, fmu)])
        fmu = self._at(t, u, x, d, "to complete a step")
        enter, stop = self._call("to complete a step", t, fmu.completed_step)
        fmu.step_event = fmu.step_event or enter
        if stop:
            raise StopSimulation(f"the FMU {self.spec.path} asked to terminate at t = {t:.9g} s")
        return None
