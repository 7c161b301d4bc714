"""The ruler a heap is read with, wherever its profile came from (a dump's grains, a
photo, a measured profile): the frame (where the plate and the walls are) and the
reading (fit band, chord or half-plate; the view; the slab and the bins)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class Frame:
    """Where the plate and the two walls are, in metres."""

    plate_x_min: float
    plate_x_max: float
    plate_z: float
    y_front: float
    y_back: float

    @classmethod
    def reference(cls) -> Frame:
        """docs/flowbox.md's default frame (d = 10 mm): plate x ∈ [−0.15, 0.15] at z = 0,
        walls at y = 0 and y = 0.04."""
        return cls(plate_x_min=-0.15, plate_x_max=0.15, plate_z=0.0, y_front=0.0, y_back=0.04)


@dataclass(frozen=True)
class Reading:
    """How flank angles are read: ``fit`` over a height band; ``chord``, crest height over
    the run from the crest's edge to the plate's end; ``half_plate``, crest height over
    half the plate (the thesis's eq. 4.3 and Table 4.11: tan β = y / (x/2), which gives
    both flanks of one wall the same angle).

    ``band`` is (low, high) as fractions of the heap height; ``slab_width_m`` the depth
    of the layer against each wall whose grains make that wall's profile (centres within
    it); ``bin_width_m`` the spacing of the profile. ``view``: ``walls``, a profile per
    wall from the slab against it (four flanks); ``outline``, the highest grain over the
    box's whole depth, as a camera sees the heap through a transparent wall (both walls
    see that one outline).
    """

    method: Literal["fit", "chord", "half_plate"] = "fit"
    band: tuple[float, float] = (0.15, 0.85)
    slab_width_m: float = 0.010
    bin_width_m: float = 0.005
    view: Literal["walls", "outline"] = "walls"
