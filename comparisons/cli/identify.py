"""``centroid-fe identify SCENE --model M --fit NAMES``: which continuum is the lattice."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "identify",
        help="fit continuum parameters (poisson, length, patch, offset) to a lattice",
        description=(
            "Fit parameters of one continuum model to the direct discrete equilibrium of a "
            "static SCENE by minimising rms/U of u_D - u_C at the lattice nodes: a coarse "
            "grid, then bounded least squares, then re-optimised profiles with the interval "
            "where rms stays within 1 % of its best. Writes DIR/identify.json and "
            "DIR/profiles.png. FE solutions are cached, so a rerun is fast."
        ),
    )
    p.add_argument("scene", metavar="SCENE", help="shipped scene name or path to a .toml file")
    p.add_argument(
        "--model", required=True, metavar="MODEL", help="cauchy, second_gradient or homogenized"
    )
    p.add_argument(
        "--fit",
        required=True,
        metavar="NAMES",
        help="comma-separated parameters: poisson, length, patch, offset",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        default=None,
        help="output directory (default: reports/identify/<scene>-<model>-<names>)",
    )
    p.add_argument(
        "--tolerance",
        metavar="TOL",
        type=float,
        default=None,
        help="FE tolerance relative to U (default: the scene's, tightened to 0.1 rms)",
    )
    p.add_argument("--no-cache", action="store_true", help="re-solve every FE problem")
    p.add_argument("--quiet", action="store_true", help="no result lines")
    return p


def run(args: argparse.Namespace) -> int:
    from ..identify import describe, identify, write_identification
    from ..io import check_output_dir
    from ..scenes import load_scene

    scene = load_scene(args.scene)
    names = [n.strip() for n in args.fit.split(",") if n.strip()]
    default = Path("reports/identify") / f"{scene.name}-{args.model}-{'-'.join(names)}"
    out = check_output_dir(args.out if args.out is not None else default)
    ident = identify(scene, args.model, names, cache=not args.no_cache, tolerance=args.tolerance)
    write_identification(ident, scene, out)
    if not args.quiet:
        for line in describe(ident):
            print(line, file=sys.stdout)
        print(f"-> {out}", file=sys.stdout)
    return 0
