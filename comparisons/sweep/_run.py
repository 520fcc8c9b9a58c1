"""``sweep(...)``: build the points, skip the finished ones, run the rest, keep the table.

The client (this process) is the only writer of the output folder::

    DIR/sweep.csv             one row per point (see comparisons.sweep._table)
    DIR/sweep.json            what the columns are, the sweep file, provenance
    DIR/points/<point>/       each finished point's own files (see _verbs)
    DIR/figures/*.pdf         line figures (one axis) or phase diagrams (two axes)

Order of work: the sweep file and every point are checked first (nothing is
written if one is bad); then the previous table in ``DIR``, if any, is read and
every point whose hash has a row with ``status = ok`` is skipped; the rest go
to the cluster in batches. After each group of finished points their files are
written and the table is replaced (see :mod:`comparisons.sweep._table`), so
Ctrl-C or SIGTERM loses only the points still running.
"""

from __future__ import annotations

import logging
import math
import time
import warnings
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..io import bytes_writer, check_output_dir, write_outputs
from ..progress import progress
from ..provenance import provenance
from ._execute import batches_of, dask_client, run_batches, terminate_as_interrupt
from ._figures import FIGURES_DIR
from ._points import Point, build_points, cell_text
from ._spec import SweepSpec, load_sweep
from ._table import CSV_FILE, read_rows, summary_cell, write_table
from ._verbs import summary_columns

__all__ = ["POINTS_DIR", "SweepOutcome", "sweep", "prepare_sweep"]

logger = logging.getLogger(__name__)

