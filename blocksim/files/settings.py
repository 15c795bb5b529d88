"""A diagram file's run settings: `simulation:` (simulate()'s defaults) and `plots:`.

Each reader takes the section, the evaluated parameters, the file name and `fail(message,
file, line)`, the loader's way of raising an error that points into the file.
"""

from __future__ import annotations

import numpy as np

from ..errors import BlocksimError, did_you_mean
from ..run.options import check_setting
from ..run.simulate import SIMULATE_OPTIONS
from .values import describe_value, evaluate, plain
from .yamlread import Map


def read_simulation(section: Map, env, file, fail) -> dict:
    """The `simulation:` mapping: numbers (expressions allowed, each checked by
    run_options), a solver name, `algebraic_loops` (error or solve), `output_times` (a
    list of times), `jac_sparsity` as given, `zero_crossings` on/off, `steady_state` as
    read by read_steady_state."""
    settings = {}
    for key, raw in section.items():
        line = section.line_of(key)
        if key not in SIMULATE_OPTIONS:
            fail(f"unknown simulation setting {key!r}." + did_you_mean(str(key), SIMULATE_OPTIONS),
                 file, line)
        if key == "solver":
            from ..solvers import get_solver
            if not isinstance(raw, str):
                fail(f"simulation 'solver' must be a solver name, got {describe_value(raw)}",
                     file, line)
            try:
                get_solver(raw)
            except BlocksimError as exc:
                fail(str(exc), file, line)
            settings[key] = raw
        elif key == "jac_sparsity":
            settings[key] = plain(raw)
        elif key == "algebraic_loops":
            if raw not in ("error", "solve"):
                fail(f"simulation 'algebraic_loops' must be 'error' or 'solve', got "
                     f"{describe_value(raw)}", file, line)
            settings[key] = raw
        elif key == "output_times":
            settings[key] = _read_times(raw, env, file, line, fail)
        elif key == "zero_crossings":
            if not isinstance(raw, bool):
                fail(f"simulation 'zero_crossings' must be on or off, got {describe_value(raw)}",
                     file, line)
            settings[key] = raw
        elif key == "steady_state":
            settings[key] = read_steady_state(raw, env, file, line, fail)
        else:
            try:
                value = evaluate(raw, env)
            except BlocksimError as exc:
                fail(f"simulation '{key}': {exc}", file, line)
            if isinstance(value, bool) or not isinstance(value, float):
                fail(f"simulation '{key}' must be a number, got {describe_value(raw)}", file, line)
            try:
                settings[key] = check_setting(key, value, shown=describe_value(raw))
            except BlocksimError as exc:
                fail(f"simulation {exc}", file, line)
    if "output_step" in settings and "output_times" in settings:
        fail("simulation: give output_step or output_times, not both", file,
             section.line_of("output_times"))
    return settings


def _read_times(raw, env, file, line, fail):
    """`output_times: [0, 0.5, 2]`: increasing times, s (their range is checked by the run)."""
    try:
        times = np.asarray(evaluate(raw, env), dtype=float).ravel()
    except (BlocksimError, TypeError, ValueError) as exc:
        fail(f"simulation 'output_times' must be a list of times (s): {exc}", file, line)
    if times.size == 0 or not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        shown = times.tolist() if times.size <= 10 else f"{times.size} times"
        fail(f"simulation 'output_times' must be a non-empty list of increasing finite times "
             f"(s), got {shown}", file, line)
    return times


def read_steady_state(raw, env, file, line, fail) -> dict:
    """`{hold: [blocks], moving: [blocks], bounds: {name: [low, high]}}` (trim.py)."""
    if not isinstance(raw, Map) or set(raw) - {"hold", "moving", "bounds"}:
        fail("simulation 'steady_state' must be a mapping of 'hold' and optionally "
             "'moving' (lists of block paths) and 'bounds' ({block or state: [low, high]})",
             file, line)
    spec = {}
    for key in ("hold", "moving"):
        names = raw.get(key, [])
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            fail(f"steady_state '{key}' must be a list of block paths", file,
                 raw.line_of(key) if key in raw else line)
        spec[key] = list(names)
    bounds = raw.get("bounds", Map())
    if not isinstance(bounds, Map):
        fail("steady_state 'bounds' must map block paths or state names to [low, high]",
             file, raw.line_of("bounds"))
    spec["bounds"] = {}
    for name, pair in bounds.items():
        try:
            value = [float(v) for v in evaluate(pair, env)]
        except (BlocksimError, TypeError, ValueError) as exc:
            fail(f"steady_state bounds of '{name}': expected [low, high] ({exc})",
                 file, bounds.line_of(name))
        if len(value) != 2:
            fail(f"steady_state bounds of '{name}': expected [low, high], got {len(value)} "
                 f"values", file, bounds.line_of(name))
        spec["bounds"][str(name)] = value
    return spec


def read_plots(section: Map, file, fail) -> dict:
    """Named plot layouts (`blocksim plot --preset NAME`), checked, as plain data."""
    from ..present.plotting import check_preset
    presets = {}
    for name, spec in section.items():
        try:
            presets[str(name)] = check_preset(str(name), plain(spec))
        except BlocksimError as exc:
            fail(str(exc), file, section.line_of(name))
    return presets
