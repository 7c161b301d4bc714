"""Plan one flow-box run: geometry in metres, time step, stages, deck features.

Pure numbers derived from a validated `Case`; no templates, no files. The frame is
docs/flowbox.md's: x along the box (plate centred on x = 0), y across it (front wall
y = 0, back wall y = thickness), z up (plate top at z = 0).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from demcal.case import Case
from demcal.case.cost import FILL_TIME_ALLOWANCE
from demcal.case.sections import THESIS_END_TIME_S, THESIS_SETTLE_TIME_S
from demcal.core.errors import CaseError
from demcal.physics.contact_mechanics import (
    cohesion_energy_density,
    effective_radius,
    effective_youngs_modulus,
    free_fall_speed,
    hertz_contact_time,
    rayleigh_time_step,
)
from demcal.scene.contact import Contact, plan_contact
from demcal.scene.grain import Grain, plan_grain
from demcal.scene.mpi_grid import processor_grid
from demcal.scene.seeds import liggghts_seeds, size_class_seeds

# The neighbour skin as a fraction of the particle diameter (LIGGGHTS tutorials use
# 0.2 d); insertion keeps r + skin from walls, as fix wall/gran requires for meshes.
SKIN_FRACTION_OF_DIAMETER = 0.2
# Grains this far below the plate have left the heap for good and are deleted at each
# rest check, so that the catch below costs no computation.
DELETE_BELOW_PLATE_D = 2.0
# The gates open as trapdoors: they drop this far (in d) within the gate opening time,
# past the deletion level, so grains that land on them are removed with the rest.
# (Gates sliding sideways drag the bed's bottom layer into the side walls at the
# gate's speed, which blows the run up when the wall friction is high.)
GATE_DROP_D = DELETE_BELOW_PLATE_D + 1.5
# Insert a batch every this long while filling (s); FILL_TIME_ALLOWANCE fill times at
# most for the last grains to find room.
FILL_BATCH_INTERVAL_S = 0.05
# A packed bed is inserted at random into a layer whose volume the grains' envelope
# spheres fill to this fraction. Random insertion jams near 0.38 in bulk and lower in a
# box four grains thick, so the first batch takes about two thirds of the grains and the
# next ones top up the layer as it settles; it settles to about 0.6 within a few grain
# heights of fall.
PACK_FILL_FRACTION = 0.45
# The settle rule `still` needs this many quiet checks in a row.
STILL_CHECKS = 2
# The heap rule watches at most this many columns (wider ones on a very long plate).
MAX_HEAP_COLUMNS = 48


@dataclass(frozen=True)
class Box:
    """Walls, plate and gates in metres."""

    x_min: float
    x_max: float
    y_front: float
    y_back: float
    z_top: float
    plate_x_min: float
    plate_x_max: float
    plate_z: float
    gate_width: float
    catch_z: float


@dataclass(frozen=True)
class Region:
    """An axis-aligned block in metres."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    z_min: float
    z_max: float


@dataclass(frozen=True)
class Stages:
    """Step counts of each stage (LIGGGHTS counts steps, not seconds)."""

    fill_batch_steps: int
    fill_rate_per_s: float
    fill_max_time_s: float
    settle_steps: int
    gate_steps: int
    gate_drop_speed_m_s: float
    check_steps: int
    hold_checks: int
    max_time_s: float
    thermo_steps: int
    fixed_end: bool
    snapshot_steps: int  # 0: no time series, only the final state
    packed_bed: bool = False  # insert/pack near the bed height instead of rain
    settle_still: bool = False  # end the settle once the bed is still
    settle_ke_threshold_j: float = 0.0
    still_checks: int = STILL_CHECKS
    heap_rule: bool = False  # rest: the heap has stopped changing (plate and columns)
    heap_tolerance_spheres: int = 0  # rest.tolerance_grains × spheres per grain


