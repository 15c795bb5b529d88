"""Building a SerialArm from a diagram file's `objects:` entry.

```yaml
objects:
  hat_arm:
    type: SerialArm
    gravity: [0, 0, -9.81]          # m/s², inertial frame
    mount: {translation: [5, 0, 3]} # m, arm base in the ship frame (or a 4x4 matrix)
    payload: 226.7                  # kg at the tool point
    method: symbolic                # or numeric
    links:                          # standard DH, base to tip
      - {d: 0.6, a: 0.2, alpha: pi/2, mass: 80, model: rod}
      - {d: 0, a: 1.2, alpha: 0, mass: 60, model: rod}
      - {d: 0, a: 1.2, alpha: 0, mass: 40, com: [-0.6,0,0], inertia: [[0,0,0],[0,4.8,0],[0,0,4.8]]}
```

A link with `model: rod` is a slender rod between its joint origins (`presets.rod_link`);
otherwise `com` (m, link frame) and `inertia` (kg·m² about the COM) are given.
`joint: prismatic` and `offset` (rad) as in `Link`.
"""

from __future__ import annotations

import numpy as np

from .link import Link
from .payload import Payload
from .presets import rod_link

_LINK_KEYS = {"a", "alpha", "d", "offset", "joint", "mass", "com", "inertia", "model"}
_ARM_KEYS = {"links", "gravity", "mount", "tool", "payload", "method"}


def _transform(value, evaluate, name):
    if isinstance(value, dict):
        unknown = set(value) - {"translation", "rotation"}
        if unknown:
            raise ValueError(f"SerialArm: '{name}' takes 'translation' (m) and 'rotation' "
                             f"(3x3), got {sorted(unknown)}")
        T = np.eye(4)
        if "translation" in value:
            T[:3, 3] = np.asarray(evaluate(value["translation"]), dtype=float).reshape(3)
        if "rotation" in value:
            T[:3, :3] = np.asarray(evaluate(value["rotation"]), dtype=float).reshape(3, 3)
        return T
    return np.asarray(evaluate(value), dtype=float)


def _link(i, spec, evaluate):
    if not isinstance(spec, dict):
        raise ValueError(f"SerialArm: link {i + 1} must be a mapping of DH parameters, "
                         f"got {spec!r}")
    unknown = set(spec) - _LINK_KEYS
    if unknown:
        raise ValueError(f"SerialArm: link {i + 1} has unknown keys {sorted(unknown)}; "
                         f"valid: {sorted(_LINK_KEYS)}")
    num = {k: float(evaluate(spec[k])) for k in ("a", "alpha", "d", "offset", "mass") if k in spec}
    joint = spec.get("joint", "revolute")
    model = spec.get("model")
    if model is not None:
        if model != "rod":
            raise ValueError(f"SerialArm: link {i + 1} model must be 'rod', got {model!r}")
        if "com" in spec or "inertia" in spec:
            raise ValueError(f"SerialArm: link {i + 1} gives a rod model and com/inertia; "
                             f"choose one")
        return rod_link(num.get("d", 0.0), num.get("a", 0.0), num.get("alpha", 0.0),
                        num.get("mass", 0.0), offset=num.get("offset", 0.0), joint=joint)
    extra = {k: np.asarray(evaluate(spec[k]), dtype=float) for k in ("com", "inertia") if k in spec}
    return Link(joint=joint, **num, **extra)


def serial_arm_from_config(cls, data, evaluate):
    """A SerialArm from the mapping `data`; `evaluate` turns file values into numbers."""
    if not isinstance(data, dict):
        raise ValueError(f"SerialArm: expected a mapping, got {data!r}")
    unknown = set(data) - _ARM_KEYS
    if unknown:
        raise ValueError(f"SerialArm: unknown keys {sorted(unknown)}; valid: {sorted(_ARM_KEYS)}")
    links = data.get("links")
    if not isinstance(links, list) or not links:
        raise ValueError("SerialArm: 'links' must be a non-empty list of link mappings")
    kwargs = {"links": [_link(i, spec, evaluate) for i, spec in enumerate(links)]}
    if "gravity" in data:
        kwargs["gravity"] = np.asarray(evaluate(data["gravity"]), dtype=float)
    for name in ("mount", "tool"):
        if name in data:
            kwargs[name] = _transform(data[name], evaluate, name)
    if "payload" in data:
        payload = data["payload"]
        if isinstance(payload, dict):
            unknown = set(payload) - {"mass", "inertia"}
            if unknown:
                raise ValueError(f"SerialArm: payload takes 'mass' (kg) and 'inertia' "
                                 f"(3x3, kg m^2), got {sorted(unknown)}")
            kwargs["payload"] = Payload(float(evaluate(payload.get("mass", 0.0))),
                                        np.asarray(evaluate(payload["inertia"]), dtype=float)
                                        if "inertia" in payload else None)
        else:
            kwargs["payload"] = float(evaluate(payload))
    if "method" in data:
        kwargs["method"] = data["method"]
    return cls(**kwargs)


def serial_arm_to_config(arm) -> dict:
    """The data `serial_arm_from_config` reads back into the same arm (links written out
    with their COM and inertia; a rod link becomes its explicit equivalent)."""
    links = [{"a": link.a, "alpha": link.alpha, "d": link.d, "offset": link.offset,
              "joint": link.joint, "mass": link.mass, "com": link.com.tolist(),
              "inertia": link.inertia.tolist()} for link in arm.links]
    payload = {"mass": arm.payload.mass}
    if arm.payload.inertia.any():
        payload["inertia"] = arm.payload.inertia.tolist()
    return {"links": links, "gravity": arm.gravity.tolist(), "mount": arm.mount.tolist(),
            "tool": arm.tool.tolist(), "payload": payload, "method": arm.method}
