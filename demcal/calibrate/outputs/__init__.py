"""What a calibration writes: ladder and pair tables, report.md, the pictures, the
calibrated case and the material card."""
