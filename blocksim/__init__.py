"""blocksim: Simulink-like block-diagram time-domain simulation.

    from blocksim import Diagram, Subsystem, simulate
    import blocks

The names below are imported on first use, so that `import blocksim` (and the
`blocksim --help` command) does not pay for scipy, networkx or matplotlib.
"""

from importlib import import_module

from . import accelerated, compiler  # noqa: F401 - each plugs itself into a stage below it
from .run.solver_jacobian import register_solver_jacobian


def _solver_jacobian(model, ctx):
    # linearisation's joining of the blocks' Jacobians, for the implicit solvers of a run
    # (blocksim.linear, a stage above the run: imported at the first such run, with scipy)
    return import_module(".linear.solver_jacobian", __name__).build(model, ctx)


register_solver_jacobian(_solver_jacobian)

__version__ = "0.1.0"

_WHERE = {
    "Block": "block", "Kernel": "block", "Diagram": "diagram", "Subsystem": "diagram",
    "dump": "files.dumper",
    "load": "files.loader", "Model": "compiler.model", "SimState": "compiler.model",
    "Result": "run.result", "simulate": "run.simulate", "RunOptions": "options",
    "linearize": "linear", "loop_transfer": "linear", "LinearModel": "linear",
    "sweep": "study", "Study": "study", "StudyError": "study", "view": "present.view",
    **dict.fromkeys(["AlgebraicLoopError", "AssertionFailure", "BlocksimError", "DiagramError",
                     "EventStormError", "ExpressionError", "LinearizationError", "ParameterError",
                     "SampleTimeError", "ShapeError", "SimulationError", "StopSimulation",
                     "BlocksimWarning", "OutputError", "OptionError"], "errors"),
    **dict.fromkeys(["REQUIRED", "Array", "Data", "FilePath", "Flag", "Function", "Number",
                     "Param", "Rate", "Ref", "Text"], "params"),
    **dict.fromkeys(["CONSTANT", "CONTINUOUS", "INHERITED", "SampleTime"], "sample_time"),
}

__all__ = [
    "Block", "Kernel", "Diagram", "Subsystem", "Model", "SimState", "Result", "simulate",
    "RunOptions", "load",
    "dump",
    "linearize", "loop_transfer", "LinearModel", "sweep", "Study", "StudyError", "view",
    "Param", "Number", "Array", "Rate", "Text", "FilePath", "Flag", "Function", "Data", "Ref",
    "REQUIRED",
    "SampleTime", "CONTINUOUS", "CONSTANT", "INHERITED",
    "BlocksimError", "ParameterError", "DiagramError", "ShapeError", "AlgebraicLoopError",
    "SampleTimeError", "ExpressionError", "SimulationError", "EventStormError",
    "LinearizationError", "OptionError",
    "StopSimulation", "AssertionFailure",
]


def __getattr__(name):
    if name in _WHERE:
        value = getattr(import_module(f".{_WHERE[name]}", __name__), name)
    elif not name.startswith("_"):   # a stage (`blocksim.run`) after a bare `import blocksim`
        try:
            value = import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module 'blocksim' has no attribute {name!r}") from None
    else:
        raise AttributeError(f"module 'blocksim' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))