@dataclass(frozen=True)
class CohesionPlan:
    """SJKR cohesion energy densities (J/m³); ``sjkr2`` picks LIGGGHTS' second variant."""

    sjkr2: bool
    density_pp: float
    density_pw: float


@dataclass(frozen=True)
class Scene:
    """Everything a deck needs, in SI units."""

    radius_m: float
    diameter_m: float
    count: int
    density_kg_m3: float
    grain: Grain
    cohesion: CohesionPlan | None
    contact: Contact
    box: Box
    domain: Region
    fill_region: Region
    on_plate: Region
    in_box: Region
    delete_below_z: float
    skin_m: float
    rayleigh_time_s: float
    hertz_time_s: float
    time_step_s: float
    stages: Stages
    ke_threshold_j: float
    seeds: tuple[int, int, int]
    class_seeds: tuple[int, ...]
    mpi_ranks: int
    processor_grid: tuple[int, int, int]
    heap_columns: tuple[Region, ...] = ()  # the heap rule's columns across the plate
    periodic: bool = False  # the flow box has walls on every side (the deck's boundary)

    @property
    def fall_energy_per_atom_j(self) -> float:
        """m g (box height + catch depth) per sphere: more kinetic energy than this
        cannot come from the fall (LIGGGHTS sums kinetic energy over spheres)."""
        drop = self.box.z_top - self.box.catch_z
        return self.grain.lift_work_per_sphere_j(drop)


def plan_box(case: Case) -> Box:
    """The flow box in metres, in the frame of docs/flowbox.md (plate centred on x = 0,
    its top at z = 0, the front wall at y = 0)."""
    d, g = case.particles.diameter_m, case.geometry
    length, plate = g.box_length_d * d, g.plate_width_d * d
    return Box(
        x_min=-length / 2.0,
        x_max=length / 2.0,
        y_front=0.0,
        y_back=g.box_thickness_d * d,
        z_top=g.box_height_d * d,
        plate_x_min=-plate / 2.0,
        plate_x_max=plate / 2.0,
        plate_z=0.0,
        gate_width=(length - plate) / 2.0,
        catch_z=-g.catch_depth_d * d,
    )


@dataclass(frozen=True)
class Regions:
    """The regions a run names: the simulation domain, where grains are inserted, the
    plate's column (grains on the plate) and the box (grains not yet gone)."""

    domain: Region
    fill: Region
    on_plate: Region
    in_box: Region


def plan_regions(case: Case, box: Box, skin_m: float) -> Regions:
    """The regions of ``box``: a domain 2 d beyond it, the fill region one radius and a
    skin inside the walls (a packed bed's only as high as its layer)."""
    d = case.particles.diameter_m
    margin = 2.0 * d
    domain = Region(
        x_min=box.x_min - margin,
        x_max=box.x_max + margin,
        y_min=-margin,
        y_max=box.y_back + margin,
        z_min=box.catch_z - margin,
        z_max=box.z_top + margin,
    )
    clearance = d / 2.0 + skin_m
    fill_top = case.geometry.fill_height_d * d
    if case.run.bed == "pack":
        across = (box.x_max - box.x_min - 2.0 * clearance) * (box.y_back - 2.0 * clearance)
        fill_top = min(fill_top, clearance + packed_layer_height(case, across))
    fill = Region(
        x_min=box.x_min + clearance,
        x_max=box.x_max - clearance,
        y_min=clearance,
        y_max=box.y_back - clearance,
        z_min=box.plate_z + clearance,
        z_max=fill_top,
    )
    on_plate = Region(
        x_min=box.plate_x_min,
        x_max=box.plate_x_max,
        y_min=box.y_front,
        y_max=box.y_back,
        z_min=box.plate_z,
        z_max=domain.z_max,
    )
    in_box = Region(
        x_min=box.x_min,
        x_max=box.x_max,
        y_min=box.y_front,
        y_max=box.y_back,
        z_min=box.catch_z,
        z_max=domain.z_max,
    )
    return Regions(domain, fill, on_plate, in_box)


