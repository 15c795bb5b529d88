"""Linearisation: a diagram's (A, B, C, D) at an operating point, and what to do with it.

`operating_point` finds the point, `block_jacobian` differentiates each block,
`interconnect` joins them through the wiring, `linear_model` holds the result;
`solver_jacobian` joins them for a run's implicit solver where a block asks for it
(blocksim's __init__ registers it with the run).
"""

from .linear_model import LinearModel
from .linearize import linearize, loop_transfer

__all__ = ["linearize", "loop_transfer", "LinearModel"]
