"""ParaView files of a run or a comparison: an XDMF time series or VTU files with a PVD.

Run export
    One mesh: the true elements at their reference positions ``X_k`` (3D, zero
    z) and every initial bond as a line cell. Per time step (one per recorded
    frame, the time value is the step number): point data ``displacement``
    (``x - X``, 3D) and ``dee`` (DEE per element, see :mod:`._fields`), cell
    data ``intact`` (1 intact, 0 broken). In ParaView, *Threshold* on
    ``intact`` >= 1 hides the broken bonds and *Warp By Vector* on
    ``displacement`` shows the deformed lattice.

    * ``xdmf``: ``<name>.xdmf`` with its ``<name>.h5`` (one mesh, data per step);
    * ``vtu``: ``<name>_<step>.vtu`` per step and ``<name>.pvd``, the collection
      that ParaView opens as a time series.

Compare export
    ``lattice.<ext>``: the lattice nodes ``X_k`` (vertex cells) with point data
    ``u_discrete``, every ``u_<model>`` and ``error_<model>`` = ``u_<model> -
    u_discrete``; ``fe_<model>.<ext>``: each model's FE triangles with point
    data ``displacement``. ``vtu`` adds ``compare.pvd`` listing them as parts.

Every file is made in a scratch folder first and then moved into place with
:func:`comparisons.io.write_outputs`: all files appear together or none does.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO
from xml.sax.saxutils import quoteattr

import numpy as np

from ..io import Writer, check_output_dir, write_outputs
from ._fields import bond_break_steps, bond_cells, element_dee, intact_at, pad3, reference_points
from ._load import CompareData, ExportError, RunFrames

__all__ = ["FORMATS", "run_steps", "write_run_export", "write_compare_export", "pvd_text"]

#: Export formats.
FORMATS = ("xdmf", "vtu")

Step = tuple[int, dict[str, np.ndarray], dict[str, np.ndarray]]


def run_steps(frames: RunFrames) -> Iterator[Step]:
    """``(step, point_data, cell_data)`` of every frame, computed as iterated."""
    lat = frames.lattice
    ref = lat.spacing * lat.true_indices.astype(float)
    breaks = bond_break_steps(lat, frames.broken, frames.broken_step)
    for step, x in zip(frames.steps.tolist(), frames.positions, strict=True):
        intact = intact_at(breaks, step)
        flat = x.reshape(-1, lat.dim)
        point_data = {"displacement": pad3(flat - ref), "dee": element_dee(lat, x, intact)}
        yield int(step), point_data, {"intact": intact}


def copy_writer(path: Path) -> Writer:
    def write(fh: BinaryIO) -> None:
        with open(path, "rb") as src:
            shutil.copyfileobj(src, fh, 1 << 20)

    return write


def _publish(scratch: Path, out_dir: Path, names: list[str]) -> list[Path]:
    """Move the scratch files ``names`` into ``out_dir``, all or nothing."""
    return write_outputs(out_dir, {n: copy_writer(scratch / n) for n in names})


def scratch_parent(out_dir: Path) -> Path:
    """The nearest existing folder of ``out_dir``: scratch space on the same disk."""
    d = out_dir
    while not d.exists() and d.parent != d:
        d = d.parent
    return d


def _time_series_writer():
    """meshio's XDMF time series writer, with the HDF5 file beside the ``.xdmf``.

    meshio opens the HDF5 file by bare name, i.e. in the working directory; the
    ``.xdmf`` refers to it by bare name too, so it belongs next to the ``.xdmf``.
    """
    import h5py
    from meshio.xdmf import TimeSeriesWriter

    class _Writer(TimeSeriesWriter):
        def __enter__(self):
            self.h5_filename = str(self.filename.with_suffix(".h5"))
            self.h5_file = h5py.File(self.h5_filename, "w")
            return self

    return _Writer


def pvd_text(parts: list[tuple[float, int, str]]) -> str:
    """A ParaView ``.pvd`` collection of ``(time, part, file)`` entries."""
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "  <Collection>",
    ]
    for time, part, name in parts:
        lines.append(
            f'    <DataSet timestep="{time!r}" group="" part="{int(part)}" file={quoteattr(name)}/>'
        )
    lines += ["  </Collection>", "</VTKFile>", ""]
    return "\n".join(lines)


def _targets(out: Path, fmt: str, stem: str, *, single_file_ok: bool) -> tuple[Path, str]:
    """``(folder, stem)`` of the files to write; checks the folder is usable."""
    if fmt not in FORMATS:
        raise ExportError(f"--format: {fmt!r} unknown; pick one of {list(FORMATS)}")
    suffix = out.suffix.lower()
    if suffix == ".xdmf" and single_file_ok and fmt == "xdmf":
        if out.is_dir():
            raise ExportError(f"{out}: --out: is a folder, not a .xdmf file")
        folder, stem = out.parent, out.stem
    elif suffix in (".xdmf", ".h5", ".vtu", ".pvd"):
        also = " or a .xdmf file" if single_file_ok and fmt == "xdmf" else ""
        raise ExportError(f"{out}: --out: must be a folder{also} for this export")
    else:
        folder = out
    check_output_dir(folder)
    return folder, stem


def write_run_export(
    frames: RunFrames,
    out: str | Path,
    fmt: str = "xdmf",
    *,
    stem: str = "lattice",
    progress: Callable[[int, int], None] | None = None,
) -> list[Path]:
    """Write the ParaView export of a run; return the files written.

    ``out`` is a folder (files ``<stem>.xdmf``/``.h5`` or ``<stem>_<step>.vtu``
    and ``<stem>.pvd`` inside it) or, for ``xdmf``, the ``.xdmf`` file itself.
    ``progress(done, total)`` is called after each frame.
    """
    import meshio

    folder, stem = _targets(Path(out), fmt, stem, single_file_ok=True)
    lat = frames.lattice
    points = reference_points(lat)
    cells = [("line", bond_cells(lat))]
    total = frames.n_frames
    with tempfile.TemporaryDirectory(prefix=".export-", dir=scratch_parent(folder)) as tmp:
        scratch = Path(tmp)
        names: list[str] = []
        if fmt == "xdmf":
            with _time_series_writer()(scratch / f"{stem}.xdmf") as w:
                w.write_points_cells(points, cells)
                for i, (step, pdata, cdata) in enumerate(run_steps(frames)):
                    w.write_data(float(step), point_data=pdata, cell_data=_blocks(cdata))
                    if progress is not None:
                        progress(i + 1, total)
            names = [f"{stem}.xdmf", f"{stem}.h5"]
        else:
            width = len(str(int(frames.steps[-1])))
            entries = []
            for i, (step, pdata, cdata) in enumerate(run_steps(frames)):
                name = f"{stem}_{step:0{width}d}.vtu"
                mesh = meshio.Mesh(points, cells, point_data=pdata, cell_data=_blocks(cdata))
                meshio.write(scratch / name, mesh, file_format="vtu")
                names.append(name)
                entries.append((float(step), 0, name))
                if progress is not None:
                    progress(i + 1, total)
            (scratch / f"{stem}.pvd").write_text(pvd_text(entries))
            names.append(f"{stem}.pvd")
        return _publish(scratch, folder, names)


def _blocks(cell_data: dict[str, np.ndarray]) -> dict[str, list[np.ndarray]]:
    return {k: [v] for k, v in cell_data.items()}


def _compare_meshes(data: CompareData) -> list[tuple[str, object]]:
    import meshio

    n = len(data.points)
    pdata = {"u_discrete": pad3(data.u_discrete)}
    for m, u in data.u_models.items():
        pdata[f"u_{m}"] = pad3(u)
        pdata[f"error_{m}"] = pad3(u - data.u_discrete)
    vertices = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
    out = [("lattice", meshio.Mesh(pad3(data.points), vertices, point_data=pdata))]
    for m, fe in data.meshes.items():
        mesh = meshio.Mesh(
            pad3(fe.points),
            [("triangle", fe.triangles)],
            point_data={"displacement": pad3(fe.displacement)},
        )
        out.append((f"fe_{m}", mesh))
    return out


def write_compare_export(data: CompareData, out: str | Path, fmt: str = "xdmf") -> list[Path]:
    """Write the ParaView export of a comparison into the folder ``out``; return the files."""
    import meshio

    folder, _ = _targets(Path(out), fmt, "compare", single_file_ok=False)
    with tempfile.TemporaryDirectory(prefix=".export-", dir=scratch_parent(folder)) as tmp:
        scratch = Path(tmp)
        names: list[str] = []
        entries = []
        for part, (stem, mesh) in enumerate(_compare_meshes(data)):
            if fmt == "xdmf":
                meshio.write(scratch / f"{stem}.xdmf", mesh, file_format="xdmf")
                names += [f"{stem}.xdmf", f"{stem}.h5"]
            else:
                meshio.write(scratch / f"{stem}.vtu", mesh, file_format="vtu")
                names.append(f"{stem}.vtu")
                entries.append((0.0, part, f"{stem}.vtu"))
        if fmt == "vtu":
            (scratch / "compare.pvd").write_text(pvd_text(entries))
            names.append("compare.pvd")
        return _publish(scratch, folder, names)
