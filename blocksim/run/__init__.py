"""Stage 3, run: the simulation loop, event handling, the output grid, recording, the
`Result` and its files, warnings per run, and steady-state initialisation (trim).

RunOptions moved below the compiler (blocksim/options.py); `blocksim.run.options` stays
importable as that module, for code written against the old place."""

import sys

from .. import options

sys.modules[__name__ + ".options"] = options
