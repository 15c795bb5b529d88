"""The symbolic path at run time: derive once, generate code, cache it, call it."""

from __future__ import annotations

import time
import warnings

import numpy as np

from blocksim.compiler import code_cache

from . import cache
from .base_motion import SEA_SIZE


def _flat(x) -> list:
    """x as a list of numbers; ndarrays via tolist (Python floats are fastest)."""
    t = type(x)
    if t is np.ndarray and x.ndim == 1:
        return x.tolist()
    if t is list:
        return x
    if t is tuple:
        return list(x)
    return np.asarray(x, dtype=float).ravel().tolist()


def _list(x, n: int, name: str) -> list:
    x = _flat(x)
    if len(x) != n:
        raise ValueError(f"SerialArm: {name} must have {n} numbers, got {len(x)}")
    return x


_NOF = (0.0,) * 6


def _wrench(f_ext):
    if f_ext is None:
        return _NOF
    f = _flat(f_ext)
    if len(f) == 3:
        return f + [0.0, 0.0, 0.0]
    if len(f) != 6:
        raise ValueError(f"SerialArm: f_ext must have 3 (force) or 6 (force, moment) numbers, "
                         f"got {len(f)}")
    return f


def cache_key(arm) -> str:
    """Hash of everything the generated code depends on: links, gravity, mount, tool,
    payload and the code-generator version."""
    return cache.key_of(("blocks.robotics", cache.CODEGEN_VERSION, arm.key()))


class GeneratedDynamics:
    """Dynamics of a `SerialArm` from generated code (see symbolic.py, codegen.py).

    Attributes: key (cache hash), path (cached source), loaded_from_cache (bool),
    derive_seconds (derivation + code generation time, 0 when cached),
    load_seconds (time to load the cached module).
    """

    def __init__(self, arm):
        self.arm = arm
        self.n = arm.n
        self.key = cache_key(arm)
        folder = code_cache.usable_folder(cache.SUBDIR)
        self.path = None if folder is None else folder / cache.file_name(self.key)
        t0 = time.perf_counter()
        mod = None if self.path is None else cache.load_module(self.path, self.key)
        self.loaded_from_cache = mod is not None
        self.derive_seconds = 0.0
        if mod is None:
            from . import codegen          # sympy only when deriving
            from .symbolic import derive
            D = derive(arm)
            self._source = codegen.generate(D, self.key, repr(arm))
            if self.path is not None:
                try:
                    code_cache.write_atomic(self.path, self._source)
                except OSError as exc:   # a full disk: keep this process going
                    warnings.warn(f"SerialArm: cannot write the dynamics cache {self.path} "
                                  f"({exc})", stacklevel=2)
            mod = code_cache.module_from_source(self._source, cache.module_name(self.key),
                                                str(self.path or "<generated arm dynamics>"))
            self.derive_seconds = time.perf_counter() - t0
        else:
            self._source = None
        self.load_seconds = time.perf_counter() - t0 - self.derive_seconds
        self.module = mod

    def source(self) -> str:
        """The generated Python source (as verified in the cache, or as just generated)."""
        if self._source is None:
            self._source = code_cache.read_verified(self.path)
        if self._source is None:
            raise RuntimeError(f"SerialArm: the cached dynamics {self.path} changed since it "
                               f"was loaded")
        return self._source

    @staticmethod
    def _sea(sea):
        return _list(sea, SEA_SIZE, "sea state")

    def fkine(self, q):
        return np.array(self.module.fkine(_list(q, self.n, "q"))).reshape(4, 4)

    def jacobian(self, q):
        return np.array(self.module.jacobian(_list(q, self.n, "q"))).reshape(6, self.n)

    def mass_matrix(self, q):
        return np.array(self.module.mass_matrix(_list(q, self.n, "q"))).reshape(self.n, self.n)

    def coriolis(self, q, qd):
        return np.array(self.module.coriolis(_list(q, self.n, "q"), _list(qd, self.n, "qd")))

    def gravity_load(self, q):
        return np.array(self.module.gravity(_list(q, self.n, "q")))

    def inverse_dynamics(self, q, qd, qdd, sea, f_ext):
        n, m = self.n, self.module
        args = (_list(q, n, "q"), _list(qd, n, "qd"), _list(qdd, n, "qdd"))
        f = _wrench(f_ext)
        tau = m.inverse_still(*args, f) if sea is None else m.inverse(*args, self._sea(sea), f)
        return np.array(tau)

    def _forward(self, q, qd, tau, sea, f_ext):
        n, m = self.n, self.module
        q, qd, tau, f = _list(q, n, "q"), _list(qd, n, "qd"), _list(tau, n, "tau"), _wrench(f_ext)
        if sea is None:
            return m.forward_still(q, qd, tau, f)
        return m.forward(q, qd, tau, _list(sea, SEA_SIZE, "sea state"), f)

    def forward_dynamics(self, q, qd, tau, sea, f_ext):
        return np.array(self._forward(q, qd, tau, sea, f_ext)[0])

    def forward_with_load(self, q, qd, tau, sea, f_ext):
        qdd, load = self._forward(q, qd, tau, sea, f_ext)
        return np.array(qdd), np.array(load)

    def load_force(self, q, qd, qdd, sea):
        n, m = self.n, self.module
        args = (_list(q, n, "q"), _list(qd, n, "qd"), _list(qdd, n, "qdd"))
        return np.array(m.load_still(*args) if sea is None else m.load(*args, self._sea(sea)))

    def tip_velocity(self, q, qd):
        return np.array(self.module.tip_velocity(_list(q, self.n, "q"), _list(qd, self.n, "qd")))
