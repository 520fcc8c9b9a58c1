"""The report's pages and the PDF: front page, one text page plus figure pages per section.

``build_report(out, config)`` runs every registered section builder (see
:mod:`comparisons.report._context`), draws a front page (versions, git revision,
date, a summary table of every metric and verdict) and one text page plus figure
pages per section, and writes one PDF atomically with matplotlib's ``PdfPages``.
A builder that raises does not stop the report: its section is drawn with the
error and :attr:`ReportBuild.failed` names it.
"""

from __future__ import annotations

import datetime as _dt
import logging
import os
import tempfile
import textwrap
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..provenance import provenance
from ._context import (
    ReportConfig,
    ReportContext,
    ReportError,
    Section,
    Table,
    fmt,
    holds,
    registered_sections,
)

__all__ = ["ReportBuild", "build_report"]

log = logging.getLogger(__name__)

# ------------------------------------------------------------------- render

_MARGIN = 0.7  # inch
_BODY = 9.0
_MONO = 7.6
_MONO_ADVANCE = 0.602  # DejaVu Sans Mono advance width per point of font size
_TEXT_WIDTH_PT = (8.27 - 2 * 0.7) * 72


class _Pages:
    """Flowing text and tables onto A4 pages drawn with matplotlib."""

    def __init__(self, pdf: Any, texts: list[str]):
        self.pdf = pdf
        self.texts = texts  # everything drawn, for tests and search
        self.fig = None
        self.y = 0.0
        self.pages = 0

    def _new(self) -> None:
        from ..figures import PAGE_A4, new_figure

        self.flush()
        self.fig = new_figure(PAGE_A4)
        self.fig.set_layout_engine(None)
        self.y = PAGE_A4[1] - _MARGIN

    def flush(self) -> None:
        if self.fig is not None:
            self.pdf.savefig(self.fig)
            self.pages += 1
            self.fig = None

    def _need(self, height: float) -> None:
        if self.fig is None or self.y - height < _MARGIN:
            self._new()

    def text(
        self,
        s: str,
        *,
        size: float = _BODY,
        weight: str = "normal",
        family: str = "DejaVu Sans",
        color: str = "black",
        width: int = 100,
        gap: float = 0.06,
    ) -> None:
        from ..figures import PAGE_A4

        for para in s.split("\n"):
            lines = textwrap.wrap(para, width=width, subsequent_indent="  ") or [""]
            for line in lines:
                h = size * 1.38 / 72
                self._need(h)
                self.fig.text(
                    _MARGIN / PAGE_A4[0],
                    self.y / PAGE_A4[1],
                    line,
                    size=size,
                    weight=weight,
                    family=family,
                    color=color,
                    va="top",
                )
                self.texts.append(line)
                self.y -= h
        self.y -= gap

    def heading(self, s: str, size: float = 14) -> None:
        self._need(1.0)
        width = int(_TEXT_WIDTH_PT / (0.64 * size))  # bold DejaVu Sans, average advance
        self.text(s, size=size, weight="bold", width=width, gap=0.12)

    def label(self, s: str) -> None:
        self._need(0.6)
        self.text(s, size=10, weight="bold", gap=0.03)

    def table(self, t: Table) -> None:
        cells = [[fmt(c) for c in row] for row in t.rows]
        cols = [str(c) for c in t.columns]
        widths = [len(c) for c in cols]
        for row in cells:
            widths = [max(w, len(c)) for w, c in zip(widths, row, strict=False)]
        line = "  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=False))
        body = [line, "-" * len(line)] + [
            "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=False)) for row in cells
        ]
        # shrink a wide table to the text width instead of wrapping its rows
        longest = max(len(b) for b in body)
        size = min(_MONO, _TEXT_WIDTH_PT / (_MONO_ADVANCE * max(longest, 1)))
        self.label(t.title)
        for b in body:
            self.text(b, size=size, family="DejaVu Sans Mono", width=10_000, gap=0.0)
        if t.note:
            self.text(t.note, size=7.5, color="#444444", width=118, gap=0.0)
        self.y -= 0.12


