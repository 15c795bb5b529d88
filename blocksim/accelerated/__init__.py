"""The accelerated mode (`simulate(..., mode="accelerated")`): the diagram's hot path
compiled to native code by numba, calling the blocks' kernels (block contract point 11).
See docs/accelerated.md."""
