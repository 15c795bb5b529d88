"""Build the test FMUs from the C sources in this folder (no FMU is redistributable here).

`build_fmu(model, fmi, interfaces, folder)` compiles `<model>.c` with the FMI `fmi`
glue (fmi2.c / fmi3.c) by the system C compiler against the FMI headers FMPy's wheel
ships, writes the modelDescription.xml from MODELS below and zips both into
`<folder>/<model>_fmi<fmi>_<me|cs|mecs>.fmu`. `compiler()` is the compiler or None.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import uuid
import zipfile
from xml.sax.saxutils import quoteattr

HERE = os.path.dirname(os.path.abspath(__file__))

# (name, value reference, causality, variability, start, unit, derivative of vr or None)
MSD = dict(
    description="mass-spring-damper m x'' + c x' + k x = F",
    variables=[
        ("m", 0, "parameter", "fixed", 1.0, "kg", None),
        ("k", 1, "parameter", "fixed", 40.0, "N/m", None),
        ("c", 2, "parameter", "fixed", 0.8, "N.s/m", None),
        ("F", 3, "input", "continuous", 0.0, "N", None),
        ("x", 4, "local", "continuous", 1.0, "m", None),
        ("v", 5, "local", "continuous", 0.0, "m/s", None),
        ("der(x)", 6, "local", "continuous", None, "m/s", 4),
        ("der(v)", 7, "local", "continuous", None, "m/s2", 5),
        ("y", 8, "output", "continuous", None, "m", None),
        ("a", 9, "output", "continuous", None, "m/s2", None),
        ("F_max", 10, "parameter", "fixed", 1e3, "N", None),
    ],
    # output or derivative vr -> the state and input vrs it depends on
    dependencies={8: [4], 9: [3, 4, 5], 6: [5], 7: [3, 4, 5]},
    event_indicators=[],
    directional=True,   # msd.c's partial() gives fmi*GetDirectionalDerivative
    stop_time=3.0, step=1e-3)

BOUNCING_BALL = dict(
    description="a ball bouncing on the floor with restitution e",
    variables=[
        ("g", 0, "parameter", "fixed", 9.81, "m/s2", None),
        ("e", 1, "parameter", "fixed", 0.7, "1", None),
        ("h", 2, "local", "continuous", 1.0, "m", None),
        ("v", 3, "local", "continuous", 0.0, "m/s", None),
        ("der(h)", 4, "local", "continuous", None, "m/s", 2),
        ("der(v)", 5, "local", "continuous", None, "m/s2", 3),
        ("height", 6, "output", "continuous", None, "m", None),
    ],
    dependencies={6: [2], 4: [3], 5: []},
    event_indicators=[2],
    stop_time=2.0, step=1e-3)

VANDERPOL = dict(
    description="Van der Pol oscillator, stiff at mu = 1000",
    variables=[
        ("mu", 0, "parameter", "fixed", 1000.0, "1", None),
        ("x0", 1, "local", "continuous", 2.0, "1", None),
        ("x1", 2, "local", "continuous", 0.0, "1", None),
        ("der(x0)", 3, "local", "continuous", None, "1", 1),
        ("der(x1)", 4, "local", "continuous", None, "1", 2),
        ("y", 5, "output", "continuous", None, "1", None),
    ],
    dependencies={5: [1], 3: [2], 4: [1, 2]},
    event_indicators=[],
    directional=True,   # vanderpol.c's partial() gives fmi*GetDirectionalDerivative
    stop_time=3000.0, step=1.0)

TIMER = dict(
    description="a ramp whose slope flips at t = T, 2T, ... and which resets at reset_at",
    variables=[
        ("T", 0, "parameter", "fixed", 0.3, "s", None),
        ("reset_at", 1, "parameter", "fixed", 0.0, "m", None),
        ("x", 2, "local", "continuous", 0.0, "m", None),
        ("der(x)", 3, "local", "continuous", None, "m/s", 2),
        ("level", 4, "local", "discrete", 1.0, "m/s", None),
        ("flips", 5, "output", "discrete", None, "1", None),
        ("y", 6, "output", "continuous", None, "m", None),
        ("run", 7, "input", "discrete", True, "1", None),
        ("limit", 8, "parameter", "fixed", 0, "1", None),
    ],
    types={5: "Integer", 7: "Boolean", 8: "Integer"},   # the others are Real / Float64
    dependencies={6: [2], 5: [], 3: [7]},
    event_indicators=[],
    stop_time=1.0, step=1e-2)

MODELS = {"msd": MSD, "bouncing_ball": BOUNCING_BALL, "vanderpol": VANDERPOL, "timer": TIMER}
PLATFORM = {2: "linux64", 3: "x86_64-linux"}


def compiler() -> str | None:
    """The system C compiler (cc or gcc), or None."""
    return shutil.which("cc") or shutil.which("gcc")


def fmpy_headers() -> str:
    """The folder of the FMI 2 and 3 headers FMPy's wheel ships."""
    import fmpy
    return os.path.join(os.path.dirname(fmpy.__file__), "c-code")


