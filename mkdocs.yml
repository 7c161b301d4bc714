site_name: demcal
site_description: Calibrate DEM material parameters against the flow-box angle of repose, driving the real LIGGGHTS
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - User guide:
      - Commands: guide/commands.md
      - Case files: guide/cases.md
      - Comparing with EDEM and papers: guide/comparing.md
      - Calibration, the valley and the material card: guide/calibration.md
      - Photos of a lab heap: photos.md
      - Studies: guide/studies.md
      - Run folders and statuses: guide/runs.md
      - Many runs and a cluster: cluster.md
  - The scene and procedure: flowbox.md
  - The shear cell: shear_cell.md
  - Architecture: architecture.md
  - Benchmarks: benchmarks.md
  - Validation:
      - Against the thesis and Zhou: validation.md
      - Two observables, one pair: two_observables.md
      - The thesis's workflow: thesis_workflow.md
      - Fidelity, thesis spheres: fidelity_thesis_spheres.md
      - Fidelity, glass spheres: fidelity_glass_spheres.md
      - The time step at the bounds: time_step.md
      - A calibration of glass spheres: calibration_glass_spheres.md
  - Changes and decisions: changelog.md
