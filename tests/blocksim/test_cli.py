"""The `blocksim` command, run as a subprocess on the example diagrams."""

import os
import subprocess
import sys

import numpy as np
import pytest

import blocksim
from blocksim import Result, simulate

DIAGRAMS = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "diagrams"))


def blocksim_cmd(*args, cwd=None):
    """Run `python -m blocksim.cli ARGS`; returns (exit code, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "blocksim.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=120)
    return proc.returncode, proc.stdout, proc.stderr


def test_run_saves_what_the_python_api_computes(tmp_path):
    path = os.path.join(DIAGRAMS, "msd.yaml")
    out, png = tmp_path / "msd.npz", tmp_path / "msd.png"
    code, stdout, stderr = blocksim_cmd("run", path, "--set", "k=8", "--set", "acc.gain=2/m",
                                        "--out", out, "--plot", png)
    assert code == 0, stderr
    saved = Result.load(out)
    expected = simulate(blocksim.load(path, {"k": 8, "acc.gain": "2/m"}))
    np.testing.assert_array_equal(saved.t, expected.t)
    np.testing.assert_array_equal(saved["x.out"], expected["x.out"])
    assert saved.parameters["k"] == 8.0
    assert saved.meta["log"] == ["x.out", "v.out"]
    # the one-screen summary: solver, statistics, final values of the logged signals
    assert f"{expected.stats['steps']} steps" in stdout
    assert f"{expected.stats['rhs_evaluations']} RHS evaluations" in stdout
    assert f"x.out  {expected['x.out'][-1]:.6g}" in stdout
    assert "solver rk45 (rtol 1e-06" in stdout
    assert png.stat().st_size > 10_000


def test_run_options_override_the_file_and_included_parameters(tmp_path):
    path = os.path.join(DIAGRAMS, "motor_pi.yaml")
    out = tmp_path / "m.npz"
    code, stdout, stderr = blocksim_cmd("run", path, "--set", "motor.J=0.02", "--solver", "rk4",
                                        "--dt", "0.001", "--t-final", "1", "--out", out, "--quiet")
    assert code == 0, stderr
    assert stdout == ""                 # --quiet
    saved = Result.load(out)
    expected = simulate(blocksim.load(path, {"motor.J": 0.02}), solver="rk4", dt=0.001,
                        t_final=1.0)
    assert saved.stats["solver"] == "rk4" and saved.t[-1] == 1.0
    np.testing.assert_array_equal(saved["motor.omega"], expected["motor.omega"])


def test_check_prints_the_schedule_and_errors_exit_1_without_traceback(tmp_path):
    code, stdout, stderr = blocksim_cmd("check", os.path.join(DIAGRAMS, "sampled_p.yaml"))
    assert code == 0, stderr
    assert "discrete 0.25 s" in stdout and "sorted order" in stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("blocks:\n  g: {type: Gian}\n")
    code, stdout, stderr = blocksim_cmd("check", bad)
    assert code == 1
    assert stderr == (f"blocksim check: error: {bad}:2: block 'g': unknown block type 'Gian'. "
                      f"Did you mean 'Gain'?\n")
    code, _, stderr = blocksim_cmd("check", bad, "--debug")
    assert code == 1 and "Traceback" in stderr and "DiagramFileError" in stderr


def test_compile_errors_point_into_the_file(tmp_path):
    # an unconnected input is found by compile (the engine), which names the block's origin
    bad = tmp_path / "open.yaml"
    bad.write_text("blocks:\n  g: {type: Gain}\n")
    code, _, stderr = blocksim_cmd("check", bad)
    assert code == 1 and "Traceback" not in stderr
    assert stderr.startswith(f"blocksim check: error: unconnected input: 'g.in' (Gain at {bad}:2)")


def test_usage_errors_exit_2():
    assert blocksim_cmd("run")[0] == 2
    assert blocksim_cmd("frobnicate")[0] == 2
    assert blocksim_cmd()[0] == 2


def test_blocks_lists_and_describes():
    code, stdout, _ = blocksim_cmd("blocks")
    assert code == 0 and "Integrator" in stdout and "ZeroOrderHold" in stdout
    code, stdout, _ = blocksim_cmd("blocks", "Step")
    assert code == 0 and "step_time" in stdout and "[s]" in stdout    # parameters with units
    code, _, stderr = blocksim_cmd("blocks", "Stpe")
    assert code == 1 and "Did you mean" in stderr and "'Step'" in stderr


def test_plot_and_draw_write_images(tmp_path):
    path = os.path.join(DIAGRAMS, "two_lags.yaml")
    out = tmp_path / "r.npz"
    assert blocksim_cmd("run", path, "--out", out, "--quiet")[0] == 0
    code, stdout, stderr = blocksim_cmd("plot", out, "--signals", "lag1.y,lag2.y",
                                        "-o", tmp_path / "p.png")
    assert code == 0, stderr
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, _, stderr = blocksim_cmd("plot", out, "--signals", "lag3.y")
    assert code == 1 and "no signal 'lag3.y'" in stderr
    code, stdout, stderr = blocksim_cmd("draw", path, "-o", tmp_path / "d.svg", "--depth", "0")
    assert code == 0, stderr
    svg = (tmp_path / "d.svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "lag1" in svg


@pytest.mark.parametrize("argv", [["run", "x.yaml", "--set", "novalue"]])
def test_bad_set_syntax_is_an_error(argv, tmp_path):
    code, _, stderr = blocksim_cmd(*argv, cwd=tmp_path)
    assert code == 1 and "--set expects NAME=VALUE, got 'novalue'" in stderr


def test_a_failed_run_saves_the_partial_result(tmp_path):
    # x' = x^2, x(0) = 1 has the solution 1/(1 - t), which leaves every bound at t = 1 s
    path = tmp_path / "blow.yaml"
    path.write_text("blocks:\n  sq: {type: Product, ops: '**'}\n  x: {type: Integrator, x0: 1.0}\n"
                    "connections:\n  - x -> sq.in1\n  - x -> sq.in2\n  - sq -> x\n"
                    "simulation: {t_final: 2, solver: rk45}\n")
    out = tmp_path / "blow.npz"
    code, _, stderr = blocksim_cmd("run", path, "--out", out)
    assert code == 1 and "Traceback" not in stderr
    assert f"is saved in {out}" in stderr
    partial = Result.load(out)
    assert 0.99 < partial.t[-1] < 1.0
    np.testing.assert_allclose(partial["x.out"][:10], 1 / (1 - partial.t[:10]), rtol=1e-3)
