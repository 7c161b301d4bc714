"""Running a calibration's points: the evaluator (seeds, retries, budget, journal), the
local model it consults, and the progress it says."""
