"""``centroid-fe crack SCENE``: crack measures and Griffith quantities of a fracture scene.

Runs the scene (recording the energy and the broken bonds), then writes

* ``DIR/crack.json`` -- final broken count (defects / by the load), crack
  length and tip, split step, last break, the plateau after the leaders stop,
  and the Griffith table (:mod:`comparisons.engine._griffith`) against the same load
  without fracture;
* ``DIR/crack.npz`` -- the histories: ``steps``, ``broken_count``,
  ``load_broken_count``, ``length``, ``tip``, ``components``, ``energy``, and
  the run's ``broken`` / ``broken_step`` / ``broken_energy``;
* with ``--figures``: ``crack_energy.pdf``, ``crack_lattice.pdf`` and (if the
  scene records a trajectory) ``crack_snapshots.pdf``.

All files are written atomically, together.
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["add_parser", "run", "crack_report"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "crack",
        help="crack measures and Griffith quantities of a fracture scene",
        description=(
            "Run the fracture scene SCENE and write DIR/crack.json (broken count, crack "
            "length and tip, split step, plateau, Griffith table against the same load "
            "without fracture) and DIR/crack.npz (the histories); --figures adds PDFs."
        ),
    )
    p.add_argument("scene", metavar="SCENE", help="shipped scene name or path to a .toml file")
    p.add_argument(
        "--out", metavar="DIR", type=Path, default=None, help="default reports/crack/<name>"
    )
    p.add_argument("--steps", metavar="N", type=int, default=None, help="run exactly N steps")
    p.add_argument(
        "--side",
        choices=("bottom", "top", "left", "right"),
        default=None,
        help="edge the crack starts from (default: nearest to the first breaks)",
    )
    p.add_argument("--no-griffith", action="store_true", help="skip the Griffith table")
    p.add_argument("--figures", action="store_true", help="also write the PDF figures")
    p.add_argument("--quiet", action="store_true", help="no result lines")
    return p


def crack_report(
    scene: Any, result: Any, *, side: str | None = None, griffith: bool = True
) -> dict:
    """The JSON document of ``crack.json`` (plain numbers) and the history object."""
    from discrete.crack import CrackError, crack_history, leaders_stop, plateau

    from ..engine import GriffithError, griffith_for_model

    model = scene.model
    lat = model.lattice
    h = crack_history(lat, result, side=side)
    try:
        t_stop = leaders_stop(model)
    except CrackError:  # a leader that moves forever: no stop, no plateau
        t_stop = None
    p = plateau(result.broken_step, t_stop, h.split_step) if t_stop is not None else None
    doc: dict[str, Any] = {
        "scene": scene.name,
        "threshold": float(model.fracture.threshold),
        "t": int(result.t),
        "broken": int(h.broken_count[-1]),
        "defects": int(h.broken_count[0]),
        "broken_by_load": int(h.load_broken_count[-1]),
        "side": h.side,
        "crack_length": float(h.length[-1]),
        "tip": None if np.isnan(h.tip[-1]).any() else [float(c) for c in h.tip[-1]],
        "split": h.split_step is not None,
        "split_step": h.split_step,
        "last_break": h.growth_stopped(),
        "leaders_stop": t_stop,
        "plateau": {
            "t_open": None if p is None else p.t_open,
            "duration": None if p is None or not np.isfinite(p.duration) else p.duration,
            "quiet": None if p is None or not np.isfinite(p.quiet) else p.quiet,
        },
        "final_dee": float(result.energy[-1]) if result.energy is not None else None,
    }
    if griffith and lat.dim == 2:
        try:
            g = griffith_for_model(model, result)
            doc["griffith"] = {k: _num(v) for k, v in g.as_dict().items()}
        except (GriffithError, ValueError) as e:
            doc["griffith"] = {"unavailable": str(e)}
    return {"doc": doc, "history": h, "plateau": p}


def _num(v: Any) -> Any:
    if isinstance(v, float | np.floating):
        return float(v) if np.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    return v


def _pdf_writer(fig):
    """Render now (inside the figure style), write the bytes later, atomically."""
    from ..io import bytes_writer

    buf = io.BytesIO()
    fig.savefig(buf, format="pdf")
    return bytes_writer(buf.getvalue())


def crack_files(scene, result, doc: dict, h) -> dict:
    """``{"crack.json": writer, "crack.npz": writer}`` of a crack analysis (provenance stamped)."""
    from ..io import json_writer, npz_writer
    from ..provenance import provenance

    arrays = {
        "steps": h.steps,
        "broken_count": h.broken_count,
        "load_broken_count": h.load_broken_count,
        "length": h.length,
        "tip": h.tip,
        "components": h.components,
        "energy": np.asarray(result.energy, dtype=float),
        "broken": np.asarray(result.broken, dtype=np.int64),
        "broken_step": np.asarray(result.broken_step, dtype=np.int64),
        "broken_energy": np.asarray(result.broken_energy, dtype=float),
    }
    return {
        "crack.json": json_writer({**doc, "provenance": provenance(scene.raw)}),
        "crack.npz": npz_writer(arrays),
    }


def run(args: argparse.Namespace) -> int:
    import discrete

    from ..errors import RunFailed, UserError
    from ..io import check_output_dir, write_outputs
    from ..scenes import load_scene

    scene = load_scene(args.scene)
    if scene.model.fracture is None:
        raise UserError(
            f"{scene.source or scene.name}: fracture: the scene has no [fracture] table"
        )
    if args.steps is not None and args.steps < 1:
        raise UserError(f"--steps: must be >= 1 (got {args.steps})")
    out = check_output_dir(args.out if args.out is not None else Path("reports/crack") / scene.name)
    rs = scene.run
    record = tuple(sorted(set(rs.record) | {"final", "energy", "broken"}))
    try:
        result = discrete.simulate(
            scene.model, **rs.simulate_options(steps=args.steps, record=record)
        )
    except (discrete.NumericalError, ValueError) as e:
        raise RunFailed(f"{scene.source or scene.name}: run: {e}") from e
    from discrete.crack import CrackError

    try:
        rep = crack_report(scene, result, side=args.side, griffith=not args.no_griffith)
    except CrackError as e:
        raise UserError(f"{scene.source or scene.name}: --side: {e}") from e
    doc, h = rep["doc"], rep["history"]
    files = crack_files(scene, result, doc, h)
    if args.figures:
        files.update(_figures(scene, result, doc))
    write_outputs(out, files)
    if not args.quiet:
        g = doc.get("griffith", {})
        beta = g.get("beta") if isinstance(g, dict) else None
        print(
            f"{scene.name}: t = {doc['t']}, broken = {doc['broken']} "
            f"({doc['defects']} defects, {doc['broken_by_load']} by the load), "
            f"crack length {doc['crack_length']:g} a from {doc['side']}, "
            + (f"split at step {doc['split_step']}" if doc["split"] else "body whole")
            + (f", beta = {beta:.4g}" if beta is not None else "")
            + f" -> {out}",
            file=sys.stdout,
        )
    return 0


def _figures(scene: Any, result: Any, doc: dict) -> dict:
    from ..figures import _fracture as F
    from ..figures import figure_style

    markers = {} if doc["leaders_stop"] is None else {"stop": doc["leaders_stop"]}
    if doc["plateau"]["t_open"] is not None:
        markers["opening"] = doc["plateau"]["t_open"]
    elif doc["split_step"] is not None:
        markers["split"] = doc["split_step"]
    files = {}
    with figure_style():
        files["crack_energy.pdf"] = _pdf_writer(
            F.crack_energy_figure(
                result.energy, result.broken_step, markers=markers, title=scene.name
            )
        )
        files["crack_lattice.pdf"] = _pdf_writer(
            F.broken_lattice_figure(
                result.positions,
                result.broken,
                result.broken_step,
                title=f"{scene.name}, t = {result.t}",
            )
        )
        if result.trajectory is not None and len(result.trajectory) > 1:
            steps = np.asarray(result.trajectory_steps)
            times = snapshot_times(doc, int(steps[-1]))
            files["crack_snapshots.pdf"] = _pdf_writer(
                F.crack_snapshots_figure(
                    result.trajectory,
                    steps,
                    result.broken,
                    result.broken_step,
                    times,
                    leader_ranks=_true_leader_ranks(scene),
                )
            )
    return files


def snapshot_times(doc: dict, t_final: int, n: int = 4) -> list[int]:
    """Telling moments of a crack run: stop, opening, split, end (padded evenly to ``n``)."""
    keys = (doc["leaders_stop"], doc["plateau"]["t_open"], doc["split_step"], t_final)
    # (None entries -- no stop, no opening, no split -- are skipped)
    times = sorted({int(t) for t in keys if t is not None and 0 < t <= t_final})
    grid = np.linspace(0, t_final, n + 1)[1:].astype(int)
    for t in grid:
        if len(times) >= n:
            break
        if all(abs(t - s) > t_final / (2 * n) for s in times):
            times.append(int(t))
    return sorted(times)[:n]


def _true_leader_ranks(scene: Any) -> list[int]:
    lat = scene.model.lattice
    out = []
    for g in scene.model.leaders:
        for k in g.indices:
            if lat.is_true(k):
                out.append(int(np.ravel_multi_index(tuple(k), lat.shape)))
    return out
