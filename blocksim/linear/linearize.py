"""linearize(): a diagram's linear model at an operating point (Simulink's linmod)."""

from __future__ import annotations

import re
import warnings

import numpy as np

from ..errors import DiagramError, LinearizationError
from .block_jacobian import BlockFunction, block_jacobian
from .interconnect import Points, Wiring, continuous, discrete
from .linear_model import LinearModel
from .operating_point import evaluate_at, operating_point
from .pade import pade_state_space
from ..sample_time import check_period

_ELEMENT = re.compile(r"^(.*)\[(\d+)\]$")


def linearize(model, inputs, outputs, at=None, pade=None, sample_time=None,
              open_loops=()) -> LinearModel:
    """The linear model from `inputs` to `outputs` of a Model (or Diagram) at a point.

    inputs: signal names ('block.port', an element 'arm.q[1]'); a perturbation is added
    to each, as every block that reads it sees it. outputs: the signals measured, as
    their readers see them. at: None (the initial state, after the file's steady_state
    solve if it has one), "steady", a SimState (e.g. result.final_state) or a time t
    (s) to run to. pade: order N of the Padé approximation replacing each pure delay
    (refused without). sample_time: Ts (s) for a discrete-time model of a diagram whose
    discrete blocks all run at Ts; without it discrete blocks are held at their values.
    open_loops: signals cut open (Simulink's loop opening): their readers see only the
    perturbation, an output there measures the value from the source, so
    inputs = outputs = open_loops = [s] gives −L, the loop transfer at s (see
    `loop_transfer`). The Model is left as it was (the evaluation has its own Context).
    """
    model = _as_model(model)
    inputs, outputs = _names(inputs, "inputs"), _names(outputs, "outputs")
    if pade is not None and (not isinstance(pade, int) or isinstance(pade, bool) or pade < 0):
        raise LinearizationError(f"linearize: pade must be an order N >= 0, got {pade!r}")
    Ts = _sample_time(sample_time)
    # the names are checked before any solve or run to the operating point
    in_elems = [e for name in inputs for e in _elements(model, name)]
    out_elems = [e for name in outputs for e in _elements(model, name)]
    cut_elems = [e for name in _names(open_loops, "open_loops", empty=True)
                 for e in _elements(model, name)]
    point = operating_point(model, at)
    if Ts is not None:
        point = _running(model, point)
    ctx, S = evaluate_at(model, point)
    return _linearize(model, ctx, point, S, in_elems, out_elems, cut_elems, pade, Ts)


class Plan:
    """How one block enters the linear model: its Jacobian J (given, or found from `kind`:
    'x' its continuous state, 'd' its discrete state, None stateless) and the indices of
    its state in the linear model's x (continuous) or d (discrete) part."""

    def __init__(self, cb, kind=None, states=(), discrete=False, J=None):
        self.cb, self.kind, self.states, self.discrete, self.J = \
            cb, kind, list(states), discrete, J


def join(model, ctx, t, x, S, plans, wiring, report):
    """Each plan's block Jacobian at (t, x) (its given J, else found; the signals S, the
    discrete states and modes in ctx) added to `wiring`; how each was found into `report`."""
    for plan in plans:
        cb, J = plan.cb, plan.J
        held = model.contexts.linear_note(cb, ctx.discrete) if model.contexts else None
        if held is not None and held[0]:   # inside a conditional subsystem that is off
            size = sum(model.signals[s].size for s in cb.outputs)
            n_in = sum(model.signals[s].size for s in cb.inputs)
            J = np.zeros((len(plan.states) + size, len(plan.states) + n_in))
            report[cb.path] = held[1]
        if J is None and plan.kind is None and not cb.inputs:
            report[cb.path] = "held (source)"
            continue
        if J is None:
            xb, db, *modes = ctx.block_states(cb, x)
            u = tuple(S[sid] for sid in cb.inputs)
            J, report[cb.path] = block_jacobian(
                BlockFunction(model, cb, t, u, xb, db, plan.kind, modes))
            if held is not None:
                report[cb.path] += f" ({held[1]})"
        wiring.add(cb, J, plan.states, plan.discrete)


def _linearize(model, ctx, point, S, in_elems, out_elems, cut_elems, pade, Ts):
    plans, report, extra_names, d_names = _plan(model, pade, Ts)
    n_x = model.n_states + len(extra_names)
    wiring = Wiring(model, n_x, len(d_names))
    join(model, ctx, point.t, point.x, S, plans, wiring, report)
    points = _points(wiring, in_elems, out_elems, cut_elems)
    A, B, C, D = continuous(wiring, points) if Ts is None else discrete(wiring, points, Ts)
    for name, value in zip("ABCD", (A, B, C, D)):
        if not np.all(np.isfinite(value)):
            raise LinearizationError(f"linearize: {name} is not finite")
    return LinearModel(A, B, C, D, states=model.state_names() + extra_names + d_names,
                       inputs=[e[2] for e in in_elems], outputs=[e[2] for e in out_elems],
                       dt=Ts, report=report, point=point)


