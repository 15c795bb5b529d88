"""Execution contexts: the conditional subsystems of a compiled model, as part of its plan.

Each conditional subsystem (blocksim/diagram/conditional.py) is an execution context:
its control block's discrete state holds the flags (runs, enabled, held by a level reset,
reset pending) in the run's D array, so a Model stays frozen and a restart is a copy.
The compiled passes (codegen.py, and the accelerated mode's source.py through the same
writer) guard each block inside by the flags of every context it sits in:

- outputs are computed while all its contexts run (a block in a triggered context: only
  in the passes at the edge), else read from the held values H, which keep the last
  value computed (or `initial_outputs`, or a reset output's initial value);
- derivatives are dx/dt while they run and no `level` reset holds them, else 0;
- updates (Context.run_updates, accelerated/updates.py) run under the same condition;
- modes are decided only while the block runs.

The flags change only at events, in the control blocks' event actions; then
`after_events` resets the states inside where the settings ask (a reset edge, an enable
with `states_when_enabling: reset`) and sets the outputs that reset when disabled.
A Merge (a block with `merge_inputs = True`) has its mode decided here: the index of the
input whose driving context ran most recently.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..diagram.conditional import ENABLED, HELD, PENDING, RUNS, Conditions
from ..errors import DiagramError, ShapeError, did_you_mean
from ..sample_time import CONSTANT, CONTINUOUS


@dataclass
class ExecutionContext:
    """One conditional subsystem in the compiled model."""
    index: int
    path: str
    conditions: Conditions
    control: object                 # its SubsystemControl's CompiledBlock
    parent: int | None = None
    members: list = field(default_factory=list)   # indices of the blocks inside (nested too)
    reset_outputs: list = field(default_factory=list)   # (signal id, value when disabled)

    def slot(self, flag: int) -> int:
        return self.control.d_start + flag

    @property
    def triggered(self) -> bool:
        return bool(self.conditions.trigger)

    @property
    def level(self) -> bool:
        return self.conditions.reset == "level"

    @property
    def label(self) -> str:
        where = f" at {self.control.origin}" if self.control.origin else ""
        return f"{self.conditions.kind} subsystem '{self.path}'{where}"


class ContextPlan:
    """The execution contexts of a model and the guards its passes and its loop use."""

    def __init__(self, contexts=(), chains=None, initial=None, merges=None, blocks=()):
        self.contexts: list[ExecutionContext] = list(contexts)
        self.chains: dict[int, tuple] = chains or {}     # block index -> contexts, outer first
        self.initial: dict[int, np.ndarray] = initial or {}   # signal id -> initial held value
        self.merges: dict[int, list] = merges or {}      # Merge block index -> guard per input
        self.blocks = blocks

    def __bool__(self) -> bool:
        return bool(self.contexts)

    # ---- the guards, as expressions over D (both modes' generated code) -------------
    def chain(self, cb) -> tuple:
        return self.chains.get(cb.index, ())

    def guard(self, cb) -> str | None:
        """When block `cb` runs (its outputs, its modes), or None: always."""
        return self._guard(self.chain(cb))

    def _guard(self, chain) -> str | None:
        terms = [f"D[{c.slot(RUNS)}] > 0.5" for c in chain if c.conditions.conditional]
        return " and ".join(terms) or None

    def active(self, cb) -> str | None:
        """When block `cb`'s states move (derivatives, updates): it runs and no `level`
        reset holds them; None: always."""
        terms = [f"D[{c.slot(RUNS)}] > 0.5" for c in self.chain(cb) if c.conditions.conditional]
        terms += [f"D[{c.slot(HELD)}] < 0.5" for c in self.chain(cb) if c.level]
        return " and ".join(terms) or None

    def at_edges_only(self, cb) -> bool:
        """Whether `cb` runs only at a trigger's edges (it sits in a triggered context)."""
        return any(c.triggered for c in self.chain(cb))

    def merge_guards(self, cb) -> list | None:
        """For a Merge: when each input's driving context runs (its mode's rule)."""
        return self.merges.get(cb.index)

    # ---- the run (Python, both modes) ---------------------------------------------------
    def allows_update(self, cb, D) -> bool:
        """Whether block `cb`'s update runs now (Context.run_updates)."""
        for c in self.chain(cb):
            if c.conditions.conditional and D[c.slot(RUNS)] <= 0.5:
                return False
            if c.level and D[c.slot(HELD)] >= 0.5:
                return False
        return True

    def initial_held(self, n_signals: int) -> list:
        """The held values a run starts from: the outputs of blocks inside a conditional
        subsystem before they first run (`initial_outputs`, else 0)."""
        held = [None] * n_signals
        for sid, value in self.initial.items():
            held[sid] = value.copy() if value.ndim else float(value)
        return held

    def flags(self, D) -> np.ndarray | None:
        """The flags before an event's actions (for `after_events`)."""
        if not self.contexts:
            return None
        return np.array([D[c.slot(ENABLED)] for c in self.contexts])

    def after_events(self, ctx, x, before) -> np.ndarray:
        """After the control blocks' event actions: reset the states inside a context
        whose reset edge came or that was enabled with `states_when_enabling: reset`, and
        set the outputs that reset when disabled. Returns the new continuous state."""
        D = ctx.discrete
        for k, c in enumerate(self.contexts):
            was, now = before[k], D[c.slot(ENABLED)]
            gated = c.conditions.enable or c.conditions.action
            if gated and now > was and c.conditions.states_when_enabling == "reset":
                self._reset_states(ctx, c, x)
            if gated and now < was:
                for sid, value in c.reset_outputs:
                    ctx.held_values[sid] = value
            if D[c.slot(PENDING)] > 0.5:
                D[c.slot(PENDING)] = 0.0
                self._reset_states(ctx, c, x)
        return x

    def _reset_states(self, ctx, c, x):
        for i in c.members:
            cb = self.blocks[i]
            if cb.x_size:
                x[cb.x_start:cb.x_start + cb.x_size] = np.ravel(cb.x0)
            if cb.d_size:
                ctx.discrete[cb.d_start:cb.d_start + cb.d_size] = np.ravel(cb.d0)
            if cb.m_size:
                ctx.modes[cb.m_start:cb.m_start + cb.m_size] = np.ravel(cb.m0)

    def start_flags(self, ctx, t, x, S) -> None:
        """Set the flags as a run's start sets them (the control blocks' initial
        conditions from their inputs S at t), for an operating point at the start."""
        for c in self.contexts:
            cb = c.control
            _, d = cb.block.initial_conditions(t, tuple(S[sid] for sid in cb.inputs), None,
                                               None)
            ctx.discrete[cb.d_start:cb.d_start + cb.d_size] = d

    def linear_note(self, cb, D) -> tuple[bool, str] | None:
        """How linearisation takes block `cb` at a point with flags D: (held, note) —
        held: its conditional subsystem does not run there (a triggered one runs only at
        its edges), so its states are frozen and its outputs held: no dynamics, no
        feedthrough; else linearised as it runs. None outside conditional subsystems."""
        for c in self.contexts:
            if c.control is cb:
                state = "" if c.triggered or not c.conditions.conditional else \
                    (", on" if D[c.slot(RUNS)] > 0.5 else ", off")
                return True, f"the control of {c.conditions.kind} subsystem '{c.path}'" \
                             f"{state} at the operating point (its switches are events)"
        chain = [c for c in self.chain(cb) if c.conditions.conditional]
        if not chain:
            return None
        for c in chain:
            if c.triggered:
                return True, f"held (in triggered subsystem '{c.path}', which runs only at " \
                             f"its edges)"
            if D[c.slot(RUNS)] <= 0.5:
                return True, f"held ({c.conditions.kind} subsystem '{c.path}' is off at " \
                             f"the operating point)"
        return False, f"{chain[-1].conditions.kind} subsystem '{chain[-1].path}' on at the " \
                      f"operating point"

    def describe(self) -> list[str]:
        """Lines for Model.describe()."""
        if not self.contexts:
            return []
        lines = ["conditional subsystems:"]
        for c in self.contexts:
            inside = len(c.members)
            lines.append(f"  {c.path}: {c.conditions.kind}, {inside} block"
                         f"{'s' if inside != 1 else ''} inside, flags D[{c.slot(0)}:"
                         f"{c.slot(4)}]")
        return lines


