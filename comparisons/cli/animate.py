"""``centroid-fe animate DIR``: a GIF or MP4 of a recorded run."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._args import positive_int

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "animate",
        help="animate a recorded run (GIF, or MP4 with ffmpeg)",
        description=(
            "Animate DIR, a folder written by `centroid-fe run` for a scene that records its "
            'trajectory (record = ["trajectory"], every = k): one frame per recorded step '
            "showing the deformed lattice, the broken bonds (red stubs on the crack faces, "
            "grey for defects), the leaders (hollow once released) and a DEE inset. The type "
            "follows the --out suffix: .gif (Pillow) or .mp4 (needs ffmpeg)."
        ),
    )
    p.add_argument("dir", metavar="DIR", type=Path, help="a run output folder")
    p.add_argument(
        "--out",
        metavar="FILE",
        type=Path,
        default=None,
        help="animation file, .gif or .mp4 (default DIR/animation.gif)",
    )
    p.add_argument(
        "--fps", metavar="N", type=positive_int, default=10, help="frames per second (10)"
    )
    p.add_argument(
        "--dpi",
        metavar="N",
        type=positive_int,
        default=80,
        help="resolution of the 6.4 x 4.8 inch frames (80: 512 x 384 pixels)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no result line")
    return p


def run(args: argparse.Namespace) -> int:
    from ..export import ExportError, animate_run, output_kind, read_run
    from ..progress import progress

    if output_kind(args.dir) != "run":
        raise ExportError(f"{args.dir}: a compare output has no trajectory; animate a run folder")
    frames = read_run(args.dir)
    out = args.out if args.out is not None else args.dir / "animation.gif"
    try:
        with progress(f"animate {frames.name}", frames.n_frames, quiet=args.quiet) as bar:
            path = animate_run(frames, out, fps=args.fps, dpi=args.dpi, progress=bar)
    except OSError as e:  # permissions, disk full: nothing was left behind
        raise ExportError(f"{out}: --out: cannot write the animation ({e.strerror or e})") from e
    if not args.quiet:
        print(f"{args.dir}: {frames.n_frames} frames -> {path}", file=sys.stdout)
    return 0
