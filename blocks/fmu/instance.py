"""Live FMU instances, through FMPy: one per run, looked up by a key in the run's state.

A block holds no run-time state (blocksim/block.py, point 4), but an FMU instance is
one: a co-simulation FMU integrates inside it, a model-exchange FMU keeps its discrete
variables. So each run makes its own instance in `initial_conditions` and keeps only
its integer key in the block's discrete state; every callback looks the instance up by
that key (two runs of one Model, also in threads, never share one). Before
`initial_conditions` (the first outputs pass) and for a run continued from a saved
state in another process, a model-exchange block makes one on demand: its callbacks set
time, inputs and states before they read, so any initialised instance gives the same
answers. At most MAX_LIVE instances stay alive per process; the oldest is freed.
"""

from __future__ import annotations

import itertools
import threading
from collections import OrderedDict
from ctypes import POINTER, byref, c_double

import numpy as np

from .spec import REAL_TYPES

MAX_LIVE = 64

_live: OrderedDict[int, Instance] = OrderedDict()
_keys = itertools.count(1)
_lock = threading.Lock()


class FmuCallError(RuntimeError):
    """An FMI call that failed; the message carries the FMU's own log."""


def new_instance(spec, t0: float) -> int:
    """Make and initialise an instance of `spec` (a block's FmuSpec) at t0; its key."""
    instance = Instance(spec, t0)
    with _lock:
        key = next(_keys)
        _live[key] = instance
        while len(_live) > MAX_LIVE:
            _live.popitem(last=False)[1].free()
    return key


def instance(key: int, spec, t: float) -> Instance:
    """The live instance under `key`; for model exchange one made afresh if it is gone
    (None for co-simulation: its state is lost)."""
    with _lock:
        found = _live.get(key)
    if found is not None and found.spec is spec:
        return found
    if spec.interface == "co-simulation":
        return None
    with _lock:
        scratch = _scratch.get((id(spec), threading.get_ident()))
    if scratch is None or scratch.spec is not spec:
        scratch = Instance(spec, t)
        with _lock:
            _scratch[(id(spec), threading.get_ident())] = scratch
    return scratch


_scratch: dict[tuple[int, int], Instance] = {}


