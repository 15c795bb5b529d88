"""A diagram file's run settings: `simulation:` (simulate()'s defaults) and `plots:`.

Each reader takes the section, the evaluated parameters, the file name and `fail(message,
file, line)`, the loader's way of raising an error that points into the file.
"""

from __future__ import annotations

from ..errors import BlocksimError
from ..options import NUMERIC_SETTINGS, RunOptions
from .values import describe_value, evaluate, plain
from .yamlread import Map


def read_simulation(section: Map, env, file, fail) -> dict:
    """The `simulation:` mapping, as checked and stored by RunOptions (options.py):
    numbers (expressions allowed), `output_times` (a list of times), `jac_sparsity` as
    given, `steady_state` as read by read_steady_state, the rest as written. An unknown
    key or an impossible value is an error at its line."""
    values, shown = Map(line=section.line, lines=section.lines), {}
    for key, raw in section.items():
        line = section.line_of(key)
        shown[key] = describe_value(raw)
        if key in NUMERIC_SETTINGS and not isinstance(raw, bool):
            try:
                values[key] = evaluate(raw, env)
            except BlocksimError as exc:
                fail(f"simulation '{key}': {exc}", file, line)
        elif key == "output_times":
            values[key] = _read_times(raw, env, file, line, fail)
        elif key == "steady_state":
            values[key] = read_steady_state(raw, env, file, line, fail)
        else:
            values[key] = plain(raw)
    options = RunOptions.from_mapping(values, file, shown)
    return {key: getattr(options, key) for key in values}


def _read_times(raw, env, file, line, fail):
    """`output_times: [0, 0.5, 2]`: times, s (RunOptions checks them, the run their range)."""
    try:
        return evaluate(raw, env)
    except BlocksimError as exc:
        fail(f"simulation 'output_times' must be a list of times (s): {exc}", file, line)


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
    from .plot_presets import check_preset
    presets = {}
    for name, spec in section.items():
        try:
            presets[str(name)] = check_preset(str(name), plain(spec))
        except BlocksimError as exc:
            fail(str(exc), file, section.line_of(name))
    return presets
