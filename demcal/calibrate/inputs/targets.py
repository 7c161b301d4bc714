"""What a calibration aims at: one angle or several (``--target 35,42,48.4``), or the β
of a finished run or of a case run first (``--target-from``, the thesis's workflow:
flow a shape once, calibrate cheap spheres to its angle)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from demcal.case import Case, load_case
from demcal.case.sections import MAX_SEED
from demcal.core.errors import ReadError, UsageError
from demcal.core.numbers import parse_numbers
from demcal.measure.measurement import reading_of
from demcal.measure.repose import reading_name
from demcal.measure.uncertainty import beta_error
from demcal.run.executor import Executor
from demcal.run.rundir import RunDir


@dataclass(frozen=True)
class Target:
    """An angle to calibrate to (°) and where it came from (for the folder's record)."""

    beta_deg: float
    source: str


def parse_targets(text: str) -> list[float]:
    """``35`` or ``35,42,48.4``: each in (0°, 90°), none twice (UsageError naming
    --target otherwise); read by the command line's one number parser."""
    try:
        values = parse_numbers(str(text))
    except ValueError as error:
        raise UsageError(f"--target {error}") from None
    for value in values:
        if not 0.0 < value < 90.0:
            raise UsageError(f"--target {value:g}: an angle of repose lies in (0, 90) degrees")
    return list(values)


def target_from_run(path: Path, case: Case) -> Target:
    """β of a finished ``ok`` run whose result checks out (its checksum), in the
    calibration case's reading: a run that holds no β in that reading is refused, never
    read in another (a chord and a fit differ by degrees)."""
    try:
        result = RunDir(path).load_intact()
    except ReadError as err:
        raise UsageError(f"--target-from {path}: not a finished run ({err})") from None
    if not result.ok or result.beta is None:
        raise UsageError(
            f"--target-from {path}: the run ended {result.status}, not ok with an angle"
        )
    wanted = reading_name(reading_of(case))
    angles = (result.readings or {}).get(wanted)
    if angles is None or angles.beta is None:
        held = ", ".join(sorted(result.readings or {})) or "none"
        raise UsageError(
            f"--target-from {path}: the run holds no β in the calibration's reading "
            f"{wanted} (its readings: {held}); run its case again with this demcal"
        )
    return Target(angles.beta, f"run {path} ({result.case.name}, seed {result.seed}, {wanted})")


def target_from_case(
    shape: Case, case: Case, executor: Executor, on_progress: Callable[[str], None] | None = None
) -> Target:
    """The mean β of ``shape`` over the calibration's replicates (its seeds from
    ``shape``'s own, through the run cache), read as the calibration reads."""
    say = on_progress or (lambda _line: None)
    n = case.calibration.replicates
    seeds = [shape.run.seed + i for i in range(n)]
    if seeds[-1] > MAX_SEED:  # refused before the first of them runs
        raise UsageError(
            f"--target-from {shape.name}: its seeds {seeds[0]}–{seeds[-1]} pass the largest "
            f"seed {MAX_SEED}; give its run.seed at most {MAX_SEED - n + 1}"
        )
    wanted = reading_name(reading_of(case))
    say(
        f"the target: {shape.name}, seeds {seeds[0]}–{seeds[-1]}, read by {wanted}, through "
        "the run cache (a shape's run can take many minutes)"
    )
    futures = [executor.submit(shape.with_values({"run.seed": s})) for s in seeds]
    betas = []
    for seed, future in zip(seeds, futures, strict=True):
        result = future.result()
        angles = (result.readings or {}).get(wanted) if result.ok else None
        if angles is not None and angles.beta is not None:
            betas.append(angles.beta)
        shown = (
            f"{angles.beta:.2f}°"
            if angles is not None and angles.beta is not None
            else (result.status)
        )
        say(f"the target: {shape.name} seed {seed}: {shown} ({result.wall_time_s:.0f} s)")
    if not betas:
        raise UsageError(f"--target-from {shape.name}: no run of it ended ok with a heap")
    error = beta_error(betas)
    return Target(
        error.mean,
        f"case {shape.name}: mean of {error.n} of {n} seeds {seeds[0]}–{seeds[-1]} "
        f"({wanted}, ± {error.scatter:.2f}° standard error)",
    )


def load_target_case(text: str) -> Case | None:
    """``--target-from`` names a case (a file or a packaged name) rather than a run
    directory: the case, else None."""
    path = Path(text)
    if path.is_dir():
        return None
    return load_case(text)


def multi_target_dir(name: str, targets: list[float]) -> Path:
    return Path("calibrations") / f"{name}_{'-'.join(f'{t:g}' for t in targets)}deg"


def resolve_targets(
    target: str | None,
    target_from: str | None,
    case: Case,
    runs_dir: Path,
    jobs: int,
    on_progress: Callable[[str], None] | None = None,
    from_photos: float | None = None,
    photos_source: str | None = None,
) -> tuple[list[float], str]:
    """(the targets, where they came from) from ``--target``, ``--target-from`` or the
    photos' β (``from_photos``, `demcal.calibrate.inputs.lab_targets`), exactly one of
    them; checked before anything is written or run."""
    from demcal.run.executor import make_executor

    given = sum(x is not None for x in (target, target_from, from_photos))
    if given != 1:
        raise UsageError(
            "give --target ANGLE[,ANGLE...], --target-from RUN_DIR|CASE or --target-photo, "
            "one of them"
        )
    if from_photos is not None:
        return [from_photos], photos_source or "photos"
    if target is not None:
        return parse_targets(target), "given"
    assert target_from is not None
    shape = load_target_case(target_from)
    if shape is None:
        found = target_from_run(Path(target_from), case)
    else:
        with make_executor("local", runs_dir, jobs) as executor:
            found = target_from_case(shape, case, executor, on_progress)
    return [round(found.beta_deg, 2)], found.source
