"""Pictures and reports from finished runs and folders, never by re-measuring: heap
pictures (`render`, `scene3d`), VTK export (`export`) and the HTML reports (`html`).

May import: studies, calibrate, run, measure, scene, case, physics, core.
See docs/architecture.md.
"""
