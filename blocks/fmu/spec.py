"""What an FMU block knows of its FMU: ports, states, event indicators, start values.

Built once per block from the unpacked archive (archive.py) and FMPy's reading of the
model description; it holds no instance (instance.py holds those, per run). It pickles
as its file and settings, so a Dask worker re-opens (and unpacks) the FMU itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .archive import FmuRefused, open_fmu

REAL_TYPES = ("Real", "Float64", "Float32")
INTEGER_TYPES = ("Integer", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64",
                 "UInt64")
VALUE_TYPES = REAL_TYPES + INTEGER_TYPES + ("Boolean",)   # what blocksim connects and sets


@dataclass(frozen=True)
class Port:
    """An FMU input or output: name, value reference, shape, unit, description, and its
    FMI type (a signal is a float: an integer or boolean port rounds or tests it ≠ 0)."""
    name: str
    vr: int
    shape: tuple
    unit: str
    doc: str
    depends_on: tuple | None = None   # outputs: the input names it reads (None: all)
    type: str = "Float64"

    @property
    def real(self) -> bool:
        return self.type in REAL_TYPES

    @property
    def size(self) -> int:
        return math.prod(self.shape)


class FmuSpec:
    """The FMU file `path` opened for `interface` with parameter `parameters`."""

    def __init__(self, path: str, interface: str, parameters: dict, step: float | None) -> None:
        self.settings = (path, interface, dict(parameters), step)
        archive = open_fmu(path)
        d = archive.description
        self.path, self.folder, self.description, self.version = (
            path, archive.folder, d, archive.version)
        offered = [name for name, kind in (("model-exchange", d.modelExchange),
                                           ("co-simulation", d.coSimulation)) if kind]
        if interface == "auto":
            interface = offered[0]
        elif interface not in offered:
            raise FmuRefused(f"{path}: offers no {interface} (it offers {', '.join(offered)})")
        self.interface = interface
        self.instance_name = d.modelName or "fmu"
        variables = {v.name: v for v in d.modelVariables}
        self.variables = variables
        self.inputs = [self._port(v) for v in d.modelVariables if v.causality == "input"]
        outputs = {u.variable.name: u for u in d.outputs}
        self.outputs = []
        for v in d.modelVariables:
            if v.causality == "output":
                unknown = outputs.get(v.name)
                deps = None if unknown is None or unknown.dependencies is None else tuple(
                    dep.name for dep in unknown.dependencies if dep.causality == "input")
                self.outputs.append(self._port(v, deps))
        self.n_states = len(d.derivatives) if interface == "model-exchange" else 0
        self.n_indicators = (d.numberOfEventIndicators or 0) if interface == "model-exchange" else 0
        self.directional = interface == "model-exchange" and archive.directional
        self.state_vrs = [u.variable.derivative.valueReference for u in d.derivatives]
        self.derivative_vrs = [u.variable.valueReference for u in d.derivatives]
        self.x0 = [_start(u.variable.derivative) for u in d.derivatives] if self.n_states else []
        self.parameter_names = [v.name for v in d.modelVariables
                                if v.causality == "parameter" and v.variability != "constant"]
        self.start_values, self.start_types = [], []
        for name, value in parameters.items():
            if name not in self.parameter_names:
                from blocksim.errors import did_you_mean
                raise FmuRefused(f"{path} has no parameter '{name}'."
                                 + did_you_mean(name, self.parameter_names))
            kind = variables[name].type
            if kind not in VALUE_TYPES:
                raise FmuRefused(f"{path}: parameter '{name}' is of type {kind}; blocksim "
                                 f"sets real, integer and boolean parameters only")
            if kind not in REAL_TYPES and not (float(value).is_integer() and (
                    kind != "Boolean" or value in (0, 1))):
                raise FmuRefused(f"{path}: parameter '{name}' is of type {kind}: give "
                                 f"{'0 or 1' if kind == 'Boolean' else 'a whole number'}, "
                                 f"not {value!r}")
            self.start_values.append((variables[name].valueReference, float(value)))
            self.start_types.append(kind)
        cs = d.coSimulation
        default = d.defaultExperiment.stepSize if d.defaultExperiment else None
        self.step = step if step is not None else (float(default) if default else None)
        if interface == "co-simulation" and not self.step:
            raise FmuRefused(f"{path}: give the communication step `step` (s): the FMU "
                             f"names no default step size")
        self.can_vary_step = bool(cs and cs.canHandleVariableCommunicationStepSize)

    def _port(self, v, deps=None) -> Port:
        if v.type not in VALUE_TYPES:
            raise FmuRefused(f"{self.path}: {v.causality} '{v.name}' is of type {v.type}; "
                             f"blocksim connects real, integer and boolean ports only")
        shape = tuple(int(dim.start) if dim.start is not None else int(
            _start(dim.variable)) for dim in (v.dimensions or ()))
        return Port(v.name, v.valueReference, shape, v.unit or
                    (v.declaredType.unit if v.declaredType is not None else "") or "",
                    v.description or "", deps, v.type)

    def __reduce__(self):
        return (FmuSpec, self.settings)


def _start(variable) -> float:
    value = getattr(variable, "start", None)
    try:
        return float(value) if value is not None else 0.0
    except (TypeError, ValueError):
        return 0.0