class Instance:
    """One instantiated, initialised FMU (FMI 2 or 3, model exchange or co-simulation)
    with the few calls the FMU block makes."""

    def __init__(self, spec, t0: float) -> None:
        self.spec = spec
        self.log: list[str] = []
        self.next_event = np.inf
        self.step_event = False   # completedIntegratorStep asked for event mode
        self.fmi3 = spec.version == "3.0"
        self.time = t0            # co-simulation: the FMU's own time
        self.fmu = self._instantiate()
        self._initialise(t0)

    # ---- life cycle ------------------------------------------------------------
    def _instantiate(self):
        spec, d = self.spec, self.spec.description
        cs = spec.interface == "co-simulation"
        kind = d.coSimulation if cs else d.modelExchange
        args = dict(guid=d.guid, unzipDirectory=spec.folder, modelIdentifier=kind.modelIdentifier,
                    instanceName=spec.instance_name)
        if self.fmi3:
            from fmpy.fmi3 import FMU3Model, FMU3Slave
            fmu = (FMU3Slave if cs else FMU3Model)(**args)
            fmu.instantiate(logMessage=self._log3)
        else:
            from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                                   fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                                   fmi2CallbackLoggerTYPE)
            from fmpy import calloc, free
            from fmpy.logging import addLoggerProxy
            fmu = (FMU2Slave if cs else FMU2Model)(**args)
            callbacks = fmi2CallbackFunctions()
            callbacks.logger = fmi2CallbackLoggerTYPE(self._log2)
            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            addLoggerProxy(byref(callbacks))
            self._callbacks = callbacks   # kept alive as long as the instance
            fmu.instantiate(callbacks=callbacks)
        return fmu

    def _initialise(self, t0: float) -> None:
        fmu, spec = self.fmu, self.spec
        if not self.fmi3:
            fmu.setupExperiment(startTime=t0)
        for (vr, value), kind in zip(spec.start_values, spec.start_types):
            self._set(kind, [vr], [value])
        self.call(fmu.enterInitializationMode, *(() if not self.fmi3 else (None, t0)))
        self.call(fmu.exitInitializationMode)
        if spec.interface == "model-exchange":
            self._discrete_updates()
            self.call(fmu.enterContinuousTimeMode)

    def free(self) -> None:
        try:
            self.fmu.terminate()
            self.fmu.freeInstance()
        except Exception:   # an instance already in error: freeing is best effort
            pass

    # ---- logging ---------------------------------------------------------------
    def _log2(self, env, name, status, category, message):
        self.log.append(message.decode("utf-8", "replace") if message else "")

    def _log3(self, env, status, category, message):
        self.log.append(message.decode("utf-8", "replace") if message else "")

    def call(self, function, *args):
        """Call an FMPy function; a failed status raises FmuCallError with the FMU's log."""
        from fmpy.fmi1 import FMICallException
        start = len(self.log)
        try:
            return function(*args)
        except FMICallException as exc:
            said = "; ".join(m for m in self.log[start:] if m) or "no log message"
            raise FmuCallError(f"{exc.function} returned "
                               f"{_STATUS.get(exc.status, exc.status)}: {said}") from None

    # ---- values ----------------------------------------------------------------
    def _function(self, verb: str, kind: str):
        """FMPy's get/set function of FMI type `kind` (fmi2 Real/Integer/Boolean, fmi3
        Float64/Int32/.../Boolean)."""
        if not self.fmi3:
            kind = "Real" if kind in REAL_TYPES else kind
        return getattr(self.fmu, verb + kind)

    def _set(self, kind: str, vrs, values) -> None:
        if kind in REAL_TYPES:
            values = [float(v) for v in values]
        elif kind == "Boolean":
            values = [bool(v != 0) for v in values]
        else:   # an integer type: the signal rounded
            values = [int(round(float(v))) for v in values]
        self.call(self._function("set", kind), list(vrs), values)

    def _get(self, kind: str, vrs, count: int) -> np.ndarray:
        function = self._function("get", kind)
        values = self.call(function, list(vrs), count) if self.fmi3 else \
            self.call(function, list(vrs))
        return np.array(values, dtype=float)

    def get(self, ports) -> np.ndarray:
        """The values of `ports` (spec Ports), flattened and concatenated, as floats."""
        sizes = [p.size for p in ports]
        starts = np.cumsum([0] + sizes)
        out = np.zeros(int(starts[-1]))
        for kind in dict.fromkeys(p.type for p in ports):   # one call per type
            chosen = [k for k, p in enumerate(ports) if p.type == kind]
            values = self._get(kind, [ports[k].vr for k in chosen],
                               sum(sizes[k] for k in chosen))
            at = 0
            for k in chosen:
                out[starts[k]:starts[k + 1]] = values[at:at + sizes[k]]
                at += sizes[k]
        return out

    def set_inputs(self, u, ports) -> None:
        given = {}
        for value, port in zip(u, ports):
            if port is not None:
                vrs, values = given.setdefault(port.type, ([], []))
                vrs.append(port.vr)
                values.extend(np.ravel(value))
        for kind, (vrs, values) in given.items():
            self._set(kind, vrs, values)

    def set_point(self, t: float, u, ports, x) -> None:
        """Model exchange: the time, the inputs given (None in `ports`: skip) and states."""
        self.call(self.fmu.setTime, t)
        self.set_inputs(u, ports)
        if x is not None:
            xs = np.ascontiguousarray(x, dtype=float).reshape(-1)
            self.call(self.fmu.setContinuousStates, xs.ctypes.data_as(POINTER(c_double)), xs.size)

    def vector(self, getter, n: int) -> np.ndarray:
        out = np.zeros(n)
        if n:
            self.call(getter, out.ctypes.data_as(POINTER(c_double)), n)
        return out

    def derivatives(self, n: int) -> np.ndarray:
        getter = self.fmu.getContinuousStateDerivatives if self.fmi3 else self.fmu.getDerivatives
        return self.vector(getter, n)

    def states(self, n: int) -> np.ndarray:
        return self.vector(self.fmu.getContinuousStates, n)

    def event_indicators(self, n: int) -> np.ndarray:
        return self.vector(self.fmu.getEventIndicators, n)

    def directional(self, unknowns, knowns) -> np.ndarray:
        """d(unknowns)/d(knowns) (value references, scalars) at the point set, by columns."""
        out = np.zeros((len(unknowns), len(knowns)))
        if not unknowns:
            return out
        for j in range(len(knowns)):
            seed = [0.0] * len(knowns)
            seed[j] = 1.0
            out[:, j] = self.call(self.fmu.getDirectionalDerivative, list(unknowns),
                                  list(knowns), seed)
        return out

    # ---- events ----------------------------------------------------------------
    def _discrete_updates(self) -> bool:
        """Event iteration until the FMU needs no more; True if it asks to terminate."""
        for _ in range(1000):
            if self.fmi3:
                more, stop, _, _, defined, when = self.call(self.fmu.updateDiscreteStates)
            else:
                more, stop, _, _, defined, when = self.call(self.fmu.newDiscreteStates)
            self.next_event = when if defined else np.inf
            if stop or not more:
                return bool(stop)
        raise FmuCallError("the event iteration did not settle in 1000 rounds")

    def event(self) -> bool:
        """Event mode and back (the state or time event at the point set); True: stop."""
        self.call(self.fmu.enterEventMode)
        stop = self._discrete_updates()
        self.call(self.fmu.enterContinuousTimeMode)
        return stop

    def completed_step(self) -> tuple[bool, bool]:
        if self.fmi3:
            return self.call(self.fmu.completedIntegratorStep, True)
        return self.call(self.fmu.completedIntegratorStep, 1)

    def do_step(self, t: float, h: float) -> None:
        result = self.call(self.fmu.doStep, t, h)
        self.time = t + h
        if self.fmi3 and result[1]:
            raise FmuCallError("the FMU asked to terminate the simulation")


_STATUS = {1: "fmiWarning", 2: "fmiDiscard", 3: "fmiError", 4: "fmiFatal", 5: "fmiPending"}
