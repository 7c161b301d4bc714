"""The sections of a case: every field typed, with its unit in its name, its range,
and unknown keys refused. Defaults are the reference scene of Santos (2013) / Zhou
et al. (2002): glass spheres of 10 mm in a 40 d × 4 d × 40 d box. Keys name their
unit: ``_m`` metres, ``_s`` seconds, ``_pa`` pascal, ``_kg_m3`` kg/m³; ``_d`` is a
length in particle diameters (the box is described in diameters so that it scales
with the grain).
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_serializer, model_validator

from demcal.case.rolling import RollingFriction
from demcal.physics.contact_mechanics import youngs_modulus_from_shear

# LIGGGHTS 3.8 refuses a Young's modulus below 5e6 Pa in SI units unless the deck says
# `soft_particles yes` (src/global_properties.cpp); the scene adds it only then
# (`demcal.scene.contact.Contact.soft`). Below this floor the overlap of a 10 mm grain
# under its own bed's weight passes a few per cent of its radius: not a DEM solid.
LIGGGHTS_MIN_YOUNGS_MODULUS_PA = 5.0e6
MIN_YOUNGS_MODULUS_PA = 1.0e5

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
# Stiffer than any solid (diamond: E ≈ 1.1e12 Pa) is a typing error, and E = 2G(1 + ν)
# of 1e308 would overflow.
Modulus = Annotated[float, Field(gt=0, le=1e13, allow_inf_nan=False)]

# The largest seed a case may hold (LIGGGHTS' seeds are primes above 10000 made from it).
MAX_SEED = 999_999


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class PairValues(_Strict):
    """A property of particle–particle (pp) and particle–wall (pw) contacts."""

    pp: NonNegative
    pw: NonNegative


# LIGGGHTS 3.8.0 refuses e ≤ 0.05 ("0.05 < coefficientRestitution <= 1 required",
# src/global_properties.cpp); it takes ln e for the damping.
MIN_RESTITUTION = 0.05


class Restitution(_Strict):
    """Coefficient of restitution; LIGGGHTS needs 0.05 < e ≤ 1."""

    pp: Annotated[float, Field(gt=MIN_RESTITUTION, le=1, allow_inf_nan=False)] = 0.5
    pw: Annotated[float, Field(gt=MIN_RESTITUTION, le=1, allow_inf_nan=False)] = 0.25


class StaticFriction(_Strict):
    """Coulomb friction coefficients μs (dimensionless)."""

    pp: Annotated[float, Field(ge=0, le=10, allow_inf_nan=False)] = 0.4
    pw: Annotated[float, Field(ge=0, le=10, allow_inf_nan=False)] = 0.6


class Elastic(_Strict):
    """Elastic constants of a solid: ν and exactly one of G or E (Pa)."""

    poisson_ratio: Annotated[float, Field(gt=0, lt=0.5, allow_inf_nan=False)] = 0.3
    shear_modulus_pa: Modulus | None = 8.31e7
    youngs_modulus_pa: Modulus | None = None

    @model_validator(mode="before")
    @classmethod
    def _youngs_replaces_default_shear(cls, data: Any) -> Any:
        if (
            isinstance(data, dict)
            and "youngs_modulus_pa" in data
            and "shear_modulus_pa" not in data
        ):
            return {**data, "shear_modulus_pa": None}
        return data

    @model_validator(mode="after")
    def _one_modulus(self) -> Elastic:
        if self.shear_modulus_pa is not None and self.youngs_modulus_pa is not None:
            raise ValueError("give shear_modulus_pa or youngs_modulus_pa, not both")
        if self.youngs_pa < MIN_YOUNGS_MODULUS_PA:
            raise ValueError(
                f"Young's modulus {self.youngs_pa:.3g} Pa is below demcal's floor of "
                f"{MIN_YOUNGS_MODULUS_PA:.0e} Pa (below {LIGGGHTS_MIN_YOUNGS_MODULUS_PA:.0e} Pa "
                "the deck runs LIGGGHTS with soft_particles yes)"
            )
        return self

    @property
    def youngs_pa(self) -> float:
        """Young's modulus in Pa (from G and ν when G was given; G = 8.31e7 Pa by default)."""
        if self.youngs_modulus_pa is not None:
            return self.youngs_modulus_pa
        assert self.shear_modulus_pa is not None  # one of the two is always set
        return youngs_modulus_from_shear(self.shear_modulus_pa, self.poisson_ratio)

    @property
    def shear_pa(self) -> float:
        """Shear modulus in Pa."""
        return self.youngs_pa / (2.0 * (1.0 + self.poisson_ratio))


