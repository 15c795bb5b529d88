"""Start-up: the quick commands import none of the heavy libraries; --version; the run's
header comes before the simulation."""

import json
import os
import re
import subprocess
import sys

import pytest

import blocksim.run.simulate  # noqa: F401 (the module, for the spy below)
from blocksim.cli import main

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
MSD = os.path.join(ROOT, "diagrams", "msd.yaml")
HEAVY = ("scipy", "matplotlib", "sympy", "networkx")

PROBE = """
import json, sys
from blocksim.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as exc:
    code = exc.code
heavy = sorted({m.split(".")[0] for m in sys.modules} & set(%r))
print(json.dumps({"code": code, "heavy": heavy}), file=sys.stderr)
""" % (HEAVY,)


def imported_by(*argv):
    proc = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True,
                          timeout=120)
    return json.loads(proc.stderr.strip().splitlines()[-1])


@pytest.mark.parametrize("argv, code", [
    (["--help"], 0), (["blocks"], 0), (["blocks", "HydraulicCylinder"], 0),
    (["blocks", "SeaState"], 0), (["run"], 2), (["run", "x.yaml", "--rtol", "small"], 2),
    (["frobnicate"], 2), (["--version"], 0)])
def test_quick_commands_import_no_heavy_library(argv, code):
    assert imported_by(*argv) == {"code": code, "heavy": []}


def test_version_is_the_packages():
    """The version pyproject.toml declares (the installed metadata comes from it)."""
    text = open(os.path.join(ROOT, "pyproject.toml"), encoding="utf-8").read()
    version = re.search(r'^version = "([^"]+)"', text, flags=re.M).group(1)
    proc = subprocess.run([sys.executable, "-m", "blocksim.cli", "--version"],
                          capture_output=True, text=True, timeout=120)
    assert (proc.returncode, proc.stdout) == (0, f"blocksim {version}\n")


def test_the_header_is_printed_before_simulating(monkeypatch, capsys):
    seen = {}
    module = sys.modules["blocksim.run.simulate"]    # blocksim.simulate is the function
    real = module.simulate

    def spy(*args, **kwargs):
        seen["before"] = capsys.readouterr().out
        return real(*args, **kwargs)
    monkeypatch.setattr(module, "simulate", spy)
    assert main(["run", MSD, "--t-final", "1"]) == 0
    # 7 blocks and 2 states: msd.yaml's u, sum, acc, v, x, c, k and its two integrators
    header = "mass_spring_damper (%s): 7 blocks, 2 continuous states, 0 discrete states\n" % MSD
    assert seen["before"] == header
    rest = capsys.readouterr().out
    assert rest.startswith("solver rk45") and "final values:" in rest


def test_the_package_pickles_by_name_for_dask():
    """cloudpickle (Dask's) sends a function with the modules it reads; the lazy package
    must travel by name, as a plain module does, and arrive as the same module."""
    import pickle

    import cloudpickle

    import blocksim
    assert pickle.loads(cloudpickle.dumps(blocksim)) is blocksim
    fn = pickle.loads(cloudpickle.dumps(lambda: blocksim.simulate))
    assert fn() is blocksim.simulate
