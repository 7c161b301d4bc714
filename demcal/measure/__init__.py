"""Reading what LIGGGHTS dumped and measuring it: dump files (`dump`), the four-sided
angle of repose and its readings (`repose`), a run folder's measurement (`measurement`)
and the seed and fit errors (`uncertainty`). Measurement is pure: arrays in, typed results out.

May import: scene, case, physics, core. See docs/architecture.md.
"""
