"""How a flow box is split among MPI ranks."""

from __future__ import annotations

import math

# A subdomain no thinner than this across the box (in d), so that y is split only in
# thick boxes.
MIN_SUBDOMAIN_D = 4.0


def processor_grid(
    ranks: int, length_m: float, thickness_m: float, d: float
) -> tuple[int, int, int]:
    """The MPI grid (x, y, z) for ``ranks``: z is never split (the grains end at the
    bottom, so ranks above would idle); x and y are split so the subdomains are as
    square in plan as they can be, none thinner than MIN_SUBDOMAIN_D grains in y. The
    reference box (40 d × 4 d) is split along x only."""
    best = (ranks, 1, 1)
    best_gap = math.inf
    for py in range(1, ranks + 1):
        if ranks % py or thickness_m / py < MIN_SUBDOMAIN_D * d:
            continue
        gap = abs(length_m / (ranks // py) - thickness_m / py)
        if gap < best_gap:
            best, best_gap = (ranks // py, py, 1), gap
    return best
