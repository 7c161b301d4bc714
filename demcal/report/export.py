"""`demcal export`: a run's grains and flow box as VTK files that ParaView opens.

RUN_DIR/vtk/ gets ``grains_final.vtp`` (the final state: one point per sphere with
radius, velocity, angular velocity, mass and body id; in ParaView, a Point Gaussian
or Glyph filter scaled by ``radius`` draws the spheres), ``grains_NNNNNNNNN.vtp`` for
each step of a time series when the run dumped one (``run.snapshot_interval_s``;
ParaView opens the numbered files as one series), and the plate, the
opened gates and the walls, one file each in ``box/``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from demcal.core.atomic import write_bytes_atomic
from demcal.core.errors import SetupError
from demcal.core.folders import make_folder
from demcal.core.output_paths import output_dir
from demcal.measure.dump import read_dump
from demcal.report.scene3d import box_meshes, grains_mesh
from demcal.run.rundir import RunDir
from demcal.scene.plan import plan_scene

EXPORT_FOLDER = "vtk"


def export_run(run_dir: str | Path, out_dir: str | Path | None = None) -> list[Path]:
    """Write the VTK files of a run (see the module docstring); return their paths."""
    folder = RunDir(Path(run_dir))
    out = output_dir(out_dir) if out_dir is not None else folder.path / EXPORT_FOLDER
    scene = plan_scene(folder.load().case)
    final = read_dump(folder.final_dump)[-1]  # DumpError before any folder is made
    make_folder(out, "VTK folder")
    written = [_save(grains_mesh(final), out / "grains_final.vtp")]
    for path in folder.series_dumps():  # each named by its step below
        for snapshot in read_dump(path):
            name = f"grains_{snapshot.timestep:09d}.vtp"
            written.append(_save(grains_mesh(snapshot), out / name))
    make_folder(out / "box", "VTK folder")
    for name, mesh in box_meshes(scene).items():
        written.append(_save(mesh, out / "box" / f"{name}.vtp"))
    return written


def _save(mesh: Any, path: Path) -> Path:
    """The mesh as a VTK XML file, made in memory and written by Python atomically: VTK's
    own file writer aborts the process when the disk or a file-size limit stops it."""
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    writer = vtkXMLPolyDataWriter()
    writer.SetInputData(mesh)
    writer.SetDataModeToBinary()
    writer.WriteToOutputStringOn()
    if not writer.Write():
        raise SetupError(f"{path}: VTK could not encode the mesh")
    write_bytes_atomic(path, writer.GetOutputString().encode())  # base64 inline: text
    return path