def build_contexts(flat, blocks, signals, resolve_rates) -> ContextPlan:
    """The ContextPlan of a flattened, bound, shaped model whose rates are resolved,
    checking what Simulink refuses. It fixes the rates of the blocks inside a conditional
    subsystem, resolving the others again (`resolve_rates(forced)`): one inside is
    continuous as its readers see it (its output changes when its context switches, never
    "constant"), and in its own right runs at its triggered context's edges (a constant
    rate, which the guards override) or, constant in an enabled one, whenever it runs."""
    by_path = {cb.path: cb for cb in blocks}
    contexts, index = [], {}
    for path, conditions in flat.conditions.items():
        index[path] = len(contexts)
        contexts.append(ExecutionContext(len(contexts), path, conditions, by_path[path]))
    if not contexts:
        plan = ContextPlan(blocks=blocks)
        _check_merges(plan, blocks, signals)
        return plan
    for c in contexts:
        outer = [p for p in index if c.path.startswith(p + "/")]
        c.parent = index[max(outer, key=len)] if outer else None
    chains = {}
    for cb in blocks:
        paths = flat.chains.get(cb.path)
        if not paths:
            continue
        chain = tuple(contexts[index[p]] for p in paths)
        chains[cb.index] = chain
        for c in chain:
            c.members.append(cb.index)
        _check_state(cb, chain)
    forced = {i: CONTINUOUS for i, chain in chains.items()
              if any(c.triggered for c in chain) or
              (blocks[i].rate.is_constant and any(c.conditions.conditional for c in chain))}
    if forced:
        resolve_rates(forced)
        for i, chain in chains.items():
            if any(c.triggered for c in chain):
                blocks[i].rate = CONSTANT   # runs when its context fires (the guards)
    initial = {}
    for cb in blocks:
        if cb.index in chains and any(c.conditions.conditional for c in chains[cb.index]):
            for sid in cb.outputs:
                initial[sid] = np.zeros(signals[sid].shape)
    by_name = {s.name: s for s in signals}
    for c in contexts:
        _outputs(c, flat, by_name, initial)
    plan = ContextPlan(contexts, chains, initial, {}, blocks)
    _check_actions(contexts, blocks, signals)
    _check_merges(plan, blocks, signals)
    return plan


