"""cases/stability/: each case is refused clearly, or its checks say what to expect."""

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from demcal.case import Case, load_case
from demcal.core.errors import CaseError
from demcal.report.render import render_heap
from demcal.run.diagnose import diagnose
from demcal.run.runner import run_case

from .conftest import CASES
from .pictures import BACK_BLUE, FRONT_RED, count_near, picture_stats

STABILITY = CASES / "stability"
REFUSED = {
    "bed_too_large.yaml": "particles.count",
    "youngs_below_floor.yaml": r"below demcal's floor of 1e\+05 Pa",
    "restitution_low.yaml": "greater than 0.05",
}
FAILS_BEFORE_RUNNING = {"time_step_1_rayleigh.yaml", "time_step_5_rayleigh.yaml"}


def test_every_listed_case_is_there():
    names = {p.name for p in STABILITY.glob("*.yaml")}
    assert set(REFUSED) | FAILS_BEFORE_RUNNING <= names


@pytest.mark.parametrize("path", sorted(STABILITY.glob("*.yaml")), ids=lambda p: p.stem)
def test_stability_case(path: Path, tmp_path: Path):
    if path.name in REFUSED:
        with pytest.raises(CaseError, match=REFUSED[path.name]):
            load_case(path)
        return
    before = {c.name: c for c in diagnose(load_case(path), tmp_path).before}
    rayleigh = before["time step / Rayleigh time"]
    if path.name in FAILS_BEFORE_RUNNING:
        assert rayleigh.verdict == "fail"
    else:
        assert all(c.verdict == "pass" for c in before.values()), before


@pytest.mark.liggghts
def test_one_rayleigh_time_reports_no_angle(tmp_path: Path):
    # The soft reference survives Δt = T_R in LIGGGHTS (no warning, no blow-up), but
    # a run that fails a check never reports an angle.
    case = load_case(
        CASES / "smoke.yaml", ["run.time_step_fraction=1.0", "run.unsafe_time_step=true"]
    )
    result = run_case(case, tmp_path)
    assert result.status == "unstable", result.message
    assert "time step / Rayleigh time" in result.message
    assert result.beta is None
    assert result.readings is None and result.beta_fit_stderr is None  # no angle at all
    # its picture shows the heap, its status, and no flank lines
    picture = render_heap(result.run_dir, tmp_path / "heap.png")
    assert picture_stats(picture)["colours"] > 500
    assert count_near(picture, FRONT_RED) == 0 and count_near(picture, BACK_BLUE) == 0


# Each runnable stability case, shrunk to the smoke scene (its own material and time
# step kept) and run with the real LIGGGHTS. Full-size: benchmarks/bench_stability.py.
SMOKE_SCENE_KEYS = ("geometry", "particles.count", "run.fill_time_s", "run.settle_time_s",
                    "run.max_time_s", "run.rest.hold_time_s")  # fmt: skip
RUNS_SOUND = {"mu_s_high.yaml", "restitution_lowest.yaml", "restitution_high.yaml"}


def value_at(case: Case, key: str) -> object:
    value: object = case
    for part in key.split("."):
        value = getattr(value, part)
    return value


RUNNABLE = sorted(p for p in STABILITY.glob("*.yaml") if p.name not in REFUSED)


def tiny_case(path: Path) -> Case:
    """The stability case on the smoke scene: smoke's box, count and stage times, but
    the default (rained) bed, which smoke itself packs."""
    smoke = load_case(CASES / "smoke.yaml")
    values = {key: value_at(smoke, key) for key in SMOKE_SCENE_KEYS}
    if path.name == "glass_stiff.yaml":  # a time step 17× smaller: fewer grains, shorter
        values |= {"particles.count": 120, "run.bed": "pack", "run.fill_time_s": 0.15,
                   "run.settle_time_s": 0.05, "run.rest.hold_time_s": 0.2,
                   "run.max_time_s": 0.45}  # fmt: skip
    if path.name == "mu_r_zero.yaml":  # expected not to come to rest: half the time says so
        values |= {"run.max_time_s": 3.0}
    return load_case(path).with_values(values, f"tiny {path.name}")


@pytest.fixture(scope="module")
def tiny_results(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict]:
    """Every runnable stability case, tiny, two LIGGGHTS runs at a time."""
    out = tmp_path_factory.mktemp("stability_runs")
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = pool.map(lambda p: run_case(tiny_case(p), out), RUNNABLE)
        return {p.name: r for p, r in zip(RUNNABLE, results, strict=True)}


# What each tiny run must end as, and a word its message must hold. The statuses are
# those the physics allows on the 400-grain smoke scene, not every status there is.
EXPECTED: dict[str, tuple[set[str], str]] = {
    # sticky grains leave a steep heap, or arch over the outlets and leave none
    "cohesion_arching.yaml": ({"ok", "failed"}, ""),
    # 0.45 s at a 17× smaller step is too short to come to rest: the deck must run,
    # hard_particles and all, and say it did not settle
    "glass_stiff.yaml": ({"not_settled"}, "not at rest"),
    # the bed does not flow off the plate: a block, not a heap
    "mu_r_high.yaml": ({"failed"}, "at an end of the plate"),
    # spheres that roll freely keep rolling off: no rest within run.max_time_s
    "mu_r_zero.yaml": ({"not_settled"}, "not at rest"),
    "mu_s_high.yaml": ({"ok"}, "at rest"),
    # frictionless grains spread into a layer, not a heap
    "mu_s_zero.yaml": ({"failed"}, "no heap"),
    "restitution_high.yaml": ({"ok"}, "at rest"),
    "restitution_lowest.yaml": ({"ok"}, "at rest"),
    # refused by the checks before the run, or by LIGGGHTS' own time-step warnings
    "time_step_1_rayleigh.yaml": ({"unstable"}, "time step / Rayleigh time"),
    "time_step_5_rayleigh.yaml": ({"unstable"}, "of the Rayleigh time"),
}


def test_every_runnable_case_has_its_expected_status():
    assert set(EXPECTED) == {p.name for p in RUNNABLE}
    assert {n for n, (statuses, _) in EXPECTED.items() if statuses == {"ok"}} == RUNS_SOUND
    assert {n for n, (statuses, _) in EXPECTED.items() if statuses == {"unstable"}} == (
        FAILS_BEFORE_RUNNING
    )


@pytest.mark.liggghts
@pytest.mark.parametrize("path", RUNNABLE, ids=lambda p: p.stem)
def test_tiny_stability_run_ends_sound_or_says_why(path: Path, tiny_results: dict):
    result = tiny_results[path.name]
    statuses, hint = EXPECTED[path.name]
    assert result.status in statuses, result.message
    assert hint in result.message
    assert "ERROR" not in result.message, result.message  # every deck is one LIGGGHTS runs
    if result.status == "ok":
        assert 0.0 < result.beta < 90.0
        assert all(c.verdict != "fail" for c in result.checks)
    else:
        assert result.beta is None  # never a silent angle from a broken run
        assert result.readings is None
