"""Helpers of the diagram-file loader (`blocksim.loader`): YAML with line numbers,
connection lines, values read by parameter kind, and shared-object types."""
