"""What determines a member's numbers: the diagram's content, its parameters, every run
setting and the seed. A member's id is a hash of these, never of its metrics.

The run settings are the member's effective `RunOptions` (the diagram file's
`simulation:` with the study's options replacing them), written as plain JSON. A file
setting written as an expression of parameters is kept as its text: its value follows
from the diagram's content and the member's parameters, which the id holds.
"""

from __future__ import annotations

import hashlib
import json
import pickle

import numpy as np

# run options that change how a run is shown or bounded, not its numbers (a member that
# timed out is run again: rows.py)
NOT_NUMBERS = ("progress", "timeout")


def run_settings(diagram, options: dict) -> dict:
    """Every run setting of a study's members, as plain JSON values (sorted by name)."""
    from ..options import OPTIONS, RunOptions
    given = {k: v for k, v in options.items() if k != "initial_state"}
    effective = RunOptions.from_mapping(diagram.simulation).replace(**given)
    settings = {}
    for name in OPTIONS:
        if name in NOT_NUMBERS:
            continue
        if name not in given and name in diagram.simulation_expressions:
            settings[name] = {"file": str(diagram.simulation_expressions[name][0])}
        else:
            settings[name] = _plain(getattr(effective, name))
    if options.get("initial_state") is not None:
        settings["initial_state"] = {"sha256": hashlib.sha256(
            pickle.dumps(options["initial_state"])).hexdigest()}
    return dict(sorted(settings.items()))


def _plain(value):
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if hasattr(value, "tocsc"):             # a scipy sparse pattern
        value = value.toarray()
    return {"sha256": hashlib.sha256(pickle.dumps(np.asarray(value))).hexdigest()}


def member_id(overrides: dict, diagram_sha256: str, settings: dict, seed) -> str:
    """A stable id from all that determines a member's numbers."""
    text = json.dumps({"diagram": diagram_sha256, "overrides": overrides, "run": settings,
                       "seed": seed}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def differences(there: dict, here: dict) -> list[str]:
    """The settings two studies' manifests differ in, in words ('t_final: 10 there, 20
    here'); empty when their members are the same runs."""
    out = []
    if there.get("diagram", {}).get("sha256") != here["diagram"]["sha256"]:
        out.append("the diagram's content (its file or a file it names changed)")
    a, b = there.get("run") or {}, here["run"]
    for name in sorted(set(a) | set(b)):
        if a.get(name, "unset") != b.get(name, "unset"):
            out.append(f"{name}: {_shown(a.get(name))} there, {_shown(b.get(name))} here")
    if there.get("seed") != here.get("seed"):
        out.append(f"seed: {_shown(there.get('seed'))} there, {_shown(here.get('seed'))} here")
    return out


def _shown(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, dict) and set(value) == {"file"}:
        return f"the file's {value['file']!r}"
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."
