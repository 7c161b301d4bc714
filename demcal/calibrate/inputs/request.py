"""What a user asks of a calibration (`CalibrationRequest`), and where its folder goes
by default."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from demcal.calibrate.inputs.lab_targets import TargetUncertainty
from demcal.case import Case
from demcal.run.executor import ExecutorKind


@dataclass(frozen=True)
class SecondTarget:
    """A target beside β from the same run (`demcal.measure.bed`): ``observable`` is
    ``bed_bulk_density_kg_m3``, ``bed_porosity`` or ``retained_fraction``."""

    observable: str
    value: float


@dataclass(frozen=True)
class CalibrationRequest:
    """What the user asked for (CLI options override the case's ``calibration`` section)."""

    case: Case
    target: float
    source: str = "case"  # where the case came from, for the outputs' comments
    out_dir: Path | None = None
    runs_dir: Path = Path("runs")
    jobs: int = 1
    fresh: bool = False
    oversubscribe: bool = False
    executor: ExecutorKind = "local"
    scheduler: str | None = None
    # where the target came from (`demcal.calibrate.inputs.targets`), and the journals of the other
    # targets of the same material (`demcal.calibrate.drivers.many`), whose runs the surrogate
    # shares
    target_source: str = "given"
    shared_journals: tuple[Path, ...] = ()
    pictures: bool = True  # ladder.png and valley.png (tests of the logic go without)
    # a second target: then μs and μr are both unknowns (`demcal.calibrate.joint.model`)
    second: SecondTarget | None = None
    # the target's own scatter (lab heaps, photos): it widens the answer's intervals
    # (`demcal.calibrate.inputs.lab_targets`); None: the target is taken as exact
    target_uncertainty: TargetUncertainty | None = None
    # the 95 % half-widths (± μs, ± μr) a two-number answer must be within to pin the
    # pair; None: an eighth of the bounds (`demcal.calibrate.surrogate.identifiability`)
    precision: tuple[float, float] | None = None

    def settings_sha256(self) -> str:
        """The hash of what decides a calibration's path besides its journal's header
        (the case's ``calibration`` settings: budget, seeds, tolerance, bounds): a
        finished calibration asked again with the same is finished
        (`demcal.calibrate.record.folder.CalibrationDir.finished`)."""
        settings: dict[str, object] = self.case.calibration.model_dump(mode="json")
        if self.target_uncertainty is not None:  # the answer's intervals depend on it
            settings["target_uncertainty"] = dataclasses.asdict(self.target_uncertainty)
        if self.precision is not None:  # whether the answer pins the pair depends on it
            settings["precision"] = list(self.precision)
        text = json.dumps(settings, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()


Progress = Callable[[str], None]


def default_out_dir(name: str, target: float, second: SecondTarget | None = None) -> Path:
    if second is None:
        return Path("calibrations") / f"{name}_{target:g}deg"
    return Path("calibrations") / f"{name}_{target:g}deg_{second.observable}_{second.value:g}"
