"""blocksim's block library, one module per library group as in Simulink's browser.

Every public Block class here is registered with the engine through the
`blocksim.blocks` entry point, under its class name.
"""

from .continuous import Integrator
from .discrete import UnitDelay, ZeroOrderHold
from .math_operations import Gain, Product, Sum
from .sinks import Scope, Terminator
from .sources import Constant, Sine, Step
from .user_defined import SFunction, from_function

__all__ = [
    "Constant", "Step", "Sine",
    "Gain", "Sum", "Product",
    "Integrator",
    "UnitDelay", "ZeroOrderHold",
    "Scope", "Terminator",
    "SFunction", "from_function",
]
