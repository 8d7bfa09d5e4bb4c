"""Post-processing: plots drawn from a run's output directory (matplotlib lives only here)."""
