"""Studies over many runs: what every study shares (`study`), sweeps, the fidelity
study of the time step and particle count, and the validation against the thesis and Zhou
(`validation`, its tables and its report).

Owns: study folders (``studies/<name>/``). May import: calibrate, run, measure, scene,
case, physics, core. See docs/architecture.md.
"""
