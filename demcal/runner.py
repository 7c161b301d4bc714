"""Run one flow-box case with LIGGGHTS in its own run directory.

Three verbs over one directory (after ASE's calculators): write the rendered files,
execute LIGGGHTS under the launch profile, read the results. The directory is named
by a hash of every rendered file (the deck holds the seeds and the MPI grid), so an
edited template or case can never reuse a stale result, and a finished ``ok`` run is
reused instead of rerun.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import signal
import subprocess
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from demcal import __version__
from demcal.atomic import write_json_atomic, write_text_atomic
from demcal.case import Case, case_from_dict
from demcal.checks import ENERGY_BLOWUP_FACTOR, post_run_checks, pre_run_checks
from demcal.deck import DECK_NAME, RenderedRun, render_run
from demcal.dump import Snapshot, read_final_snapshot
from demcal.errors import DemcalError, MeasureError, SetupError
from demcal.locks import folder_lock
from demcal.logscan import LogScan, scan_line
from demcal.profile import Profile, load_profile
from demcal.repose import (
    ANGLE_KEYS,
    MEASURE_VERSION,
    Frame,
    Reading,
    ReposeResult,
    compare_readings,
    measure_heap,
    reading_name,
)
from demcal.scene import Scene, plan_scene

RESULT_NAME = "result.json"
LOG_NAME = "log.liggghts"
SCREEN_NAME = "screen.txt"
FINAL_DUMP = "dump/final.dump"
SERIES_DUMPS = "dump/series.*.dump"
HASH_LENGTH = 12
# Fit bands every result also reads, beside the case's own reading and the chord: the
# default, and one above the shoulder of 1–2 grains along the plate edges.
COMPARISON_BANDS = ((0.15, 0.85), (0.3, 0.85))

Progress = Callable[[float, str], None]


@dataclass(frozen=True)
class Execution:
    """How the LIGGGHTS process ended."""

    exit_code: int | None
    wall_s: float
    timed_out: bool
    scan: LogScan


def run_key(rendered: RenderedRun) -> str:
    """sha256 over every rendered file (path and text), in path order."""
    digest = hashlib.sha256()
    for path in sorted(rendered.files):
        digest.update(path.encode())
        digest.update(b"\0")
        digest.update(rendered.files[path].encode())
        digest.update(b"\0")
    return digest.hexdigest()


def files_key(run_dir: Path, names: list[str]) -> str | None:
    """The same hash over files as they are on disk (None if one is missing)."""
    try:
        files = {name: (run_dir / name).read_text(encoding="utf-8") for name in names}
    except (OSError, UnicodeDecodeError):
        return None
    return run_key(RenderedRun(files=files))


def run_lock(run_dir: Path, wait_s: float) -> contextlib.AbstractContextManager[None]:
    """An exclusive lock on a run directory. Another demcal running the same case (two
    calibrations sharing the cache) is waited for, so that its finished run is reused."""
    return folder_lock(
        run_dir,
        wait_s,
        f"another demcal process has been running this case for over {wait_s:g} s; "
        "try again when it has finished",
    )


def content_sha256(result: dict[str, Any]) -> str:
    """sha256 of a result's canonical JSON, leaving out the checksum field itself."""
    body = {k: v for k, v in result.items() if k != "content_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def file_sha256(path: Path) -> str | None:
    """sha256 of a file's bytes (None if it cannot be read)."""
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def check_cached(run_dir: Path, key: str) -> tuple[dict[str, Any] | None, str | None]:
    """(result, None) for a finished ``ok`` run whose files all check out, else
    (None, why it cannot be reused) — None as the reason when there is simply no result.

    Re-checked on every load: result.json's own checksum, the rendered files against
    the run key, and the final dump against the checksum the result recorded.
    """
    path = run_dir / RESULT_NAME
    if not path.exists():
        return None, None
    try:
        result = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, UnicodeDecodeError):
        return None, f"{path} is unreadable or truncated"
    if not isinstance(result, dict):
        return None, f"{path} is not a result"
    if result.get("status") != "ok":
        return None, None  # a failure is never reused: it is simply run again
    if result.get("content_sha256") != content_sha256(result):
        return None, f"{path} was edited (its checksum does not match)"
    if result.get("run_key") != key or files_key(run_dir, result.get("files", [])) != key:
        return None, f"the deck or meshes in {run_dir} were edited"
    if file_sha256(run_dir / FINAL_DUMP) != result.get("final_dump_sha256"):
        return None, f"{run_dir / FINAL_DUMP} is missing or was changed"
    return result, None


