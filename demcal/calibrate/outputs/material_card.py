"""A calibrated material as a card: ``material.json`` (every parameter in the case's
convention and as LIGGGHTS coefficients, with the measurement behind it) and
``material.liggghts`` (the lines to paste into one's own LIGGGHTS deck)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from demcal import __version__
from demcal.calibrate.record.journal import RunRecord
from demcal.calibrate.record.summary import (
    CalibrationSummary,
    frictions_line,
    targets_shown,
    uncertainty_line,
)
from demcal.case import Case
from demcal.core.atomic import write_json_atomic, write_text_atomic
from demcal.core.errors import ReadError
from demcal.core.formatting import with_interval
from demcal.core.text import comment_lines
from demcal.measure.measurement import reading_of
from demcal.measure.repose import reading_name
from demcal.measure.uncertainty import beta_error
from demcal.run.rundir import load_run
from demcal.scene.deck import render_contact_model, render_materials
from demcal.scene.plan import plan_scene

MATERIAL_JSON = "material.json"
MATERIAL_LIGGGHTS = "material.liggghts"


def material_record(
    case: Case, summary: CalibrationSummary, runs: list[RunRecord]
) -> dict[str, Any]:
    """material.json: the calibrated case's material, its LIGGGHTS coefficients, and β
    ± E over the seeds of the answer's runs (``runs``)."""
    scene = plan_scene(case)
    m, c = case.material, scene.contact
    rf = m.rolling_friction
    ok = [r for r in runs if r.ok and r.beta is not None]
    error = beta_error([r.beta for r in ok if r.beta is not None], [r.beta_fit_stderr for r in ok])
    liggghts = {_liggghts_version(r) for r in ok} - {None}
    return {
        "case": case.name,
        "status": summary.status,
        "target_deg": summary.target,
        "reading": reading_name(reading_of(case)),
        "beta_deg": error.mean if error.n else None,
        "beta_error_deg": error.combined if error.n > 1 else None,
        # the answer as the calibration states it: β with its 95 % interval and basis
        "stated_beta_deg": summary.beta,
        "beta_interval_deg": summary.beta_interval_deg,
        "beta_basis": summary.beta_basis,
        "seeds": [r.seed for r in ok],
        "runs": [r.run_dir for r in ok],
        "calibration_runs": summary.runs,
        "material": m.model_dump(mode="json"),
        "wall": case.wall.model_dump(mode="json"),
        "rolling_model": rf.model,
        "rolling_friction_convention": rf.convention,
        "liggghts": {
            "youngsModulus": [c.youngs_particle_pa, c.youngs_wall_pa],
            "poissonsRatio": [c.poisson_particle, c.poisson_wall],
            "coefficientRestitution": [c.restitution_pp, c.restitution_pw],
            "coefficientFriction": [c.friction_pp, c.friction_pw],
            "coefficientRollingFriction": [c.rolling_pp, c.rolling_pw],
            "coefficientRollingViscousDamping": list(c.rolling_damping or []) or None,
            "rollingStiffness": c.rolling_stiffness,
        },
        "valley": [v.model_dump(mode="json") for v in summary.valley],
        "targets": [t.model_dump(mode="json") for t in summary.targets],
        "identifiability": (
            summary.identifiability.model_dump(mode="json") if summary.identifiability else None
        ),
        "versions": {"demcal": __version__, "liggghts": sorted(liggghts) or None},
    }


def _liggghts_version(record: RunRecord) -> str | None:
    if not record.run_dir:
        return None
    try:
        return load_run(record.run_dir).versions.liggghts
    except ReadError:
        return None


def material_lines(case: Case, source: str, summary: CalibrationSummary | None = None) -> str:
    """material.liggghts: atom type 1 the grains, type 2 the walls, as in demcal's decks,
    under a header that says what answer it is (status, targets, β ± its interval, the
    frictions' intervals, reading and convention)."""
    scene = plan_scene(case)
    # the walls take the pair style's own contact model (cohesion and rolling included)
    wall = render_contact_model(scene)
    # ``source`` is a path: escaped onto one comment line, it can add no deck line
    header = [f"{source}: the calibrated material, as LIGGGHTS coefficients (demcal {__version__})"]
    if summary is not None:
        header += answer_lines(case, summary)
    header.append(f"use the same contact model on your walls: fix ID all wall/gran {wall} ...")
    return (
        comment_lines(header)
        + ("hard_particles  yes\n" if scene.contact.hard else "")
        + ("soft_particles  yes\n" if scene.contact.soft else "")
        + render_materials(scene)
    )


def answer_lines(case: Case, summary: CalibrationSummary) -> list[str]:
    """The card's header: what was asked, what was measured, how sure."""
    # the reading by its method and band, and the view apart (`reading_name` joins them)
    reading = reading_name(dataclasses.replace(reading_of(case), view="walls"))
    view = "the walls view" if case.measure.view == "walls" else "the outline view, as a photo"
    beta = "—" if summary.beta is None else with_interval(summary.beta, summary.beta_interval_deg)
    return [
        f"status: {summary.status}; target: {targets_shown(summary)} (reading {reading}, {view})",
        f"measured: β = {beta}° (95 %, {summary.beta_basis or 'no interval'})",
        frictions_line(summary),
        uncertainty_line(summary),
        f"frictions ± 95 %: {summary.friction_basis or 'not stated'}",
    ]


def write_material_card(
    out: Path, case: Case, summary: CalibrationSummary, runs: list[RunRecord], source: str
) -> None:
    """material.json always (the record of what was measured, with its status); the
    paste-ready material.liggghts only for an answer (converged): a folder without one
    gets none, and a card an earlier call left there goes."""
    write_json_atomic(out / MATERIAL_JSON, material_record(case, summary, runs))
    card = out / MATERIAL_LIGGGHTS
    if summary.status != "converged":
        card.unlink(missing_ok=True)
        return
    write_text_atomic(card, material_lines(case, source, summary))
