"""Run settings: one RunOptions (blocksim/options.py) built alike by simulate()'s
keyword arguments, a file's `simulation:` and `blocksim run`; impossible values refused
where they are given, with exact messages; the options files and the command can set."""

from dataclasses import FrozenInstanceError, fields

import numpy as np
import pytest

from blocksim import BlocksimError, DiagramError, OptionError, RunOptions, load, simulate
from blocksim.cli import main
from blocksim.files.loader import parse_overrides
from blocksim.run.simulate import run_options
from blocksim.solvers import SolverOptions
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
    (["--mode", "fast"], "argument --mode: invalid choice: 'fast' (choose from 'normal', "
                         "'accelerated')"),
    (["--zero-crossings", "maybe"], "argument --zero-crossings: zero_crossings (zero-crossing "
                                    "location) must be on or off, got maybe"),
    (["--max-consecutive-events", "2.5"], "argument --max-consecutive-events: "
                                          "max_consecutive_events (a count of events) must be a "
                                          "positive whole number, got 2.5"),
])
def test_impossible_options_of_the_command_are_usage_errors(tmp_path, capsys, argv, message):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", ""))
    with pytest.raises(SystemExit) as exit_:
        main(["run", str(path), *argv])
    assert exit_.value.code == 2
    assert message in capsys.readouterr().err


