"""The accelerated mode (`simulate(..., mode="accelerated")`): the diagram's hot path
compiled to native code by numba, calling the blocks' kernels (block contract point 11).
See docs/accelerated.md."""

from ..run.backends import register_loop


def _accelerated_run():
    from .run import AcceleratedRun   # numba, the accelerated loop: at the first such run
    return AcceleratedRun


register_loop("accelerated", _accelerated_run)