def build_fmu(model: str, fmi: int, interfaces: tuple[str, ...], folder: str,
              directional: bool = True) -> str:
    """Compile and zip the FMU; returns its path. interfaces: ("me",), ("cs",) or both;
    directional=False: the model description does not offer the directional derivatives
    the C code has (the same binary, for comparing with finite differences)."""
    folder = os.path.abspath(folder)   # the compiler runs in this folder, not the caller's
    os.makedirs(folder, exist_ok=True)
    tag = ("mecs" if len(interfaces) == 2 else interfaces[0]) + ("" if directional else "_nodd")
    path = os.path.join(folder, f"{model}_fmi{fmi}_{tag}.fmu")
    if os.path.exists(path):
        return path
    library = os.path.join(folder, f"{model}_fmi{fmi}.so")
    if not os.path.exists(library):
        sources = [f"fmi{fmi}.c"] + (["fmi3_unsupported.c"] if fmi == 3 else [])
        subprocess.run([compiler(), "-std=c99", "-shared", "-fPIC", "-O2", "-I", fmpy_headers(),
                        f'-DMODEL_SOURCE="{model}.c"', *[os.path.join(HERE, s) for s in sources],
                        "-o", library], check=True, cwd=HERE)
    xml = model_description(model, fmi, interfaces, directional)
    tmp = path + ".part"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", xml)
        z.write(library, f"binaries/{PLATFORM[fmi]}/{model}.so")
    os.replace(tmp, path)
    return path


def model_description(model: str, fmi: int, interfaces: tuple[str, ...],
                      directional: bool = True) -> str:
    """The modelDescription.xml of `model` for FMI `fmi` (2 or 3); directional=False
    leaves out the directional derivatives the model offers."""
    spec = MODELS[model]
    token = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"blocksim-test-{model}")) + "}"
    units = sorted({v[5] for v in spec["variables"]})
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    head = (f'<fmiModelDescription fmiVersion="{fmi}.0" modelName="{model}" '
            f'description={quoteattr(spec["description"])} generationTool="blocksim tests" ')
    n_z = len(spec["event_indicators"])
    lines.append(head + (f'guid="{token}" numberOfEventIndicators="{n_z}">'
                         if fmi == 2 else f'instantiationToken="{token}">'))
    if "me" in interfaces:
        flag = "providesDirectionalDerivative" + ("s" if fmi == 3 else "")
        offers = f' {flag}="true"' if spec.get("directional") and directional else ""
        lines.append(f'  <ModelExchange modelIdentifier="{model}"{offers}/>')
    if "cs" in interfaces:
        lines.append(f'  <CoSimulation modelIdentifier="{model}" '
                     f'canHandleVariableCommunicationStepSize="true"/>')
    lines.append("  <UnitDefinitions>")
    lines += [f"    <Unit name={quoteattr(u)}/>" for u in units]
    lines.append("  </UnitDefinitions>")
    lines.append(f'  <DefaultExperiment startTime="0" stopTime="{spec["stop_time"]}" '
                 f'stepSize="{spec["step"]}"/>')
    lines.append("  <ModelVariables>")
    index = {}
    if fmi == 3:
        lines.append('    <Float64 name="time" valueReference="1000" causality="independent" '
                     'variability="continuous"/>')
    for k, (name, vr, causality, variability, start, unit, der) in enumerate(spec["variables"]):
        index[vr] = k + 1
        attrs = (f'name={quoteattr(name)} valueReference="{vr}" causality="{causality}" '
                 f'variability="{variability}"')
        if start is not None:
            attrs += ' initial="exact"' if causality != "input" else ""
        elif causality == "output" or der is not None:
            attrs += ' initial="calculated"'
        kind = spec.get("types", {}).get(vr, "Real")
        text = ("true" if start else "false") if kind == "Boolean" else repr(start)
        if fmi == 2:
            real = f'unit={quoteattr(unit)}' if kind == "Real" else ""
            real += f' start="{text}"' if start is not None else ""
            real += f' derivative="{index[der]}"' if der is not None else ""
            lines.append(f"    <ScalarVariable {attrs}><{kind} {real.strip()}/></ScalarVariable>")
        else:
            attrs += f' unit={quoteattr(unit)}' if kind == "Real" else ""
            attrs += f' start="{text}"' if start is not None else ""
            attrs += f' derivative="{der}"' if der is not None else ""
            tag = {"Real": "Float64", "Integer": "Int32"}.get(kind, kind)
            lines.append(f"    <{tag} {attrs}/>")
    lines.append("  </ModelVariables>")
    lines.append("  <ModelStructure>")
    outputs = [v[1] for v in spec["variables"] if v[2] == "output"]
    derivatives = [v[1] for v in spec["variables"] if v[6] is not None]
    deps = spec["dependencies"]
    if fmi == 2:
        def unknown(vr):
            return (f'      <Unknown index="{index[vr]}" '
                    f'dependencies="{" ".join(str(index[d]) for d in deps[vr])}"/>')
        lines += ["    <Outputs>", *map(unknown, outputs), "    </Outputs>"]
        lines += ["    <Derivatives>", *map(unknown, derivatives), "    </Derivatives>"]
        lines += ["    <InitialUnknowns>", *map(unknown, outputs + derivatives),
                  "    </InitialUnknowns>"]
    else:
        def unknown(tag, vr):
            return (f'    <{tag} valueReference="{vr}" '
                    f'dependencies="{" ".join(map(str, deps[vr]))}"/>')
        lines += [unknown("Output", vr) for vr in outputs]
        lines += [unknown("ContinuousStateDerivative", vr) for vr in derivatives]
        lines += [unknown("InitialUnknown", vr) for vr in outputs + derivatives]
        lines += [f'    <EventIndicator valueReference="{vr}"/>' for vr in spec["event_indicators"]]
    lines.append("  </ModelStructure>")
    lines.append("</fmiModelDescription>")
    return "\n".join(lines) + "\n"
