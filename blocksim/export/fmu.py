"""`blocksim export-fmu FILE -o model.fmu [--fmi 2]`: a diagram file as a co-simulation FMU.

The FMU is built by pythonfmu3 (FMI 3.0) or pythonfmu (FMI 2.0), the well-kept
packagers of Python code as FMUs: a small generated slave class (below) and the
diagram file in the FMU's resources. Its inputs and outputs are the file's exported
`inputs`/`outputs`, its parameters the file's `parameters` given as numbers (those
given as expressions follow them). At each communication point the slave runs the
diagram through blocksim (fmu_runtime.py), so the FMU needs Python with blocksim
installed where it runs.
"""

from __future__ import annotations

import os
import re
import shutil
import sys
import tempfile

from ..atomic import write_atomic
from ..errors import BlocksimError

SLAVE = '''"""{description} -- written by blocksim export-fmu; runs {file} through blocksim."""
import os

from {package} import {base}, {causality}, {variability}, {real}{imports}
from blocksim.export.fmu_runtime import DiagramStepper

INPUTS = {inputs!r}
OUTPUTS = {outputs!r}
PARAMETERS = {parameters!r}


class {cls}({base}):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.description = {description!r}
        self.stepper = None
{time}        for name in INPUTS:
            setattr(self, name, 0.0)
            self.register_variable({real}(name, causality={causality}.input, start=0.0))
        for name in OUTPUTS:
            setattr(self, name, 0.0)
            self.register_variable({real}(name, causality={causality}.output{output_extra}))
        for name, value in PARAMETERS.items():
            setattr(self, name, value)
            self.register_variable({real}(name, causality={causality}.parameter,
                                          variability={variability}.fixed, start=value))

    def exit_initialization_mode(self):
        self.stepper = DiagramStepper(
            os.path.join(self.resources, {file!r}), INPUTS, OUTPUTS,
            {{n: getattr(self, n) for n in PARAMETERS}}, self._inputs(), {start!r})
        self._show(self.stepper.values)

    def do_step(self, current_time, step_size, *more):
        self._show(self.stepper.step(current_time, step_size, self._inputs()))
        return True

    def _inputs(self):
        return {{n: float(getattr(self, n)) for n in INPUTS}}

    def _show(self, values):
        for name, value in values.items():
            setattr(self, name, value)
'''

FMI = {
    3: dict(package="pythonfmu3", base="Fmi3Slave", causality="Fmi3Causality",
            variability="Fmi3Variability", real="Float64", imports="", output_extra="",
            time="        self.time = 0.0\n        self.register_variable(Float64(\"time\", "
                 "causality=Fmi3Causality.independent, variability=Fmi3Variability.continuous))\n"),
    2: dict(package="pythonfmu", base="Fmi2Slave", causality="Fmi2Causality",
            variability="Fmi2Variability", real="Real", time="",
            # pythonfmu writes no InitialUnknowns: outputs declared exact need none
            imports=", Fmi2Initial", output_extra=", initial=Fmi2Initial.exact, start=0.0"),
}


def export_fmu(path: str, out: str, fmi: int = 3, allow_outside: bool = False) -> str:
    """Write the diagram file `path` as a co-simulation FMU at `out`; returns `out`."""
    from ..files.loader import load
    diagram = load(path, allow_outside=allow_outside)
    inputs = list(getattr(diagram, "exported_inputs", {}) or {})
    outputs = list(getattr(diagram, "exported_outputs", {}) or {})
    if not outputs:
        raise BlocksimError(f"{path}: export-fmu needs a file with exported `outputs` (and "
                            f"`inputs`, if any): they become the FMU's ports")
    for name in inputs + outputs:
        if not name.isidentifier():
            raise BlocksimError(f"{path}: port '{name}' is not a name an FMU variable can "
                                f"have here (letters, digits, _)")
    texts = getattr(diagram, "expressions", {}) or {}
    parameters = {name: float(value) for name, value in (diagram.parameters or {}).items()
                  if name not in texts and isinstance(value, (int, float))
                  and not isinstance(value, bool)}
    sim = diagram.simulation or {}
    # the packagers import the slave as a module of this name, once per process: the
    # version in it lets an FMI 2 and an FMI 3 export of one file run side by side
    cls = re.sub(r"\W", "_", diagram.name) or "model"
    cls = (cls if cls[0].isalpha() else "m_" + cls) + f"_fmi{fmi}"
    packager = FMI[fmi]
    try:
        module = __import__(packager["package"] + ".builder", fromlist=["FmuBuilder"])
    except ImportError:
        raise BlocksimError(f"export-fmu --fmi {fmi} needs {packager['package']}: "
                            f"pip install blocksim[fmu]") from None
    with tempfile.TemporaryDirectory(prefix="blocksim-export-") as work:
        resource = os.path.join(work, "diagram.yaml")
        shutil.copyfile(path, resource)
        script = os.path.join(work, cls + ".py")
        with open(script, "w", encoding="utf-8") as f:
            f.write(SLAVE.format(cls=cls, description=diagram.description or diagram.name,
                                 file="diagram.yaml", inputs=inputs, outputs=outputs,
                                 parameters=parameters, start=float(sim.get("t_start") or 0.0),
                                 **packager))
        # the packagers import the script by its name: not an earlier one of that name
        sys.modules.pop(cls, None)
        built = module.FmuBuilder.build_FMU(script, dest=work, project_files=[resource])
        with open(built, "rb") as f:
            data = f.read()
    write_atomic(out, lambda f: f.write(data), binary=True)
    return out
