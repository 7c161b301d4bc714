"""The ``calibration`` section of a case: the friction ladder's settings (`demcal
calibrate`), beside the scene's sections in `demcal.case.sections`."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from demcal.case.sections import NonNegative, Positive, _Strict


class Calibration(_Strict):
    """Settings of the friction ladder (`demcal calibrate`).

    Rolling-friction bounds and first step are in the case's own convention; left
    out, they come from LIGGGHTS coefficients 0.4 (max) and 0.01 (first step from
    zero), i.e. 1 mm and 0.025 mm as lengths for 10 mm spheres. Particle–wall values
    follow the thesis's practice by default (``thesis``, its Table 4.17: μs_pw stays as
    the case gives it, μr_pw follows μr_pp by the start case's ratio), follow both
    particle–particle values by the start case's ratios (``ratios``: Zhou's 1.5 and
    2), or both stay as the case gives them (``fixed``). A rule never moves a wall
    value past its particle–particle bound. Friction above 1 is no glass, so μs_max
    is 1.0 by default; widen it as a case key.
    """

    first: Literal["static", "rolling"] = "static"
    wall_rule: Literal["thesis", "ratios", "fixed"] = "thesis"
    mu_s_min: Annotated[float, Field(ge=0, le=10, allow_inf_nan=False)] = 0.05
    mu_s_max: Annotated[float, Field(gt=0, le=10, allow_inf_nan=False)] = 1.0
    mu_s_factor: Annotated[float, Field(gt=1, le=10, allow_inf_nan=False)] = 1.5
    mu_r_min: NonNegative = 0.0
    mu_r_max: Positive | None = None
    mu_r_factor: Annotated[float, Field(gt=1, le=10, allow_inf_nan=False)] = 2.0
    mu_r_first_step: Positive | None = None
    replicates: Annotated[int, Field(ge=1, le=50)] = 3
    # Ladder rungs far from the target are scouted with fewer seeds (see calibrate.py);
    # scout_margin_deg null: 3 seed standard deviations of the start, at least 2°.
    scout_seeds: Annotated[int, Field(ge=1, le=50)] = 1
    scout_margin_deg: Annotated[float, Field(gt=0, le=90, allow_inf_nan=False)] | None = None
    confirm_seeds: Annotated[int, Field(ge=1, le=100)] = 5
    tolerance_deg: Annotated[float, Field(gt=0, le=45, allow_inf_nan=False)] = 0.5
    max_runs: Annotated[int, Field(ge=1, le=10_000)] = 30
    max_refinements: Annotated[int, Field(ge=1, le=100)] = 6
    # A lone new run (scout, top-up, retry) takes the idle slots as MPI ranks. Ranks
    # change a run's trajectory, so false keeps every run on mpi_ranks: the same
    # answer whatever --jobs or the executor.
    spread_lone_runs: bool = True
    # Once the run cache knows the material, the surrogate
    # (demcal.calibrate.surrogate.valley) places the ladder's start and aims its rungs and
    # refinements; false: the blind ladder from the case's own pair, whose answer does
    # not depend on what else the cache holds.
    surrogate: bool = True
    # With the surrogate: an answer whose β the surrogate's posterior over every run so
    # far knows as surely as confirm_seeds seeds would is taken without them
    # (demcal.calibrate.ladder.answer; coverage measured in benchmarks/bench_ladder_noise.py).
    local_answer: bool = True
    # Valley points run for real after the answer (replicates seeds each); 0 only traces.
    valley_checks: Annotated[int, Field(ge=0, le=5)] = 2

    @model_validator(mode="after")
    def _ordered(self) -> Calibration:
        if self.mu_s_min >= self.mu_s_max:
            raise ValueError("mu_s_min must be below mu_s_max")
        if self.mu_r_max is not None and self.mu_r_min >= self.mu_r_max:
            raise ValueError("mu_r_min must be below mu_r_max")
        if self.scout_seeds > self.replicates:
            raise ValueError("scout_seeds must not exceed replicates")
        return self
