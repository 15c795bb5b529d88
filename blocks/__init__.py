"""blocksim's block library, one module per library group as in Simulink's browser.

Every public Block class here is registered with the engine through the
`blocksim.blocks` entry point, under its class name. `blocks.catalog()` describes
every registered block type (see `blocksim.present.catalog`).
"""

from blocksim.present.catalog import catalog

from .conditional import If, Merge, SwitchCase
from .continuous import (PID, Derivative, Integrator, StateSpace, TransferFunction,
                         TransportDelay, ZeroPole)
from .discontinuities import (Backlash, CoulombViscousFriction, DeadZone, HitCrossing,
                              Quantizer, RateLimiter, Relay, Saturation, Switch)
from .discrete import (DiscreteFilter, DiscreteIntegrator, DiscretePID, DiscreteStateSpace,
                       DiscreteTransferFunction, Memory, UnitDelay, ZeroOrderHold)
from .math_operations import (Abs, DotProduct, Fcn, Gain, Lookup1D, LookupND, MathFunction,
                              MatrixMultiply, MinMax, Product, Sum, Trig)
from .routing import Concatenate, Demux, From, Goto, Mux, RateTransition, Selector
from .sinks import Assertion, Scope, Stop, Terminator, ToWorkspace
from .sources import (Chirp, Clock, Constant, FromTable, PulseGenerator, Ramp,
                      SignalGenerator, Sine, Step, WhiteNoise)
from .user_defined import SFunction, from_function

__all__ = [
    # sources
    "Constant", "Clock", "Step", "Ramp", "Sine", "PulseGenerator", "SignalGenerator",
    "FromTable", "WhiteNoise", "Chirp",
    # math operations and lookup tables
    "Gain", "Sum", "Product", "Abs", "MathFunction", "Trig", "MinMax", "Fcn",
    "Lookup1D", "LookupND", "DotProduct", "MatrixMultiply",
    # continuous
    "Integrator", "Derivative", "TransferFunction", "StateSpace", "ZeroPole",
    "TransportDelay", "PID",
    # discrete
    "UnitDelay", "Memory", "ZeroOrderHold", "DiscreteTransferFunction", "DiscreteFilter",
    "DiscreteStateSpace", "DiscreteIntegrator", "DiscretePID",
    # discontinuities
    "Saturation", "DeadZone", "RateLimiter", "Switch", "Relay", "Backlash", "Quantizer",
    "CoulombViscousFriction", "HitCrossing",
    # signal routing
    "Mux", "Demux", "Selector", "Concatenate", "RateTransition", "Goto", "From",
    # conditional execution (ports & subsystems)
    "If", "SwitchCase", "Merge",
    # sinks
    "Scope", "ToWorkspace", "Terminator", "Stop", "Assertion",
    # user-defined
    "SFunction", "from_function",
    "catalog",
]
