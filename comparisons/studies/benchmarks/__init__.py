"""Measurement modules of `centroid-fe bench` (also runnable as scripts under benchmarks/).

Each module's ``main`` writes its ``--json`` result with :func:`save_json`: the
toolkit's one JSON writer, atomically, stamped with the provenance block every
JSON output carries.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["save_json"]


def save_json(path: str | Path, result: dict) -> Path:
    """Write ``result`` as JSON to ``path`` atomically, with a ``provenance`` block first.

    Missing parent directories are created (and removed again if the write fails).
    """
    from ...io import json_writer, write_atomic
    from ...provenance import provenance

    return write_atomic(Path(path), json_writer({"provenance": provenance(), **result}))
