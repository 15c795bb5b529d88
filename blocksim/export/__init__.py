"""Writing a diagram file as a co-simulation FMU (`blocksim export-fmu`, docs/fmu.md)."""
