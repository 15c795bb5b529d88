"""Study files (`studies/*.yaml`): a diagram, its grid and samples, metrics, run settings.

    diagram: ../diagrams/hat.yaml        # relative to this file
    grid: {heading: [0, 1.571, 3.142], seed: "1:50:50"}
    samples: {human_stiffness: "uniform(100, 2000)"}
    n: 20
    seed: 7                              # of the Monte Carlo draws
    metrics: {z_span: "ptp(arm.tip[:, 2])"}
    simulation: {t_final: 120}           # simulate() options for every member
    timeout: 600                         # s of wall time a member may run (then: failed)

A grid entry may be `{values: ..., unit: rad}`, a sample `{law: ..., unit: N/m}` and a
metric `{expression: ..., unit: m}`: the units go on the study's plots.
"""

from __future__ import annotations

import os

from ..files.yamlread import Map, read_yaml
from ..files.loader import DiagramFileError, _read
from ..files.settings import read_simulation
from ..errors import OptionError
from ..options import check_setting
from .members import StudyError, distribution, grid_values
from .metrics import metrics as make_metrics

KEYS = ("description", "diagram", "grid", "samples", "n", "seed", "metrics", "simulation",
        "timeout")


def is_study_file(path) -> bool:
    """True when `path` is a study file (it names a `diagram:`), not a diagram file."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = read_yaml(f.read())
    except Exception:  # noqa: BLE001 - the real reader reports it properly
        return False
    return isinstance(doc, Map) and "diagram" in doc


def read_study(path) -> dict:
    """The keyword arguments of `sweep()` a study file gives; errors name file and line."""
    path = os.fspath(path)
    doc = _read(path, sections=KEYS, kind="a study file")

    def fail(message, key=None):
        raise DiagramFileError(message, path, doc.line_of(key) if key else doc.line)
    unknown = [k for k in doc if k not in KEYS]
    if unknown:
        fail(f"unknown key '{unknown[0]}' in the study file; valid: {', '.join(KEYS)}", unknown[0])
    if not isinstance(doc.get("diagram"), str):
        fail("a study file names its diagram file: 'diagram: path/to/diagram.yaml'", "diagram")
    source = os.path.normpath(os.path.join(os.path.dirname(path), doc["diagram"]))
    if not os.path.isfile(source):
        fail(f"diagram file '{doc['diagram']}' not found (relative to the study file)", "diagram")
    raw = {}
    for key in ("grid", "samples", "metrics", "simulation"):
        raw[key] = doc.get(key, Map())
        if not isinstance(raw[key], dict):
            fail(f"'{key}' must be a mapping of name to value", key)
    out = {"source": source, "units": {}}
    try:
        raw["grid"] = _with_units(raw["grid"], "values", "grid", out["units"])
        raw["samples"] = _with_units(raw["samples"], "law", "sample", out["units"])
        out["grid"] = {k: grid_values(k, list(v) if isinstance(v, list) else v)
                       for k, v in raw["grid"].items()}
        for name, text in raw["samples"].items():
            distribution(name, text)
        out["units"].update({m.name: m.unit for m in make_metrics(_plain(raw["metrics"]))
                             if m.unit})
    except StudyError as exc:
        raise DiagramFileError(str(exc), path, _line_in(raw, str(exc)) or doc.line) from None
    for key in ("n", "seed"):
        if key in doc:
            if isinstance(doc[key], bool) or not isinstance(doc[key], int):
                fail(f"'{key}' must be a whole number, got {doc[key]!r}", key)
            out[key] = doc[key]
    out["samples"], out["metrics"] = dict(raw["samples"]), _plain(raw["metrics"])
    out["options"] = read_simulation(raw["simulation"], {}, path, _fail)
    if "timeout" in doc:
        try:
            out["options"]["timeout"] = check_setting("timeout", doc["timeout"])
        except OptionError as exc:
            fail(str(exc), "timeout")
    return out


def _with_units(section, key, what, units):
    """{name: value or {key: value, unit: text}} → the same Map with plain values; the
    units into `units`."""
    out = Map(line=section.line, lines=section.lines)
    for name, entry in section.items():
        if isinstance(entry, dict):
            if set(entry) - {key, "unit"} or key not in entry \
                    or not isinstance(entry.get("unit", ""), str):
                raise StudyError(f"{what} '{name}': expected a value or {{{key}: ..., unit: "
                                 f"...}}, got keys {sorted(entry)}")
            units[name] = entry.get("unit", "")
            entry = entry[key]
        out[name] = entry
    return out


def _plain(metrics):
    return {k: dict(v) if isinstance(v, dict) else v for k, v in metrics.items()}


def _fail(message, file, line):
    raise DiagramFileError(message, file, line)


def _line_in(sections, message):
    """The line of the entry a study error names ('sample 'x': ...')."""
    for key, what in (("grid", "grid"), ("samples", "sample"), ("metrics", "metric")):
        section = sections[key]
        for name in section:
            if message.startswith(f"{what} '{name}'"):
                return section.line_of(name)
    return None
