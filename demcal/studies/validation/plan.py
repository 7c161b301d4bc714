"""What `demcal study validate` runs: its points by name, in parts (``--parts``), each a
packaged case with the edits that make it one setting of one comparison."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from demcal.case import Case, load_case
from demcal.studies.fidelity import CAREFUL_SETTING
from demcal.studies.study import StudyPoint, seeded_point
from demcal.studies.validation.published import FORMA_CASES, ZHOU_SWEEPS, ZHOU_TIED_SWEEPS

# η_r of epsd and epsd3: Ai et al. (2011) recommend 0.3 for the viscous rolling damping.
ROLLING_DAMPING = {"pp": 0.3, "pw": 0.3}
# Each row of the rolling-model table: its label, and the rolling_friction values it sets
# (epsd3 at its default stiffness 2.25 is epsd by construction: LIGGGHTS 3.8.0's
# rolling_model_epsd.h hard-codes k_r = 2.25 k_n μr² R*², epsd3 takes that factor from
# rollingStiffness; two runs gave bit-identical dumps. Its other stiffnesses say more.)
MODELS: dict[str, dict[str, Any]] = {
    "epsd2": {"model": "epsd2"},
    "cdt": {"model": "cdt"},
    "epsd": {"model": "epsd", "viscous_damping": ROLLING_DAMPING},
    "epsd3": {"model": "epsd3", "viscous_damping": ROLLING_DAMPING},  # 2.25: epsd's own
    "epsd3 k1": {"model": "epsd3", "viscous_damping": ROLLING_DAMPING, "stiffness": 1.0},
    "epsd3 k10": {"model": "epsd3", "viscous_damping": ROLLING_DAMPING, "stiffness": 10.0},
}


# The parts of the validation, cheapest first: a call may run some of them (``--parts``)
# and its report names the rest as not run. Run time on one core as the records hold it
# (docs/records/validation/), hours: spheres ≈ 0.5, zhou ≈ 0.4 (40 seeds of three
# settings), bed ≈ 0.2, shapes ≈ 2.7 (24 clump runs of 2–20 min), zhou_sweeps ≈ 0.3,
# calibration ≈ 0.15.
PARTS = ("spheres", "zhou", "bed", "shapes", "zhou_sweeps", "calibration")
# The bed's convergence (docs/validation.md): thesis_spheres' settled bed against the
# time step (the fidelity study's careful 0.2 and 0.3 Rayleigh times beside the default
# 0.5) and the fill (pack beside the default rain); the default is "thesis epsd2".
TIME_STEP_SETTING = "thesis bed dt 0.2"  # at NO_EFFECT_SEEDS, as is the default
BED_SETTINGS: dict[str, dict[str, Any]] = {
    "thesis bed dt 0.3": {"run.time_step_fraction": 0.3},
    "thesis bed dt 0.2": {"run.time_step_fraction": 0.2},
    "thesis bed pack": {"run.bed": "pack"},
}


@dataclass
class Plan:
    """Every point of the study by name, in the order they are run."""

    points: dict[str, StudyPoint] = field(default_factory=dict)
    parts: dict[str, str] = field(default_factory=dict)  # point name: its part (records)
    part: str = PARTS[0]  # the part the next points belong to

    def add(self, name: str, case: Case, seeds: int) -> None:
        self.points[name] = seeded_point(case, "validation", name, seeds)
        self.parts[name] = self.part


def with_model(case: Case, model: str) -> Case:
    rolling = case.material.rolling_friction.model_dump(mode="json")
    rolling.update({"viscous_damping": None, "stiffness": None, **MODELS[model]})
    return case.with_values({"material.rolling_friction": rolling}, f"{case.name} {model}")


def careful(case: Case) -> Case:
    """The case at the careful setting (demcal.studies.fidelity: the old, slower defaults)."""
    return case.with_values(dict(CAREFUL_SETTING), f"{case.name} careful")


# Snapshots of the runs that draw β over time (docs/beta_over_time.png), simulated s.
SNAPSHOT_INTERVAL_S = 0.25
WIDE_BOX = ZHOU_SWEEPS["w"][2]  # 24 d thick, 12 000 grains
# LIGGGHTS' floor without soft_particles, which this case ran until 2026-12-20
FLOOR_E = {"material.elastic.youngs_modulus_pa": 5e6, "wall.youngs_modulus_pa": 5e6}
TORSION = {"material.rolling_friction.torsion_torque": True}


def series(case: Case) -> Case:
    """The case at rest with snapshots every SNAPSHOT_INTERVAL_S (the same trajectory:
    a dump changes nothing of the run)."""
    return case.with_values({"run.snapshot_interval_s": SNAPSHOT_INTERVAL_S}, f"{case.name} series")


def thesis_protocol(case: Case) -> Case:
    """The case stopped at the thesis's end time (`run.protocol: thesis`)."""
    return case.with_values({"run.protocol": "thesis"}, f"{case.name} thesis protocol")


