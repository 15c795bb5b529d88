"""Event handling of the loop (run/simulate.py's `_Run`): zero crossings detected over a
step and located by bisection on its dense output, the state just after a crossing, an
event's two sides and its actions, scheduled time events, the storm guard."""

from __future__ import annotations

import numpy as np

from ..errors import EventStormError
from ..solvers import StepFailure


class EventHandling:
    """The loop's event methods: a mixin of `_Run`, on its model, context and stepper."""

    def _event(self, t, x, S_left, g_before, g_left, fired, t_prev, hits=None,
               hits_taken=False):
        """An event at t: the left side (modes held) is a major step — recorded (unless
        t_prev is None: the caller did), work states updated —, then the event actions,
        again while they push further signals across, then the modes decided and the
        sample hits due at t taken, and the right side recorded. Returns
        (t, x, S, zero-crossing values, hits) after it."""
        model, ctx = self.model, self.ctx
        if t_prev is not None:
            self._record(t, S_left, x, event=True)
            if model.update_blocks:
                ctx.run_updates(t, x, S_left, self.nohits)
        if hits is None:
            hits = self._hits_at(t)
        if self.next_time_events and min(self.next_time_events) <= t:
            self._time_events(t)   # a scheduled instant that an event fell on
        S, g_now = S_left, g_left
        direction = np.zeros(len(g_left))
        while True:
            direction[fired] = np.where(g_now > g_before, 1.0, -1.0)[fired]
            self._log_crossings(t, fired, g_before, g_now)
            x = ctx.run_events(t, x, S, fired)
            S = ctx.major_modes(t, x, self.nohits)
            self.n_events += 1
            self.event_times.append(t)
            self.storm = self.storm + 1 if t - self.last_event <= self._storm_tol(t) else 0
            self.last_event = t
            if self.storm >= self.max_events:
                raise EventStormError(
                    f"{self.storm} zero-crossing events in a row within "
                    f"{self._storm_tol(t):.3g} s of each other near t = {t:.12g} s "
                    f"(blocks {self._fired_blocks(fired)}): the model chatters or "
                    f"is Zeno; raise max_consecutive_events or change the model",
                    time=t, state=x)
            g = ctx.crossings(t, x, S)
            # other signals the action pushed across fire too (those just fired do not); one
            # that only reached 0 has not crossed (a quantizer's input at a half-way point)
            again = _crossings(g_now, g, model.zc_directions, False) & ~fired & (g != 0)
            if not again.any():
                break
            g_before, g_now, fired = g_now, g, again
        if any(hits) and not hits_taken:   # the event fell on a sample hit: take it too
            S = ctx.major_modes(t, x, hits)
            g = ctx.crossings(t, x, S)
        # a signal that crossed onto exactly 0 and goes on in its direction is the same
        # crossing (a Switch on the Clock at a hit), not a new one leaving 0
        self.zero_dir = np.where(g == 0, direction, 0.0) if np.any(g == 0) else None
        self._record(t, S, x, event=True)
        self.need_reset = True
        self.t, self.x = t, x
        return t, x, S, g, hits

    def _same_crossing(self, g, g_new, fired):
        """Drop from `fired` the signals that an event left at exactly 0 and that now go
        on in the direction they crossed in (the same crossing, not a new one)."""
        zero_dir = self.zero_dir
        if fired is not None:
            fired = fired & ~((g == 0) & (np.sign(g_new) == zero_dir) & (zero_dir != 0))
            fired = fired if fired.any() else None
        still = (g_new == 0) & (zero_dir != 0)
        self.zero_dir = np.where(still, zero_dir, 0.0) if still.any() else None
        return fired

    def _time_events(self, t):
        """Log the scheduled instants that fall on t and find each block's next one."""
        for k, cb in enumerate(self.model.time_event_blocks):
            if self.next_time_events[k] <= t:
                self.event_log.append((t, cb.path, -1, 0))
                self.next_time_events[k] = cb.block.next_time_event(t)
        self.n_events += 1
        self.event_times.append(t)

    def _log_crossings(self, t, fired, g_before, g_after):
        for cb in self.model.zc_blocks:
            for i in range(cb.zc_start, cb.zc_start + cb.zc_size):
                if fired[i]:
                    rising = g_after[i] > g_before[i]
                    self.event_log.append((t, cb.path, i - cb.zc_start, 1 if rising else -1))

    def _state_after(self, t, x, t_lo, t_hi, g_a, fired, leave_zero):
        """The state just after a located crossing at t_hi.

        The step that found the crossing integrated across it, and where the crossing is a
        jump in the inputs its stages beyond the jump are wrong. So integrate afresh from
        (t, x) to t_lo, just before it (every stage sees the old inputs), and take one
        tiny Euler step to t_hi. If the fresh trajectory has not yet crossed there (a
        state crossing it moved by its own integration error), the located step's dense
        output, which crossed by construction, gives the state instead.
        """
        dense = self.stepper.dense()
        if t_lo - t > 1e-9 * max(1.0, abs(t)):
            stepper = self.stepper
            stepper.reset(t, x)
            stepper.set_bound(t_lo)
            try:
                while stepper.t < t_lo:
                    stepper.step()
            except StepFailure:
                return np.array(dense(t_hi), dtype=float)
            x_lo = np.array(stepper.x, dtype=float)
        else:
            x_lo = np.array(dense(t_lo), dtype=float)
        x_hi = x_lo + (t_hi - t_lo) * self.ctx.minor(t_lo, x_lo)
        model, ctx = self.model, self.ctx
        g_hi = ctx.crossings(t_hi, x_hi, ctx.major(t_hi, x_hi, self.nohits))
        crossed = _crossings(g_a, g_hi, model.zc_directions, leave_zero)
        if np.all(crossed[fired]):
            return x_hi
        return np.array(dense(t_hi), dtype=float)

    def _locate(self, t_a, t_b, g_a, fired, leave_zero):
        """Bisect [t_a, t_b] to the earliest crossing: (t just before it, t just after it,
        the signals crossed by then)."""
        model, ctx, dense = self.model, self.ctx, self.stepper.dense()
        mask = None if model.zc_all_located else model.zc_located
        tol = 1e-12 * max(1.0, abs(t_b))
        lo, hi = t_a, t_b
        while hi - lo > tol:
            mid = lo + 0.5 * (hi - lo)
            x_mid = dense(mid)
            g_mid = ctx.crossings(mid, x_mid, ctx.major(mid, x_mid, self.nohits))
            now = _crossings(g_a, g_mid, model.zc_directions, leave_zero)
            if mask is not None:
                now = now & mask
            if now.any():
                hi, fired = mid, now
            else:
                lo = mid
        return lo, hi, fired

    def _storm_tol(self, t):
        return 1e-10 * max(1.0, abs(t))

    def _fired_blocks(self, fired):
        names = [cb.path for cb in self.model.zc_blocks
                 if fired[cb.zc_start:cb.zc_start + cb.zc_size].any()]
        return ", ".join(f"'{n}'" for n in names)


def _crossings(g_a, g_b, directions, leave_zero=True):
    """Bool per signal: did it cross zero from g_a to g_b in its direction? (A signal
    that sits at 0 and leaves it counts when leave_zero.)"""
    rising = (g_a < 0) & (g_b >= 0)
    falling = (g_a > 0) & (g_b <= 0)
    if leave_zero:
        rising |= (g_a == 0) & (g_b > 0)
        falling |= (g_a == 0) & (g_b < 0)
    return np.where(directions > 0, rising, np.where(directions < 0, falling, rising | falling))


def _fired(g_a, g_b, directions, leave_zero=True):
    """The signals that crossed (as _crossings), or None if none did: the loop's check
    at every step, where most steps cross nothing and a sign test in Python is cheapest."""
    for a, b in zip(g_a.tolist(), g_b.tolist()):
        if (a < 0) != (b < 0) or (a > 0) != (b > 0):
            break
    else:
        return None
    fired = _crossings(g_a, g_b, directions, leave_zero)
    return fired if fired.any() else None