POINTS_DIR = "points"


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep did.

    Attributes
    ----------
    out : Path
        The output folder.
    points : int
        Points of the grid.
    skipped : int
        Points already finished (``status = ok``, same hash) by an earlier run.
    executed : int
        Points run this time.
    tasks : int
        Tasks submitted to the cluster this time (0 when every point was done).
    errors : int
        Rows with ``status = error`` in the table.
    figures : tuple of Path
        Figures written.
    """

    out: Path
    points: int
    skipped: int
    executed: int
    tasks: int
    errors: int
    figures: tuple[Path, ...] = ()


def prepare_sweep(path: str | Path) -> tuple[SweepSpec, list[Point], tuple[str, ...]]:
    """Read a sweep file and build (validate) its points: ``(spec, points, summary columns)``."""
    from ..scenes import parse_scene

    spec = load_sweep(path)
    points = build_points(spec)  # warns once about what every point would warn about
    scenes = []
    if spec.verb == "compare":  # the model list may itself be an axis
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scenes = [parse_scene(p.document, source=spec.scene_source) for p in points]
    return spec, points, summary_columns(spec.verb, scenes)


def sweep(
    path: str | Path,
    *,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    batch: int = 1,
    client: Any = None,
    quiet: bool = False,
    figures: bool = True,
    on_results: Callable[[list[dict]], None] | None = None,
) -> SweepOutcome:
    """Run the sweep file ``path`` on dask.distributed and write its table.

    Parameters
    ----------
    path : path
        The sweep file.
    out : path, optional
        Output folder (default ``reports/sweeps/<sweep name>``). A folder
        holding an earlier run of the same sweep is resumed.
    workers : int, optional
        Worker processes of the local cluster (default: the cores).
    scheduler : str, optional
        Address of an existing cluster's scheduler (instead of a local cluster).
    batch : int
        Points per task (1: one task per point); the table is the same either way.
    client : distributed.Client, optional
        An existing client to use (left open).
    quiet : bool
        No progress bar.
    figures : bool
        Write the figures when the sweep is complete.
    on_results : callable, optional
        Called with each group of finished results after the table is written
        (e.g. to stop a sweep from a test).

    Raises
    ------
    SweepError
        A bad sweep file or point (before anything is written).
    KeyboardInterrupt
        Ctrl-C, or :class:`SweepTerminated` on SIGTERM: the cluster is shut
        down and the table keeps every finished row.
    """
    spec, points, summary = prepare_sweep(path)
    if batch < 1:
        batches_of([], batch)  # raises the one-line error
    folder = check_output_dir(out if out is not None else Path("reports/sweeps") / spec.name)
    header = ["point", *spec.keys, "status", "error", *summary]
    previous = read_rows(folder)
    rows: dict[str, dict[str, str]] = {}
    for p in points:
        old = previous.get(p.hash)
        if old is not None and old.get("status") == "ok":
            rows[p.hash] = _row(spec, p, old)
    todo = [p for p in points if p.hash not in rows]
    meta = _meta(spec, points, summary)
    order = {p.hash: p for p in points}

    def table_rows() -> list[dict[str, str]]:
        return [rows[p.hash] for p in points if p.hash in rows]

    table = _Throttled(lambda: write_table(folder, header, table_rows(), meta))

    def record(results: list[dict]) -> None:
        _write_point_files(folder, [r for r in results if r["status"] == "ok" and r["files"]])
        for r in results:
            p = order[r["point"]]
            cells = {k: summary_cell(r["columns"].get(k)) for k in summary}
            rows[p.hash] = _row(spec, p, {"status": r["status"], "error": r["error"], **cells})
        table.write()
        if bar is not None:
            bar(len(rows), len(points))
        if on_results is not None:
            on_results(results)

    tasks = 0
    with terminate_as_interrupt(), progress(f"sweep {spec.name}", len(points), quiet=quiet) as bar:
        if bar is not None:
            bar(len(rows), len(points))
        if todo:
            from ..engine import cache_root

            cache = str(cache_root().resolve())
            items = [(p.hash, p.document, str(spec.scene_source)) for p in todo]
            try:
                with dask_client(workers=workers, scheduler=scheduler, client=client) as c:
                    tasks = run_batches(c, spec.verb, batches_of(items, batch), cache, record)
            finally:  # also on Ctrl-C / SIGTERM: every finished row reaches the table
                table.flush()
        else:
            table.write()
    written: tuple[Path, ...] = ()  # (figures of an unchanged table are not redrawn)
    if figures and (todo or not (folder / FIGURES_DIR).is_dir()):
        from ._figures import write_figures

        written = tuple(write_figures(folder))
    errors = sum(1 for r in rows.values() if r["status"] != "ok")
    logger.info("%s: %d points, %d run in %d tasks", spec.name, len(points), len(todo), tasks)
    return SweepOutcome(
        out=folder,
        points=len(points),
        skipped=len(points) - len(todo),
        executed=len(todo),
        tasks=tasks,
        errors=errors,
        figures=written,
    )


def _write_point_files(folder: Path, results: list[dict]) -> None:
    """Each point's files into ``DIR/points/<point>/``, several points at once.

    Every file is fsynced before its rename; a few threads overlap those waits
    (they release the GIL), which is most of the client's time per point. All are
    written before the table names the points.
    """

    def one(r: dict) -> None:
        files = {name: bytes_writer(data) for name, data in r["files"].items()}
        write_outputs(folder / POINTS_DIR / r["point"], files)

    if len(results) <= 1:
        for r in results:
            one(r)
        return
    with ThreadPoolExecutor(max_workers=min(8, len(results))) as pool:
        for f in [pool.submit(one, r) for r in results]:
            f.result()


class _Throttled:
    """Rewrite the table after a group of finished points, unless the last rewrite was
    so recent that rewriting would take more than a tenth of the time (large tables,
    many tiny points); :meth:`flush` writes whatever is pending."""

    def __init__(self, write: Callable[[], None]) -> None:
        self._write = write
        self._last = -math.inf
        self._cost = 0.0
        self.pending = False

    def write(self) -> None:
        self.pending = True
        if time.perf_counter() - self._last >= 10 * self._cost:
            self.flush()

    def flush(self) -> None:
        if not self.pending:
            return
        t0 = time.perf_counter()
        self._write()
        self._last = time.perf_counter()
        self._cost = self._last - t0
        self.pending = False


def _row(spec: SweepSpec, p: Point, cells: dict[str, str]) -> dict[str, str]:
    row = {**cells, "point": p.hash}  # an earlier row's axis cells give way to this grid's
    row.update({k: cell_text(v) for k, v in zip(spec.keys, p.values, strict=True)})
    return row


def _meta(spec: SweepSpec, points: list[Point], summary: tuple[str, ...]) -> dict:
    return {
        "name": spec.name,
        "description": spec.description,
        "sweep": str(spec.source),
        "scene": str(spec.scene_source),
        "verb": spec.verb,
        "axes": [{"keys": list(a.keys), "values": [list(v) for v in a.values]} for a in spec.axes],
        "set": {k: v for k, v in spec.fixed},
        "summary": list(summary),
        "figure": asdict(spec.figure),
        "points": len(points),
        "table": CSV_FILE,
        "provenance": provenance(),
    }
