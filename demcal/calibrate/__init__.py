"""Calibrating frictions against a target angle: the friction ladder (`ladder`, pure, on
an injected evaluation), its rungs and tolerance (`rungs`), measuring a point over seeds
(`evaluate`), the journal, the calibration folder (`calibration`, `many`), targets read
from a run (`targets`), the valley's surrogate and its picture (`valley`,
`valley_report`), the material card and the ladder report.

Owns: calibration folders (``calibrations/<name>/``). May import: run, measure, scene,
case, physics, core. See docs/architecture.md.
"""
