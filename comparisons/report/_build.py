"""The report's PDF: sections built, figures written as SVG, a Typst document compiled.

``build_report(out, config)`` runs every registered section builder (see
:mod:`comparisons.report._context`), writes each section's figures as SVG files
and the generated Typst source (:mod:`comparisons.report._typst`) into a
temporary build folder, compiles it with the ``typst`` package, and publishes the
PDF and ``report-metrics.csv`` (every metric, the appendix table) together and
atomically. A builder that raises does not stop the report: its section is
printed with the error and :attr:`ReportBuild.failed` names it.
"""

from __future__ import annotations

import datetime as _dt
import logging
import os
import re
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..io import bytes_writer, write_outputs
from ..provenance import provenance
from ._allmetrics import metrics, metrics_csv, metrics_table
from ._context import (
    ReportConfig,
    ReportContext,
    ReportError,
    Section,
    registered_sections,
)
from ._figcache import FigureRenderer
from ._prefetch import Prefetcher
from ._typst import FigureFile, document

__all__ = ["ReportBuild", "build_report", "METRICS_CSV"]

#: The CSV of every metric, written beside the PDF.
METRICS_CSV = "report-metrics.csv"

log = logging.getLogger(__name__)


@dataclass
class ReportBuild:
    """What :func:`build_report` did.

    Attributes
    ----------
    path : Path
        The PDF written.
    sections : list of Section
        As built, figures included (they are freed with the build: clearing
        each figure here would cost most of a second of a warm build).
    pages : int
    source : str
        The Typst source the PDF was compiled from.
    metrics : Path
        The CSV of every metric, beside the PDF.
    seconds : float
        Wall time of the whole build.
    """

    path: Path
    sections: list[Section]
    pages: int
    source: str
    metrics: Path
    seconds: float
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def titles(self) -> list[str]:
        return [s.title for s in self.sections]

    @property
    def failed(self) -> list[str]:
        """Titles of the sections whose builder raised."""
        return [s.title for s in self.sections if s.error]


def _progress(total: int, enabled: bool | None):
    """A tqdm bar on a terminal (stderr a TTY, not CI), else None."""
    import sys

    if enabled is None:
        enabled = sys.stderr.isatty() and not os.environ.get("CI")
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="report", unit="section", file=sys.stderr, leave=False)


def _selected(config: ReportConfig) -> list[tuple[float, str, Any]]:
    """The registered sections the configuration asks for, in order."""
    todo = registered_sections()
    if config.only:
        todo = [r for r in todo if any(s.lower() in r[1].lower() for s in config.only)]
    return todo


def _build_sections(
    ctx: ReportContext, on_figures: Callable[[list[Any]], None] | None = None
) -> list[Section]:
    """Every selected section, in document order; ``on_figures`` gets each one's figures.

    Sections are built in document order, except those marked :func:`build_late`,
    which are built after all the others.
    """
    todo = _selected(ctx.config)
    bar = _progress(len(todo), ctx.config.progress)
    if bar is not None:
        ctx._status = lambda msg: bar.set_postfix_str(msg[:50], refresh=True)
    order = sorted(range(len(todo)), key=lambda i: bool(getattr(todo[i][2], "build_late", False)))
    built: dict[int, Section] = {}
    try:
        for i in order:
            _, title, builder = todo[i]
            t0 = time.perf_counter()
            try:
                sec = builder(ctx)
                sec.title = title
            except Exception as e:  # drawn as a failed section; the CLI exits non-zero
                log.exception("section %r failed", title)
                sec = Section(title=title, error=f"{type(e).__name__}: {e}")
            sec.seconds = time.perf_counter() - t0
            built[i] = sec
            if on_figures is not None and sec.figures:
                on_figures([f.source for f in sec.figures])
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return [built[i] for i in range(len(todo))]


