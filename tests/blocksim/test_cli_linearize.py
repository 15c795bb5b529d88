"""`blocksim linearize`: the printed summary, --json, --bode, --margins and the errors."""

import json
import math
import os

import numpy as np
import pytest

from blocksim.cli import main

DIAGRAMS = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "diagrams"))
MSD = os.path.join(DIAGRAMS, "msd.yaml")


def test_summary_has_poles_dc_gain_transfer_function_and_margins(capsys):
    # msd.yaml with k = 8: X/U = 1/(s² + 0.5 s + 8), poles with wn = √8, zeta = 0.25/√8;
    # DC gain 1/8. |L|² = 1/((8 − w²)² + 0.25 w²) < 1 for all w (the quadratic
    # W² − 15.75 W + 63 in W = w² has no real root) and the phase never reaches −180°:
    # no crossover, so no margin is finite
    code = main(["linearize", MSD, "--input", "u.out", "--output", "x.out", "--set", "k=8",
                 "--margins"])
    out = capsys.readouterr().out
    assert code == 0
    wn = math.sqrt(8)
    assert f"wn = {wn:.6g} rad/s  zeta = {0.25 / wn:.4g}" in out
    assert "DC gain: 0.125" in out
    assert "transfer function: (1) / (1 s^2 + 0.5 s + 8)" in out
    assert "gain margin: none: the phase never crosses -180 deg" in out
    assert "phase margin: none: the gain never crosses 1" in out


