"""Recovery of a hidden friction pair by a calibration to two targets (β and the settled
bed's bulk density): how far each answer lies from its hidden pair, against the region
the answer states, and the runs it took.

Model mode (default): hidden pairs drawn at random inside the bounds on a model
material (tests/fake_joint.py: β and ρ linear in μs and μr, seed noise 0.8° and
4 kg/m³, iso-lines crossing at 50°); targets are the model's noiseless values; each
calibration runs `demcal.calibrate.drivers.calibration.calibrate` itself on the model's runs,
with its own seeds. Goal: the stated 95 % region holds the hidden pair for ≥ 90 % of
the hidden pairs.

LIGGGHTS mode (``--liggghts``): thesis_spheres at hidden pairs the calibration is not
told, run at seeds 101–105 (which the calibration does not use), their mean β and bulk
density taken as targets; then `demcal calibrate` through the run cache. Goal: each
answer's region holds its hidden pair.

    python benchmarks/bench_joint.py --pairs 200
    python benchmarks/bench_joint.py --liggghts --jobs 2
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the model lives in tests/

from demcal.calibrate.drivers.calibration import calibrate
from demcal.calibrate.inputs.request import CalibrationRequest, SecondTarget
from demcal.calibrate.record.summary import CalibrationSummary
from demcal.calibrate.surrogate.identifiability import Region
from demcal.case import load_case
from tests.fake_joint import ModelMaterial

RHO = "bed_bulk_density_kg_m3"
LIGGGHTS_HIDDEN = ((0.3, 0.08), (0.5, 0.15), (0.7, 0.25))  # (μs_pp, μr_pp) EDEM RVD
HIDDEN_SEEDS = range(101, 106)


def region_of(summary: CalibrationSummary) -> Region | None:
    ident = summary.identifiability
    if ident is None or ident.covariance is None:
        return None
    c = ident.covariance
    return Region(
        mu_s=ident.mu_s_pp,
        mu_r=ident.mu_r_pp,
        covariance=((c[0], c[1]), (c[2], c[3])),
        half_width_mu_s=ident.half_width_mu_s or 0.0,
        half_width_mu_r=ident.half_width_mu_r or 0.0,
        semi_axes=(0.0, 0.0),
        orientation_deg=0.0,
        level=ident.level or 2.4477,
    )


def report(rows: list[tuple[tuple[float, float], CalibrationSummary]]) -> None:
    converged = [(h, s) for h, s in rows if s.status == "converged"]
    held = [region_of(s) is not None and region_of(s).contains(*h) for h, s in converged]
    runs = np.array([s.runs for _, s in rows])
    misses = np.array([math.hypot(s.mu_s_pp - h[0], s.mu_r_pp - h[1]) for h, s in converged])
    statuses = {st: sum(s.status == st for _, s in rows) for st in {s.status for _, s in rows}}
    print(f"hidden pairs: {len(rows)}; statuses: {statuses}")
    print(f"runs: mean {runs.mean():.1f}, p90 {np.percentile(runs, 90):.0f}, max {runs.max()}")
    stated = [(h, region_of(s)) for h, s in rows if region_of(s) is not None]
    if stated:
        inside = sum(region.contains(*h) for h, region in stated)
        print(
            f"every answer that states a region (its last proposal when not converged): the "
            f"region holds the hidden pair in {inside} of {len(stated)} "
            f"({inside / len(stated):.1%}); of all {len(rows)} hidden pairs "
            f"{inside / len(rows):.1%} (goal ≥ 90 %); its 95 % half-widths: μs mean "
            f"{np.mean([r.half_width_mu_s for _, r in stated]):.3f}, μr mean "
            f"{np.mean([r.half_width_mu_r for _, r in stated]):.3f}"
        )
    if converged:
        print(
            f"converged: the stated 95 % region holds the hidden pair in {sum(held)} of "
            f"{len(held)} ({sum(held) / len(held):.1%}); distance in the "
            f"(μs, μr) plane mean {misses.mean():.3f}, p90 {np.percentile(misses, 90):.3f}"
        )


def model_mode(pairs: int, seed: int) -> None:
    material, rng = ModelMaterial(), np.random.default_rng(seed)
    case = load_case("thesis_spheres")
    rows = []
    started = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(pairs):
            hidden = (float(rng.uniform(0.2, 0.85)), float(rng.uniform(0.06, 0.34)))
            request = CalibrationRequest(
                case=case.with_values({"run.seed": 1 + 10 * i}),
                target=material.beta(*hidden),
                out_dir=Path(tmp) / f"cal{i}",
                runs_dir=Path(tmp) / "runs",
                pictures=False,
                second=SecondTarget(RHO, material.rho(*hidden)),
            )
            rows.append((hidden, calibrate(request, run_point=material.run)))
    print(f"model material, {pairs} hidden pairs, {time.monotonic() - started:.0f} s")
    report(rows)


def liggghts_mode(jobs: int, runs_dir: Path) -> None:
    from demcal.calibrate.inputs.friction_case import FrictionCase
    from demcal.calibrate.inputs.point import Point
    from demcal.run.executor import make_executor
    from demcal.studies.sensitivity.study import value_of

    case = load_case("thesis_spheres")
    friction = FrictionCase(case)
    rows = []
    for hidden in LIGGGHTS_HIDDEN:
        started = time.monotonic()
        with make_executor("local", runs_dir, jobs, None, None) as executor:
            futures = [
                executor.submit(friction.case_at(Point.of(*hidden), seed)) for seed in HIDDEN_SEEDS
            ]
            results = [f.result() for f in futures]
        beta = [v for r in results if (v := value_of(r, "beta")) is not None]
        rho = [v for r in results if (v := value_of(r, RHO)) is not None]
        request = CalibrationRequest(
            case=case,
            target=float(np.mean(beta)),
            out_dir=Path("calibrations") / f"bench_joint_{hidden[0]:g}_{hidden[1]:g}",
            runs_dir=runs_dir,
            jobs=jobs,
            second=SecondTarget(RHO, float(np.mean(rho))),
        )
        summary = calibrate(request, on_progress=print)
        print(
            f"hidden μs {hidden[0]:g}, μr {hidden[1]:g}: targets β {request.target:.2f}°, ρ "
            f"{request.second.value:.1f} kg/m³ ({len(beta)} seeds); {summary.status} at μs "
            f"{summary.mu_s_pp:g}, μr {summary.mu_r_pp:g} in {summary.runs} runs, "
            f"{time.monotonic() - started:.0f} s"
        )
        rows.append((hidden, summary))
    report(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=200, help="hidden pairs (model mode)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--liggghts", action="store_true", help="thesis_spheres on LIGGGHTS")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--runs", type=Path, default=Path("runs"))
    args = parser.parse_args()
    if args.liggghts:
        liggghts_mode(args.jobs, args.runs)
    else:
        model_mode(args.pairs, args.seed)


if __name__ == "__main__":
    main()
