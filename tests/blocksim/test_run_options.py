"""Run settings: impossible values refused where they are given (simulate(), a file's
`simulation:`, `blocksim run`), and the options files and the command can set."""

import numpy as np
import pytest

import blocks
from blocksim import BlocksimError, DiagramError, Diagram, load, simulate
from blocksim.cli import main
from blocksim.files.loader import parse_overrides
from engine_helpers import first_order_lag_loop

# Each would hang (NaN or zero tolerances), run wrongly (a negative or infinite
# tolerance) or disable a guard (infinite event count): the exact message names the rule.
REFUSED = [
    ({"rtol": 0.0}, "rtol (a relative tolerance) must be between 2.22e-14 and 1, got 0.0"),
    ({"rtol": float("nan")}, "rtol (a relative tolerance) must be between 2.22e-14 and 1, got nan"),
    ({"rtol": -1.0}, "rtol (a relative tolerance) must be between 2.22e-14 and 1, got -1.0"),
    ({"rtol": 1e-16}, "rtol (a relative tolerance) must be between 2.22e-14 and 1, got 1e-16"),
    ({"atol": 0.0, "rtol": 0.0}, "rtol (a relative tolerance) must be between"),
    ({"atol": float("inf")}, "atol (an absolute tolerance) must be positive and finite, got inf"),
    ({"atol": 0.0}, "atol (an absolute tolerance) must be positive and finite, got 0.0"),
    ({"max_step": 0.0}, "max_step (the largest step, s) must be positive (inf: no bound), got 0.0"),
    ({"first_step": float("nan")}, "first_step (the first step, s) must be positive and finite, "
                                   "got nan"),
    ({"max_consecutive_events": float("inf")},
     "max_consecutive_events (a count of events) must be a positive whole number, got inf"),
    ({"max_consecutive_events": float("nan")},
     "max_consecutive_events (a count of events) must be a positive whole number, got nan"),
    ({"max_consecutive_events": 2.5}, "must be a positive whole number, got 2.5"),
    ({"t_final": float("inf")}, "t_final (the final time, s) must be finite, got inf"),
]


@pytest.mark.parametrize("options,message", REFUSED)
def test_impossible_settings_are_refused_by_simulate(options, message):
    options = {"t_final": 1.0, "solver": "rk45", **options}
    with pytest.raises(BlocksimError) as err:
        simulate(first_order_lag_loop(), **options)
    assert message in str(err.value)


def test_max_step_is_accepted_as_infinite():
    r = simulate(first_order_lag_loop(), t_final=1.0, max_step=float("inf"))
    assert r.stats["max_step"] == float("inf")


LAG_FILE = """\
name: lag
simulation:
  t_final: 1.0
  SETTING
blocks:
  u: {type: Constant, value: 1.0}
  err: {type: Sum, signs: "+-"}
  y: {type: Integrator}
connections:
  - u -> err.in1
  - y -> err.in2
  - err -> y
"""


@pytest.mark.parametrize("setting,message", [
    ("rtol: 0", "simulation rtol (a relative tolerance) must be between 2.22e-14 and 1, got 0"),
    ("atol: .inf", "simulation atol (an absolute tolerance) must be positive and finite, got inf"),
    ("first_step: .nan", "simulation first_step (the first step, s) must be positive and "
                         "finite, got nan"),
    ("max_consecutive_events: .inf", "simulation max_consecutive_events (a count of events) "
                                     "must be a positive whole number, got inf"),
    ("max_consecutive_events: .nan", "simulation max_consecutive_events (a count of events) "
                                     "must be a positive whole number, got nan"),
    ("output_step: -1", "simulation output_step (the output grid's spacing, s) must be "
                        "positive and finite, got -1"),
    ("algebraic_loops: tear", "simulation algebraic_loops (the handling of algebraic loops) "
                              "must be 'error' or 'solve', got 'tear'"),
    ("output_times: [0.5, 0.1]", "simulation output_times (the recording times, s) must be a "
                                 "non-empty list of increasing finite times, got [0.5, 0.1]"),
])
def test_impossible_settings_in_a_file_are_refused_at_their_line(tmp_path, setting, message):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", setting))
    with pytest.raises(BlocksimError) as err:
        load(path)
    assert str(err.value) == f"{path}:4: {message}"


