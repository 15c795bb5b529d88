"""Stage 1, the diagram: `Diagram` and `Subsystem` builders, From/Goto tags, and the
flattening of subsystems into path names (with the one resolver of 'block.port' names)."""

from .builders import Diagram, Subsystem

__all__ = ["Diagram", "Subsystem"]