def cached_result(run_dir: Path, key: str) -> dict[str, Any] | None:
    """A finished ``ok`` result of this exact run, re-checked against its files, or None."""
    return check_cached(run_dir, key)[0]


def prepare_run_dir(run_dir: Path, rendered: RenderedRun) -> None:
    """Clear what an earlier attempt left and write the rendered files."""
    for name in (RESULT_NAME, LOG_NAME, SCREEN_NAME):
        (run_dir / name).unlink(missing_ok=True)
    shutil.rmtree(run_dir / "dump", ignore_errors=True)
    (run_dir / "dump").mkdir()
    for name, text in rendered.files.items():
        target = run_dir / name
        target.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(target, text)


class RunInterrupted(DemcalError):
    """demcal was interrupted (Ctrl-C, SIGTERM) while LIGGGHTS ran; nothing was recorded."""


_live: set[subprocess.Popen[str]] = set()
_live_lock = threading.Lock()
_stopping = threading.Event()


def stop_all_runs() -> None:
    """End every LIGGGHTS this process started (called on SIGINT/SIGTERM).

    Runs ended this way raise RunInterrupted instead of recording a failure, so a
    resumed calibration measures them again rather than counting them as failed.
    """
    _stopping.set()
    with _live_lock:
        processes = list(_live)
    for process in processes:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)


