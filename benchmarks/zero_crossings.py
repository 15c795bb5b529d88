"""Zero-crossing cost: fixed-step runs with a zero-crossing block against the same
diagram without one.

A driven mass-spring-damper (m = 1, c = 0.5, k = 4) whose force passes a block before
the sum: a Gain(1) (no zero crossings), a Saturation(±0.5) (modes, two crossings
located), the same Saturation with zero crossings off (modes at the instant), and a
Relay (hysteresis, one crossing). Each runs with rk4 at dt = 1 ms for 20 s; the ratio
to the Gain run is the cost of the crossings. Target (issue 15): at most 1.2.

    python benchmarks/zero_crossings.py [--quick]
"""

from __future__ import annotations

import sys
import time

import blocks
from blocksim import Diagram, simulate


def msd_with(block, zero_crossings=True):
    d = Diagram("msd_zc")
    d.add("u", blocks.Sine(amplitude=1.0, frequency=1.0))
    d.add("f", block, zero_crossings=zero_crossings)
    d.add("sum", blocks.Sum("+--"))
    d.add("acc", blocks.Gain(1.0))
    d.add("v", blocks.Integrator(0.0))
    d.add("x", blocks.Integrator(0.0))
    d.add("c", blocks.Gain(0.5))
    d.add("k", blocks.Gain(4.0))
    d.connect("u", "f")
    d.connect("f", "sum.in1")
    d.connect("c", "sum.in2")
    d.connect("k", "sum.in3")
    d.connect("sum", "acc")
    d.connect("acc", "v")
    d.connect("v", "x", "c")
    d.connect("x", "k")
    return d


CASES = [
    ("Gain (no zero crossings)", lambda: msd_with(blocks.Gain(1.0))),
    ("Saturation, zero crossings on", lambda: msd_with(blocks.Saturation(0.5, -0.5))),
    ("Saturation, zero crossings off", lambda: msd_with(blocks.Saturation(0.5, -0.5), False)),
    ("Relay, zero crossings on", lambda: msd_with(blocks.Relay(0.5, -0.5, 0.5, -0.5))),
]


def main(quick=False):
    t_final, rounds = (4.0, 2) if quick else (10.0, 5)
    print(f"rk4, dt = 1 ms, {t_final:g} s ({int(t_final * 1000)} steps); best of {rounds} "
          f"interleaved rounds (CPU time of this process)")
    models = [(name, build().compile()) for name, build in CASES]
    best = {name: float("inf") for name, _ in models}
    events = {}
    for _ in range(rounds):   # interleaved, so a busy machine slows every case alike
        for name, model in models:
            start = time.process_time()
            r = simulate(model, t_final=t_final, solver="rk4", dt=1e-3)
            best[name] = min(best[name], time.process_time() - start)
            events[name] = r.stats["events"]
    base = best[models[0][0]]
    for name, _ in models:
        wall = best[name]
        print(f"  {name:34s} {wall * 1e3:8.1f} ms  ratio {wall / base:5.2f}  "
              f"events {events[name]:3d}  µs/step {wall / (t_final * 1000) * 1e6:6.1f}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