@dataclass
class ReportBuild:
    """What :func:`build_report` did.

    Attributes
    ----------
    path : Path
        The PDF written.
    sections : list of Section
    pages : int
    texts : list of str
        Every line of text drawn on the text pages (front page included).
    seconds : float
        Wall time of the whole build.
    """

    path: Path
    sections: list[Section]
    pages: int
    texts: list[str]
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


def _build_sections(ctx: ReportContext) -> list[Section]:
    todo = registered_sections()
    if ctx.config.only:
        todo = [r for r in todo if any(s.lower() in r[1].lower() for s in ctx.config.only)]
    bar = _progress(len(todo), ctx.config.progress)
    if bar is not None:
        ctx._status = lambda msg: bar.set_postfix_str(msg[:50], refresh=True)
    sections = []
    try:
        for _, title, builder in todo:
            t0 = time.perf_counter()
            try:
                sec = builder(ctx)
                sec.title = title
            except Exception as e:  # drawn as a failed section; the CLI exits non-zero
                log.exception("section %r failed", title)
                sec = Section(title=title, error=f"{type(e).__name__}: {e}")
            sec.seconds = time.perf_counter() - t0
            sections.append(sec)
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return sections


def _front_page(pages: _Pages, sections: list[Section], config: ReportConfig) -> None:
    pages.heading("Centroid-based propagating lattices vs. continua", size=16)
    pages.text(
        "Reproduction report of Della Corte, Battista, dell'Isola, Giorgio (2017), "
        "'Modeling deformable bodies using discrete systems with centroid-based propagating "
        "interaction: fracture and crack evolution', against scikit-fem Cauchy, Mindlin "
        "second-gradient and homogenized continua. Every number in this report was computed "
        "by the run that wrote it; every verdict follows from the rule stated in its section.",
        width=100,
    )
    prov = provenance()
    pages.label("Build")
    now = _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M:%S %Z")
    lines = [
        f"date: {now}",
        f"centroid-fe {prov['centroid-fe']}, git revision: {prov['git'] or 'not a git checkout'}",
        "configuration: "
        + ("tiny (CI: coarse fixed FE meshes)" if config.tiny else "full")
        + ("; caches off" if not config.use_cache else "; cached results reused"),
        "versions: " + ", ".join(f"{k} {val}" for k, val in prov["packages"].items()),
    ]
    for s in lines:
        pages.text(s, size=8.5, width=110, gap=0.0)
    pages.y -= 0.15
    rows = []
    for n, s in enumerate(sections, 1):
        verdict = "ERROR" if s.error else holds(s.verdict)
        key = "; ".join(f"{k} {fmt(val)}" for k, val in s.summary.items())
        rows.append([f"{n}. {_short(s.title)}", verdict, key[:80]])
    pages.table(
        Table(
            "Summary: every section, its verdict and headline numbers",
            ["section", "verdict", "headline numbers"],
            rows,
            note="Lengths in units of the lattice step a; shape errors relative to U, the "
            "largest prescribed displacement.",
        )
    )
    rows = list(_all_metrics(sections))
    if rows:
        pages.table(
            Table(
                "All metrics: every number of every section's tables",
                ["section", "row", "quantity", "value"],
                rows,
            )
        )


def _all_metrics(sections: list[Section]):
    """``[section, row label, column, value]`` for every numeric cell of every table."""
    for n, s in enumerate(sections, 1):
        for t in s.tables:
            for row in t.rows:
                label = str(row[0])[:34] if row else ""
                for col, cell in zip(t.columns[1:], row[1:], strict=False):
                    if isinstance(cell, bool | np.bool_) or not isinstance(
                        cell, int | float | np.integer | np.floating
                    ):
                        continue
                    yield [f"{n}. {_short(s.title)}", label, str(col)[:28], cell]


def _short(title: str) -> str:
    """``"Fig 8: opposed corners ..."`` -> ``"Fig 8"`` (the part before the colon)."""
    return title.split(":", 1)[0][:30]


