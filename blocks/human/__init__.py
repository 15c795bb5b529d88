"""blocksim human library: the human operator of a strength amplifier.

See docs/human_and_control.md.
"""

from .operator import HumanOperator

__all__ = ["HumanOperator"]
