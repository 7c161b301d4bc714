"""Which grain each dumped sphere belongs to, with the ids checked before they count.

A dump's ids are read, never trusted: a duplicated atom id would count a sphere twice;
mol ids that put every sphere in one body, or give each sphere of a clump its own,
would count grains wrong by the hundred. With the case's shape known, every body must
hold that shape's sphere count; without it, the bodies must all be of one size, and
spheres that overlap as a clump's members do (deeper than CLUMP_OVERLAP of their radii:
settled grains overlap by well under 1 %) must share a body when the dump names one
body per sphere. Pure: arrays in, ids out.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from demcal.core.errors import MeasureError
from demcal.measure.dump import Snapshot

# Overlap (of the smaller radius) past which two spheres are one clump's members.
CLUMP_OVERLAP = 0.2
# Share of spheres in such pairs, with no common body, past which a dump is refused.
CLUMP_SHARE = 0.05


def unique_atom_ids(snapshot: Snapshot, source: str) -> None:
    """MeasureError if an atom id appears more than once (each sphere once)."""
    if "id" not in snapshot.atoms.columns:
        return
    ids = snapshot.column("id")
    repeated = len(ids) - len(np.unique(ids))
    if repeated:
        raise MeasureError(
            f"{source}: {repeated} atom id(s) appear more than once; a dump holds each "
            "sphere once (was it concatenated or edited?)"
        )


def body_ids(snapshot: Snapshot, spheres_per_body: int | None, source: str) -> np.ndarray | None:
    """The body id of each sphere (None: each sphere is a grain). ``spheres_per_body``
    is the case's shape (1 for spheres), or None when no case says it."""
    unique_atom_ids(snapshot, source)
    has_mol = "mol" in snapshot.atoms.columns and bool(snapshot.column("mol").any())
    if spheres_per_body == 1:
        return None
    if not has_mol:
        if spheres_per_body is not None:
            raise MeasureError(
                f"{source}: the case's grains are clumps of {spheres_per_body} spheres, but "
                "the dump carries no body ids (mol)"
            )
        return None  # a dump of single spheres (LIGGGHTS writes mol for clumps only)
    mol = snapshot.column("mol")
    _, sizes = np.unique(mol, return_counts=True)
    if spheres_per_body is not None and not (sizes == spheres_per_body).all():
        raise MeasureError(
            f"{source}: its mol ids make bodies of {_sizes(sizes)} spheres, but the case's "
            f"clump has {spheres_per_body}: the dump is not of this case's shape"
        )
    if spheres_per_body is None and len(np.unique(sizes)) > 1:
        raise MeasureError(
            f"{source}: its mol ids make bodies of {_sizes(sizes)} spheres; one shape's "
            "clumps are all one size (pass the dump's case with --case)"
        )
    if (sizes == 1).all():
        _no_hidden_clumps(snapshot, mol, source)
        return None
    return mol


def _sizes(sizes: np.ndarray) -> str:
    values, counts = np.unique(sizes, return_counts=True)
    shown = ", ".join(f"{int(v)} ({int(c)}×)" for v, c in zip(values[:4], counts[:4], strict=True))
    return shown + (", …" if len(values) > 4 else "")


def _no_hidden_clumps(snapshot: Snapshot, mol: np.ndarray, source: str) -> None:
    """MeasureError if many spheres overlap as a clump's members do but are counted as
    grains of their own."""
    x, y, z, r = (snapshot.column(c) for c in ("x", "y", "z", "radius"))
    if len(x) < 2:
        return
    points = np.column_stack([x, y, z])
    pairs = cKDTree(points).query_pairs(2.0 * float(r.max()), output_type="ndarray")
    if len(pairs) == 0:
        return
    i, j = pairs[:, 0], pairs[:, 1]
    gap = np.linalg.norm(points[i] - points[j], axis=1)
    deep = (r[i] + r[j] - gap) > CLUMP_OVERLAP * np.minimum(r[i], r[j])
    deep &= mol[i] != mol[j]
    members = len(np.unique(np.concatenate([i[deep], j[deep]])))
    if members > CLUMP_SHARE * len(x):
        raise MeasureError(
            f"{source}: {members} of {len(x)} spheres overlap as a clump's members do, but "
            "no body id joins them (the dump's mol ids); pass the dump's case with --case "
            "or a dump whose mol ids name each clump"
        )