# The thesis's simulated end time by shape (Santos 2013, Appendix A), and its settling
# time with the gates closed (docs/flowbox.md, 'Procedure').
THESIS_END_TIME_S = {
    "sphere": 7.0,
    "forma1": 7.0,
    "forma2": 5.0,
    "forma3": 5.0,
    "forma4": 4.0,
    "forma4_equal": 4.0,
}
THESIS_SETTLE_TIME_S = 1.0

Coordinate = Annotated[float, Field(ge=-1, le=1, allow_inf_nan=False)]
MAX_CLUMP_SPHERES = 50


class ClumpSphere(_Strict):
    """One sphere of a user clump: centre relative to the clump's origin, and radius (m)."""

    x_m: Coordinate
    y_m: Coordinate
    z_m: Coordinate
    radius_m: Annotated[float, Field(ge=1e-6, le=1, allow_inf_nan=False)]


class Particles(_Strict):
    """The grains (thesis Table 4.13: 2000 glass spheres of 10 mm).

    ``shape``: ``sphere``; a library clump ``forma1``–``forma4`` or ``forma4_equal``
    (Santos 2013, see `demcal shapes`), scaled from its 10 mm envelope to
    ``diameter_m``; or ``custom`` with ``clump``, a list of spheres that must lie
    within ``diameter_m`` / 2 of the clump's origin. ``size_sd_fraction`` is σ/R of a
    normal size distribution of spheres (the thesis's cohesive runs: 0.05).
    """

    shape: Literal["sphere", "forma1", "forma2", "forma3", "forma4", "forma4_equal", "custom"] = (
        "sphere"
    )
    diameter_m: Annotated[float, Field(ge=1e-5, le=1.0, allow_inf_nan=False)] = 0.010
    count: Annotated[int, Field(ge=1)] = 2000
    density_kg_m3: Annotated[float, Field(ge=1.0, le=25_000, allow_inf_nan=False)] = 2500.0
    size_sd_fraction: Annotated[float, Field(ge=0, le=0.2, allow_inf_nan=False)] = 0.0
    clump: (
        Annotated[
            tuple[ClumpSphere, ...],
            Field(max_length=MAX_CLUMP_SPHERES, strict=False),  # YAML gives a list
        ]
        | None
    ) = None

    @model_validator(mode="after")
    def _shape_fits(self) -> Particles:
        if self.shape == "custom":
            if not self.clump:
                raise ValueError("shape custom needs clump: a list of {x_m, y_m, z_m, radius_m}")
            envelope = self.diameter_m / 2.0
            for i, s in enumerate(self.clump):
                reach = math.sqrt(s.x_m**2 + s.y_m**2 + s.z_m**2) + s.radius_m
                if reach > envelope * (1 + 1e-9):
                    raise ValueError(
                        f"clump sphere {i} reaches {reach:.4g} m from the origin, outside the "
                        f"envelope diameter_m / 2 = {envelope:.4g} m"
                    )
        elif self.clump is not None:
            raise ValueError(f"clump is only for shape custom (shape is {self.shape})")
        if self.size_sd_fraction > 0 and self.shape != "sphere":
            raise ValueError("size_sd_fraction applies to spheres only")
        return self

    @property
    def is_clump(self) -> bool:
        """Whether the grains are multisphere clumps (Forma 1 is one sphere: not a clump)."""
        return self.shape not in ("sphere", "forma1")


class Cohesion(_Strict):
    """JKR-like cohesion, LIGGGHTS' ``cohesion sjkr`` (or ``sjkr2``).

    Give the surface energy γ (J/m², as the thesis gives EDEM's JKR: γ_pp 0.15,
    γ_pw 0.01), converted by `physics.cohesion_energy_density`, or LIGGGHTS'
    cohesion energy density (J/m³) directly.
    """

    model: Literal["sjkr", "sjkr2"] = "sjkr"
    surface_energy_j_m2: PairValues | None = None
    energy_density_j_m3: PairValues | None = None

    @model_validator(mode="after")
    def _one_form(self) -> Cohesion:
        if (self.surface_energy_j_m2 is None) == (self.energy_density_j_m3 is None):
            raise ValueError("give surface_energy_j_m2 or energy_density_j_m3 (one of them)")
        return self


class Material(_Strict):
    """Particle material and contact coefficients (thesis Table 4.13)."""

    elastic: Elastic = Elastic()
    restitution: Restitution = Restitution()
    static_friction: StaticFriction = StaticFriction()
    rolling_friction: RollingFriction = RollingFriction(
        convention="length_m", pp=0.05e-3, pw=0.1e-3
    )
    cohesion: Cohesion | None = None