def _check_merges(plan, blocks, signals):
    for cb in blocks:
        if getattr(cb.block, "merge_inputs", False):
            plan.merges[cb.index] = _merge_guards(plan, cb, blocks, signals)


def _check_state(cb, chain):
    triggered = [c for c in chain if c.triggered]
    if triggered and cb.x_size:
        where = f"{cb.origin}: " if cb.origin else ""
        raise DiagramError(f"{where}block '{cb.path}' ({cb.type_name}) has a continuous "
                           f"state inside triggered subsystem '{triggered[-1].path}', whose "
                           f"contents run only at its edges: move it out, or make the "
                           f"subsystem enabled")


def _outputs(c, flat, by_name, initial):
    """The signals of `c`'s exported outputs: their initial values, and which reset."""
    conditions = c.conditions
    exported = {key.split(".", 1)[1]: target for key, target in flat.aliases.items()
                if key.rpartition(".")[0] == c.path}
    where = f"{c.control.origin}: " if c.control.origin else ""
    for key in ("outputs_when_disabled", "initial_outputs"):
        for port in getattr(conditions, key):
            if port not in exported:
                raise DiagramError(f"{where}subsystem '{c.path}': {key} names '{port}', which "
                                   f"is not one of its outputs."
                                   + (did_you_mean(port, exported) if exported else
                                      " It has no outputs."))
    for port, target in exported.items():
        sig = by_name[target]
        value = conditions.initial_outputs.get(port, 0.0)
        try:
            value = np.broadcast_to(value, sig.shape).astype(float)
        except ValueError:
            raise ShapeError(f"{where}subsystem '{c.path}': initial_outputs: {port} has shape "
                             f"{np.shape(value)}, but output '{port}' has shape "
                             f"{sig.shape}") from None
        if port in conditions.initial_outputs or sig.id in initial:
            initial[sig.id] = value
        if conditions.outputs_when_disabled.get(port) == "reset":
            c.reset_outputs.append((sig.id, value if value.ndim else float(value)))


def _check_actions(contexts, blocks, signals):
    """An action port must be driven by an If's or a SwitchCase's output."""
    for c in contexts:
        if not c.conditions.action:
            continue
        sid = c.control.inputs[c.control.block.input_names().index("action")]
        src = blocks[signals[sid].block]
        if not getattr(src.block, "action_outputs", False):
            where = f"{c.control.origin}: " if c.control.origin else ""
            raise DiagramError(f"{where}action subsystem '{c.path}': its input 'action' is "
                               f"driven by '{signals[sid].name}' ({src.type_name}), not by an "
                               f"If or a SwitchCase output")


def _merge_guards(plan, cb, blocks, signals) -> list:
    """When each input of Merge `cb` is computed: its driving context runs. Refuse an
    input from a block that runs always (relative to the Merge) or an output that resets
    when disabled (Simulink's rule: Merge inputs come from conditionally executed
    subsystems whose outputs are held)."""
    own = plan.chain(cb)
    where = f"{cb.origin}: " if cb.origin else ""
    guards = []
    for port, sid in zip(cb.block.input_names(), cb.inputs):
        src = blocks[signals[sid].block]
        chain = plan.chain(src)
        driving = [c for c in chain[len(own):] if c.conditions.conditional]
        if chain[:len(own)] != own or not driving:
            raise DiagramError(f"{where}Merge '{cb.path}': input '{port}' is driven by "
                               f"'{signals[sid].name}' ({src.type_name}), which always runs: "
                               f"a Merge takes the outputs of enabled, triggered or action "
                               f"subsystems")
        for c in driving:
            if any(s == sid for s, _ in c.reset_outputs):
                raise DiagramError(f"{where}Merge '{cb.path}': input '{port}' is an output of "
                                   f"'{c.path}' that resets when disabled; a Merge needs its "
                                   f"inputs held (outputs_when_disabled: held)")
        guards.append(plan._guard(chain))
    return guards


def check_loops(plan, order) -> None:
    """Refuse a solved algebraic loop through blocks inside a conditional subsystem (its
    solver evaluates the tasks itself, without the guards)."""
    if not plan:
        return
    for item in order:
        if hasattr(item, "torn"):
            for task in item.tasks:
                if plan.chain(task.block):
                    raise DiagramError(f"algebraic loop [{', '.join(item.blocks)}] passes "
                                       f"through block {task.block.label} inside conditional "
                                       f"subsystem '{plan.chain(task.block)[-1].path}': break "
                                       f"it with a block that has state")
