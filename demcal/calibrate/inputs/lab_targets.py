"""A target that carries the lab's uncertainty (docs/photos.md): the mean β of repeated
lab heaps — photos read by the simulation's ruler in the outline view, or a number
measured elsewhere with its sd and count — and its standard error. Without one, a
target is taken as exact, and the answer says so."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.stats import t as student_t

from demcal.case import Case
from demcal.case.yaml_io import parse_yaml
from demcal.core.errors import UsageError
from demcal.core.inputs import read_text
from demcal.measure.lab_heap import PhotoReading
from demcal.measure.photo import PlateEnds
from demcal.run.measure_source import measure_lab_heap, ruler_of

MAX_PHOTOS = 100
MAX_LIST_BYTES = 1_000_000


@dataclass(frozen=True)
class TargetUncertainty:
    """A target's own scatter: the sd (°) of ``n`` lab heaps, and what they were."""

    sd_deg: float
    n: int
    basis: str  # "4 photos", "measured elsewhere"

    @property
    def stderr_deg(self) -> float:
        return self.sd_deg / math.sqrt(self.n)

    @property
    def half_width_deg(self) -> float:
        """The target mean's 95 % half-width: Student's t at n − 1 degrees of freedom."""
        return float(student_t.ppf(0.975, self.n - 1)) * self.stderr_deg


def stated_uncertainty(sd_deg: float | None, n: int | None) -> TargetUncertainty | None:
    """``--target-sd`` and ``--target-n`` of a number measured elsewhere (both, or none)."""
    if sd_deg is None and n is None:
        return None
    if sd_deg is None or n is None:
        raise UsageError("give --target-sd and --target-n together (the sd of n lab heaps)")
    if n < 2:
        raise UsageError(f"--target-n {n}: an sd needs at least 2 lab heaps")
    return TargetUncertainty(sd_deg, n, "measured elsewhere")


@dataclass(frozen=True)
class PhotoTarget:
    """One lab photo and its plate's two ends (pixels)."""

    path: Path
    ends: PlateEnds


def read_photo_list(path: Path) -> list[PhotoTarget]:
    """A YAML list of photos with their plate ends, relative to the list's folder::

    photos:
      - {photo: front_1.jpg, plate_ends: [112, 845, 1790, 851]}
    """
    data = parse_yaml(read_text(path, "photo list", MAX_LIST_BYTES), str(path))
    items = data.get("photos") if isinstance(data, dict) else None
    if not isinstance(items, list) or not items or len(items) > MAX_PHOTOS:
        raise UsageError(f"{path}: give photos: a list of 1 to {MAX_PHOTOS} entries")
    photos = []
    for i, item in enumerate(items):
        ends = item.get("plate_ends") if isinstance(item, dict) else None
        name = item.get("photo") if isinstance(item, dict) else None
        if not isinstance(name, str) or not isinstance(ends, list) or len(ends) != 4:
            raise UsageError(
                f"{path}: photos[{i}]: give photo: FILE and plate_ends: [X1, Y1, X2, Y2]"
            )
        try:
            parsed = PlateEnds.parse(",".join(str(v) for v in ends))
        except ValueError as err:
            raise UsageError(f"{path}: photos[{i}].plate_ends: {err}") from None
        photos.append(PhotoTarget(path.parent / name, parsed))
    return photos


def target_from_photos(
    photos: list[PhotoTarget], case: Case
) -> tuple[float, TargetUncertainty | None]:
    """The mean β of the photos, each read as the case reads a heap in the outline view,
    and their scatter (None for one photo: nothing to say of its scatter)."""
    ruler = ruler_of(case, view="outline")
    betas = []
    for photo in photos:
        read, _frame = measure_lab_heap(photo.path, ruler, photo.ends)
        betas.append(read.reading.beta if isinstance(read, PhotoReading) else read.beta)
    mean = float(np.mean(betas))
    if len(betas) < 2:
        return mean, None
    return mean, TargetUncertainty(float(np.std(betas, ddof=1)), len(betas), f"{len(betas)} photos")


@dataclass(frozen=True)
class LabTarget:
    """What the lab gave beside ``--target``: the photos' mean β (None: the target is a
    number), the target's own scatter, and where it came from."""

    beta_deg: float | None
    uncertainty: TargetUncertainty | None
    source: str | None

    @property
    def from_photos(self) -> bool:
        return self.beta_deg is not None


def resolve_lab_target(
    case: Case,
    photos: list[Path],
    plate_ends: PlateEnds | None,
    photo_list: Path | None,
    sd_deg: float | None,
    n: int | None,
) -> LabTarget:
    """The target's photos (``--target-photo`` with one ``--plate-ends``, or a list
    file), each read in the outline view by ``case``'s reading, or a number's stated
    scatter (``--target-sd``, ``--target-n``); UsageError for a mix of them."""
    stated = stated_uncertainty(sd_deg, n)
    if photos and photo_list is not None:
        raise UsageError("give --target-photo or --target-photos FILE, not both")
    if photos and plate_ends is None:
        raise UsageError("--target-photo needs --plate-ends X1,Y1,X2,Y2 (the same for each photo)")
    listed = [PhotoTarget(p, plate_ends) for p in photos] if plate_ends is not None else []
    if photo_list is not None:
        listed = read_photo_list(photo_list)
    if not listed:
        return LabTarget(None, stated, None)
    if stated is not None:
        raise UsageError("a target from photos has its own scatter: leave out --target-sd")
    beta, scatter = target_from_photos(listed, case)
    names = ", ".join(p.path.name for p in listed[:4]) + (" …" if len(listed) > 4 else "")
    source = f"{len(listed)} photo{'s' if len(listed) > 1 else ''} ({names}), outline view"
    return LabTarget(round(beta, 2), scatter, source)
