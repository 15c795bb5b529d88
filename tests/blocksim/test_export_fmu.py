"""`blocksim export-fmu`: the exported FMU checked by FMPy and run against blocksim itself."""

import os
import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy", reason="FMPy is not installed (pip install blocksim[fmu])")
from fmpy.validation import validate_fmu  # noqa: E402

import blocks  # noqa: E402
import blocksim  # noqa: E402

FILE = os.path.join(os.path.dirname(__file__), os.pardir, "fmus", "msd_export.yaml")
H = 0.01          # communication step (s); the file's rk4 step 1e-3 divides it
FORCE = 0.5       # N, the exported input held


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from blocksim.cli import main
    folder = tmp_path_factory.mktemp("exported")
    paths = {}
    for fmi in (2, 3):
        packager = "pythonfmu3" if fmi == 3 else "pythonfmu"
        pytest.importorskip(packager, reason=f"{packager} is not installed (pip install "
                                             f"blocksim[fmu])")
        paths[fmi] = str(folder / f"msd{fmi}.fmu")
        assert main(["export-fmu", FILE, "-o", paths[fmi], "--fmi", str(fmi)]) == 0
    return paths


def _reference(times, file=FILE, **overrides):
    """The file itself run by blocksim with its own `simulation` settings, its input F fed
    the same constant force."""
    model = blocksim.load(file, overrides)
    d = blocksim.Diagram("reference")
    d.add("f", blocks.Constant(FORCE))
    d.add("model", model)
    d.connect("f", "model.F")
    options = blocksim.RunOptions.from_mapping(model.simulation)
    return blocksim.simulate(d, options, t_final=float(times[-1]), output_times=times)


ADAPTIVE = {"rk45": "{solver: rk45, rtol: 1.0e-6, atol: 1.0e-8}",
            "radau": "{solver: radau, rtol: 1.0e-6, atol: 1.0e-8}"}


@pytest.fixture(scope="module")
def adaptive(tmp_path_factory):
    """The MSD file under each adaptive solver of ADAPTIVE, and its FMI 3 export:
    {solver: (file, fmu)}."""
    from blocksim.cli import main
    pytest.importorskip("pythonfmu3", reason="pythonfmu3 is not installed (pip install "
                                             "blocksim[fmu])")
    folder = tmp_path_factory.mktemp("adaptive")
    text = open(FILE, encoding="utf-8").read()
    fixed = "simulation: {t_final: 2.0, solver: rk4, dt: 1.0e-3}"
    assert fixed in text and "name: msd_export\n" in text
    made = {}
    for solver, settings in ADAPTIVE.items():
        # a name of its own: a process runs one exported model of a name (docs/fmu.md)
        path = folder / f"msd_{solver}.yaml"
        path.write_text(text.replace("name: msd_export\n", f"name: msd_export_{solver}\n")
                        .replace(fixed, "simulation: {t_final: 2.0, " + settings[1:]))
        out = str(folder / f"msd_{solver}.fmu")
        assert main(["export-fmu", str(path), "-o", out]) == 0
        made[solver] = (str(path), out)
    return made


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpy_validates_the_exported_fmu(exported, fmi):
    assert validate_fmu(exported[fmi]) == []
    md = fmpy.read_model_description(exported[fmi])
    ports = {(v.name, v.causality) for v in md.modelVariables if v.causality != "independent"}
    assert ports == {("F", "input"), ("y", "output"), ("a", "output"), ("m", "parameter"),
                     ("k", "parameter"), ("c", "parameter")}


@pytest.mark.parametrize("fmi", [2, 3])
def test_exported_fmu_under_fmpy_equals_blocksim_run(exported, fmi):
    # the reference: blocksim's own run of the file; on the file's fixed step (which
    # divides the communication step) the restarts at communication points change nothing
    force = np.array([(0.0, FORCE)], dtype=[("time", float), ("F", float)])
    r = fmpy.simulate_fmu(exported[fmi], stop_time=0.5, output_interval=H, input=force,
                          start_values={"m": 3.0}, output=["y", "a"])
    ref = _reference(r["time"], m=3.0)
    np.testing.assert_allclose(r["y"], ref["model.y"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(r["a"], ref["model.a"], rtol=0, atol=1e-9)


@pytest.mark.parametrize("solver", list(ADAPTIVE))
def test_exported_fmu_on_an_adaptive_solver_equals_blocksim_run_to_its_tolerance(adaptive,
                                                                                solver):
    # the reference: blocksim's own run of the file (one integration over 2 s); inside
    # the FMU the solver restarts at every communication point, so the two agree to the
    # file's tolerance, rtol·max|value| + atol (rtol 1e-6, atol 1e-8), not to rounding
    file, exported = adaptive[solver]
    force = np.array([(0.0, FORCE)], dtype=[("time", float), ("F", float)])
    r = fmpy.simulate_fmu(exported, stop_time=2.0, output_interval=H, input=force,
                          start_values={"m": 3.0}, output=["y", "a"])
    ref = _reference(r["time"], file, m=3.0)
    for name in ("y", "a"):
        bound = 1e-6 * np.max(np.abs(ref[f"model.{name}"])) + 1e-8
        np.testing.assert_allclose(r[name], ref[f"model.{name}"], rtol=0, atol=bound)
    # the FMU's solver takes the file's own max_step ((t_final − t_start)/50, as the
    # run's), not one from a communication step's span
    from blocksim.export.fmu_runtime import DiagramStepper
    stepper = DiagramStepper(file, ["F"], ["y", "a"], {}, {"F": FORCE}, 0.0)
    assert stepper.options["max_step"] == ref.stats["max_step"] == 2.0 / 50


def test_exported_fmu_imported_back_equals_the_original_diagram(exported):
    d = blocksim.Diagram("round_trip")
    d.add("f", blocks.Constant(FORCE))
    d.add("plant", blocks.FMU(exported[3], step=H))
    d.connect("f", "plant.F")
    times = np.round(np.arange(0.0, 0.3 + H / 2, H), 12)
    r = blocksim.simulate(d, t_final=0.3, output_times=times)
    np.testing.assert_allclose(r["plant.y"], _reference(times)["model.y"], rtol=0, atol=1e-9)


def test_export_fmu_command_says_what_it_wrote(tmp_path, capsys):
    from blocksim.cli import main
    out = str(tmp_path / "msd.fmu")
    assert main(["export-fmu", FILE, "-o", out]) == 0
    assert capsys.readouterr().out == f"wrote {out} (FMI 3.0 co-simulation)\n"
    assert validate_fmu(out) == []


def test_export_needs_exported_outputs(tmp_path):
    plain = os.path.join(os.path.dirname(__file__), os.pardir, os.pardir, "diagrams", "msd.yaml")
    from blocksim.export.fmu import export_fmu
    with pytest.raises(blocksim.BlocksimError) as info:
        export_fmu(plain, str(tmp_path / "x.fmu"))
    assert str(info.value) == (f"{plain}: export-fmu needs a file with exported `outputs` (and "
                               f"`inputs`, if any): they become the FMU's ports")
