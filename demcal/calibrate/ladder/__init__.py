"""The friction ladder, pure: rungs and their statistics, the moves, the ends (converged,
unreachable, jammed, budget) and the stated answer, on an injected evaluation."""