@pytest.mark.parametrize("argv,message", [
    (["--rtol", "0"], "argument --rtol: rtol (a relative tolerance) must be between 2.22e-14 "
                      "and 1, got 0"),
    (["--rtol", "nan"], "argument --rtol: rtol (a relative tolerance) must be between "
                        "2.22e-14 and 1, got nan"),
    (["--rtol", "-1"], "got -1"),
    (["--atol", "inf"], "argument --atol: atol (an absolute tolerance) must be positive and "
                        "finite, got inf"),
    (["--rtol", "0", "--atol", "0"], "argument --rtol"),
    (["--max-step", "0"], "argument --max-step: max_step (the largest step, s) must be "
                          "positive (inf: no bound), got 0"),
    (["--dt", "abc"], "argument --dt: expected a number, got 'abc'"),
    (["--algebraic-loops", "tear"], "argument --algebraic-loops: invalid choice: 'tear'"),
])
def test_impossible_options_of_the_command_are_usage_errors(tmp_path, capsys, argv, message):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", ""))
    with pytest.raises(SystemExit) as exit_:
        main(["run", str(path), *argv])
    assert exit_.value.code == 2
    assert message in capsys.readouterr().err


def test_set_with_an_empty_block_name_is_refused(tmp_path):
    # '.k=1' was once read as the parameter 'k'
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", "").replace("name: lag", "name: lag\n"
                                                           "parameters: {k: 2.0}"))
    assert parse_overrides([".k=1"]) == {".k": 1}   # read as given, refused when applied
    for key in (".k", "y.", "a..k", "/y.x0"):
        with pytest.raises(BlocksimError) as err:
            load(path, {key: 1})
        assert str(err.value) == (f"{path}: --set {key}: expected NAME, BLOCK.PARAM or "
                                  "SUB/BLOCK.PARAM")


def test_set_with_an_empty_block_name_is_refused_by_the_command(tmp_path, capsys):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", ""))
    assert main(["check", str(path), "--set", ".k=1"]) == 1
    assert capsys.readouterr().err.strip() == (
        f"blocksim check: error: {path}: --set .k: expected NAME, BLOCK.PARAM or "
        "SUB/BLOCK.PARAM")


LOOP_FILE = """\
name: loop
simulation: {t_final: 1.0, SETTING}
blocks:
  u: {type: Constant, value: 1.0}
  e: {type: Sum, signs: "+-"}
  k: {type: Gain, gain: 4.0}
connections:
  - u -> e.in1
  - e -> k
  - k -> e.in2
"""


def test_algebraic_loops_solve_from_a_file_and_the_command(tmp_path, capsys):
    # e = u - 4 e: e = 1/5, k = 4/5 (the loop solved at every evaluation)
    path = tmp_path / "loop.yaml"
    path.write_text(LOOP_FILE.replace(", SETTING", ""))
    with pytest.raises(DiagramError, match="algebraic loop"):
        load(path).compile()
    assert main(["run", str(path), "--quiet"]) == 1
    assert "algebraic loop" in capsys.readouterr().err
    assert main(["run", str(path), "--algebraic-loops", "solve"]) == 0
    assert "k.out  0.8\n" in capsys.readouterr().out
    path.write_text(LOOP_FILE.replace("SETTING", "algebraic_loops: solve"))
    assert simulate(load(path))["k.out"][-1] == pytest.approx(0.8, abs=1e-12)
    assert main(["run", str(path), "--algebraic-loops", "error", "--quiet"]) == 1


def test_max_step_from_the_command_and_a_file(tmp_path, capsys):
    # y' = 1 - y over 1 s with max_step 0.01: rk45 takes at least 100 steps
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", "solver: rk45"))
    assert main(["run", str(path), "--max-step", "0.01", "--out", str(tmp_path / "r.npz"),
                 "--quiet"]) == 0
    from blocksim import Result
    stats = Result.load(tmp_path / "r.npz").stats
    assert stats["max_step"] == 0.01 and stats["steps"] >= 100
    path.write_text(LAG_FILE.replace("SETTING", "max_step: 0.02"))
    r = simulate(load(path))
    assert r.stats["max_step"] == 0.02 and r.stats["steps"] >= 50
    assert np.max(np.diff(r.t)) <= 0.02 + 1e-15


def test_a_file_with_both_output_step_and_output_times_is_refused(tmp_path):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", "output_step: 0.1\n  output_times: [0.5]"))
    with pytest.raises(BlocksimError) as err:
        load(path)
    assert str(err.value) == f"{path}:5: simulation: give output_step or output_times, not both"
