"""An FMU in a diagram: the test mass-spring-damper FMU under a PID position loop.

Builds the FMI 3 model-exchange FMU from tests/fmus/ (needs a C compiler and FMPy:
`pip install blocksim[fmu]`), writes a diagram file that names it, runs it under radau
and plots the position. Usage: python examples/fmu_demo.py [FOLDER] (default: a new
temporary folder); it writes FOLDER/fmu_demo.yaml and FOLDER/fmu_demo.png.
"""

import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)   # the test FMUs' builder lives in tests/fmus/

import blocksim  # noqa: E402
from blocksim.present.plotting import plot_result  # noqa: E402
from tests.fmus.build import build_fmu, compiler  # noqa: E402

DIAGRAM = """\
# A PID loop holding the MSD FMU's position at 0.5 m (the FMU: m x'' + c x' + k x = F).
name: fmu_demo
blocks:
  ref:   {type: Step, step_time: 0.5, initial: 0.0, final: 0.5}   # m
  err:   {type: Sum, signs: "+-"}
  pid:   {type: PID, Kp: 200.0, Ki: 400.0, Kd: 20.0}  # N/m, N/(m s), N s/m
  plant: {type: FMU, path: FMU_FILE, parameters: {m: 2.0, k: 40.0}}
connections:
  - ref -> err.in1
  - err -> pid -> plant.F
  - plant.y -> err.in2
simulation: {t_final: 5.0, solver: radau, rtol: 1.0e-6}
log: [ref.out, plant.y]
"""


def main(folder):
    if compiler() is None:
        sys.exit("fmu_demo: no C compiler (cc/gcc) to build the test FMU")
    fmu = build_fmu("msd", 3, ("me", "cs"), folder)
    path = os.path.join(folder, "fmu_demo.yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(DIAGRAM.replace("FMU_FILE", os.path.basename(fmu)))
    result = blocksim.simulate(blocksim.load(path))
    print(f"x(5 s) = {result['plant.y'][-1]:.6f} m after {result.stats['steps']} steps")
    plot_result(result, path=os.path.join(folder, "fmu_demo.png"),
                title="MSD FMU under PID control")
    return path


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="fmu_demo-"))
