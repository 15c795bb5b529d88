"""RunOptions: every option of a run, with its default, unit and check, in one place.

One frozen dataclass (Drake's SimulatorConfig) that `simulate()`'s keyword arguments, a
diagram file's `simulation:` section and `blocksim run`'s options all build. Making one
checks every field, so an impossible value is refused where it is given, before any
simulation time is spent: a NaN or zero tolerance would make the step control loop
forever, an infinite event count would disable the storm guard.

Each field's metadata holds what it is, its unit, its rule in words, its check, what
`None` stands for, and its command-line metavar (`cli`, None: not an option of `blocksim
run`) and whether a file's `simulation:` may set it (`file`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .errors import BlocksimError, DiagramFileError, OptionError, did_you_mean

RTOL_FLOOR = 100 * 2.220446049250313e-16   # scipy's smallest relative tolerance
MAX_OUTPUT_POINTS = 10_000_000              # rows an output grid may ask for
GRID = ("output_step", "output_times")      # a new grid replaces the old one
_ON_OFF = {"on": True, "true": True, "off": False, "false": False}   # YAML's words


class _Refused(Exception):
    """A check's refusal; its argument, if any, replaces the value in the message."""


# ---- the checks: each returns the value as stored, or raises _Refused -----------------
def _number(test: Callable[[float], bool], whole: bool = False):
    def check(value):
        if isinstance(value, bool) or (isinstance(value, np.ndarray) and value.ndim):
            raise _Refused
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise _Refused from None
        if math.isnan(number) or not test(number):
            raise _Refused
        return int(number) if whole else number
    check.numeric = True
    return check


def _finite(v):
    return math.isfinite(v)


def _positive_finite(v):
    return 0.0 < v < math.inf


def _one_of(*choices):
    def check(value):
        if not isinstance(value, str) or value not in choices:
            raise _Refused
        return value
    return check


def _on_off(value):
    if not isinstance(value, (bool, np.bool_)):
        raise _Refused
    return bool(value)


def _solver(value):
    if not isinstance(value, str):
        raise _Refused
    from .solvers import get_solver   # scipy: only when a solver is named
    get_solver(value)                  # an unknown name: its own did-you-mean error
    return value


def _times(value):
    try:
        times = np.array(value, dtype=float).ravel()
    except (TypeError, ValueError):
        raise _Refused from None
    if times.size == 0 or not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise _Refused(times.tolist() if times.size <= 10 else f"{times.size} times")
    times.flags.writeable = False
    return times


def _names(value):
    if isinstance(value, str) or not isinstance(value, Sequence) or \
            not all(isinstance(n, str) for n in value):
        raise _Refused
    return tuple(value)


def _steady_state(value):
    if not isinstance(value, Mapping) or set(value) - {"hold", "moving", "bounds"}:
        raise _Refused
    spec = {key: list(_names(value.get(key, ()))) for key in ("hold", "moving")}
    bounds = value.get("bounds") or {}
    if not isinstance(bounds, Mapping):
        raise _Refused
    spec["bounds"] = {}
    for name, pair in bounds.items():
        try:
            low, high = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise _Refused from None
        spec["bounds"][str(name)] = [low, high]
    return spec


def _sparsity(value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, str):
        if value != "auto":
            raise _Refused
        return value
    if not hasattr(value, "tocsc") and np.ndim(value) != 2:   # scipy sparse, or an array
        raise _Refused
    return value


def _bool(value):
    if not isinstance(value, bool):
        raise _Refused
    return value


def _option(default, what: str, rule: str, check, *, unit: str = "", none: str = "",
            cli: str | None = None, file: bool = True):
    """A field of RunOptions. what/unit/rule: for messages and help; none: what None
    stands for; cli: the metavar of its `blocksim run` option (None: no option)."""
    return field(default=default, metadata=dict(what=what, unit=unit, rule=rule, check=check,
                                                none=none, cli=cli, file=file))


