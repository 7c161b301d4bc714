"""Calibrating frictions against a target angle (and a second number), by stage: what a
calibration is asked (`inputs`), the pure models (`ladder`, `surrogate`), what it keeps
(`record`), running its points (`execution`), the valley checked (`checks`), two
numbers (`joint`), what it writes (`outputs`) and the calibrations end to end
(`drivers`). An inner import-linter contract holds that order.

Owns: calibration folders (``calibrations/<name>/``). May import: run, measure, scene,
case, physics, core. See docs/architecture.md.
"""