def steps_of(seconds: float, dt: float) -> int:
    """Time steps of ``dt`` that cover ``seconds`` (at least one: LIGGGHTS counts steps)."""
    return max(1, math.ceil(seconds / dt - 1e-9))


def plan_stages(case: Case, grain: Grain, dt: float) -> Stages:
    """The stages of a run (fill, settle, gates, rest) in time steps of ``dt``."""
    run, d = case.run, case.particles.diameter_m

    def steps(seconds: float) -> int:
        return steps_of(seconds, dt)

    # a packed bed asks for every grain in the first batch and tops up in the next ones
    batch_s = min(FILL_BATCH_INTERVAL_S, run.fill_time_s)
    fill_s = batch_s if run.bed == "pack" else run.fill_time_s
    gate_steps = steps(run.gate_open_time_s)
    check_steps = steps(run.rest.check_interval_s)
    thesis = run.protocol == "thesis"  # a fixed settle and a fixed end (Run's docstring)
    settle_s = THESIS_SETTLE_TIME_S if thesis else run.settle_time_s
    return Stages(
        fill_batch_steps=steps(batch_s),
        fill_rate_per_s=case.particles.count / fill_s,
        fill_max_time_s=FILL_TIME_ALLOWANCE * run.fill_time_s,
        settle_steps=steps(settle_s) if settle_s > 0 else 0,
        gate_steps=gate_steps,
        gate_drop_speed_m_s=GATE_DROP_D * d / (gate_steps * dt),
        check_steps=check_steps,
        hold_checks=max(1, math.ceil(run.rest.hold_time_s / (check_steps * dt) - 1e-9)),
        max_time_s=THESIS_END_TIME_S[case.particles.shape] if thesis else run.max_time_s,
        thermo_steps=check_steps,
        fixed_end=thesis or run.rest.rule == "fixed_time",
        snapshot_steps=steps(run.snapshot_interval_s) if run.snapshot_interval_s else 0,
        packed_bed=run.bed == "pack",
        settle_still=run.settle == "still" and not thesis,
        settle_ke_threshold_j=grain.lift_work_per_sphere_j(d, run.settle_ke_ratio),
        heap_rule=run.rest.rule == "heap",
        # LIGGGHTS counts spheres: a clump that moves counts once per sphere
        heap_tolerance_spheres=run.rest.tolerance_grains * grain.n_spheres,
    )


def plan_scene(case: Case) -> Scene:
    """Derive the run plan from a case: the box and its regions, the grain and its
    contact, the time step (a fraction of the smallest sphere's Rayleigh time,
    docs/flowbox.md 'Time step') and the stages."""
    if not case.in_flow_box:
        raise CaseError(
            f"{case.name}: scene {case.scene} has no flow box (its angle, heap and pictures); "
            "this needs scene: flow_box"
        )
    d, run = case.particles.diameter_m, case.run
    box = plan_box(case)
    skin = SKIN_FRACTION_OF_DIAMETER * d
    regions = plan_regions(case, box, skin)
    grain = plan_grain(case)
    rayleigh, dt, hertz = plan_time_step(case, grain, regions.fill.z_max - box.plate_z)
    contact = plan_contact(case, grain)
    domain = regions.domain
    heap_rule = run.rest.rule == "heap"
    return Scene(
        radius_m=d / 2.0,
        diameter_m=d,
        count=case.particles.count,
        density_kg_m3=case.particles.density_kg_m3,
        grain=grain,
        cohesion=plan_cohesion(case, grain, contact),
        contact=contact,
        box=box,
        domain=domain,
        fill_region=regions.fill,
        on_plate=regions.on_plate,
        in_box=regions.in_box,
        delete_below_z=box.plate_z - DELETE_BELOW_PLATE_D * d,
        skin_m=skin,
        rayleigh_time_s=rayleigh,
        hertz_time_s=hertz,
        time_step_s=dt,
        stages=plan_stages(case, grain, dt),
        ke_threshold_j=grain.lift_work_per_sphere_j(d, run.rest.ke_ratio),
        seeds=liggghts_seeds(run.seed),
        class_seeds=size_class_seeds(run.seed, len(grain.size_classes)),
        mpi_ranks=case.mpi_ranks,
        processor_grid=processor_grid(
            case.mpi_ranks, domain.x_max - domain.x_min, domain.y_max - domain.y_min, d
        ),
        heap_columns=heap_columns(regions.on_plate, run.rest.column_width_d * d)
        if heap_rule
        else (),
    )


