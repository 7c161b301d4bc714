"""Planning one run of a case: its grain, contact models, time step, stages, MPI grid and
LIGGGHTS seeds (`plan`), the deck rendered from templates/ (`deck`), and the soundness
checks of a plan and of a finished run (`checks`).

Owns: `Scene`, `Grain`, the rendered deck text. Knows nothing of running LIGGGHTS.
May import: case, physics, core. See docs/architecture.md.
"""
