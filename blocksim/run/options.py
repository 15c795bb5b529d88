"""The checks of a run's numeric settings, shared by simulate(), files and the command.

Each setting is checked where it is given (a `simulate()` argument, a file's
`simulation:` entry, a `blocksim run` option), so an impossible value is refused before
any simulation time is spent: a NaN or zero tolerance would make the step control loop
forever, an infinite event count would disable the storm guard.
"""

from __future__ import annotations

import math

from ..errors import BlocksimError

RTOL_FLOOR = 100 * 2.220446049250313e-16   # scipy's smallest relative tolerance
MAX_OUTPUT_POINTS = 10_000_000              # rows an output grid may ask for

# name -> (what it is, the rule in words, the test)
_RULES = {
    "rtol": ("a relative tolerance", f"between {RTOL_FLOOR:.3g} and 1",
             lambda v: RTOL_FLOOR <= v <= 1.0),
    "atol": ("an absolute tolerance", "positive and finite",
             lambda v: 0.0 < v < math.inf),
    "dt": ("the fixed step, s", "positive and finite", lambda v: 0.0 < v < math.inf),
    "max_step": ("the largest step, s", "positive (inf: no bound)", lambda v: v > 0.0),
    "first_step": ("the first step, s", "positive and finite", lambda v: 0.0 < v < math.inf),
    "output_step": ("the output grid's spacing, s", "positive and finite",
                    lambda v: 0.0 < v < math.inf),
    "t_final": ("the final time, s", "finite", math.isfinite),
    "t_start": ("the start time, s", "finite", math.isfinite),
    "max_consecutive_events": ("a count of events", "a positive whole number",
                               lambda v: math.isfinite(v) and v >= 1 and v == int(v)),
}

NUMERIC_SETTINGS = tuple(_RULES)


def check_setting(name: str, value, shown=None):
    """`value` as a float (an int for counts) if it is valid for setting `name`; else a
    BlocksimError saying what the setting must be (quoting `shown`, else the value).
    None passes (not given)."""
    if value is None or name not in _RULES:
        return value
    what, rule, ok = _RULES[name]
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = None
    if isinstance(value, bool) or number is None or math.isnan(number) or not ok(number):
        raise BlocksimError(f"{name} ({what}) must be {rule}, got "
                            f"{shown if shown is not None else repr(value)}")
    return int(number) if name == "max_consecutive_events" else number


def cli_type(name: str):
    """An argparse `type` for option `name`: the checked number, or a usage error."""
    import argparse

    def parse(text):
        try:
            return check_setting(name, float(text), shown=text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        except BlocksimError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    parse.__name__ = name   # argparse names the type in its messages
    return parse