def _write_figures(
    sections: Sequence[Section], folder: Path, renderer: FigureRenderer, timings: dict[str, float]
) -> list[list[FigureFile]]:
    """Every section's figures as SVG files in ``folder``, numbered in document order.

    ``renderer`` got the figures while the sections were built: an unchanged
    figure's SVG comes from the cache, the others were rendered meanwhile by
    worker processes when there are several (:mod:`comparisons.report._figcache`).
    """
    t0 = time.perf_counter()
    svgs, stats = renderer.finish()
    if len(svgs) != sum(len(s.figures) for s in sections):
        raise RuntimeError("the figures rendered are not the sections' figures")
    # sections may have been built out of document order (see _build_sections)
    done = zip(renderer.figures, svgs, renderer.sizes, strict=True)
    svg_of = {id(item): (svg, size) for item, svg, size in done}
    timings["figures (waiting for the renderer)"] = time.perf_counter() - t0
    timings["figures rendered"] = float(stats.rendered)
    timings["figures cached"] = float(stats.hits)
    timings["figure workers"] = float(stats.workers)
    out: list[list[FigureFile]] = []
    n = 0
    for s in sections:
        files = []
        for f in s.figures:
            name = f"figure-{n + 1}.svg"
            svg, (w, h) = svg_of[id(f.source)]
            (folder / name).write_bytes(svg)
            n += 1
            files.append(FigureFile(name, f.caption, w, h, f"fig-{n}"))
        out.append(files)
    return out


def _compile(source: str, folder: Path) -> bytes:
    """Compile the Typst ``source`` (figures in ``folder``) to PDF bytes."""
    import typst

    main = folder / "report.typ"
    main.write_text(source, encoding="utf-8")
    return typst.compile(str(main), root=str(folder))


def _page_count(pdf: bytes) -> int:
    """Pages of a PDF whose images are all SVG (no embedded PDF page objects)."""
    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", pdf))


def _configuration(config: ReportConfig) -> str:
    return ("tiny (coarse fixed FE meshes, for CI)" if config.tiny else "full") + (
        "; caches off" if not config.use_cache else "; cached results reused"
    )


def _typeset(
    sections: list[Section],
    config: ReportConfig,
    timings: dict[str, float],
    renderer: FigureRenderer,
) -> tuple[bytes, str, bytes]:
    """PDF bytes, Typst source and metrics CSV of the built sections."""
    every = metrics(sections)
    with tempfile.TemporaryDirectory(prefix="centroid-fe-report-") as tmp:
        folder = Path(tmp)
        figures = _write_figures(sections, folder, renderer, timings)
        source = document(
            sections,
            figures,
            every,
            prov=provenance(),
            date=_dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M:%S %Z"),
            configuration=_configuration(config),
        )
        t0 = time.perf_counter()
        pdf = _compile(source, folder)
        timings["typst"] = time.perf_counter() - t0
    return pdf, source, metrics_csv(metrics_table(sections))


def build_report(
    out: str | Path = "reports/report.pdf",
    config: ReportConfig | None = None,
    *,
    gallery: str | Path | None = None,
) -> ReportBuild:
    """Build every section and write the PDF and its metrics CSV atomically.

    Parameters
    ----------
    out : path
        The PDF to write (its folder is created); ``report-metrics.csv`` is written
        beside it.
    config : ReportConfig
    gallery : path, optional
        Also write the gallery PNGs (:mod:`comparisons.figures._gallery`) into this folder.

    Returns
    -------
    ReportBuild
    """
    from ..figures import figure_style

    t0 = time.perf_counter()
    config = config or ReportConfig()
    out = Path(out)
    if out.exists() and out.is_dir():
        raise ReportError(f"{out}: is a folder; give the PDF file to write, e.g. {out}/report.pdf")
    if out.name == METRICS_CSV:
        raise ReportError(f"{out}: this name is taken by the metrics table; name the PDF otherwise")
    ctx = ReportContext(config)
    renderer = FigureRenderer(
        root=config.cache_dir, use_cache=config.use_cache, workers=config.workers
    )
    ctx.prefetch = Prefetcher.for_build(ctx, [t for _, t, _ in _selected(config)])
    try:
        with figure_style():
            sections = _build_sections(ctx, renderer.add)
            if not sections:
                raise ReportError("no section matches; nothing to report")
            if gallery is not None:
                from ..figures import write_gallery

                write_gallery(sections, gallery)
            t1 = time.perf_counter()
            pdf, source, csv = _typeset(sections, config, ctx.timings, renderer)
            ctx.timings["typeset"] = time.perf_counter() - t1
    finally:
        renderer.close()
        ctx.prefetch.close()
    write_outputs(out.parent, {out.name: bytes_writer(pdf), METRICS_CSV: bytes_writer(csv)})
    build = ReportBuild(
        path=out,
        sections=sections,
        pages=_page_count(pdf),
        source=source,
        metrics=out.parent / METRICS_CSV,
        seconds=time.perf_counter() - t0,
        timings=ctx.timings,
    )
    return build
