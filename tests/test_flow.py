"""The box's discharge (demcal.measure.flow): a drain whose curve is known, and the
drain of a real run."""

from __future__ import annotations

import numpy as np
import pytest

from demcal.measure.flow import discharge


def test_a_steady_drain_reads_its_own_time_and_rate():
    # 1000 grains of 1 g, 600 of them draining at 2000 grains/s from t = 1.0 s, checks
    # every 0.02 s: 20 % → 80 % of the 600 takes 360 / 2000 = 0.18 s, at 2 kg/s
    times = np.arange(1.02, 2.0, 0.02)
    left = [max(400, round(1000 - 2000 * (t - 1.0))) for t in times]
    flow = discharge(list(times), left, 1000, 1.0, 1e-3)
    assert flow is not None
    assert flow.drain_time_20_80_s == pytest.approx(0.18, abs=1e-3)
    assert flow.initial_mass_flow_kg_s == pytest.approx(2.0, rel=0.02)
    assert flow.drained_fraction == pytest.approx(0.6)


def test_a_drain_that_slows_reads_longer_than_a_steady_one():
    times = np.arange(1.02, 4.0, 0.02)
    steady = [max(400, round(1000 - 2000 * (t - 1.0))) for t in times]
    slowing = [round(400 + 600 * np.exp(-(t - 1.0) / 0.3)) for t in times]
    a, b = (discharge(list(times), c, 1000, 1.0, 1e-3) for c in (steady, slowing))
    assert a is not None and b is not None
    assert b.drain_time_20_80_s > 2 * a.drain_time_20_80_s  # ln 4 × 0.3 s = 0.42 s


def test_nothing_drained_or_too_few_checks_is_no_flow():
    assert discharge([1.1, 1.2, 1.3], [1000, 1000, 1000], 1000, 1.0, 1e-3) is None
    assert discharge([1.1, 1.2], [900, 800], 1000, 1.0, 1e-3) is None


@pytest.mark.liggghts
def test_a_real_run_carries_its_drain(smoke_run):
    flow = smoke_run.flow
    assert flow is not None and 0.0 < flow.drain_time_20_80_s < 5.0
    assert flow.initial_mass_flow_kg_s > 0 and 0.05 < flow.drained_fraction < 1.0