@dataclass(frozen=True, eq=False)
class RunOptions:
    """How to run a simulation. Every field is checked when the object is made.

    Build one with `RunOptions(t_final=10.0, solver="radau")`, from a mapping of settings
    (`RunOptions.from_mapping`), or from another (`options.replace(rtol=1e-8)`). A `None`
    stands for the default its field's docs name (derived from the run: the span, the
    sample times, the initial state).
    """
    t_final: float | None = _option(None, "the final time", "finite", _number(_finite),
                                    unit="s", none="required", cli="T")
    t_start: float | None = _option(None, "the start time", "finite", _number(_finite),
                                    unit="s", none="the initial state's time, else 0", cli="T")
    solver: str | None = _option(None, "the solver", "a solver name (rk45, radau, bdf, rk4, ...)",
                                 _solver,
                                 none="rk4 with dt, else rk45", cli="NAME")
    dt: float | None = _option(None, "the fixed step", "positive and finite",
                               _number(_positive_finite), unit="s",
                               none="the fundamental sample time, else (t_final - t_start)/50",
                               cli="H")
    rtol: float = _option(1e-3, "a relative tolerance", f"between {RTOL_FLOOR:.3g} and 1",
                          _number(lambda v: RTOL_FLOOR <= v <= 1.0), cli="R")
    atol: float = _option(1e-6, "an absolute tolerance", "positive and finite",
                          _number(_positive_finite), cli="A")
    max_step: float | None = _option(None, "the largest step", "positive (inf: no bound)",
                                     _number(lambda v: v > 0.0), unit="s",
                                     none="(t_final - t_start)/50", cli="H")
    first_step: float | None = _option(None, "the first step", "positive and finite",
                                       _number(_positive_finite), unit="s",
                                       none="the solver's choice", cli="H")
    output_step: float | None = _option(None, "the output grid's spacing", "positive and finite",
                                        _number(_positive_finite), unit="s",
                                        none="every solver step", cli="H")
    output_times: np.ndarray | None = _option(
        None, "the recording times", "a non-empty list of increasing finite times", _times,
        unit="s", none="every solver step")
    refine: int = _option(4, "rows per variable step", "a whole number from 1 to 100",
                          _number(lambda v: math.isfinite(v) and 1 <= v <= 100 and v == int(v),
                                  whole=True),
                          cli="N")
    algebraic_loops: str = _option("error", "the handling of algebraic loops",
                                   "'error' or 'solve'", _one_of("error", "solve"),
                                   cli="error|solve")
    zero_crossings: bool = _option(True, "zero-crossing location", "on or off", _on_off,
                                   cli="on|off")
    max_consecutive_events: int = _option(1000, "a count of events", "a positive whole number",
                                          _number(lambda v: math.isfinite(v) and v >= 1
                                                  and v == int(v), whole=True), cli="N")
    steady_state: dict | None = _option(
        None, "a start at rest", "a mapping of 'hold' and optionally 'moving' (lists of block "
        "paths) and 'bounds' ({block or state: [low, high]})", _steady_state,
        none="the blocks' initial states")
    jac_sparsity: Any = _option("auto", "the Jacobian's sparsity pattern of a stiff solver",
                                "'auto', true, false or an n x n pattern", _sparsity)
    mode: str = _option("normal", "the execution mode", "'normal' or 'accelerated'",
                        _one_of("normal", "accelerated"), cli="normal|accelerated")
    log: tuple[str, ...] | None = _option(None, "the signals to record", "a list of signal names",
                                          _names, none="the diagram's log, else every signal",
                                          file=False)
    progress: bool = _option(False, "a progress bar on long runs", "true or false", _bool,
                             file=False)
    timeout: float | None = _option(None, "a wall-clock limit of the run", "positive (inf: none)",
                                    _number(lambda v: v > 0.0), unit="s", none="no limit",
                                    file=False)

    def __post_init__(self):
        for f in fields(self):
            value = check_setting(f.name, getattr(self, f.name))
            if value is None:   # not given: the default (jac_sparsity's None: dense)
                value = False if f.name == "jac_sparsity" else f.default
            object.__setattr__(self, f.name, value)
        if self.output_step is not None and self.output_times is not None:
            raise OptionError("give output_step or output_times, not both", "output_times",
                              in_file="simulation: give output_step or output_times, not both")
        if self.dt is not None and self.solver is not None:
            from .solvers import get_solver
            if not get_solver(self.solver).fixed_step:
                raise OptionError(f"dt is for fixed-step solvers; '{self.solver}' is "
                                  f"variable-step (use max_step to bound its step)", "dt")

    # ---- making one ---------------------------------------------------------------------
    @classmethod
    def from_mapping(cls, data: Mapping, where: str | None = None,
                     shown: Mapping | None = None) -> RunOptions:
        """The options a `simulation:` mapping gives (the others default). where: the
        file it was read from, for errors at `data.line_of(key)`; shown: how each value
        was written there, quoted in errors."""
        try:
            for key in data:
                if key in _NOT_IN_FILES:
                    raise OptionError(f"{key!r} is no simulation setting of a file: "
                                      f"{_NOT_IN_FILES[key]}", key)
                if key not in FILE_KEYS:
                    raise OptionError(f"unknown simulation setting {key!r}."
                                      + did_you_mean(str(key), FILE_KEYS), key)
            return cls(**{k: _shown(data[k], (shown or {}).get(k)) for k in data})
        except OptionError as exc:
            if where is None:
                raise
            line = data.line_of(exc.option) if hasattr(data, "line_of") else None
            raise DiagramFileError(exc.in_file, where, line) from None

    def replace(self, **changes) -> RunOptions:
        """A copy with `changes`; a new output grid (output_step or output_times) replaces
        the old one."""
        unknown = [k for k in changes if k not in OPTIONS]
        if unknown:
            raise OptionError(f"unknown run option {unknown[0]!r}."
                              + did_you_mean(unknown[0], OPTIONS), unknown[0])
        values = {k: getattr(self, k) for k in OPTIONS}
        if any(changes.get(k) is not None for k in GRID):
            values.update(dict.fromkeys(GRID))
        values.update(changes)
        return RunOptions(**values)

    def given(self) -> dict:
        """The fields that differ from their defaults."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if not _equal(getattr(self, f.name), f.default)}

    def __eq__(self, other):
        if not isinstance(other, RunOptions):
            return NotImplemented
        return all(_equal(getattr(self, k), getattr(other, k)) for k in OPTIONS)

    __hash__ = None   # a mapping and arrays inside

    def __repr__(self):
        changed = ", ".join(f"{k}={v!r}" for k, v in self.given().items())
        return f"RunOptions({changed})"


class _Shown:
    """A value with the text a file wrote it as (for the error message only)."""
    __slots__ = ("value", "text")

    def __init__(self, value, text):
        self.value, self.text = value, text


def _shown(value, text):
    return value if text is None else _Shown(value, text)


def check_setting(name: str, value, shown=None):
    """`value` as run option `name` stores it (a float, an int for counts, ...), or an
    OptionError saying what the option must be (quoting `shown`, else the value). None
    passes (not given)."""
    if isinstance(value, _Shown):
        value, shown = value.value, value.text
    if value is None:
        return None
    meta = _FIELDS[name].metadata
    try:
        return meta["check"](value)
    except _Refused as exc:
        if exc.args:
            shown = exc.args[0]
        message = (f"{name} ({meta['what']}{', ' + meta['unit'] if meta['unit'] else ''}) "
                   f"must be {meta['rule']}, got {shown if shown is not None else repr(value)}")
        raise OptionError(message, name, in_file=f"simulation {message}") from None
    except OptionError:
        raise
    except BlocksimError as exc:   # the solver registry's own message
        raise OptionError(str(exc), name) from None


def _equal(a, b) -> bool:
    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b)
    if hasattr(a, "tocsc") or hasattr(b, "tocsc"):   # scipy sparse patterns
        return hasattr(a, "tocsc") and hasattr(b, "tocsc") and a.shape == b.shape \
            and (a != b).nnz == 0
    return type(a) is type(b) and a == b


_FIELDS = {f.name: f for f in fields(RunOptions)}
OPTIONS = tuple(_FIELDS)                                             # every run option
FILE_KEYS = tuple(k for k, f in _FIELDS.items() if f.metadata["file"])   # a file's simulation:
CLI_OPTIONS = tuple(k for k, f in _FIELDS.items() if f.metadata["cli"])  # `blocksim run`'s
_NOT_IN_FILES = {"log": "the file's top-level 'log:' lists the signals to record",
                 "progress": "simulate(progress=True) shows a progress bar, as 'blocksim run' does",
                 "timeout": "a wall-clock limit is the caller's: simulate(timeout=...), or a "
                            "study's 'timeout:' or 'blocksim sweep --member-timeout'"}
NUMERIC_SETTINGS = tuple(k for k, f in _FIELDS.items()
                         if getattr(f.metadata["check"], "numeric", False))


def describe(name: str) -> str:
    """A field in words, for help texts: 'the final time, s: finite (default: the file's
    setting, else required)'."""
    f = _FIELDS[name]
    meta, default = f.metadata, f.default
    if default is None:
        default = meta["none"]
    elif isinstance(default, bool):
        default = "on" if default else "off"
    unit = f", {meta['unit']}" if meta["unit"] else ""
    return f"{meta['what']}{unit}: {meta['rule']} (default: the file's setting, else {default})"


