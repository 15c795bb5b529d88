"""Which kernel computes a block's callback, and that kernel compiled by numba.

A callback is compiled when a kernel computes it (`blocksim.block.callback_kernel`).
Anything else (a user's method, an SFunction, a Fcn's expression) is called back in
Python (fallback.py).
"""

from __future__ import annotations

import hashlib
import inspect
import sys
import types

import numpy as np

from ..block import Kernel, callback_kernel, compiled_body

_jitted: dict = {}


def kernel_of(callback) -> Kernel | None:
    """The Kernel a callback computes with, or None if it must run in Python (no kernel,
    or a closure: its captured values would be frozen into shared compiled code)."""
    kernel = callback_kernel(callback)
    if kernel is None or not isinstance(kernel.function, types.FunctionType) \
            or kernel.function.__closure__:
        return None
    return kernel


def _helpers(function) -> dict:
    """The plain Python functions a function's body names as globals (its helpers)."""
    found = {}
    codes = [function.__code__]
    while codes:
        code = codes.pop()
        for name in code.co_names:
            value = function.__globals__.get(name)
            if isinstance(value, types.FunctionType):
                found[name] = value
        codes += [c for c in code.co_consts if isinstance(c, types.CodeType)]
    return found


def _known_to_numba(function) -> bool:
    """Whether numba already has an implementation of `function` (a helper registered
    with `numba.extending.register_jitable` or `overload`): it is then left to numba."""
    from numba.core import registry
    context = registry.cpu_target.typing_context
    context.refresh()
    try:
        context.resolve_value_type(function)
    except Exception:   # numba: "cannot determine Numba type of <class 'function'>"
        return False
    return True


def _importable(function) -> None:
    """numba's cached code names the module of each function it calls, and a later
    process imports it by that name: a kernel from a module made from source (the
    robotics code cache's) is registered under its name, with its globals."""
    name = getattr(function, "__module__", None)
    if name and name not in sys.modules and inspect.getmodule(function) is None:
        module = types.ModuleType(name)
        module.__dict__.update(function.__globals__)
        sys.modules[name] = module


def jitted(function, python=True):
    """numba.njit of `function` (or of the body its `COMPILED_BODY` attribute names:
    blocks/_jit.py's `jitable(compiled=g)`), its helper functions compiled with it (a
    kernel may call plain module-level functions: each is compiled in turn, unless numba
    knows it already). `python=False`: callable from compiled code only, as the
    generated passes call kernels and kernels their helpers — numba then writes no
    CPython or C wrapper for it (a tenth of the flagship's compile). Once per process."""
    key = (function, python)
    if key in _jitted:
        return _jitted[key]
    import numba
    body = compiled_body(function)
    _importable(body)
    helpers = {name: f for name, f in _helpers(body).items() if not _known_to_numba(f)}
    _jitted[key] = None   # a helper calling back into `function`: numba refuses it
    target = body
    if helpers:
        glb = dict(body.__globals__)
        glb.update({name: jitted(f, python=False) for name, f in helpers.items()
                    if f is not function})
        target = types.FunctionType(body.__code__, glb, body.__name__, body.__defaults__,
                                    body.__closure__)
    options = {} if python else {"no_cpython_wrapper": True, "no_cfunc_wrapper": True}
    dispatcher = numba.njit(**options)(target)
    _cache_on_disk(dispatcher, function, python)
    _jitted[key] = dispatcher
    return dispatcher


def _cache_on_disk(dispatcher, function, python) -> None:
    """The kernel's machine code in the checked folder (disk_cache.py), keyed by its
    fingerprint (its code and its helpers'), the sha256 of the files they are in and the
    variant (with or without numba's wrappers): a process compiling a new diagram's
    passes loads the kernels an earlier one compiled instead of compiling them again."""
    from . import disk_cache
    where = disk_cache.folder()
    if where is None:
        return
    stamp = hashlib.sha256("".join([fingerprint(function), str(python),
                                    *source_digests(function)]).encode()).hexdigest()
    disk_cache.attach(dispatcher, f"kernel-{stamp[:16]}", stamp, where)


