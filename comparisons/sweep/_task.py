"""The function a dask worker runs: a batch of points in, plain results out.

A task carries only plain data (the verb, each point's hash, scene document
and scene file path, the cache location) and returns plain data (status,
one-line error, summary columns, the point's files as bytes), so it runs on any
worker that can import the toolkit, local or remote, and nothing of the output
folder is touched on the worker.
"""

from __future__ import annotations

import os
import warnings
from typing import Any

__all__ = ["THREAD_ENV", "PointTask", "run_points", "single_threaded_env", "one_line_error"]

#: Environment that keeps a worker process on one core: OpenMP, BLAS and numba
#: each start one thread (the cluster gives each worker one dask thread).
THREAD_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
}

#: ``(hash, scene document, scene source path)`` of one point.
PointTask = tuple[str, dict, str]


def single_threaded_env() -> None:
    """Set :data:`THREAD_ENV` where unset (effective before numba and BLAS first load)."""
    for k, v in THREAD_ENV.items():
        os.environ.setdefault(k, v)


def run_points(verb: str, points: list[PointTask], cache_root: str | None) -> list[dict[str, Any]]:
    """Run ``verb`` on each point; one result dict per point, in order.

    ``cache_root`` is the FE cache of the client (``$CENTROID_FE_CACHE`` or
    ``./.cache/centroid-fe`` as the client resolved it): one cache for the whole
    sweep, so a remote worker needs that path on a shared file system. A point
    that fails is returned with ``status = "error"`` and a one-line ``error``;
    the others go on.
    """
    single_threaded_env()
    from ..engine import CACHE_ENV

    if cache_root is not None:
        os.environ[CACHE_ENV] = cache_root
    from ..scenes import parse_scene
    from ._verbs import execute_point

    out = []
    for point, document, source in points:
        try:
            with warnings.catch_warnings():  # the client has shown them, once
                warnings.simplefilter("ignore")
                scene = parse_scene(document, source=source)
            columns, files = execute_point(verb, scene)
            row = {"point": point, "status": "ok", "error": "", "columns": columns}
            out.append({**row, "files": files})
        except Exception as e:  # noqa: BLE001 - a failing point is recorded, never fatal
            row = {"point": point, "status": "error", "error": one_line_error(e), "columns": {}}
            out.append({**row, "files": {}})
    return out


def one_line_error(e: BaseException) -> str:
    """``Type: message`` on one line (a user error's message already says where)."""
    from ..errors import UserError

    text = " ".join(str(e).split())
    return text if isinstance(e, UserError) and text else f"{type(e).__name__}: {text}"
