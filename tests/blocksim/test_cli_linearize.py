"""`blocksim linearize`: the printed summary, --json, --bode, --margins and the errors."""

import json
import math
import os

import numpy as np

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
    assert "gain margin: inf (inf dB) at nan rad/s" in out
    assert "phase margin: nan deg at nan rad/s" in out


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