def test_json_and_bode(tmp_path, capsys):
    png = tmp_path / "bode.png"
    code = main(["linearize", MSD, "--input", "u.out", "--output", "x.out", "--json",
                 "--bode", str(png)])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    # m = 1, c = 0.5, k = 4 (msd.yaml): x = [v, x], v' = u − 0.5 v − 4 x
    assert data["A"] == [[-0.5, -4.0], [1.0, 0.0]] and data["B"] == [[1.0], [0.0]]
    assert data["states"] == ["v", "x"] and data["inputs"] == ["u.out"]
    np.testing.assert_allclose(sorted(p[1] for p in data["poles"]),
                               [-math.sqrt(4 - 0.0625), math.sqrt(4 - 0.0625)])
    assert set(data) == {"A", "B", "C", "D", "states", "inputs", "outputs", "poles"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_held_discrete_blocks_warn_and_errors_name_the_signal(capsys):
    code = main(["linearize", os.path.join(DIAGRAMS, "sampled_p.yaml"), "--input", "ref.out",
                 "--output", "y.out"])
    err = capsys.readouterr().err
    assert code == 0
    assert "blocksim linearize: warning: discrete blocks held at their values" in err
    code = main(["linearize", MSD, "--input", "u.out", "--output", "x.outt"])
    err = capsys.readouterr().err
    assert code == 1
    assert err.strip() == ("blocksim linearize: error: no signal 'x.outt' in model "
                           "'mass_spring_damper'. Did you mean 'x.out'?")
    code = main(["linearize", MSD, "--input", "u.out", "--output", "x.out", "--at", "soon"])
    assert code == 1
    assert "--at must be 'steady' or a time in s, got 'soon'" in capsys.readouterr().err


# ---- loop margins from the command line, against python-control's own margin() ---------
MOTOR_PI = os.path.join(DIAGRAMS, "motor_pi.yaml")


def _motor_pi_loop(control, Kp=100.0, Ki=200.0):
    """The loop transfer at u.out, built in python-control from the equations alone:
    PI controller C = Kp + Ki/s times dc_motor.yaml's V → ω, K/((J s + b)(L s + R) + K²)
    (J = 0.01, b = 0.1, K = 0.01, R = 1, L = 0.5)."""
    J, b, K, R, L = 0.01, 0.1, 0.01, 1.0, 0.5
    s = control.tf("s")
    return (Kp + Ki / s) * K / ((J * s + b) * (L * s + R) + K ** 2)


@pytest.mark.parametrize("sets", [[], ["--set", "Kp=0"]])
def test_open_loop_margins_match_python_control(capsys, sets):
    control = pytest.importorskip("control", reason="python-control is not installed")
    gm, pm, w_gm, w_pm = control.margin(_motor_pi_loop(control, Kp=0.0 if sets else 100.0))
    assert main(["linearize", MOTOR_PI, "--open-loop", "u.out", "--margins", "--json",
                 *sets]) == 0
    margins = json.loads(capsys.readouterr().out)["margins"]
    assert math.isclose(margins["phase_margin_deg"], pm, rel_tol=1e-9)
    assert math.isclose(margins["gain_crossover_rad_s"], w_pm, rel_tol=1e-9)
    assert main(["linearize", MOTOR_PI, "--open-loop", "u.out", "--margins", *sets]) == 0
    out = capsys.readouterr().out
    assert f"phase margin: {pm:.4g} deg at {w_pm:.6g} rad/s" in out and "nan" not in out
    if math.isinf(gm):    # Kp = 100: the zero at −2 keeps the phase above −180°
        assert margins["gain_margin"] is None
        assert "gain margin: none: the phase never crosses -180 deg" in out
    else:                 # Kp = 0: an integrator and two lags cross −180°
        assert math.isclose(margins["gain_margin"], gm, rel_tol=1e-9)
        assert math.isclose(margins["phase_crossover_rad_s"], w_gm, rel_tol=1e-9)
        assert (f"gain margin: {gm:.6g} ({20 * math.log10(gm):.4g} dB) at {w_gm:.6g} rad/s"
                in out)


def test_undefined_margins_are_said_in_words(capsys):
    # msd.yaml with k = 8 as a loop: |L| < 1 everywhere and the phase never reaches −180°
    # (see the first test); python-control agrees: both margins inf
    control = pytest.importorskip("control", reason="python-control is not installed")
    gm, pm, _, _ = control.margin(control.tf([1.0], [1.0, 0.5, 8.0]))
    assert math.isinf(gm) and math.isinf(pm)
    main(["linearize", MSD, "--input", "u.out", "--output", "x.out", "--set", "k=8",
          "--margins"])
    out = capsys.readouterr().out
    assert "gain margin: none: the phase never crosses -180 deg" in out
    assert "phase margin: none: the gain never crosses 1" in out
    assert "nan" not in out


def test_open_loop_needs_one_signal_and_inputs_need_outputs(capsys):
    assert main(["linearize", MOTOR_PI, "--input", "u.out"]) == 2
    assert capsys.readouterr().err.strip() == (
        "blocksim linearize: error: give --input and --output, or --open-loop SIG alone for "
        "the loop transfer at SIG")
    assert main(["linearize", MOTOR_PI, "--open-loop", "u.out", "--open-loop", "err.out"]) == 2
    assert "the loop transfer is taken at one signal" in capsys.readouterr().err


def test_bode_says_what_it_wrote_and_is_checked_first(tmp_path, capsys):
    png = tmp_path / "loop.png"
    assert main(["linearize", MOTOR_PI, "--open-loop", "u.out", "--bode", str(png)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[-1] == f"wrote the Bode plot of u.out from u.out to {png}"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["linearize", MOTOR_PI, "--open-loop", "u.out", "--bode",
                 str(tmp_path / "none" / "b.png")]) == 1
    assert "--bode" in capsys.readouterr().err and not (tmp_path / "none").exists()


def test_a_high_order_chain_prints_poles_and_zeros_not_polynomials(tmp_path, capsys):
    # 25 lags k/(s + k), k = 1..25, in a chain: poles −1..−25, no zeros, DC gain 1; its
    # denominator's coefficients reach 25! ≈ 1.6e25, printed they would say nothing
    n = 25
    blocks_text = "\n".join(f"  lag{k}: {{type: TransferFunction, num: [{k}.0], den: [1.0, {k}.0]}}"
                            for k in range(1, n + 1))
    wires = "\n".join(f"  - lag{k} -> lag{k + 1}" for k in range(1, n))
    path = tmp_path / "chain.yaml"
    path.write_text(f"name: chain\nblocks:\n  u: {{type: Constant, value: 0.0}}\n{blocks_text}\n"
                    f"connections:\n  - u -> lag1\n{wires}\n")
    assert main(["linearize", str(path), "--input", "u.out", "--output", f"lag{n}.out"]) == 0
    out = capsys.readouterr().out
    assert "s^" not in out and "e+" not in out
    assert (f"transfer function: order {n}, given by its poles (above) and zeros: "
            f"polynomials above order 20 are not printed") in out
    assert "zeros: none" in out and "DC gain: 1\n" in out
    poles = [float(line.split()[0]) for line in
             out.split(f"poles ({n}):\n")[1].split("DC gain")[0].splitlines()]
    np.testing.assert_allclose(poles, -np.arange(1.0, n + 1), rtol=1e-8)