# Seeds of the settings a "no effect" claim compares (his E against LIGGGHTS' floor,
# torsion on against off, at his 4 d box; the careful time step against the default on
# thesis_spheres): at a per-seed sd of about 2°, 40 seeds a setting bound |Δβ| to about
# ±1° at 95 % (Student's t at 78 degrees of freedom).
NO_EFFECT_SEEDS = 40


def plan(
    seeds: int,
    forma_seeds: int,
    parts: tuple[str, ...] = PARTS,
    no_effect_seeds: int = NO_EFFECT_SEEDS,
) -> Plan:
    thesis, zhou = load_case("thesis_spheres"), load_case("zhou2002")
    out = Plan()
    if "spheres" in parts:
        out.part = "spheres"
        for model in MODELS:
            # epsd2 is the default the time step's "no effect" is judged against
            n = no_effect_seeds if model == "epsd2" else seeds
            out.add(f"thesis {model}", with_model(thesis, model), n)
        out.add("glass_spheres", load_case("glass_spheres"), seeds)
        out.add("thesis cdt careful", careful(with_model(thesis, "cdt")), seeds)
        out.add("thesis_spheres series", series(thesis), seeds)
        out.add("thesis_spheres thesis", thesis_protocol(thesis), seeds)
        out.add(
            "thesis cdt careful thesis", thesis_protocol(careful(with_model(thesis, "cdt"))), seeds
        )
    if "zhou" in parts:
        out.part = "zhou"
        out.add("zhou", zhou, no_effect_seeds)
        out.add("zhou torsion", zhou.with_values(TORSION), no_effect_seeds)
        out.add("zhou E 5e6", zhou.with_values(FLOOR_E, "zhou2002 at 5e6 Pa"), no_effect_seeds)
        out.add("zhou cdt", with_model(zhou, "cdt"), seeds)
        out.add("zhou cdt careful", careful(with_model(zhou, "cdt")), seeds)
    if "bed" in parts:
        out.part = "bed"
        for name, values in BED_SETTINGS.items():
            n = no_effect_seeds if name == TIME_STEP_SETTING else seeds
            out.add(name, thesis.with_values(values, f"thesis_spheres {name[11:]}"), n)
    if "shapes" in parts:
        out.part = "shapes"
        for name in FORMA_CASES[1:]:
            out.add(f"{name} series", series(load_case(name)), forma_seeds)
            out.add(f"{name} thesis", thesis_protocol(load_case(name)), forma_seeds)
    if "zhou_sweeps" in parts:
        out.part = "zhou_sweeps"
        for prefix, sweeps in (("zhou", ZHOU_SWEEPS), ("zhou tied", ZHOU_TIED_SWEEPS)):
            for symbol, (_, low, high) in sweeps.items():
                for end, values in (("low", low), ("high", high)):
                    if values:
                        edited = zhou.with_values(values, f"zhou2002 {symbol}")
                        out.add(f"{prefix} {symbol} {end}", edited, seeds)
        out.add("zhou w high torsion", zhou.with_values({**WIDE_BOX, **TORSION}), seeds)
    return out
