"""``centroid-fe export DIR``: ParaView files (XDMF or VTU/PVD) of a run or compare output."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "export",
        help="write ParaView files (XDMF time series or VTU + PVD) of a run or compare output",
        description=(
            "Export DIR, a folder written by `centroid-fe run` (result.npz, summary.json) or "
            "`centroid-fe compare` (compare.npz, metrics.json, fe_<model>.npz), for ParaView. "
            "A run becomes one mesh: the true elements at their reference positions and every "
            "initial bond as a line, with point data `displacement` (x - X) and `dee` (half the "
            "DEE terms of each element's first-neighbour pairs) and cell data `intact` (0 once "
            "the bond broke), one time step per recorded frame (a run recorded with "
            'record = ["trajectory"], every = k gives steps 0, k, 2k, ... and the last; '
            "otherwise only the final state). Threshold on `intact` hides the broken bonds; "
            "Warp By Vector on `displacement` shows the deformed lattice. A comparison becomes "
            "the lattice nodes (u_discrete, u_<model>, error_<model>) and each FE mesh with "
            "its displacement. All files appear together or none does."
        ),
    )
    p.add_argument("dir", metavar="DIR", type=Path, help="a run or compare output folder")
    p.add_argument(
        "--format",
        choices=("xdmf", "vtu"),
        default="xdmf",
        help="xdmf: one XDMF file with its HDF5 data (default); vtu: one .vtu per step and "
        "a .pvd collection",
    )
    p.add_argument(
        "--out",
        metavar="PATH",
        type=Path,
        default=None,
        help="output folder (default DIR/export); for a run with --format xdmf also the "
        ".xdmf file itself (its .h5 goes beside it)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no result line")
    return p


def run(args: argparse.Namespace) -> int:
    from ..export import (
        ExportError,
        output_kind,
        read_compare,
        read_run,
        write_compare_export,
        write_run_export,
    )
    from ..progress import progress

    kind = output_kind(args.dir)
    out = args.out if args.out is not None else args.dir / "export"
    try:
        if kind == "run":
            frames = read_run(args.dir)
            with progress(f"export {frames.name}", frames.n_frames, quiet=args.quiet) as bar:
                paths = write_run_export(frames, out, args.format, progress=bar)
            what = f"{frames.n_frames} step{'s' if frames.n_frames != 1 else ''}"
        else:
            data = read_compare(args.dir)
            paths = write_compare_export(data, out, args.format)
            n = len(data.meshes)
            what = f"lattice and {n} FE mesh{'es' if n != 1 else ''}"
    except OSError as e:  # permissions, disk full: write_outputs has left nothing behind
        raise ExportError(f"{out}: --out: cannot write the export ({e.strerror or e})") from e
    if not args.quiet:
        print(f"{args.dir}: {kind} export ({what}) -> {paths[0].parent}", file=sys.stdout)
    return 0
