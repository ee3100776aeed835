"""Particle snapshots of a run file as VTK: one ``.vtu`` per frame (meshio) and a ``.pvd`` collection.

Points are the particles, as vertex cells: at z = 0 for a 2-D run (``velocity`` with w = 0), at their x, y, z
for a 3-D one (the run file's ``particle_z``, ``particle_w``). Point data: ``velocity`` (3 components),
``pressure``, ``phase`` (0 fluid, 1 solid, 2 wall) and ``body`` (index into the run file's bodies, −1 for
fluid and wall). The ``.pvd`` index (a small XML file; meshio does not write it) lists every frame with
its time, for ParaView. Every file is written under a temporary name and renamed when complete.
"""

from __future__ import annotations

import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .atomic import atomic_path, write_text_atomic


class ExportError(Exception):
    pass


def export_vtk(run_path: str | os.PathLike, out_dir: str | os.PathLike) -> tuple[Path, list[Path]]:
    """Write ``out_dir/<stem>_NNNN.vtu`` for every frame and ``out_dir/<stem>.pvd``; returns (pvd, vtus)."""
    import meshio

    from .runfile import read_run_file

    run_path, out_dir = Path(run_path), Path(out_dir)
    ds = read_run_file(run_path)
    try:
        n_frame = ds.sizes.get("frame", 0)
        if n_frame == 0:
            raise ExportError(f"{run_path}: the run file has no particle frames (output.particle_frames was false)")
        out_dir.mkdir(parents=True, exist_ok=True)
        stem = run_path.stem if run_path.name != "run.nc" else (run_path.parent.name or "run")
        stem = "".join(ch if ch.isalnum() or ch in "._=-" else "_" for ch in stem)
        phase = np.asarray(ds["particle_phase"].values, np.int32)
        body = np.asarray(ds["particle_body"].values, np.int32)
        n = phase.shape[0]
        cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
        times = np.asarray(ds["frame_time"].values, float)
        three_d = "particle_z" in ds.variables
        written = []
        for k in range(n_frame):
            one = lambda name: np.asarray(ds[name][k].values, float)  # one frame read, not the whole array  # noqa: E731
            z, w = (one("particle_z"), one("particle_w")) if three_d else (np.zeros(n), np.zeros(n))
            points = np.column_stack([one("particle_x"), one("particle_y"), z])
            velocity = np.column_stack([one("particle_u"), one("particle_v"), w])
            mesh = meshio.Mesh(points, cells, point_data={
                "velocity": velocity, "pressure": one("particle_p"), "phase": phase, "body": body})
            path = out_dir / f"{stem}_{k:04d}.vtu"
            with atomic_path(path, suffix=".vtu") as tmp:
                meshio.write(tmp, mesh, file_format="vtu")
            written.append(path)
    finally:
        ds.close()
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    for t, path in zip(times, written):
        lines.append(f'    <DataSet timestep="{t:.10g}" group="" part="0" file={quoteattr(path.name)}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    pvd = out_dir / f"{stem}.pvd"
    write_text_atomic(pvd, "\n".join(lines))
    return pvd, written


__all__ = ["export_vtk", "ExportError"]
