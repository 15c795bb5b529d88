"""blocksim control library."""