def _section_pages(pages: _Pages, n: int, s: Section, fig_no: list[int]) -> None:
    pages._new()
    pages.heading(f"{n}. {s.title}")
    if s.error:
        pages.label("This section could not be built")
        pages.text(s.error, color="#CC0000")
        return
    pages.label("What the paper claims")
    pages.text(s.claim)
    pages.label("Verdict: " + holds(s.verdict))
    pages.text(s.verdict_text)
    for t in s.tables:
        pages.table(t)
    if s.figures:
        pages.label("Figures")
        for k, f in enumerate(s.figures):
            pages.text(f"Figure {fig_no[0] + k}: {f.caption}", size=8.5)
    if s.parameters:
        pages.label("Scene parameters")
        pages.text(s.parameters, size=7.2, family="DejaVu Sans Mono", width=120, gap=0.0)
    pages.text(f"(section built in {s.seconds:.1f} s)", size=7, color="#666666")
    pages.flush()
    for f in s.figures:
        caption = f"Figure {fig_no[0]}: {f.caption}"
        old = f.fig._suptitle.get_text() if f.fig._suptitle is not None else ""
        f.fig.suptitle(
            "\n".join(textwrap.wrap(caption, _caption_chars(f.fig))) + (f"\n{old}" if old else ""),
            fontsize=8.5,
            ha="center",
        )
        pages.pdf.savefig(f.fig)
        pages.pages += 1
        fig_no[0] += 1


def _caption_chars(fig: Any) -> int:
    """Characters of an 8.5 pt caption line that fit the figure's width."""
    return max(40, int(13.5 * float(fig.get_figwidth())))


def _publish(tmp: str | Path, out: Path) -> None:
    """Give a finished temp file the usual permissions (mkstemp makes 0600) and rename it."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(tmp, 0o666 & ~mask)
    os.replace(tmp, out)


def build_report(
    out: str | Path = "reports/report.pdf",
    config: ReportConfig | None = None,
    *,
    gallery: str | Path | None = None,
) -> ReportBuild:
    """Build every section and write the PDF atomically.

    Parameters
    ----------
    out : path
        The PDF to write (its folder is created).
    config : ReportConfig
    gallery : path, optional
        Also write the gallery PNGs (:mod:`comparisons.figures._gallery`) into this folder.

    Returns
    -------
    ReportBuild
    """
    from matplotlib.backends.backend_pdf import PdfPages

    from ..figures import figure_style

    t0 = time.perf_counter()
    config = config or ReportConfig()
    out = Path(out)
    if out.exists() and out.is_dir():
        raise ReportError(f"{out}: is a folder; give the PDF file to write, e.g. {out}/report.pdf")
    out.parent.mkdir(parents=True, exist_ok=True)
    ctx = ReportContext(config)
    texts: list[str] = []
    with figure_style():
        sections = _build_sections(ctx)
        if not sections:
            raise ReportError("no section matches; nothing to report")
        if gallery is not None:  # before the PDF adds its figure captions
            from ..figures import write_gallery

            write_gallery(sections, gallery)
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".pdf", dir=out.parent)
        os.close(fd)
        try:
            meta = {
                "Title": "centroid-fe report",
                "Author": "centroid-fe",
                "Subject": "Sections: " + "; ".join(s.title for s in sections),
                "Keywords": "; ".join(s.title for s in sections),
                "Creator": "centroid-fe report (matplotlib PdfPages)",
            }
            with PdfPages(tmp, metadata=meta) as pdf:
                pages = _Pages(pdf, texts)
                _front_page(pages, sections, config)
                fig_no = [1]
                for n, s in enumerate(sections, 1):
                    _section_pages(pages, n, s, fig_no)
                pages.flush()
            _publish(tmp, out)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    build = ReportBuild(
        path=out,
        sections=sections,
        pages=pages.pages,
        texts=texts,
        seconds=time.perf_counter() - t0,
        timings=ctx.timings,
    )
    for s in sections:
        for f in s.figures:
            f.fig.clear()
    return build
