"""The files of a comparison: ``compare.npz`` (arrays) and ``metrics.json`` (numbers).

Both are written together, all or nothing (:func:`comparisons.io.write_outputs`);
``metrics.json`` carries the provenance block of the scene.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import io
from ._compare import Comparison

__all__ = ["comparison_arrays", "comparison_files", "write_comparison"]


def comparison_arrays(cmp: Comparison) -> dict[str, np.ndarray]:
    """The arrays of ``compare.npz``: ``points``, ``u_discrete``, ``u_<model>``, plus the
    boundary ``loop`` and each model's FE mesh (``mesh_points_<model>``,
    ``mesh_triangles_<model>``, ``mesh_u_<model>``) for plots."""
    arrays: dict[str, np.ndarray] = {
        "points": cmp.points,
        "u_discrete": cmp.u_discrete,
        "loop": cmp.loop,
    }
    for name, u in cmp.u_models.items():
        arrays[f"u_{name}"] = u
        fe = cmp.fe[name]
        if fe.mesh_points is not None:
            arrays[f"mesh_points_{name}"] = fe.mesh_points
            arrays[f"mesh_triangles_{name}"] = fe.mesh_triangles
            arrays[f"mesh_u_{name}"] = fe.mesh_u
    return arrays


def comparison_files(cmp: Comparison) -> dict:
    """``{"compare.npz": writer, "metrics.json": writer, "fe_<model>.npz": writer, ...}`` for
    :func:`comparisons.io.write_outputs`.

    ``fe_<model>.npz`` holds one model's FE mesh, for ``centroid-fe export``: ``points``
    (nv, 2) vertices, ``triangles`` (nt, 3) vertex indices and ``displacement`` (nv, 2) at
    the vertices (finer mesh level). The JSON is serialised here, so a value JSON cannot hold
    fails before any file is written.
    """
    from ..io import json_writer, npz_writer

    files = {
        "compare.npz": npz_writer(comparison_arrays(cmp)),
        "metrics.json": json_writer({**cmp.metrics, "provenance": cmp.provenance}),
    }
    for name, fe in cmp.fe.items():
        if fe.mesh_points is not None:
            mesh = {"points": fe.mesh_points, "triangles": fe.mesh_triangles}
            files[f"fe_{name}.npz"] = npz_writer({**mesh, "displacement": fe.mesh_u})
    return files


def write_comparison(cmp: Comparison, out_dir: str | Path, extra: dict | None = None) -> list[Path]:
    """Write ``DIR/compare.npz`` and ``DIR/metrics.json`` atomically (all or nothing).

    ``extra`` adds more ``{file name: writer}`` (e.g. figures) to the same all-or-nothing write.
    """
    return io.write_outputs(out_dir, {**comparison_files(cmp), **(extra or {})})