def test_a_bad_option_value_is_one_line_not_the_usage(tmp_path, capsys):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", ""))
    with pytest.raises(SystemExit) as exit_:
        main(["run", str(path), "--dt", "1ms"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err == ("blocksim run: error: argument --dt: expected a number, "
                                       "got '1ms' (see blocksim run --help)\n")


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


# ---- RunOptions: one object, every default in one place, three entry points ---------------
# the same settings as a file's `simulation:` entries, keyword arguments and command options
SETTINGS = {"t_final": 2.5, "t_start": 0.5, "solver": "radau", "rtol": 1e-6, "atol": 1e-9,
            "max_step": 0.25, "first_step": 1e-4, "output_step": 0.5, "algebraic_loops": "solve",
            "zero_crossings": False, "max_consecutive_events": 50, "mode": "accelerated"}
FILE_TEXT = ("t_final: 2.5\n  t_start: 0.5\n  solver: radau\n  rtol: 1.0e-6\n  atol: 1.0e-9\n"
             "  max_step: 0.25\n  first_step: 1.0e-4\n  output_step: 0.5\n"
             "  algebraic_loops: solve\n  zero_crossings: off\n  max_consecutive_events: 50\n"
             "  mode: accelerated")
ARGV = ["--t-final", "2.5", "--t-start", "0.5", "--solver", "radau", "--rtol", "1e-6",
        "--atol", "1e-9", "--max-step", "0.25", "--first-step", "1e-4", "--output-step", "0.5",
        "--algebraic-loops", "solve", "--zero-crossings", "off",
        "--max-consecutive-events", "50", "--mode", "accelerated"]


def _cli_options(monkeypatch, argv):
    """The RunOptions `blocksim run` hands to simulate() (the run itself goes on, in the
    normal mode: what is checked is the options given, and compiling the accelerated
    mode's native radau for this lag would cost ~25 s of CPU in a cold cache)."""
    import blocksim.run.simulate as module
    seen, real = [], module.simulate

    def spy(model, options=None, **kwargs):
        seen.append(options)
        return real(model, options.replace(mode="normal"), **kwargs)
    monkeypatch.setattr(module, "simulate", spy)
    assert main(["run", *argv, "--quiet"]) == 0
    return seen[0]


def test_the_file_the_keywords_and_the_command_give_identical_options(tmp_path, monkeypatch):
    # FILE_TEXT, SETTINGS and ARGV spell the same twelve settings
    with_settings, bare = tmp_path / "set.yaml", tmp_path / "bare.yaml"
    with_settings.write_text(LAG_FILE.replace("t_final: 1.0\n  SETTING", FILE_TEXT))
    bare.write_text(LAG_FILE.replace("SETTING", ""))
    expected = RunOptions(**SETTINGS)
    assert expected.given() == SETTINGS                      # the rest keep their defaults
    assert run_options(load(with_settings)) == expected      # the file's simulation:
    assert run_options(load(bare), **SETTINGS) == expected   # simulate()'s keyword arguments
    assert _cli_options(monkeypatch, [str(bare), *ARGV]) == expected
    assert _cli_options(monkeypatch, [str(with_settings)]) == expected


def test_every_default_lives_in_run_options():
    """RunOptions() holds Simulink's defaults (rtol 1e-3, atol 1e-6, 'Configuration
    Parameters > Solver'; ode45's Refine 4, 'Data Import/Export'); the solvers' options, simulate() and a file take them from it."""
    defaults = RunOptions()
    assert defaults.given() == {}
    assert {f.name: getattr(defaults, f.name) for f in fields(RunOptions)} == {
        "t_final": None, "t_start": None, "solver": None, "dt": None, "rtol": 1e-3,
        "atol": 1e-6, "max_step": None, "first_step": None, "output_step": None,
        "output_times": None, "refine": 4, "algebraic_loops": "error", "zero_crossings": True,
        "max_consecutive_events": 1000, "steady_state": None, "jac_sparsity": "auto",
        "mode": "normal", "log": None, "progress": False, "timeout": None}
    assert (SolverOptions().rtol, SolverOptions().atol) == (defaults.rtol, defaults.atol)
    assert run_options(first_order_lag_loop()) == defaults
    # the run uses them: rk45 with rtol 1e-3, atol 1e-6 and max_step span/50 = 0.02 s
    stats = simulate(first_order_lag_loop(), t_final=1.0).stats
    assert (stats["solver"], stats["rtol"], stats["atol"], stats["max_step"]) == \
        ("rk45", 1e-3, 1e-6, 0.02)


def test_keywords_replace_the_files_settings_and_a_given_object_replaces_them_all(tmp_path):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", "rtol: 1.0e-5\n  output_times: [0.5, 1.0]"))
    options = run_options(load(path), rtol=1e-7, output_step=0.25)
    # a new grid replaces the file's (output_step or output_times, not both)
    assert options == RunOptions(t_final=1.0, rtol=1e-7, output_step=0.25)
    r = simulate(load(path), RunOptions(t_final=2.0))       # not the file's t_final 1 s
    assert r.t[-1] == 2.0 and r.stats["rtol"] == 1e-3
    r = simulate(load(path), RunOptions(t_final=2.0), t_final=3.0)
    assert r.t[-1] == 3.0


def test_run_options_is_frozen_and_replace_checks():
    options = RunOptions(t_final=1.0)
    with pytest.raises(FrozenInstanceError):
        options.rtol = 1.0
    assert options.replace(rtol=1e-8).rtol == 1e-8 and options.rtol == 1e-3
    with pytest.raises(OptionError) as err:
        options.replace(rtol=0.0)
    assert str(err.value) == "rtol (a relative tolerance) must be between 2.22e-14 and 1, got 0.0"


@pytest.mark.parametrize("options,message", [
    ({"mode": "fast"}, "mode (the execution mode) must be 'normal' or 'accelerated', got 'fast'"),
    ({"zero_crossings": 3}, "zero_crossings (zero-crossing location) must be on or off, got 3"),
    ({"algebraic_loops": "tear"}, "algebraic_loops (the handling of algebraic loops) must be "
                                  "'error' or 'solve', got 'tear'"),
    ({"solver": 45}, "solver (the solver) must be a solver name (rk45, radau, bdf, rk4, ...), "
                     "got 45"),
    ({"steady_state": {"hold": "arm"}}, "steady_state (a start at rest) must be a mapping of "
                                        "'hold' and optionally 'moving' (lists of block paths) "
                                        "and 'bounds' ({block or state: [low, high]}), got "
                                        "{'hold': 'arm'}"),
    ({"jac_sparsity": "sparse"}, "jac_sparsity (the Jacobian's sparsity pattern of a stiff "
                                 "solver) must be 'auto', true, false or an n x n pattern, got "
                                 "'sparse'"),
    ({"rtoll": 1e-6}, "unknown run option 'rtoll'. Did you mean 'rtol'?"),
])
def test_impossible_keywords_are_refused_with_the_exact_message(options, message):
    with pytest.raises(OptionError) as err:
        simulate(first_order_lag_loop(), t_final=1.0, **options)
    assert str(err.value) == message


def test_a_second_positional_argument_must_be_run_options():
    with pytest.raises(OptionError) as err:
        simulate(first_order_lag_loop(), 10.0)
    assert str(err.value) == ("simulate(): options must be a RunOptions, got float "
                              "(give t_final=... as a keyword)")


@pytest.mark.parametrize("setting,line,message", [
    ("rtoll: 1.0e-6", 4, "unknown simulation setting 'rtoll'. Did you mean 'rtol'?"),
    ("log: [y.out]", 4, "'log' is no simulation setting of a file: the file's top-level 'log:' "
                        "lists the signals to record"),
    ("mode: fast", 4, "simulation mode (the execution mode) must be 'normal' or 'accelerated', "
                      "got 'fast'"),
    ("solver: rk45\n  dt: 0.1", 5, "dt is for fixed-step solvers; 'rk45' is variable-step "
                                   "(use max_step to bound its step)"),
])
def test_a_files_bad_setting_is_refused_at_its_line(tmp_path, setting, line, message):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", setting))
    with pytest.raises(BlocksimError) as err:
        load(path)
    assert str(err.value).startswith(f"{path}:{line}: {message}")


def test_a_study_files_settings_are_checked_at_their_line(tmp_path):
    from blocksim.files.loader import DiagramFileError
    from blocksim.study.study_file import read_study
    diagram = tmp_path / "lag.yaml"
    diagram.write_text(LAG_FILE.replace("SETTING", ""))
    path = tmp_path / "s.yaml"
    path.write_text(f"diagram: {diagram}\ngrid: {{y.x0: [0, 1]}}\nmetrics: {{y: max(y.out)}}\n"
                    "simulation:\n  t_final: 2\n  rtol: 0\n")
    with pytest.raises(DiagramFileError) as err:
        read_study(path)
    assert str(err.value) == (f"{path}:6: simulation rtol (a relative tolerance) must be "
                              "between 2.22e-14 and 1, got 0")
    path.write_text(path.read_text().replace("rtol: 0", "rtol: 1.0e-6"))
    assert read_study(path)["options"] == {"t_final": 2.0, "rtol": 1e-6}


def test_an_unknown_solver_on_the_command_line_names_the_nearest(tmp_path, capsys):
    # checked with the options, after the file is read (the solver registry imports scipy,
    # which a usage error must not)
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", ""))
    assert main(["run", str(path), "--solver", "rk455", "--quiet"]) == 1
    assert capsys.readouterr().err == ("blocksim run: error: unknown solver 'rk455'. "
                                       "Did you mean 'rk45'?\n")


def test_a_sweeps_options_are_checked_before_any_member_runs(tmp_path):
    from blocksim import sweep
    path = tmp_path / "lag.yaml"
    path.write_text(LAG_FILE.replace("SETTING", ""))
    with pytest.raises(OptionError) as err:
        sweep(str(path), grid={"y.x0": [0.0]}, metrics={"y": "max(y.out)"}, t_final=1.0,
              rtol=0, scheduler="synchronous", progress=False)
    assert str(err.value) == "rtol (a relative tolerance) must be between 2.22e-14 and 1, got 0"
