"""One block's Jacobian at a point: its own (exact), complex step, or central differences.

The block is seen as a function of v = [its state, its inputs] (flattened, ports in
order) giving r = [its state map, its outputs]: the state map is dx/dt for the
continuous state and the update for a discrete block linearised in discrete time.
Complex step (f(v + ih)·Im / h) is exact to rounding but works only where the block's
code carries complex numbers through; it is taken where it agrees with central
differences, which are the fallback.
"""

from __future__ import annotations

import numpy as np

from ..errors import LinearizationError
from ..run.warning_log import collected

EXACT, COMPLEX, CENTRAL = "exact", "complex step", "central differences"
_STEP = np.finfo(float).eps ** (1 / 3)   # the central difference's best relative step


class BlockFunction:
    """r(v) of one compiled block at time t, other states and its modes held at their
    values (`modes`: () or (m,), passed on to the callbacks of a block with modes)."""

    def __init__(self, model, cb, t, u, x, d, state: str | None, modes=()):
        self.cb, self.t, self.state, self.modes = cb, t, state, tuple(modes)
        self.tasks = [task for task in model.tasks if task.block is cb]
        self.in_shapes = [model.signals[sid].shape for sid in cb.inputs]
        self.out_shapes = [model.signals[sid].shape for sid in cb.outputs]
        self.x, self.d, self.u = x, d, u
        shape = {"x": cb.x_shape, "d": cb.d_shape}.get(state)
        self.state_shape = shape
        self.ns = 0 if shape is None else int(np.prod(shape, dtype=int))
        self.nu = sum(int(np.prod(s, dtype=int)) for s in self.in_shapes)
        self.ny = sum(int(np.prod(s, dtype=int)) for s in self.out_shapes)

    def point(self) -> np.ndarray:
        parts = [np.ravel(v) for v in ([self._state_value()] if self.ns else []) + list(self.u)]
        return np.concatenate(parts).astype(float) if parts else np.zeros(0)

    def _state_value(self):
        return self.x if self.state == "x" else self.d

    def __call__(self, v):
        offset = self.ns
        x, d = self.x, self.d
        if self.ns:
            s = _shaped(v[:self.ns], self.state_shape)
            x, d = (s, d) if self.state == "x" else (x, s)
        u = []
        for shape in self.in_shapes:
            size = int(np.prod(shape, dtype=int))
            u.append(_shaped(v[offset:offset + size], shape))
            offset += size
        u = tuple(u)
        block, rows = self.cb.block, []
        if self.state == "x":
            rows.append(np.ravel(block.derivatives(self.t, u, x, d, *self.modes,
                                                   *self._caches("derivatives", u, x, d))))
        elif self.state == "d":
            new = block.update(self.t, u, x, d, *self.modes) if block.has_update() else None
            rows.append(np.ravel(d if new is None else new))
        outs = [None] * len(self.out_shapes)
        for task in self.tasks:
            value = task.calc(self.t, u, x, d, *self.modes,
                              *self._caches(block.cache_user(task.ports), u, x, d))
            if len(task.ports) == 1:
                outs[task.ports[0]] = value
            else:
                for p, item in zip(task.ports, value):
                    outs[p] = item
        rows += [np.ravel(y) for y in outs]
        return np.concatenate(rows) if rows else np.zeros(0)

    def _caches(self, user, u, x, d):
        """The block's cache values for callback `user` at this point (Block.add_cache)."""
        block = self.cb.block
        return block.cache_args(user, self.t, u, x, d, *self.modes) if block.caches else ()

    # ---- the three methods ---------------------------------------------------------
    def exact(self):
        """The block's own (A, B, C, D), completed and checked, or None."""
        jac = self.cb.block.jacobian(self.t, self.u, self.x, self.d)
        if jac is None:
            return None
        shapes = [(self.ns, self.ns), (self.ns, self.nu), (self.ny, self.ns), (self.ny, self.nu)]
        parts = []
        for part, shape, name in zip(jac, shapes, "ABCD"):
            part = np.zeros(shape) if part is None else np.asarray(part, dtype=float)
            if part.size == 0 and 0 in shape:
                part = np.zeros(shape)
            if part.shape != shape:
                raise LinearizationError(f"block {self.cb.label}: jacobian() returned {name} of "
                                         f"shape {part.shape}, expected {shape}")
            parts.append(part)
        return np.block([[parts[0], parts[1]], [parts[2], parts[3]]])

    def central(self, v0, steps):
        J = np.empty((self.ns + self.ny, v0.size))
        with np.errstate(all="ignore"):     # a non-finite result is reported below
            for j, h in enumerate(steps):
                up, down = v0.copy(), v0.copy()
                up[j] += h
                down[j] -= h
                J[:, j] = (self(up) - self(down)) / (up[j] - down[j])
        return J

    def complex_step(self, v0, steps):
        """The complex-step Jacobian, or None where the block's code refuses complex."""
        J = np.empty((self.ns + self.ny, v0.size))
        warned = []   # a warning (numpy's ComplexWarning: the imaginary part dropped) refuses
        with collected(lambda *w: warned.append(w)):   # this thread's only, unlike catch_warnings
            try:
                for j, h in enumerate(steps):
                    v = v0.astype(complex)
                    v[j] += 1j * h * 1e-12
                    r = np.asarray(self(v))
                    if warned or not np.iscomplexobj(r):
                        return None
                    J[:, j] = r.imag / (h * 1e-12)
            except Exception:   # any failure only means: not complex-safe
                return None
        return J


def block_jacobian(fn: BlockFunction):
    """(J, method) with J = d[state map, outputs]/d[state, inputs] at the point."""
    J = fn.exact()
    if J is not None:
        method = EXACT
    else:
        v0 = fn.point()
        steps = _STEP * np.maximum(np.abs(v0), 1.0)
        try:
            central = fn.central(v0, steps)
        except LinearizationError:
            raise
        except Exception as exc:
            raise LinearizationError(f"block {fn.cb.label} failed while being differentiated: "
                                     f"{type(exc).__name__}: {exc}") from exc
        cs = fn.complex_step(v0, steps) if v0.size else None
        if cs is not None and _agree(cs, central, v0):
            J, method = cs, COMPLEX
        else:
            J, method = central, CENTRAL
    if not np.all(np.isfinite(J)):
        raise LinearizationError(f"block {fn.cb.label}: its Jacobian ({method}) is not finite "
                                 f"at the operating point")
    return J, method


def _agree(a, b, v0) -> bool:
    """Complex step and central differences agree to central differences' accuracy."""
    scale = np.maximum(np.abs(v0), 1.0)
    sa, sb = a * scale, b * scale            # each column times its variable's size
    row = np.maximum(np.max(np.abs(sa), axis=1, initial=0.0), 1e-300)[:, None]
    return bool(np.all(np.abs(sa - sb) <= 1e-5 * row))


def _shaped(flat, shape):
    if shape == ():
        return flat[0].item()
    return flat.reshape(shape)