# ---- the command line ---------------------------------------------------------------
def add_arguments(parser, names: Sequence[str] = ()) -> None:
    """The run options `names` (default: all of `blocksim run`'s: --t-final T, --rtol R,
    ...) as command-line options, each checked as it is parsed: an impossible value is a
    usage error."""
    for name in names or CLI_OPTIONS:
        metavar = _FIELDS[name].metadata["cli"]
        flag = "--" + name.replace("_", "-")
        if "|" in metavar and _FIELDS[name].metadata["check"] is not _on_off:
            parser.add_argument(flag, choices=metavar.split("|"), help=describe(name))
        else:   # a solver name is checked when the options are made: the registry is scipy's
            parser.add_argument(flag, type=str if name == "solver" else cli_type(name),
                                metavar=metavar, help=describe(name))


def cli_changes(args) -> dict:
    """The run options given on the command line (parsed by add_arguments)."""
    return {k: getattr(args, k) for k in CLI_OPTIONS if getattr(args, k, None) is not None}


def cli_type(name: str):
    """An argparse `type` for option `name`: the checked value, or a usage error."""
    import argparse

    check = _FIELDS[name].metadata["check"]
    numeric = getattr(check, "numeric", False)

    def parse(text):
        value = _ON_OFF.get(text.lower(), text) if check is _on_off else text
        try:
            return check_setting(name, float(value) if numeric else value, shown=text)
        except ValueError as exc:
            if isinstance(exc, BlocksimError):
                raise argparse.ArgumentTypeError(str(exc)) from None
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    parse.__name__ = name   # argparse names the type in its messages
    return parse
