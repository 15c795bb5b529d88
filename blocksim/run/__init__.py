"""Stage 3, run: the simulation loop, its options, the output grid, recording, the
`Result` and its files, warnings per run, and steady-state initialisation (trim)."""
