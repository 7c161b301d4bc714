"""A case's run rendered and checked in whichever scene it names: the flow box
(`plan`, `deck`, `checks`) or the shear cell (`shear_plan`, `shear_deck`,
`shear_checks`)."""

from __future__ import annotations

from demcal.case import Case
from demcal.scene.checks import Check, pre_run_checks
from demcal.scene.deck import RenderedRun, render_run
from demcal.scene.plan import plan_scene
from demcal.scene.shear_checks import shear_pre_run_checks
from demcal.scene.shear_deck import render_shear_run
from demcal.scene.shear_plan import plan_shear_scene


def render_case_run(case: Case) -> RenderedRun:
    """The deck and meshes of one run of ``case``, in its scene."""
    if case.in_flow_box:
        return render_run(plan_scene(case))
    return render_shear_run(plan_shear_scene(case))


def case_pre_run_checks(case: Case) -> list[Check]:
    """The checks of ``case``'s planned run, in its scene (`demcal check`)."""
    if case.in_flow_box:
        return pre_run_checks(plan_scene(case), case.bed_volume_m3)
    return shear_pre_run_checks(plan_shear_scene(case))
