"""What a sweep task costs beyond its point: points per second and overhead per task.

:func:`measure_overhead` runs a sweep of tiny points (a 4x4 lattice, 5 steps:
parsing, running and serialising take about a millisecond) on a local cluster
and reports

* ``points_per_second`` -- points finished per second of the sweep, cluster
  start excluded (the client's table and per-point files included);
* ``compute_per_point`` -- the same work done serially in this process;
* ``overhead_per_task`` -- ``(wall * workers - compute) / tasks``: what each
  task costs the cluster and the client beyond its points;
* ``noop_per_task`` -- wall time per task of empty tasks on the same cluster
  (the scheduler's round trip alone, divided by nothing: it is what one client
  and one scheduler can push through).

Batching (``batch > 1``) divides the per-task part by the batch size; this is
the measurement that says when to batch. Timings belong here and in the
documentation, never in the sweep table.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["OverheadMeasure", "measure_overhead"]

_TINY = """
name = "tiny"
[lattice]
shape = [4, 4]
[[leaders]]
at = [[3, 3]]
motion = { velocity = [0.01, 0.0], until = 5 }
[run]
steps = 5
"""


@dataclass(frozen=True)
class OverheadMeasure:
    """One measurement (seconds unless named otherwise)."""

    workers: int
    points: int
    batch: int
    tasks: int
    startup: float
    wall: float
    points_per_second: float
    compute_per_point: float
    overhead_per_task: float
    noop_per_task: float

    def as_dict(self) -> dict:
        return asdict(self)


def _noop(i: int) -> int:
    return i


def _warm() -> None:
    """Load the compiled kernel in a worker (numba's cache) before anything is timed."""
    from ..scenes import parse_scene
    from ._task import single_threaded_env
    from ._verbs import execute_point

    single_threaded_env()
    import tomllib

    execute_point("run", parse_scene(tomllib.loads(_TINY)))


def measure_overhead(
    workers: int, points: int = 200, batch: int = 1, *, client=None
) -> OverheadMeasure:
    """Sweep ``points`` tiny points on a local cluster of ``workers`` processes (see module).

    With ``client`` (a running cluster of ``workers`` workers) no cluster is started
    and ``startup`` is the warm-up alone.
    """
    from ..engine import cache_root
    from ._execute import dask_client
    from ._run import prepare_sweep, sweep
    from ._task import run_points

    with tempfile.TemporaryDirectory(prefix="centroid-fe-overhead-") as tmp:
        folder = Path(tmp)
        (folder / "tiny.toml").write_text(_TINY)
        values = ", ".join(f"{1 + 4 * k / points:.6f}" for k in range(points))
        path = folder / "tiny-sweep.toml"
        path.write_text(
            f'scene = "tiny.toml"\n[[axes]]\nkey = "leaders.0.motion.until"\nvalues = [{values}]\n'
        )
        spec, pts, _ = prepare_sweep(path)
        items = [(p.hash, p.document, str(spec.scene_source)) for p in pts]
        _warm()
        t0 = time.perf_counter()
        run_points("run", items, str(cache_root().resolve()))
        compute = time.perf_counter() - t0
        t0 = time.perf_counter()
        with dask_client(workers=workers, client=client) as c:
            c.run(_warm)
            startup = time.perf_counter() - t0
            t0 = time.perf_counter()
            c.gather(c.map(_noop, range(points), pure=False))
            noop = (time.perf_counter() - t0) / points
            t0 = time.perf_counter()
            out = sweep(path, out=folder / "out", client=c, batch=batch, quiet=True, figures=False)
            wall = time.perf_counter() - t0
    return OverheadMeasure(
        workers=workers,
        points=points,
        batch=batch,
        tasks=out.tasks,
        startup=startup,
        wall=wall,
        points_per_second=points / wall,
        compute_per_point=compute / points,
        overhead_per_task=(wall * workers - compute) / out.tasks,
        noop_per_task=noop,
    )
