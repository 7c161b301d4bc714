"""Primitives every stage uses: the error family, atomic writes, the one door input
files come through, locks, output-path checks, shipped-data paths, number formatting and
figures written without a display.

May import: nothing of demcal (the standard library and third-party packages only).
See docs/architecture.md.
"""