def plan_time_step(case: Case, grain: Grain, fall_m: float) -> tuple[float, float, float]:
    """The Rayleigh time, the time step (a fraction of it) and the Hertz contact time at
    the speed of a fall of ``fall_m`` (s), all of the smallest sphere (of a clump, or of
    the size classes; docs/flowbox.md 'Time step')."""
    e, density = case.material.elastic, case.particles.density_kg_m3
    rayleigh = rayleigh_time_step(grain.smallest_radius_m, density, e.shear_pa, e.poisson_ratio)
    impact = free_fall_speed(fall_m)
    hertz = hertz_contact_time(
        grain.smallest_radius_m, density, e.youngs_pa, e.poisson_ratio, max(impact, 0.1)
    )
    return rayleigh, case.run.time_step_fraction * rayleigh, hertz


def packed_layer_height(case: Case, across_m2: float) -> float:
    """Height (m) of the layer a packed bed is inserted into, over a cross-section of
    ``across_m2``: the grains' envelope spheres fill PACK_FILL_FRACTION of it."""
    d = case.particles.diameter_m
    volume = case.particles.count * math.pi / 6.0 * d**3
    return volume / (PACK_FILL_FRACTION * across_m2)


def heap_columns(on_plate: Region, width_m: float) -> tuple[Region, ...]:
    """Columns across the plate, about ``width_m`` wide (at most MAX_HEAP_COLUMNS): the
    counts in them are the free-surface profile the heap rule watches."""
    span = on_plate.x_max - on_plate.x_min
    n = min(MAX_HEAP_COLUMNS, max(1, math.ceil(span / width_m - 1e-9)))
    edges = [on_plate.x_min + span * i / n for i in range(n + 1)]
    return tuple(
        Region(lo, hi, on_plate.y_min, on_plate.y_max, on_plate.z_min, on_plate.z_max)
        for lo, hi in itertools.pairwise(edges)
    )


def plan_cohesion(case: Case, grain: Grain, contact: Contact) -> CohesionPlan | None:
    """SJKR energy densities from the case's cohesion block (None without one)."""
    cohesion = case.material.cohesion
    if cohesion is None:
        return None
    if cohesion.energy_density_j_m3 is not None:
        pp, pw = cohesion.energy_density_j_m3.pp, cohesion.energy_density_j_m3.pw
    else:
        assert cohesion.surface_energy_j_m2 is not None
        r = grain.contact_radius_m
        e_pp = effective_youngs_modulus(
            contact.youngs_particle_pa,
            contact.poisson_particle,
            contact.youngs_particle_pa,
            contact.poisson_particle,
        )
        e_pw = effective_youngs_modulus(
            contact.youngs_particle_pa,
            contact.poisson_particle,
            contact.youngs_wall_pa,
            contact.poisson_wall,
        )
        gamma = cohesion.surface_energy_j_m2
        pp = cohesion_energy_density(gamma.pp, effective_radius(r, r), e_pp)
        pw = cohesion_energy_density(gamma.pw, effective_radius(r, math.inf), e_pw)
    return CohesionPlan(sjkr2=cohesion.model == "sjkr2", density_pp=pp, density_pw=pw)
