"""demcal: calibrate DEM material parameters against the flow-box angle of repose."""

__version__ = "0.1.0"
