"""Physics without I/O: contact-mechanics formulas (Rayleigh and Hertz times, moduli,
rolling-friction conventions, cohesion) and grain shapes (spheres, Forma 1–4 and user
clumps: volume, surface, sphericity, multisphere templates). SI units throughout.

May import: nothing of demcal. See docs/architecture.md.
"""
