"""The valley checked with real runs: probes, the surrogate fitted, points run and marked."""
