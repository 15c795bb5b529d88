"""Compiled functions passed from Python to compiled code, at the cost of a lookup.

The native variable-step solvers take the diagram's `minor` pass (and the segment the
solver's `advance` and `dense`) as numba first-class functions (variable_step.py). Each
time Python passes a dispatcher as such an argument, numba's unboxing asks
`numba.experimental.function_type._get_wrapper_address` and `_get_jit_address` for its
two entry points, and each asks the dispatcher for its compile result by signature:
about 0.2 ms apiece, hashing the signature's nested types. The thermostat's event
location calls the step's dense output ~40 times an event, so that was half its run.

The unboxing code looks both functions up by name in that module at every call, so
`install()` puts memoising wrappers there: for a dispatcher of a generated module
(program.PREFIX), the addresses of a compile result are fixed once it exists, and the
signature objects the unboxing passes are numba's unpickled constants, the same objects
call after call, so they are remembered by identity (both objects kept alive, so an
identity is never reused). Anything else goes to numba's own functions.
"""

from __future__ import annotations

MAX_REMEMBERED = 4096   # (function, signature) pairs; beyond, numba's own lookups
NAMES = ("_get_wrapper_address", "_get_jit_address")

_remembered: dict = {}   # (name, id(function), id(signature)) -> (address, function, signature)
_installed: list = []


def install() -> None:
    """Put the memoising lookups in numba's module (once per process)."""
    if _installed:
        return
    from numba.experimental import function_type

    from .program import PREFIX

    def memoised(name, original):
        def lookup(func, sig):
            key = (name, id(func), id(sig))
            hit = _remembered.get(key)
            if hit is not None:
                return hit[0]
            address = lookup.original(func, sig)
            module = getattr(getattr(func, "py_func", None), "__module__", None) or ""
            if module.startswith(PREFIX) and address > 0 and len(_remembered) < MAX_REMEMBERED:
                _remembered[key] = (address, func, sig)
            return address
        lookup.original = original
        return lookup

    for name in NAMES:   # a numba without them (another layout): its own lookups, slower
        if callable(getattr(function_type, name, None)):
            setattr(function_type, name, memoised(name, getattr(function_type, name)))
    _installed.append(True)