def _kill_group(process: subprocess.Popen[str]) -> None:
    """End LIGGGHTS and everything it started (mpirun ranks): TERM, then KILL."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(timeout=5)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def execute(
    command: list[str],
    run_dir: Path,
    wall_clock_limit_s: float,
    on_progress: Progress | None = None,
) -> Execution:
    """Run ``command`` in ``run_dir`` (stdin closed, own process group), stream its screen.

    The screen is copied to ``screen.txt`` and scanned line by line; past the wall-clock
    limit the whole process group is killed.
    """
    scan = LogScan()
    start = time.monotonic()
    try:
        process = subprocess.Popen(
            command,
            cwd=run_dir,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            errors="replace",
            start_new_session=True,
        )
    except OSError as err:
        raise SetupError(f"cannot start {command[0]!r}: {err.strerror}") from None
    with _live_lock:
        _live.add(process)

    def pump() -> None:
        in_thermo = False
        assert process.stdout is not None
        with open(run_dir / SCREEN_NAME, "w", encoding="utf-8") as screen:
            for line in process.stdout:
                screen.write(line)
                in_thermo = scan_line(scan, line, in_thermo)
                if on_progress is not None and line.startswith("DEMCAL "):
                    latest = scan.checks[-1].time_s if scan.checks else 0.0
                    on_progress(latest, scan.stage or "")

    reader = threading.Thread(target=pump, daemon=True)
    reader.start()
    timed_out = False
    try:
        process.wait(timeout=wall_clock_limit_s)
    except subprocess.TimeoutExpired:
        timed_out = True
        _kill_group(process)
    except BaseException:
        # Ctrl-C or SIGTERM of demcal: leave no LIGGGHTS behind.
        _kill_group(process)
        raise
    finally:
        with _live_lock:
            _live.discard(process)
    reader.join(timeout=10)
    if _stopping.is_set():
        raise RunInterrupted(f"{run_dir}: interrupted; this run was not recorded")
    return Execution(
        exit_code=process.returncode,
        wall_s=time.monotonic() - start,
        timed_out=timed_out,
        scan=scan,
    )


def peak_ke_per_atom(scan: LogScan) -> float:
    """The largest kinetic energy per sphere in the thermo rows and rest checks (J)."""
    return max(
        scan.thermo_ke_per_atom_max_j,
        max((c.ke_per_grain_j for c in scan.checks), default=0.0),
    )


def decide_status(execution: Execution, scene: Scene, wall_clock_limit_s: float) -> tuple[str, str]:
    """(status, message) of a finished execution, from its exit code and its log."""
    scan = execution.scan
    blowup = ENERGY_BLOWUP_FACTOR * scene.fall_energy_per_atom_j
    rayleigh = [p for kind, p in scan.timestep_warnings if kind == "rayleigh"]
    peak_ke = peak_ke_per_atom(scan)
    hertz = [p for kind, p in scan.timestep_warnings if kind == "hertz"]
    unstable_reasons = []
    if rayleigh:
        unstable_reasons.append(f"time step is {max(rayleigh):.0f} % of the Rayleigh time")
    if hertz:
        unstable_reasons.append(f"time step is {max(hertz):.0f} % of the Hertz contact time")
    if scan.non_finite_thermo:
        unstable_reasons.append("kinetic energy became NaN or infinite")
    if peak_ke > blowup:
        unstable_reasons.append(
            f"kinetic energy per grain reached {peak_ke:.3g} J,"
            f" more than the fall can give ({blowup / ENERGY_BLOWUP_FACTOR:.3g} J)"
        )

    if execution.timed_out:
        return "failed", f"wall-clock limit of {wall_clock_limit_s:g} s reached; LIGGGHTS killed"
    if unstable_reasons:
        return "unstable", "; ".join(unstable_reasons)
    if scan.errors:
        return "failed", f"LIGGGHTS: {scan.errors[0]}"
    if execution.exit_code is not None and execution.exit_code < 0:
        name = signal.Signals(-execution.exit_code).name
        return "failed", f"LIGGGHTS was killed by {name} in stage {scan.stage}"
    if execution.exit_code != 0:
        return "failed", f"LIGGGHTS exited with code {execution.exit_code} in stage {scan.stage}"
    if scan.inserted is None:
        return "failed", "LIGGGHTS ended before the fill finished (no insertion count in its log)"
    atoms = scene.count * scene.grain.n_spheres
    if scan.inserted < atoms:
        return "failed", (
            f"inserted {scan.inserted // scene.grain.n_spheres} of {scene.count} grains: "
            "the fill region is too full"
        )
    if not scan.done:
        return "failed", "LIGGGHTS ended before writing the final state"
    if scan.escaped:
        return "failed", f"{scan.escaped} grains escaped the box"
    if scan.end == "not_settled":
        return "not_settled", (
            f"the heap was not at rest after {scan.end_time_s:.2f} s (run.max_time_s); "
            "no angle is reported"
        )
    if scene.stages.fixed_end:
        return "ok", f"ended at the fixed time of {scan.end_time_s:.2f} s simulated"
    return "ok", f"at rest after {scan.end_time_s:.2f} s simulated"


def frame_of(scene: Scene) -> Frame:
    """The measurement frame of a planned scene."""
    b = scene.box
    return Frame(
        plate_x_min=b.plate_x_min,
        plate_x_max=b.plate_x_max,
        plate_z=b.plate_z,
        y_front=b.y_front,
        y_back=b.y_back,
    )


def reading_of(case: Case) -> Reading:
    """The flank reading a case asks for, in metres."""
    d = case.particles.diameter_m
    return Reading(
        method=case.measure.method,
        band=case.measure.band,
        slab_width_m=case.measure.slab_width_d * d,
        bin_width_m=case.measure.bin_width_d * d,
    )


def comparison_readings(case: Case) -> list[Reading]:
    """The case's own reading first, then the others every result carries for
    comparison: fits over COMPARISON_BANDS and the thesis's chord."""
    own = reading_of(case)
    readings = [own, *(replace(own, method="fit", band=b) for b in COMPARISON_BANDS)]
    readings.append(replace(own, method="chord"))
    unique: dict[str, Reading] = {}
    for reading in readings:
        unique.setdefault(reading_name(reading), reading)
    return list(unique.values())


def measure_final_state(
    run_dir: Path, case: Case, scene: Scene | None = None
) -> tuple[Snapshot, ReposeResult]:
    """The final dump of a run directory and the heap measured in it, as the case reads it."""
    scene = scene or plan_scene(case)
    snapshot = read_final_snapshot(run_dir / FINAL_DUMP)
    heap = measure_heap(*_spheres(snapshot), frame_of(scene), reading_of(case),
                        body=_bodies(snapshot, scene))  # fmt: skip
    return snapshot, heap


def _spheres(snapshot: Snapshot) -> tuple[np.ndarray, ...]:
    return tuple(snapshot.column(name) for name in ("x", "y", "z", "radius"))


def _bodies(snapshot: Snapshot, scene: Scene) -> np.ndarray | None:
    return snapshot.column("mol") if scene.grain.multisphere else None


