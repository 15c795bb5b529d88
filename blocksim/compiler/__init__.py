"""Stage 2, compile: binding, shapes, rates, schedule, loop tearing, state layout, the
generated hot path, and what it produces: the frozen `Model` and a run's `Context`."""

from ..diagram.builders import register_compiler


def _compile(diagram, **settings):
    from .compile import compile_diagram   # networkx: at the first compile
    return compile_diagram(diagram, **settings)


register_compiler(_compile)
