"""``centroid-fe compare SCENE``: discrete equilibrium vs continuum models, metrics, figures."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from ._formats import add_format_option

__all__ = ["add_parser", "run", "figure_files"]

logger = logging.getLogger(__name__)


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number (got {text!r})") from None
    if not v > 0 or v != v or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive finite number (got {text!r})")
    return v


def add_parser(subparsers) -> argparse.ArgumentParser:
    from continuum import model_names

    p = subparsers.add_parser(
        "compare",
        help="compare a scene's discrete equilibrium with its continuum models",
        description=(
            "Solve SCENE's discrete model to equilibrium (directly when possible), build the "
            "continuum problems of its [continuum] table from the same leaders, and write "
            "DIR/compare.npz (points, u_discrete, u_<model>), DIR/metrics.json (rms, max, "
            "boundary Hausdorff / U, convexity defects, FE error estimate of each) and the "
            "figures. FE solutions are cached (see $CENTROID_FE_CACHE)."
        ),
    )
    p.add_argument("scene", metavar="SCENE", help="shipped scene name or path to a .toml file")
    p.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        default=None,
        help="output directory (default: reports/compare/<scene name>)",
    )
    p.add_argument(
        "--models",
        nargs="+",
        metavar="MODEL",
        default=None,
        help=(
            "continuum models to compare (default: the scene's), by their names in the "
            f"continuum registry: {', '.join(model_names())}"
        ),
    )
    p.add_argument(
        "--tolerance",
        type=_positive_float,
        default=None,
        metavar="TOL",
        help="target FE error relative to U (default: the scene's)",
    )
    p.add_argument(
        "--radius",
        type=_positive_float,
        default=None,
        metavar="R",
        help="radius around each loaded vertex for the local convexity defect, units of a "
        "(default 3)",
    )
    p.add_argument(
        "--boundary-refine",
        type=int,
        default=1,
        metavar="N",
        help="sample the FE boundary N times per lattice boundary segment (default 1: the nodes)",
    )
    p.add_argument("--no-cache", action="store_true", help="solve every FE problem afresh")
    p.add_argument("--no-figures", action="store_true", help="write only compare.npz/metrics.json")
    add_format_option(p, "the metrics on stdout")
    p.add_argument("--quiet", action="store_true", help="print nothing (files are still written)")
    return p


def figure_files(cmp) -> dict:
    """Figures of a comparison as ``{file name: writer}``, rendered now (one place to wire them).

    ``overlay.pdf``: the deformed lattice over each FE deformed mesh coloured by
    ``|u|`` (paper Fig 8), from :func:`comparisons.figures.overlay_figure`.
    """
    import io

    from ..figures import FEField, figure_style, grid_shape, overlay_figure
    from ..io import bytes_writer

    fields = {}
    for name, fe in cmp.fe.items():
        if fe.mesh_points is not None:
            fields[name] = FEField(fe.mesh_points, fe.mesh_triangles, fe.mesh_u, label=name)
        else:
            fields[name] = cmp.u_models[name]
    ny = grid_shape(cmp.points)[1]
    loaded = [int(i) * ny + int(j) for i, j in cmp.metrics["loaded_vertices"]]
    leaders = (cmp.points + cmp.u_discrete)[loaded]  # the loaded vertices are leaders
    buf = io.BytesIO()
    with figure_style():  # drawn and saved in the report's style
        fig = overlay_figure(cmp.points, cmp.u_discrete, fields, title=cmp.scene, leaders=leaders)
        fig.savefig(buf, format="pdf")
    return {"overlay.pdf": bytes_writer(buf.getvalue())}


def _summary(cmp) -> str:
    m = cmp.metrics
    d = m["discrete"]
    lines = [
        f"{cmp.scene}: U = {m['U']:.4g}, t = {m['time']:g}, discrete {d['method']}, "
        f"convexity defect {d['convexity_defect']:.4g} a"
    ]
    lines.append(
        f"{'model':16s} {'rms/U':>10s} {'max/U':>10s} {'haus/U':>10s} "
        f"{'defect/a':>10s} {'FE err':>9s} {'level':>5s} {'cached':>6s}"
    )
    for name, mm in m["models"].items():
        fe = mm["fe"]
        lines.append(
            f"{name:16s} {mm['rms']:10.4g} {mm['max']:10.4g} {mm['hausdorff']:10.4g} "
            f"{mm['convexity_defect']:10.4g} {fe['error_estimate']:9.2g} {fe['level']:5d} "
            f"{'yes' if fe['cached'] else 'no':>6s}"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from ..engine import FECache, compare_scene, write_comparison
    from ..io import check_output_dir
    from ..scenes import load_scene

    scene = load_scene(args.scene)
    out = check_output_dir(
        args.out if args.out is not None else Path("reports/compare") / scene.name
    )
    from ..engine import RADIUS, ComparisonError

    if args.boundary_refine < 1:
        raise ComparisonError(f"--boundary-refine must be >= 1 (got {args.boundary_refine})")
    cmp = compare_scene(
        scene,
        models=args.models,
        tolerance=args.tolerance,
        cache=FECache(enabled=not args.no_cache),
        radius=RADIUS if args.radius is None else args.radius,
        boundary_refine=args.boundary_refine,
    )
    figures = {} if args.no_figures else figure_files(cmp)
    paths = write_comparison(cmp, out, extra=figures)  # data and figures: all or nothing
    if args.quiet:
        return 0
    written = f"-> {', '.join(str(p) for p in paths)}"
    if args.format == "table":
        print(_summary(cmp), file=sys.stdout)
        print(written, file=sys.stdout)
        return 0
    from ._formats import (
        COMPARE_COLUMNS,
        comparison_document,
        comparison_rows,
        csv_text,
        json_text,
    )

    if args.format == "csv":
        print(csv_text(COMPARE_COLUMNS, comparison_rows(cmp)), file=sys.stdout)
    else:
        print(json_text(comparison_document(cmp)), file=sys.stdout)
    print(written, file=sys.stderr)  # stdout holds the document only
    return 0
