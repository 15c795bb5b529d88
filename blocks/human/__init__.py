"""blocksim human library."""
