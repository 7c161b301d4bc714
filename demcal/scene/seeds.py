"""LIGGGHTS' random seeds from one user seed: distinct primes above 10000."""

from __future__ import annotations

import math


def is_prime(n: int) -> bool:
    """Primality by trial division (n is at most a few million here)."""
    if n < 2:
        return False
    if n % 2 == 0:
        return n == 2
    return all(n % k for k in range(3, math.isqrt(n) + 1, 2))


def next_prime(n: int) -> int:
    """The smallest prime ≥ n."""
    while not is_prime(n):
        n += 1
    return n


def liggghts_seeds(seed: int) -> tuple[int, int, int]:
    """Three distinct primes > 10000 for LIGGGHTS' random generators, from one user seed.

    LIGGGHTS wants prime seeds above 10000 for particletemplate, particledistribution
    and insertion; spacing by 1000 keeps the three streams of one seed distinct and
    every seed's triple different.
    """
    base = 10_007 + 3_000 * seed
    first = next_prime(base)
    second = next_prime(base + 1_000)
    third = next_prime(base + 2_000)
    return first, second, third


def size_class_seeds(seed: int, classes: int) -> tuple[int, ...]:
    """Distinct primes for the templates of a size distribution (none for one class)."""
    if classes == 1:
        return ()
    primes = [next_prime(10_007 + 3_000 * seed + 2_500)]
    while len(primes) < classes:
        primes.append(next_prime(primes[-1] + 2))
    return tuple(primes)


def base_layer_seeds(seed: int) -> tuple[int, int, int]:
    """Three more primes for a shear cell's base layer (its template, distribution and
    insertion), between those of `liggghts_seeds` so that no stream repeats."""
    base = 10_007 + 3_000 * seed
    return next_prime(base + 500), next_prime(base + 1_500), next_prime(base + 2_200)