def source_digests(function) -> list[str]:
    """sha256 of the source files of `function` and of its helpers (their constants and
    whatever else numba reads at compile time), in a fixed order."""
    functions, seen, files = [function], set(), set()
    while functions:
        f = functions.pop()
        if f in seen:
            continue
        seen.add(f)
        path = inspect.getsourcefile(f) if inspect.getmodule(f) is not None else None
        if path:
            files.add(path)
        functions += list(_helpers(compiled_body(f)).values())
    digests = []
    for path in sorted(files):
        try:
            with open(path, "rb") as fh:
                digests.append(hashlib.sha256(fh.read()).hexdigest())
        except OSError:   # no file to read (a frozen install): its fingerprint alone
            digests.append(path)
    return digests


def fingerprint(function, seen=None) -> str:
    """A digest of the function's code and its helpers' (the compile cache's key: a
    changed kernel is a new entry). The same code gives the same digest in any process
    and at any time (not marshal's bytes: they depend on the objects' reference counts)."""
    seen = set() if seen is None else seen
    seen.add(function)
    h = hashlib.sha256(f"{function.__module__}.{function.__qualname__}".encode())
    body = compiled_body(function)
    _digest_code(h, body.__code__)
    h.update(repr(body.__defaults__).encode())
    _digest_globals(h, body)
    for name, helper in sorted(_helpers(body).items()):
        if helper not in seen:
            h.update(name.encode() + fingerprint(helper, seen).encode())
    return h.hexdigest()[:16]


def _names(code) -> list:
    """The global and attribute names a code object and the ones nested in it read."""
    names = list(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names += _names(const)
    return names


def _digest_globals(h, function) -> None:
    """The values of the constants the function reads as globals, or as attributes of
    its own package's modules (numba freezes them into the compiled code: a changed
    constant must be a new cache entry)."""
    names = sorted(set(_names(function.__code__)))
    package = (function.__module__ or "").split(".")[0]
    for name in names:
        value = function.__globals__.get(name)
        if isinstance(value, types.ModuleType):
            if value.__name__.split(".")[0] != package:
                continue
            for attr in names:
                _digest_value(h, f"{name}.{attr}", getattr(value, attr, None))
        else:
            _digest_value(h, name, value)


def _digest_value(h, name, value) -> None:
    if isinstance(value, np.ndarray) and value.dtype.kind in "biufc":
        h.update(f"{name}={value.dtype}{value.shape}".encode() + value.tobytes())
    elif _plain(value):   # (a repr with an object's address would differ per process)
        h.update(f"{name}={value!r};".encode())


def _plain(value) -> bool:
    if isinstance(value, tuple):
        return all(_plain(v) for v in value)
    return isinstance(value, (bool, int, float, complex, str, bytes, np.number))


def _digest_code(h, code) -> None:
    """What a code object computes: its bytecode, names and constants (not its file
    name nor line numbers)."""
    h.update(code.co_code)
    h.update(repr((code.co_names, code.co_varnames, code.co_freevars, code.co_cellvars,
                   code.co_argcount, code.co_posonlyargcount, code.co_kwonlyargcount,
                   code.co_flags)).encode())
    for const in code.co_consts:
        _digest_const(h, const)


def _digest_const(h, const) -> None:
    if isinstance(const, types.CodeType):
        h.update(b"code(")
        _digest_code(h, const)
        h.update(b")")
    elif isinstance(const, (tuple, frozenset)):
        items = const if isinstance(const, tuple) else sorted(const, key=repr)
        h.update(f"{type(const).__name__}(".encode())
        for item in items:
            _digest_const(h, item)
        h.update(b")")
    else:
        h.update(f"{type(const).__name__}:{const!r};".encode())
