"""The local model a calibration states an answer from: the surrogate's posterior
(`demcal.calibrate.surrogate.valley.Surrogate`) over the calibration's runs so far, the other
targets' and the run cache's, at one pair. Each value is kept in the journal
(`LocalEntry`), so a resumed calibration, whose surrogate would also see later runs,
decides as the first call did and repeats no run."""

from __future__ import annotations

from typing import Any

import numpy as np

from demcal.calibrate.execution.evaluator import Evaluator
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.ladder.rungs import LocalModel, Point
from demcal.calibrate.record.journal import LocalEntry, RunRecord
from demcal.calibrate.record.samples import material_samples
from demcal.calibrate.surrogate.valley import fit_surrogate


def local_model(
    friction: FrictionCase, evaluator: Evaluator, shared: list[RunRecord], cache: list[Any]
) -> LocalModel | None:
    """``model(point) -> (β, sd, runs) | None``; None itself unless the case asks for
    both the surrogate and local answers (``calibration.surrogate``, ``local_answer``)."""
    s = friction.base.calibration
    if not (s.surrogate and s.local_answer):
        return None
    journal = evaluator.journal
    kept = {e.point: e for e in journal.of_kind(LocalEntry)}

    def model(point: Point) -> tuple[float, float, int] | None:
        key = point.key()
        if key not in kept:
            samples = material_samples(friction, journal.runs() + shared, cache)
            found = posterior(samples, friction.bounds.mu_s, friction.bounds.mu_r, point)
            # a posterior mean that is no angle of repose says nothing of this pair
            sure = found is not None and 0.0 < found[0] < 90.0
            beta, sd, runs = found if found is not None and sure else (None, None, None)
            kept[key] = LocalEntry(point=key, beta=beta, sd=sd, runs=runs)
            journal.append(kept[key])
        entry = kept[key]
        if entry.beta is None or entry.sd is None or entry.runs is None:
            return None
        return entry.beta, entry.sd, entry.runs

    return model


def posterior(
    samples: list[Any],
    mu_s_bounds: tuple[float, float],
    mu_r_bounds: tuple[float, float],
    point: Point,
) -> tuple[float, float, int] | None:
    """The surrogate's (β, sd) at ``point`` and the runs it rests on; None unless the
    samples span the plane (`demcal.calibrate.surrogate.valley.fit_surrogate`)."""
    surrogate = fit_surrogate(samples, mu_s_bounds, mu_r_bounds)
    if surrogate is None:
        return None
    mean, sd = surrogate.predict(np.array([point.mu_s]), np.array([point.mu_r]))
    return float(mean[0]), float(sd[0]), surrogate.samples_used