class Geometry(_Strict):
    """The flow box in particle diameters d (docs/flowbox.md).

    The two gates are the outlets left beside the plate, each
    (box_length_d − plate_width_d) / 2 wide.
    """

    box_length_d: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 40.0
    box_height_d: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 40.0
    box_thickness_d: Annotated[float, Field(ge=1.5, le=1000, allow_inf_nan=False)] = 4.0
    plate_width_d: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 30.0
    bed_height_d: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 12.0
    fill_height_d: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 36.0
    catch_depth_d: Annotated[float, Field(ge=5, le=1000, allow_inf_nan=False)] = 10.0

    @model_validator(mode="after")
    def _fits(self) -> Geometry:
        if self.plate_width_d >= self.box_length_d:
            raise ValueError(
                f"plate_width_d ({self.plate_width_d:g}) must be smaller than box_length_d "
                f"({self.box_length_d:g}): the gates are the gaps beside the plate"
            )
        if (self.box_length_d - self.plate_width_d) / 2.0 < 1.5:
            raise ValueError(
                "the gates (box_length_d − plate_width_d)/2 must be at least 1.5 d wide"
            )
        if self.bed_height_d > self.box_height_d:
            raise ValueError(
                f"bed_height_d ({self.bed_height_d:g}) exceeds box_height_d ({self.box_height_d:g})"
            )
        if not (2.0 <= self.fill_height_d <= self.box_height_d):
            raise ValueError(
                f"fill_height_d ({self.fill_height_d:g}) must lie between 2 and box_height_d "
                f"({self.box_height_d:g})"
            )
        return self


class Rest(_Strict):
    """When the heap counts as at rest (docs/flowbox.md, 'Procedure').

    ``heap`` (the default): the heap has stopped changing. The count of grains on the
    plate and the counts in columns ``column_width_d`` wide across the plate (the
    free-surface profile) stay within ``tolerance_grains`` (summed over the columns, 0
    to 100) of their values at the start of a window of ``hold_time_s``, checked every
    ``check_interval_s``; a grain still creeping inside its column does not hold the run
    up. ``kinetic`` (the careful rule): the mean translational kinetic energy per grain,
    divided by m g d (the work to lift a grain by one diameter), must stay below
    ``ke_ratio`` and the count on the plate unchanged for ``hold_time_s``. Rotation is
    left out on purpose: epsd2 resists no torsion, so a lone spinning grain could hold
    the total energy up forever. ``fixed_time`` ends every run at ``run.max_time_s``
    instead, as the thesis did (7 s for spheres).
    """

    rule: Literal["heap", "kinetic", "fixed_time"] = "heap"
    ke_ratio: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 1.0e-4
    hold_time_s: Positive = 0.5
    check_interval_s: Annotated[float, Field(ge=1e-3, allow_inf_nan=False)] = 0.05
    tolerance_grains: Annotated[int, Field(ge=0, le=100)] = 2
    column_width_d: Annotated[float, Field(ge=0.5, le=100, allow_inf_nan=False)] = 1.0


