"""blocksim hydraulics library."""