def _measurement(run_dir: Path, case: Case, scene: Scene) -> tuple[Snapshot, dict[str, Any]]:
    """The final state, and the heap's summary as the case reads it with every
    comparison reading."""
    snapshot, heap = measure_final_state(run_dir, case, scene)
    measurement = heap.summary()
    measurement["readings"] = compare_readings(
        *_spheres(snapshot), frame_of(scene), comparison_readings(case), _bodies(snapshot, scene)
    )
    return snapshot, measurement


def reread(result: dict[str, Any], run_dir: Path, case: Case, scene: Scene) -> dict[str, Any]:
    """A cached ok result as ``case`` reads it. The reading is not part of the deck, so a
    run directory is shared by cases that differ only in ``measure``: when the stored
    reading is another one, or was made by older measurement rules (MEASURE_VERSION),
    the stored final state is measured again (nothing is written; the stored result
    stays as its run made it)."""
    wanted = json.loads(json.dumps(asdict(reading_of(case))))
    if (
        result.get("reading") == wanted
        and result.get("readings") is not None
        and result.get("measure_version") == MEASURE_VERSION
    ):
        return result
    out = {**result, "case": case.model_dump(mode="json"), "remeasured": True,
           "measure_version": MEASURE_VERSION}  # fmt: skip
    try:
        _, measurement = _measurement(run_dir, case, scene)
    except (MeasureError, DemcalError) as err:
        return {**out, **dict.fromkeys(ANGLE_KEYS), "beta_fit_stderr": None, "readings": None,
                "status": "failed", "message": f"measurement: {err}"}  # fmt: skip
    for key in (*ANGLE_KEYS, "n_on_plate", "beta_fit_stderr", "reading", "fit_quality",
                "readings"):  # fmt: skip
        out[key] = measurement[key]
    return out


def load_run(run_dir: str | Path) -> tuple[dict[str, Any], Case]:
    """The result.json of a run directory and the case it ran (rebuilt and re-validated
    from the copy the result holds)."""
    run_dir = Path(run_dir)
    path = run_dir / RESULT_NAME
    try:
        result = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DemcalError(f"{run_dir}: not a run directory (no {RESULT_NAME})") from None
    except (OSError, ValueError, UnicodeDecodeError) as err:
        raise DemcalError(f"{path}: unreadable ({err})") from None
    if not isinstance(result, dict) or not isinstance(result.get("case"), dict):
        raise DemcalError(f"{path}: not a demcal run result (no case in it)")
    return result, case_from_dict(result["case"], str(path))


def run_dir_of(case: Case, out_dir: str | Path = "runs") -> Path:
    """The run directory a case runs in (it need not exist yet)."""
    return Path(out_dir).resolve() / run_key(render_run(plan_scene(case)))[:HASH_LENGTH]


