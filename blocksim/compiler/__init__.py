"""Stage 2, compile: binding, shapes, rates, schedule, loop tearing, state layout, the
generated hot path, and what it produces: the frozen `Model` and a run's `Context`."""
