"""blocksim: Simulink-like block-diagram time-domain simulation.

    from blocksim import Diagram, Subsystem, simulate
    import blocks
"""

from .block import Block
from .diagram import Diagram, Subsystem
from .dumper import dump
from .errors import (AlgebraicLoopError, AssertionFailure, BlocksimError, DiagramError,
                     EventStormError, ExpressionError, ParameterError, SampleTimeError,
                     ShapeError, SimulationError, StopSimulation)
from .loader import load
from .model import Model, SimState
from .params import (REQUIRED, Array, Data, FilePath, Flag, Function, Number, Param, Rate, Ref,
                     Text)
from .result import Result
from .sample_time import CONSTANT, CONTINUOUS, INHERITED, SampleTime
from .simulate import simulate
from .study import Study, StudyError, sweep

__version__ = "0.1.0"

__all__ = [
    "Block", "Diagram", "Subsystem", "Model", "SimState", "Result", "simulate", "load", "dump",
    "sweep", "Study", "StudyError",
    "Param", "Number", "Array", "Rate", "Text", "FilePath", "Flag", "Function", "Data", "Ref", "REQUIRED",
    "SampleTime", "CONTINUOUS", "CONSTANT", "INHERITED",
    "BlocksimError", "ParameterError", "DiagramError", "ShapeError", "AlgebraicLoopError",
    "SampleTimeError", "ExpressionError", "SimulationError", "EventStormError",
    "StopSimulation", "AssertionFailure",
]