def _plan(model, pade, Ts):
    """Each block's Plan; the report of the blocks decided already; the names of the
    Padé states and of the discrete states."""
    plans, report, held, extra_names, d_names = [], {}, [], [], []
    for cb in model.blocks:
        tau = cb.block.linear_delay()
        if tau is not None:
            if pade is None:
                raise LinearizationError(
                    f"linearize: block {cb.label} is a pure delay of {tau:g} s, which has no "
                    f"finite linear model: pass pade=N to replace it by an order-N Padé "
                    f"approximation")
            A, B, C, D = pade_state_space(float(tau), pade, model.signals[cb.outputs[0]].size)
            first = model.n_states + len(extra_names)
            extra_names += [f"{cb.path}.pade[{i}]" for i in range(A.shape[0])]
            plans.append(Plan(cb, states=range(first, first + A.shape[0]),
                               J=np.block([[A, B], [C, D]])))
            report[cb.path] = f"Padé order {pade}"
        elif cb.rate.is_discrete:
            if Ts is None:
                held.append(cb.path)
                report[cb.path] = "held (discrete)"
                continue
            if not np.isclose(cb.rate.period, Ts, rtol=1e-9) or cb.rate.offset:
                raise LinearizationError(
                    f"linearize: block {cb.label} runs at {cb.rate}, not at sample_time = "
                    f"{Ts:g} s: a discrete-time model needs one rate (multirate is not supported)")
            n = cb.d_size if cb.block.has_update() else 0
            plans.append(Plan(cb, "d" if n else None, range(len(d_names), len(d_names) + n),
                               discrete=True))
            d_names += _element_names(cb.path, n)
        else:   # continuous, or constant: a perturbed input reaches constant blocks too
            plans.append(Plan(cb, "x" if cb.x_size else None,
                               range(cb.x_start, cb.x_start + cb.x_size)))
    if held:
        warnings.warn("linearize: discrete blocks held at their values (pass sample_time=Ts "
                      "for a discrete-time model): " + ", ".join(held), stacklevel=4)
    return plans, report, extra_names, d_names


def _points(wiring, in_elems, out_elems, cut_elems) -> Points:
    n_s = wiring.n_s
    E = np.zeros((n_s, len(in_elems)))
    for j, (sid, k, _) in enumerate(in_elems):
        E[wiring.offsets[sid] + k, j] = 1.0
    cut = np.ones(n_s)
    for sid, k, _ in cut_elems:
        cut[wiring.offsets[sid] + k] = 0.0
    M_read, M_source = np.zeros((len(out_elems), n_s)), np.zeros((len(out_elems), n_s))
    for i, (sid, k, _) in enumerate(out_elems):
        row = wiring.offsets[sid] + k
        (M_read if cut[row] else M_source)[i, row] = 1.0
    return Points(E, cut, M_read, M_source)


def _running(model, point):
    """The point with each block's discrete state on its running branch
    (`Block.running_state`): the update a block takes after its first hit is the one
    linearised, not its start-up (a DiscreteIntegrator's out[0] = x0 gives 0)."""
    point = point.copy()
    for cb in model.blocks:
        if cb.d_shape is not None and cb.d_size:
            part = point.d[cb.d_start:cb.d_start + cb.d_size]
            part[:] = np.ravel(cb.block.running_state(part.reshape(cb.d_shape)))
    return point


def _as_model(model):
    from ..diagram.builders import Diagram
    from ..compiler.model import Model
    if isinstance(model, Diagram):
        return model.compile()
    if not isinstance(model, Model):
        raise LinearizationError(f"linearize() needs a Diagram or a Model, got "
                                 f"{type(model).__name__}")
    return model


def _names(value, what, empty=False):
    names = [value] if isinstance(value, str) else list(value)
    if (not names and not empty) or not all(isinstance(n, str) for n in names):
        raise LinearizationError(f"linearize: {what} must be signal names ('block.port'), "
                                 f"got {value!r}")
    return names


def _sample_time(value):
    if value is None:
        return None
    try:
        Ts = float(value)
    except (TypeError, ValueError):
        Ts = float("nan")
    if not (np.isfinite(Ts) and Ts > 0):
        raise LinearizationError(f"linearize: sample_time must be a period > 0 in s, got {value!r}")
    try:
        check_period(Ts)
    except ValueError as exc:
        raise LinearizationError(f"linearize: sample_time: {exc}") from None
    return Ts


def _elements(model, name):
    """[(signal id, flat element, display name)] of 'block.port[i]', or of every
    element of 'block.port' ('arm.q[0]', 'arm.q[1]', ... for a vector)."""
    match = _ELEMENT.match(name)
    base, index = (match.group(1), int(match.group(2))) if match else (name, None)
    try:
        sig = model.signal(base)
    except DiagramError as exc:
        raise LinearizationError(f"linearize: {exc}") from None
    if index is None:
        if sig.shape == ():
            return [(sig.id, 0, base)]
        return [(sig.id, k, f"{base}[{k}]") for k in range(sig.size)]
    if index >= sig.size:
        raise LinearizationError(f"linearize: signal '{base}' has {sig.size} elements, "
                                 f"so no element [{index}]")
    return [(sig.id, index, name)]


def _element_names(path, n):
    return [path] if n == 1 else [f"{path}[{i}]" for i in range(n)]



def loop_transfer(model, signal, at=None, pade=None, sample_time=None) -> LinearModel:
    """L at `signal` (one element) for the negative-feedback convention: the loop cut
    open there, L = −(value back at the cut)/(perturbation), so 1 + L = 0 at instability
    and `margins()` are the loop's gain and phase margins."""
    lin = linearize(model, [signal], [signal], at=at, pade=pade, sample_time=sample_time,
                    open_loops=[signal])
    if not lin.is_siso:
        raise LinearizationError(f"loop_transfer: '{signal}' has {len(lin.inputs)} elements: "
                                 f"name one, e.g. '{signal}[0]'")
    return LinearModel(lin.A, lin.B, -lin.C, -lin.D, lin.states, lin.inputs, lin.outputs,
                       dt=lin.dt, report=lin.report, point=lin.point)
