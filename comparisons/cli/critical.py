"""``centroid-fe critical SCENE``: the critical threshold and the almost-steady plateau.

Bisection on ``s_f`` (:func:`discrete.crack_study.critical_threshold`) between a
stable and a splitting outcome, each evaluation one run of ``--steps`` steps,
to ``--tol`` (default 1e-4). With ``--study`` the bracket is refined further
(to ``--fine-tol``, default 1e-12, so the distances of the study are well
resolved), then ``s_f = s_c - delta`` is run for every ``--deltas`` value and
the plateau duration (time from the leaders' stop to the abrupt opening,
:func:`discrete.crack.plateau`) is fitted by a power law and a logarithmic law
(:func:`discrete.crack_study.fit_growth`). Writes ``DIR/critical.json`` (and
``DIR/plateau.pdf`` with ``--figures``) atomically.
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["add_parser", "run", "critical_document"]


def _deltas(text: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers (got {text!r})"
        ) from None
    if not vals or any(not (v > 0) for v in vals):
        raise argparse.ArgumentTypeError(f"every delta must be > 0 (got {text!r})")
    return vals


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "critical",
        help="critical fracture threshold by bisection, plateau growth near it",
        description=(
            "Bisection on the fracture threshold of SCENE between --stable and --splitting "
            "(one run of --steps steps per evaluation) to --tol; with --study, the plateau "
            "duration for s_f = s_c - delta and its fitted growth law. Writes DIR/critical.json."
        ),
    )
    p.add_argument("scene", metavar="SCENE", help="shipped scene name or path to a .toml file")
    p.add_argument("--stable", type=float, required=True, help="a threshold whose body stays whole")
    p.add_argument("--splitting", type=float, required=True, help="a threshold whose body splits")
    p.add_argument("--steps", type=int, default=3000, help="steps per run (default 3000)")
    p.add_argument("--tol", type=float, default=1e-4, help="bracket width (default 1e-4)")
    p.add_argument("--study", action="store_true", help="also measure the plateau growth")
    p.add_argument("--fine-tol", type=float, default=1e-12, help="bracket width for the study")
    p.add_argument(
        "--deltas",
        type=_deltas,
        default=tuple(10.0**-k for k in range(2, 11)),
        help="distances s_c - s_f of the study (default 1e-2,...,1e-10)",
    )
    p.add_argument(
        "--out", metavar="DIR", type=Path, default=None, help="default reports/critical/<name>"
    )
    p.add_argument("--figures", action="store_true", help="also write plateau.pdf (with --study)")
    p.add_argument("--quiet", action="store_true", help="no result lines")
    return p


def _fit_doc(fit: Any) -> dict | None:
    if fit is None:
        return None
    return {
        "power": {"A": fit.power[0], "g": fit.power[1], "rms": fit.rms_power},
        "logarithmic": {
            "c": fit.logarithmic[0],
            "b": fit.logarithmic[1],
            "rms": fit.rms_logarithmic,
        },
        "steps_per_decade": fit.logarithmic[1] * float(np.log(10.0)),
        "best": fit.best,
    }


def critical_document(search: Any, study: Any | None = None, fine: Any | None = None) -> dict:
    """The JSON document of ``critical.json``."""
    doc: dict[str, Any] = {
        "critical": search.threshold,
        "stable": search.stable,
        "splitting": search.splitting,
        "width": search.width,
        "steps": search.steps,
        "evaluations": [
            {"threshold": s, "split": sp, "split_step": st} for s, sp, st in search.evaluations
        ],
    }
    if fine is not None:
        doc["fine"] = {
            "critical": fine.threshold,
            "stable": fine.stable,
            "splitting": fine.splitting,
        }
    if study is not None:
        doc["study"] = {
            "critical": study.critical,
            "t_stop": study.t_stop,
            "delta": [float(d) for d in study.delta],
            "threshold": [float(s) for s in study.thresholds],
            "t_open": list(study.t_open),
            "duration": list(study.duration),
            "split_step": list(study.split_step),
            "fit": _fit_doc(study.fit),
            "fit_split": _fit_doc(study.fit_split),
        }
    return doc


def run(args: argparse.Namespace) -> int:
    from discrete.crack import CrackError
    from discrete.crack_study import critical_threshold, plateau_study

    from ..errors import UserError
    from ..io import bytes_writer, check_output_dir, json_writer, write_outputs
    from ..provenance import provenance
    from ..scenes import load_scene

    scene = load_scene(args.scene)
    where = scene.source or scene.name
    if scene.model.fracture is None:
        raise UserError(f"{where}: fracture: the scene has no [fracture] table")
    if args.steps < 1 or not (args.tol > 0) or not (args.fine_tol > 0):
        raise UserError("--steps must be >= 1 and --tol, --fine-tol > 0")
    out = check_output_dir(
        args.out if args.out is not None else Path("reports/critical") / scene.name
    )
    try:
        search = critical_threshold(
            scene.model,
            stable=args.stable,
            splitting=args.splitting,
            steps=args.steps,
            tol=args.tol,
        )
        fine = study = None
        if args.study:
            fine = critical_threshold(
                scene.model,
                stable=search.stable,
                splitting=search.splitting,
                steps=args.steps,
                tol=args.fine_tol,
                max_evaluations=200,
            )
            direction = -1.0 if fine.splitting < fine.stable else 1.0
            s_c = fine.stable  # the last stable value: every s_c - delta lies on the splitting side
            study = plateau_study(
                scene.model, s_c, args.deltas, steps=args.steps, direction=direction
            )
    except CrackError as e:
        raise UserError(f"{where}: fracture.threshold: {e}") from e
    doc = critical_document(search, study, fine)
    doc["provenance"] = provenance(scene.raw)
    files = {"critical.json": json_writer(doc)}
    if args.figures and study is not None:
        from ..figures import figure_style, plateau_figure

        with figure_style():
            buf = io.BytesIO()
            plateau_figure(study, title=scene.name).savefig(buf, format="pdf")
        files["plateau.pdf"] = bytes_writer(buf.getvalue())
    write_outputs(out, files)
    if not args.quiet:
        print(
            f"{scene.name}: critical s_f = {search.threshold:.6f} "
            f"(stable {search.stable:.6f}, splits {search.splitting:.6f}; "
            f"{len(search.evaluations)} runs of {search.steps} steps)",
            file=sys.stdout,
        )
        if study is not None and study.fit is not None:
            f = study.fit
            print(
                f"plateau: {f.logarithmic[0]:.4g} + {f.logarithmic[1]:.4g} ln(1/delta) "
                f"(rms {f.rms_logarithmic:.2g}) vs {f.power[0]:.4g} delta^-{f.power[1]:.3g} "
                f"(rms {f.rms_power:.2g}): {f.best} fits better -> {out}",
                file=sys.stdout,
            )
    return 0