class Run(_Strict):
    """Run control: time step (a fraction of the Rayleigh time), stages, rest rule, seed.

    ``unsafe_time_step`` lets a stability check ask for a time step of one Rayleigh
    time or more; such a run is expected to end ``unstable``.

    ``bed``: ``rain`` (the default, and the careful way) rains the grains from
    ``geometry.fill_height_d`` at ``particles.count`` / ``fill_time_s``; ``pack``
    inserts every grain at once, at random, in a layer just above the bed's final
    height, topped up each batch until all are in (20 % fewer steps, but a looser bed:
    1.6° lower by chord on thesis_spheres). ``settle``: ``still`` (the default) ends
    the settling once the translational kinetic energy per grain is below
    ``settle_ke_ratio`` × m g d on two checks in a row, after ``settle_time_s`` at the
    latest; ``fixed_time`` settles for ``settle_time_s``. The defaults were chosen by
    the fidelity studies (docs/fidelity_glass_spheres.md, docs/fidelity_thesis_spheres.md);
    above a static friction of 1, give 0.4 Rayleigh times (`demcal check` warns).

    ``protocol``: ``at_rest`` (the default) runs the heap to rest by ``rest.rule``;
    ``thesis`` is Santos (2013)'s: settle for 1 s with the gates closed, then stop at
    the thesis's fixed simulated end time for the shape (Appendix A: 7 s spheres, 5 s
    Forma 2 and 3, 4 s Forma 4; ``THESIS_END_TIME_S``), at rest or not.
    """

    time_step_fraction: Annotated[float, Field(gt=0, le=10, allow_inf_nan=False)] = 0.5
    unsafe_time_step: bool = False
    protocol: Literal["at_rest", "thesis"] = "at_rest"
    bed: Literal["pack", "rain"] = "rain"
    settle: Literal["still", "fixed_time"] = "still"
    settle_ke_ratio: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 1.0e-3
    fill_time_s: Positive = 1.0
    settle_time_s: NonNegative = 1.0
    gate_open_time_s: Annotated[float, Field(ge=1e-4, allow_inf_nan=False)] = 0.01
    max_time_s: Positive = 20.0
    rest: Rest = Rest()
    # Dump the whole state this often (simulated s) to dump/series.<step>.dump, for
    # `demcal export` and ParaView; none: only the final state.
    snapshot_interval_s: Positive | None = None
    seed: Annotated[int, Field(ge=0, le=MAX_SEED)] = 1
    wall_clock_limit_s: Annotated[float, Field(gt=0, le=7 * 86400, allow_inf_nan=False)] = 3600.0

    @model_validator(mode="after")
    def _stages_fit(self) -> Run:
        if self.time_step_fraction >= 1.0 and not self.unsafe_time_step:
            raise ValueError(
                f"time_step_fraction {self.time_step_fraction:g} is not below 1 Rayleigh time; "
                "DEM needs 0.1–0.4 (set run.unsafe_time_step: true only to study instability)"
            )
        gates_open_at = self.fill_time_s + self.settle_time_s + self.gate_open_time_s
        if self.max_time_s <= gates_open_at + self.rest.hold_time_s:
            raise ValueError(
                f"max_time_s ({self.max_time_s:g}) must exceed fill + settle + gate opening + "
                f"rest hold ({gates_open_at + self.rest.hold_time_s:g} s)"
            )
        if self.rest.check_interval_s > self.rest.hold_time_s:
            raise ValueError("rest.check_interval_s must not exceed rest.hold_time_s")
        if self.snapshot_interval_s is not None and self.snapshot_interval_s < 0.01:
            raise ValueError(
                f"snapshot_interval_s {self.snapshot_interval_s:g} s would dump every few "
                "steps; use 0.01 s or more"
            )
        if self.snapshot_interval_s is not None and self.snapshot_interval_s > self.max_time_s:
            raise ValueError(
                f"snapshot_interval_s {self.snapshot_interval_s:g} s is longer than the run "
                f"(max_time_s {self.max_time_s:g} s)"
            )
        return self


class Measure(_Strict):
    """How a flank angle is read (docs/flowbox.md, 'The reading changes the number').

    ``fit``: least squares over the free-surface points whose height above the plate
    lies in ``band`` (fractions of the heap height), which leaves out the toe shoulder
    and the flat top. ``chord``: tan β = crest height / distance from the crest's edge
    to the plate's end. ``half_plate``: tan β = crest height / half the plate, the
    thesis's worked example (its eq. 4.3), which cannot exceed atan(2 bed height /
    plate width), 38.7° on the reference bed (docs/validation.md, 'Which reading').
    """

    method: Literal["fit", "chord", "half_plate"] = "fit"
    band: Annotated[
        tuple[
            Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False, strict=True)],
            Annotated[float, Field(gt=0, le=1, allow_inf_nan=False, strict=True)],
        ],
        Field(strict=False),  # YAML gives a list
    ] = (0.15, 0.85)
    slab_width_d: Annotated[float, Field(gt=0, le=10, allow_inf_nan=False)] = 1.0
    bin_width_d: Annotated[float, Field(gt=0, le=5, allow_inf_nan=False)] = 0.5
    # walls: a profile per wall from the slab against it; outline: the highest grain over
    # the box's depth, as a photo through a transparent wall sees it (docs/photos.md)
    view: Literal["walls", "outline"] = "walls"

    @model_serializer(mode="wrap")
    def _default_view_unwritten(self, handler: Any) -> Any:
        # a case in the default view dumps as before the view existed: journal headers
        # and run records hash the dumped case
        data = handler(self)
        if self.view == "walls" and isinstance(data, dict):
            data.pop("view", None)
        return data

    @model_validator(mode="after")
    def _band_order(self) -> Measure:
        if self.band[0] >= self.band[1]:
            raise ValueError(f"band must be [low, high] with low < high, got {list(self.band)}")
        return self
