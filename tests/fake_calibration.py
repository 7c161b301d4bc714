"""A deterministic stand-in for the *measurement* of a friction point, for ladder tests.

β rises with μs (saturating) and with μr, plus seeded noise. It is not a simulator and
is only used where the calibration machinery (journal, resume, outputs) is under test.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from demcal.calibration import CalibrationRequest, calibrate
from demcal.case import Case


def fake_beta(case: Case) -> float:
    m = case.material
    noise = np.random.default_rng(case.run.seed).normal(0.0, 0.8)
    return (
        20.0 + 12.0 * math.tanh(m.static_friction.pp / 0.6) + 15000 * m.rolling_friction.pp + noise
    )


def fake_run(case: Case, delay_s: float = 0.0) -> dict:
    time.sleep(delay_s)
    return {
        "status": "ok",
        "beta": fake_beta(case),
        "message": "fake",
        "wall_time_s": delay_s,
        "run_dir": None,
        "mpi_ranks": case.mpi_ranks,
        "cached": False,
    }


if __name__ == "__main__":
    # python -m tests.fake_calibration CASE OUT TARGET DELAY
    case_path, out, target, delay = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
    request = CalibrationRequest(case_path=Path(case_path), target=target, out_dir=Path(out))
    summary = calibrate(request, run_point=lambda case: fake_run(case, delay))
    print(summary["status"], summary["mu_s_pp"], summary["mu_r_pp"], summary["runs"])
