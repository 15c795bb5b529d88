"""A chain of n first-order lags x' = u − x in series, each a loop of a Sum and a scalar
Integrator (2n + 1 blocks), driven by a unit step at t = 0: the engine benchmarks' and
the scale tests' diagram. Lag i's exact response is the Erlang CDF
1 − e^−t Σ_{k<i+1} t^k / k!."""

import blocks
from blocksim import Diagram


def build(n=50):
    """n lags of time constant 1 s; lag i is block `x{i}`."""
    d = Diagram("lags")
    d.add("u", blocks.Step(step_time=0.0))
    src = "u"
    for i in range(n):
        d.add(f"e{i}", blocks.Sum("+-"))
        d.add(f"x{i}", blocks.Integrator(0.0))
        d.connect(src, f"e{i}.in1")
        d.connect(f"x{i}", f"e{i}.in2")
        d.connect(f"e{i}", f"x{i}")
        src = f"x{i}"
    return d
