"""``centroid-fe run SCENE``: run one scene, write ``result.npz`` and ``summary.json``."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from ._args import positive_int

__all__ = ["add_parser", "run"]

logger = logging.getLogger(__name__)


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "run",
        help="run a scene's discrete model and write its results",
        description=(
            "Run the discrete model of SCENE (a shipped scene name, see `centroid-fe scenes`, "
            "or a path to a TOML file) and write DIR/result.npz and DIR/summary.json "
            "atomically: a failed or interrupted run leaves nothing behind."
        ),
    )
    p.add_argument("scene", metavar="SCENE", help="shipped scene name or path to a .toml file")
    p.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        default=None,
        help="output directory (default: reports/runs/<scene name>)",
    )
    p.add_argument(
        "--steps",
        metavar="N",
        type=positive_int,
        default=None,
        help="run exactly N time steps instead of the scene's [run] (e.g. a quick check)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no result line")
    return p


def run(args: argparse.Namespace) -> int:
    from ..engine import run_scene, with_steps, write_run
    from ..errors import RunFailed
    from ..io import check_output_dir
    from ..progress import progress
    from ..scenes import load_scene

    scene = load_scene(args.scene)
    if args.steps is not None:
        scene = with_steps(scene, args.steps)
    out = check_output_dir(args.out if args.out is not None else Path("reports/runs") / scene.name)
    total = scene.run.steps if scene.run.steps is not None else scene.run.max_steps
    quiet = args.quiet or scene.run.method == "direct"  # one sparse solve: nothing to show
    with progress(scene.name, total, quiet=quiet) as bar:
        outcome = run_scene(scene, progress=bar)
    try:
        write_run(outcome, out, steps_override=args.steps)
    except OSError as e:  # disk full, permissions: nothing was left behind
        raise RunFailed(f"{out}: --out: cannot write the results ({e.strerror or e})") from e
    if not args.quiet:
        t = f"t = {outcome.t}"
        if outcome.method == "direct":
            t = f"equilibrium (direct, leaders held from t = {outcome.t})"
        eq = ""
        if outcome.equilibrium_reached is False:
            eq = ", equilibrium NOT reached"
        print(
            f"{scene.name}: {t}, DEE = {outcome.final_dee:.6g}, "
            f"broken = {len(outcome.broken)}{', split' if outcome.split else ''}{eq} -> {out}",
            file=sys.stdout,
        )
    return 0
