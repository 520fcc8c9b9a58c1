"""``centroid-fe report``: the PDF report of the whole paper catalogue."""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "report",
        help="build the PDF report (every catalogue row of the paper)",
        description=(
            "Run every scene of the paper catalogue, compare with the continuum models, and "
            "write one PDF typeset with Typst: a title block with versions, a contents page, "
            "the model's equations, a summary of every verdict, one section per figure of the "
            "paper and an appendix of every metric (also written as report-metrics.csv beside "
            "the PDF). Discrete runs and "
            "FE solutions are cached (.cache/centroid-fe or $CENTROID_FE_CACHE), and so is each "
            "figure's drawing, so a second run only redraws what changed. Exit code 1 if a "
            "section could not be built."
        ),
    )
    p.add_argument(
        "--out", default="reports/report.pdf", help="PDF to write (default: %(default)s)"
    )
    p.add_argument(
        "--tiny",
        action="store_true",
        help="small fast configuration for CI (coarse fixed FE meshes)",
    )
    p.add_argument("--no-cache", action="store_true", help="recompute instead of reusing caches")
    p.add_argument(
        "--gallery",
        metavar="DIR",
        help="also write the README gallery PNGs (~100 dpi, < 150 KB each) into DIR",
    )
    p.add_argument(
        "--only",
        action="append",
        metavar="TEXT",
        help="build only sections whose title contains TEXT (repeatable)",
    )
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="processes drawing the figures not in the cache (default: one per core; "
        "1: draw them in the main process and solve nothing ahead)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def run(args: argparse.Namespace) -> int:
    from ..report import ReportConfig, build_report

    config = ReportConfig(
        tiny=args.tiny,
        use_cache=not args.no_cache,
        progress=False if args.quiet else None,
        only=tuple(args.only) if args.only else None,
        workers=args.workers,
    )
    build = build_report(args.out, config, gallery=args.gallery)
    verdicts = {True: "holds", False: "does not hold", None: "no verdict"}
    for s in build.sections:
        state = f"ERROR {s.error}" if s.error else verdicts[s.verdict]
        print(f"{s.title}: {state}")
    print(f"wrote {build.path} ({build.pages} pages, {build.seconds:.1f} s)")
    if args.gallery:
        print(f"gallery images in {args.gallery}")
    if build.failed:
        print(
            f"centroid-fe: {len(build.failed)} section(s) failed: {build.failed}", file=sys.stderr
        )
        return 1
    return 0
