"""Stage 4, present: result plots, diagram pictures and the block catalogue."""
