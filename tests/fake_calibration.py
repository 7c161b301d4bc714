"""A deterministic stand-in for the *measurement* of a friction point, for ladder tests.

β rises with μs (saturating) and with μr, plus seeded noise. It is not a simulator and
is only used where the calibration machinery (journal, resume, outputs) is under test.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate
from demcal.case import Case, load_case
from demcal.measure.repose import MEASURE_VERSION, Frame
from demcal.run.result import RollingFrictionValues, RunResult, Status, Versions


def fake_beta(case: Case) -> float:
    m = case.material
    noise = np.random.default_rng(case.run.seed).normal(0.0, 0.8)
    beta = 20.0 + 12.0 * math.tanh(m.static_friction.pp / 0.6) + 15000 * m.rolling_friction.pp
    return min(beta + noise, 89.0)  # a slope stops short of vertical (the journal says so)


def fake_result(
    case: Case, status: Status = "ok", beta: float | None = None, wall_time_s: float = 0.0
) -> RunResult:
    """A RunResult of ``case`` that no simulator made: ``beta`` as given, the rest zero."""
    return RunResult(
        status=status, message="fake", beta=beta, measure_version=MEASURE_VERSION,
        n_particles=case.particles.count, n_requested=case.particles.count, n_on_plate=10,
        shape=case.particles.shape, spheres_per_grain=1, simulated_time_s=None,
        wall_time_s=wall_time_s, liggghts_wall_s=wall_time_s, time_step_s=1e-5,
        rayleigh_time_s=5e-5, hertz_time_s=1e-3, seed=case.run.seed, mpi_ranks=case.mpi_ranks,
        rolling_friction=RollingFrictionValues(convention="liggghts", pp=0.0, pw=0.0,
                                               liggghts_pp=0.0, liggghts_pw=0.0),
        run_dir="", frame=Frame.reference(), exit_code=0, case=case,
        versions=Versions(demcal="fake", liggghts=None), run_key="", files=(),
    )  # fmt: skip


def calibration_request(
    tmp_path: Path, target: float, case: Case | None = None, **fields: Any
) -> CalibrationRequest:
    """A calibration of ``case`` (the reference case by default) into ``tmp_path``: its
    folder ``cal``, its runs ``runs``, no pictures (the logic is under test)."""
    return CalibrationRequest(
        case=case or load_case("thesis_spheres"),
        target=target,
        out_dir=tmp_path / "cal",
        runs_dir=tmp_path / "runs",
        pictures=False,
        **fields,
    )


def fake_run(case: Case, delay_s: float = 0.0) -> RunResult:
    time.sleep(delay_s)
    return fake_result(case, beta=fake_beta(case), wall_time_s=delay_s)


if __name__ == "__main__":
    # python -m tests.fake_calibration CASE OUT TARGET DELAY
    case_path, out, target, delay = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
    request = CalibrationRequest(
        case=load_case(case_path), target=target, out_dir=Path(out), pictures=False
    )
    summary = calibrate(request, run_point=lambda case: fake_run(case, delay))
    print(summary.status, summary.mu_s_pp, summary.mu_r_pp, summary.runs)