def run_case(
    case: Case,
    out_dir: str | Path = "runs",
    profile: Profile | None = None,
    on_progress: Progress | None = None,
) -> dict[str, Any]:
    """Run (or reuse) one case; return the ``result.json`` mapping.

    Raises DemcalError only when nothing could be run (bad setup, unwritable output);
    a run that fails has status ``failed``, ``unstable`` or ``not_settled`` and no angle.
    """
    started = time.monotonic()
    scene = plan_scene(case)
    rendered = render_run(scene)
    key = run_key(rendered)
    run_dir = Path(out_dir).resolve() / key[:HASH_LENGTH]
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SetupError(f"{out_dir}: cannot create the run directory ({err.strerror})") from None
    if not os.access(run_dir, os.W_OK):
        raise SetupError(f"{run_dir}: run directory is not writable")
    with run_lock(run_dir, wait_s=case.run.wall_clock_limit_s):
        cached, rejected = check_cached(run_dir, key)
        if cached is not None:
            return {**reread(cached, run_dir, case, scene), "cached": True}
        command = (profile or load_profile()).command(DECK_NAME, scene.mpi_ranks)
        try:
            prepare_run_dir(run_dir, rendered)
        except OSError as err:
            raise SetupError(f"{run_dir}: cannot write the run files ({err.strerror})") from None
        execution = execute(command, run_dir, case.run.wall_clock_limit_s, on_progress)
        status, message = decide_status(execution, scene, case.run.wall_clock_limit_s)
        angles: dict[str, Any] = dict.fromkeys((*ANGLE_KEYS, "beta_fit_stderr"))
        measurement: dict[str, Any] = {}
        n_on_plate = (
            execution.scan.checks[-1].on_plate // scene.grain.n_spheres
            if execution.scan.checks
            else None
        )
        if status == "ok":
            try:
                snapshot, measurement = _measurement(run_dir, case, scene)
            except (MeasureError, DemcalError) as err:
                status, message = "failed", f"measurement: {err}"
            else:
                checks = post_run_checks(
                    scene,
                    *_spheres(snapshot),
                    peak_ke_per_atom(execution.scan),
                    execution.scan.escaped,
                    body=_bodies(snapshot, scene),
                )
                before = pre_run_checks(scene, case.bed_volume_m3)
                failing = [c for c in before + checks if c.verdict == "fail"]
                measurement["checks_before"] = [c.as_dict() for c in before]
                measurement["checks"] = [c.as_dict() for c in checks]
                if failing:
                    status = "unstable"
                    message = "; ".join(
                        f"check failed: {c.name} = {c.value:.3g} (limit {c.fail_above:g})"
                        for c in failing
                    )
                else:
                    angles = {k: measurement.pop(k) for k in (*ANGLE_KEYS, "beta_fit_stderr")}
                    n_on_plate = measurement.pop("n_on_plate")
        result = _result(
            case,
            scene,
            run_dir,
            key,
            rendered,
            execution,
            status,
            message,
            angles,
            measurement,
            n_on_plate,
            time.monotonic() - started,
        )
        result["rerun_because"] = rejected
        result["final_dump_sha256"] = file_sha256(run_dir / FINAL_DUMP) if status == "ok" else None
        result["content_sha256"] = content_sha256(result)
        try:
            write_json_atomic(run_dir / RESULT_NAME, result)
        except OSError as err:
            raise SetupError(
                f"{run_dir / RESULT_NAME}: cannot write the result ({err.strerror}); "
                "earlier results are untouched"
            ) from None
        return {**result, "cached": False}


def _result(
    case: Case,
    scene: Scene,
    run_dir: Path,
    key: str,
    rendered: RenderedRun,
    execution: Execution,
    status: str,
    message: str,
    angles: dict[str, Any],
    measurement: dict[str, Any],
    n_on_plate: int | None,
    wall_s: float,
) -> dict[str, Any]:
    b = scene.box
    rf = case.material.rolling_friction
    return {
        "status": status,
        "message": message,
        **angles,
        "reading": measurement.get("reading"),
        "measure_version": MEASURE_VERSION,
        "fit_quality": measurement.get("fit_quality"),
        "readings": measurement.get("readings") if status == "ok" else None,  # no angle else
        "checks_before": measurement.get("checks_before"),
        "checks": measurement.get("checks"),
        "n_particles": (
            None
            if execution.scan.inserted is None
            else execution.scan.inserted // scene.grain.n_spheres
        ),
        "shape": case.particles.shape,
        "spheres_per_grain": scene.grain.n_spheres,
        "n_requested": scene.count,
        "n_on_plate": n_on_plate,
        "simulated_time_s": execution.scan.end_time_s,
        "wall_time_s": wall_s,
        "liggghts_wall_s": execution.wall_s,
        "time_step_s": scene.time_step_s,
        "rayleigh_time_s": scene.rayleigh_time_s,
        "hertz_time_s": scene.hertz_time_s,
        "seed": case.run.seed,
        "mpi_ranks": scene.mpi_ranks,
        "rolling_friction": {
            "convention": rf.convention,
            "pp": rf.pp,
            "pw": rf.pw,
            "liggghts_pp": scene.contact.rolling_pp,
            "liggghts_pw": scene.contact.rolling_pw,
        },
        "run_dir": str(run_dir),
        "final_dump": str(run_dir / FINAL_DUMP) if status == "ok" else None,
        "plate": {"x_min": b.plate_x_min, "x_max": b.plate_x_max, "z": b.plate_z},
        "walls": {"y_front": b.y_front, "y_back": b.y_back},
        "exit_code": execution.exit_code,
        "warnings": execution.scan.warnings[:20],
        "case": case.model_dump(mode="json"),
        "versions": {"demcal": __version__, "liggghts": execution.scan.liggghts_version},
        "run_key": key,
        "files": sorted(rendered.files),
    }
