"""Functional Mock-up Units (FMI 2.0 and 3.0) as blocks, through FMPy (docs/fmu.md).

The FMU block imports an FMU; `blocks.fmu.export` writes a diagram as one. FMPy is
imported only when an FMU is opened (`pip install blocksim[fmu]`).
"""

from .block import FMU

__all__ = ["FMU"]
