"""How well a photo reads: the error of `demcal measure PHOTO` against the dump's own
outline reading, for photos demcal draws of real runs (`demcal render --photo`) made
coarser, blurred, noisier and tilted; and what the outline view changes against the
walls view on the packaged reference case (docs/photos.md).

Run by hand: `.venv/bin/python benchmarks/bench_photo.py` (LIGGGHTS runs the reference
case at seeds 1–3 through the run cache, `--runs`, about a minute each from an empty
cache; then no LIGGGHTS). Prints markdown tables and writes their record to
docs/records/benchmarks/photo.json (small, versioned).

Options: --runs DIR, --seeds N, --case NAME
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import tempfile
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from demcal.case import load_case
from demcal.core.atomic import write_json_atomic
from demcal.measure.dump import read_final_snapshot
from demcal.measure.lab_heap import measure_photo
from demcal.measure.measurement import bodies, frame_of, reading_of, spheres
from demcal.measure.photo import PlateEnds
from demcal.measure.repose import measure_heap
from demcal.measure.uncertainty import beta_error
from demcal.report.photo import draw_photo, write_photo
from demcal.run.result import RunResult
from demcal.run.rundir import RunDir
from demcal.run.runner import run_case
from demcal.scene.plan import plan_scene

RECORD = Path(__file__).resolve().parent.parent / "docs" / "records" / "benchmarks" / "photo.json"
METHODS = ("fit", "chord")
PIXELS_PER_GRAIN = (2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0)
BLUR_PX = (0.5, 1.0, 2.0, 3.0)
NOISE = (0.02, 0.05, 0.1)
TILT_DEG = (1.0, 3.0, 5.0, 10.0)


def _angles(read: object) -> np.ndarray:
    return np.array([getattr(read, k) for k in ("beta", "beta_left", "beta_right")])


def dump_outline(run: RunResult, method: str) -> np.ndarray:
    case, scene = run.case, plan_scene(run.case)
    reading = dataclasses.replace(reading_of(case), method=method, view="outline")
    snapshot = read_final_snapshot(RunDir(Path(run.run_dir)).final_dump)
    return _angles(
        measure_heap(*spheres(snapshot), frame_of(scene), reading, bodies(snapshot, scene))
    )


def photo_error(run: RunResult, grey: np.ndarray, ends: PlateEnds, method: str, tmp: Path) -> float:
    """The largest error of β and its two flanks (°), the photo against the dump; NaN
    when the photo is refused (too coarse, say)."""
    case = run.case
    reading = dataclasses.replace(reading_of(case), method=method, view="outline")
    write_photo(tmp / "p.png", grey, ends)
    try:
        read = measure_photo(tmp / "p.png", ends, frame_of(plan_scene(case)), reading,
                             case.particles.diameter_m).reading  # fmt: skip
    except Exception:
        return math.nan
    return float(np.max(np.abs(_angles(read) - dump_outline(run, method))))


def degraded(
    grey: np.ndarray, ends: PlateEnds, kind: str, amount: float
) -> tuple[np.ndarray, PlateEnds]:
    from skimage.filters import gaussian
    from skimage.transform import rotate

    if kind == "blur":
        return gaussian(grey, sigma=amount), ends
    if kind == "noise":
        return np.clip(grey + np.random.default_rng(7).normal(0, amount, grey.shape), 0, 1), ends
    turned = rotate(grey, amount, center=(ends.x1, ends.y1), mode="edge", order=1)
    a, dx, dy = math.radians(amount), ends.x2 - ends.x1, ends.y2 - ends.y1
    x2, y2 = (
        ends.x1 + dx * math.cos(a) + dy * math.sin(a),
        ends.y1 - dx * math.sin(a) + dy * math.cos(a),
    )
    return turned, PlateEnds(ends.x1, ends.y1, x2, y2)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=Path("runs"))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--case", default="thesis_spheres")
    args = parser.parse_args()
    runs = [
        run_case(load_case(args.case, [f"run.seed={s}"]), args.runs)
        for s in range(1, args.seeds + 1)
    ]
    runs = [r for r in runs if r.ok]
    stamp = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    record: dict[str, object] = {
        "record_version": 1,
        "case": args.case,
        "seeds": len(runs),
        "recorded_at": stamp,
    }
    # 1. what the outline view changes against the walls view, in every reading
    views = {}
    print(
        f"## Outline against walls: {args.case}, {len(runs)} seeds (mean ± se of the difference)\n"
    )
    print("| reading | walls (°) | outline (°) | outline − walls (°) |\n|---|---|---|---|")
    for name in ("fit 0.15-0.85", "chord", "half_plate"):
        walls, outline = [], []
        for r in runs:
            case = r.case.with_values({"measure.view": "outline"})
            scene, snap = plan_scene(case), read_final_snapshot(RunDir(Path(r.run_dir)).final_dump)
            method = name.split()[0]
            for view, out in (("walls", walls), ("outline", outline)):
                reading = dataclasses.replace(reading_of(case), method=method, view=view)
                out.append(
                    measure_heap(*spheres(snap), frame_of(scene), reading, bodies(snap, scene)).beta
                )
        w, o, d = (
            beta_error(walls),
            beta_error(outline),
            beta_error(list(np.subtract(outline, walls))),
        )
        views[name] = {
            "walls": [w.mean, w.scatter],
            "outline": [o.mean, o.scatter],
            "difference": [d.mean, d.scatter],
        }
        print(
            f"| {name} | {w.mean:.2f} ± {w.scatter:.2f} | {o.mean:.2f} ± {o.scatter:.2f} | "
            f"{d.mean:+.2f} ± {d.scatter:.2f} |"
        )
    record["outline_against_walls"] = views
    # 2. the photo's error against the dump's outline, seed 1's heap
    run = runs[0]
    x, _y, z, radius = spheres(read_final_snapshot(RunDir(Path(run.run_dir)).final_dump))
    frame, d = frame_of(plan_scene(run.case)), run.case.particles.diameter_m
    rows: list[dict[str, object]] = []
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        for px in PIXELS_PER_GRAIN:
            grey, ends = draw_photo(x, z, radius, frame, px / d)
            rows.append(
                {
                    "photo": f"{px:g} px a grain",
                    **{m: photo_error(run, grey, ends, m, tmp) for m in METHODS},
                }
            )
        grey, ends = draw_photo(x, z, radius, frame, 16.0 / d)
        for kind, amounts in (("blur", BLUR_PX), ("noise", NOISE), ("tilt", TILT_DEG)):
            for amount in amounts:
                g, e = degraded(grey, ends, kind, amount)
                rows.append(
                    {
                        "photo": f"16 px a grain, {kind} {amount:g}",
                        **{m: photo_error(run, g, e, m, tmp) for m in METHODS},
                    }
                )
    print(
        "\n## A photo's error against the dump's outline (largest of β and its two flanks, °), "
        f"seed {run.seed}\n"
    )
    print("| photo | fit | chord |\n|---|---|---|")
    for row in rows:
        print(
            f"| {row['photo']} | "
            + " | ".join("—" if math.isnan(row[m]) else f"{row[m]:.2f}" for m in METHODS)
            + " |"
        )
    within = [
        px
        for px, row in zip(PIXELS_PER_GRAIN, rows, strict=False)
        if all(row[m] < 1.0 for m in METHODS)
    ]
    coarsest = min(within) if within else None
    print(
        f"\nThe coarsest photo within 1° in both readings: {coarsest:g} pixels a grain diameter."
        if coarsest
        else "\nNo photo scale read within 1°."
    )
    record["photo_error_deg"] = [
        {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()}
        for row in rows
    ]
    record["coarsest_within_1deg_px_per_grain"] = coarsest
    RECORD.parent.mkdir(parents=True, exist_ok=True)
    write_json_atomic(RECORD, record)
    print(f"\nrecord: {RECORD}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
