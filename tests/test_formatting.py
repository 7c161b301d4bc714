"""One rule for numbers in every table: a float in its spec, an integer as is, no "nan"."""

import math

import numpy as np
import pytest

from demcal.core.formatting import MISSING, cell


@pytest.mark.parametrize("missing", [None, math.nan, math.inf, -math.inf, np.float64("nan")])
def test_a_missing_measurement_reads_as_a_dash(missing: object) -> None:
    assert cell(missing) == MISSING


def test_floats_follow_the_spec_and_integers_stay_whole() -> None:
    assert cell(48.3561) == "48.36"
    assert cell(np.float64(48.3561), ".1f") == "48.4"
    assert cell(0.000573, ".4g") == "0.000573"
    assert cell(300000, ".4g") == "300000"
    assert cell(np.int64(5), ".1f") == "5"


def test_text_and_flags_are_shown_as_text() -> None:
    assert cell("converged") == "converged"
    assert cell(True) == "True"
