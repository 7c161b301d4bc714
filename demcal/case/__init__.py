"""Flow-box cases: the schema (`sections`, `model`), the YAML loader (`yaml_io`,
`loading`), the ``--set`` language of the command line (`overrides`), and what a
case costs (`cost`)."""

from demcal.case.calibration_settings import Calibration
from demcal.case.cost import grain_shape, run_cost
from demcal.case.loading import load_case, read_case_data
from demcal.case.model import Case, case_from_dict

__all__ = [
    "Calibration",
    "Case",
    "case_from_dict",
    "grain_shape",
    "load_case",
    "read_case_data",
    "run_cost",
]
