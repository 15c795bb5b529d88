"""Bounds on the work any input can cause, in one place (docs/diagram-format.md, "Limits").

Every limit is checked before the work or the memory it bounds is spent, so a hostile
or broken file gets a clean `BlocksimError` in bounded time and memory. The values
leave room for diagrams far larger than the flagship (about 10,000 YAML nodes).
"""

# -- files
MAX_FILE_BYTES = 32 * 1024 * 1024   # one diagram file
MAX_INCLUDES = 1_000                # included files in one diagram, counted with repeats
# (include depth is bounded by MAX_SUBSYSTEM_DEPTH: each include is a subsystem)

# -- YAML
MAX_YAML_DEPTH = 100                # nesting of lists and mappings
MAX_YAML_NODES = 2_000_000          # nodes of one file, aliases expanded
MAX_ALIAS_NODES = 100_000           # nodes that alias expansion (incl. '<<' merges) may add

# -- diagrams
MAX_SUBSYSTEM_DEPTH = 40            # nesting of subsystems
MAX_PORTS = 10_000                  # inputs (and, separately, outputs) of one block

# -- expressions (blocksim/files/expressions.py)
MAX_EXPRESSION_LENGTH = 20_000      # characters
MAX_EXPRESSION_NODES = 5_000        # syntax-tree nodes
MAX_EXPRESSION_DEPTH = 60           # syntax-tree nesting
MAX_ELEMENTS = 1_000_000            # elements of any array a value or an expression makes
MAX_WORK = 1_000_000_000            # arithmetic operations: one array operation, and all
#                                     the expressions of one diagram load together

# -- result files (blocksim/run/npzread.py)
MAX_RESULT_BYTES = 8 * 1024 ** 3    # arrays of one .npz result, inflated
MAX_RESULT_RATIO = 200              # ... and at most this many times the file's size
#                                     (above 64 MiB): a zip bomb is refused unread
MAX_UNIT = 40                      # characters of a block output's `unit:` text
