"""Plan one shear-cell run: the periodic cell in metres, its servo and its stages.

Pure numbers from a validated `Case` whose ``scene`` is ``shear_cell``
(docs/shear_cell.md). The frame: x along the shear, y across it (both periodic, the
cell centred on x = 0 with its front at y = 0), z up (the floor at z = 0). A layer of
the case's grains on the floor is the rough base: it never moves on its own and, once
the bed is consolidated, moves as one along +x; the lid is a vaned servo wall holding
the normal stress, and the force on it is the test's reading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from demcal.case import Case
from demcal.case.cost import FILL_TIME_ALLOWANCE, scene_grains
from demcal.physics.contact_mechanics import (
    effective_youngs_modulus,
)
from demcal.scene.contact import Contact, plan_contact
from demcal.scene.grain import Grain, plan_grain
from demcal.scene.mpi_grid import processor_grid
from demcal.scene.plan import (
    FILL_BATCH_INTERVAL_S,
    SKIN_FRACTION_OF_DIAMETER,
    STILL_CHECKS,
    CohesionPlan,
    Region,
    plan_cohesion,
    plan_time_step,
    steps_of,
)
from demcal.scene.seeds import base_layer_seeds, liggghts_seeds, size_class_seeds

# The servo closes its loop in about this many time steps: slow against one step (the
# PID integrates explicitly) and against the time a wave takes through the bed.
SERVO_LOOP_STEPS = 100.0
# Its proportional gain (of the error as a fraction of the target) and the integral
# time in loop times (the integral takes out the error a dilating bed leaves).
SERVO_KP = 0.3
SERVO_INTEGRAL_LOOPS = 10.0
# The lid may never travel more than this share of half the skin in one step
# (LIGGGHTS requires vel_max < skin / (2 dt)).
SERVO_SKIN_SHARE = 0.5
# The lid's vanes (across the shear, as a ring shear tester's lid has them, so that the
# bed shears inside rather than slides under a smooth lid): this high and this far
# apart, in d. The lid is laid this far (in d) above the settled bed's highest grain
# with its vanes clear of it.
VANE_HEIGHT_D = 1.0
VANE_SPACING_D = 2.0
LID_GAP_D = 0.05
# The base: grains inserted at random into a layer this thick (in d) on the floor, to
# this solid fraction of their envelopes (random insertion finds room up to about 0.4).
BASE_LAYER_D = 1.2
BASE_SOLID_FRACTION = 0.3
# The rain falls from at most this many bed heights above the base.
FILL_TOP_BEDS = 1.6
# The shear curve is sampled this many times (each sample averaged over its steps).
SHEAR_SAMPLES = 200
# Samples this many times a second while the lid consolidates the bed.
CONSOLIDATE_SAMPLES = 20


@dataclass(frozen=True)
class Cell:
    """The periodic cell in metres."""

    x_min: float
    x_max: float
    y_front: float
    y_back: float
    base_top_z: float  # the top of the base's layer
    wall_top_z: float  # how high the domain's working part reaches
    travel_m: float  # how far the base moves
    vane_height_m: float
    vane_spacing_m: float

    @property
    def area_m2(self) -> float:
        """The cell's cross-section, the lid's area."""
        return (self.x_max - self.x_min) * (self.y_back - self.y_front)


@dataclass(frozen=True)
class Servo:
    """The lid's servo (LIGGGHTS' mesh/surface/stress/servo): the force it holds (N,
    positive: pushing down on the bed), its speed limit and its PID gains."""

    target_force_n: float
    vel_max_m_s: float
    kp: float
    ki: float


@dataclass(frozen=True)
class ShearStages:
    """Step counts of each stage."""

    fill_batch_steps: int
    fill_rate_per_s: float
    fill_max_time_s: float
    settle_steps: int
    settle_ke_threshold_j: float
    check_steps: int
    still_checks: int
    consolidate_steps: int
    consolidate_sample_steps: int
    shear_steps: int
    sample_steps: int
    shear_speed_m_s: float


@dataclass(frozen=True)
class ShearScene:
    """Everything a shear-cell deck needs, in SI units."""

    radius_m: float
    diameter_m: float
    count: int
    density_kg_m3: float
    grain: Grain
    cohesion: CohesionPlan | None
    contact: Contact
    cell: Cell
    domain: Region
    fill_region: Region
    base_region: Region
    base_count: int
    base_seeds: tuple[int, int, int]
    skin_m: float
    rayleigh_time_s: float
    hertz_time_s: float
    time_step_s: float
    stages: ShearStages
    servo: Servo
    lid_gap_m: float
    seeds: tuple[int, int, int]
    class_seeds: tuple[int, ...]
    mpi_ranks: int
    processor_grid: tuple[int, int, int]
    normal_stress_pa: float
    planned_inertial_number: float
    periodic: bool = True  # along x and y (the deck's boundary)

    @property
    def fall_energy_per_atom_j(self) -> float:
        """m g (the cell's height) per sphere: more kinetic energy than this cannot come
        from the rain (LIGGGHTS sums kinetic energy over spheres)."""
        return self.grain.lift_work_per_sphere_j(self.cell.wall_top_z)


def plan_cell(case: Case) -> Cell:
    """The cell in metres (the module docstring's frame)."""
    d, s = case.particles.diameter_m, case.shear
    length, width = s.cell_length_d * d, s.cell_width_d * d
    base_top = BASE_LAYER_D * d
    return Cell(
        x_min=-length / 2.0,
        x_max=length / 2.0,
        y_front=0.0,
        y_back=width,
        base_top_z=base_top,
        wall_top_z=base_top + (FILL_TOP_BEDS * s.bed_height_d + VANE_HEIGHT_D + 2.0) * d,
        travel_m=s.shear_displacement_d * d,
        vane_height_m=VANE_HEIGHT_D * d,
        vane_spacing_m=VANE_SPACING_D * d,
    )


def base_count(case: Case, cell: Cell) -> int:
    """Grains of the base: BASE_SOLID_FRACTION of its layer, in envelope spheres."""
    d = case.particles.diameter_m
    layer_m3 = cell.area_m2 * cell.base_top_z
    return max(1, math.floor(BASE_SOLID_FRACTION * layer_m3 / (math.pi / 6.0 * d**3)))


def bed_modulus_pa(contact: Contact, stress_pa: float) -> float:
    """A Hertzian packing's stiffness under ``stress_pa``: M ≈ E*^(2/3) σ^(1/3), E* the
    grain pair's effective modulus (Hertz: the contact stiffness grows as F^(1/3);
    docs/shear_cell.md, 'The servo'). An estimate to tune the servo with, not a result."""
    e_star = effective_youngs_modulus(
        contact.youngs_particle_pa,
        contact.poisson_particle,
        contact.youngs_particle_pa,
        contact.poisson_particle,
    )
    return e_star ** (2.0 / 3.0) * stress_pa ** (1.0 / 3.0)


def plan_servo(case: Case, contact: Contact, cell: Cell, dt: float, skin_m: float) -> Servo:
    """Gains that close the lid's loop in SERVO_LOOP_STEPS steps on a bed of the planned
    height: the lid's force changes at k v, k = M A / H, and the servo's speed is
    vel_max (kp e + ki ∫e dt) for the error e as a fraction of the target."""
    stress = case.shear.normal_stress_pa
    height = case.shear.bed_height_d * case.particles.diameter_m
    rate = 1.0 / (SERVO_LOOP_STEPS * dt)  # the loop's rate (1/s)
    vel_max = rate * stress * height / (SERVO_KP * bed_modulus_pa(contact, stress))
    vel_max = min(vel_max, SERVO_SKIN_SHARE * skin_m / (2.0 * dt))
    return Servo(
        target_force_n=stress * cell.area_m2,
        vel_max_m_s=vel_max,
        kp=SERVO_KP,
        ki=SERVO_KP * rate / SERVO_INTEGRAL_LOOPS,
    )


def plan_shear_stages(case: Case, grain: Grain, dt: float, count: int) -> ShearStages:
    """The stages in time steps of ``dt`` for ``count`` grains: rain, settle,
    consolidate, shear."""
    run, s, d = case.run, case.shear, case.particles.diameter_m

    def steps(seconds: float) -> int:
        return steps_of(seconds, dt)

    batch_s = min(FILL_BATCH_INTERVAL_S, run.fill_time_s)
    shear_steps = steps(s.shear_displacement_d * d / s.shear_speed_m_s)
    return ShearStages(
        fill_batch_steps=steps(batch_s),
        fill_rate_per_s=count / run.fill_time_s,
        fill_max_time_s=FILL_TIME_ALLOWANCE * run.fill_time_s,
        settle_steps=steps(run.settle_time_s),
        settle_ke_threshold_j=grain.lift_work_per_sphere_j(d, run.settle_ke_ratio),
        check_steps=steps(run.rest.check_interval_s),
        still_checks=STILL_CHECKS,
        consolidate_steps=steps(s.consolidate_time_s),
        consolidate_sample_steps=steps(1.0 / CONSOLIDATE_SAMPLES),
        shear_steps=shear_steps,
        sample_steps=max(1, shear_steps // SHEAR_SAMPLES),
        shear_speed_m_s=s.shear_speed_m_s,
    )


def plan_shear_scene(case: Case) -> ShearScene:
    """The run plan of a shear-cell case (docs/shear_cell.md)."""
    d = case.particles.diameter_m
    cell = plan_cell(case)
    grain = plan_grain(case)
    skin = SKIN_FRACTION_OF_DIAMETER * d
    # periodic along x and y: the domain is the cell there; the floor and the lid bound z
    domain = Region(
        x_min=cell.x_min,
        x_max=cell.x_max,
        y_min=cell.y_front,
        y_max=cell.y_back,
        z_min=-2.0 * d,
        z_max=cell.wall_top_z + 2.0 * d,
    )
    clearance = d / 2.0 + skin
    bed_top = cell.base_top_z + case.shear.bed_height_d * d
    fill = Region(
        x_min=cell.x_min,
        x_max=cell.x_max,
        y_min=cell.y_front,
        y_max=cell.y_back,
        z_min=min(bed_top, cell.wall_top_z - 3.0 * clearance),
        z_max=cell.wall_top_z - clearance,
    )
    base = Region(cell.x_min, cell.x_max, cell.y_front, cell.y_back, 0.0, cell.base_top_z)
    rayleigh, dt, hertz = plan_time_step(case, grain, fill.z_max)
    contact = plan_contact(case, grain)
    stress = case.shear.normal_stress_pa
    count = scene_grains(case)
    return ShearScene(
        radius_m=d / 2.0,
        diameter_m=d,
        count=count,
        density_kg_m3=case.particles.density_kg_m3,
        grain=grain,
        cohesion=plan_cohesion(case, grain, contact),
        contact=contact,
        cell=cell,
        domain=domain,
        fill_region=fill,
        base_region=base,
        base_count=base_count(case, cell),
        base_seeds=base_layer_seeds(case.run.seed),
        skin_m=skin,
        rayleigh_time_s=rayleigh,
        hertz_time_s=hertz,
        time_step_s=dt,
        stages=plan_shear_stages(case, grain, dt, count),
        servo=plan_servo(case, contact, cell, dt, skin),
        lid_gap_m=LID_GAP_D * d,
        seeds=liggghts_seeds(case.run.seed),
        class_seeds=size_class_seeds(case.run.seed, len(grain.size_classes)),
        mpi_ranks=case.mpi_ranks,
        processor_grid=processor_grid(
            case.mpi_ranks, domain.x_max - domain.x_min, domain.y_max - domain.y_min, d
        ),
        normal_stress_pa=stress,
        planned_inertial_number=case.shear.inertial_number(d, case.particles.density_kg_m3, stress),
    )
