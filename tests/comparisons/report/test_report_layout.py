"""The report's page layout, read back from PDFs: full pages, figures inside their section."""

from __future__ import annotations

import re

import numpy as np
import pypdf
import pytest

import comparisons.report as R
from comparisons.report import _context as report_context
from comparisons.report._pagecheck import half_empty_pages, page_fills
from comparisons.report._typst import _PREAMBLE


def _typst_pdf(tmp_path, body: str) -> bytes:
    import typst

    src = tmp_path / "t.typ"
    src.write_text(_PREAMBLE.replace("KEYWORDS", '"t",') + body, encoding="utf-8")
    return typst.compile(str(src))


LINES = "\n\n".join(f"Line {k} of the text of this section." for k in range(45))


def test_a_section_page_left_half_empty_is_found(tmp_path) -> None:
    bad = _typst_pdf(
        tmp_path,
        "= First\nA few words.\n#pagebreak()\n" + LINES + "\n= Second\nThe end.\n",
    )
    fills = page_fills(bad)
    assert [f.headings for f in fills][0] == ("1. First",)
    assert fills[0].used < 0.5 and half_empty_pages(fills) == [1]


def test_the_last_page_of_a_section_and_the_front_matter_may_end_early(tmp_path) -> None:
    good = _typst_pdf(
        tmp_path,
        "Title page.\n#pagebreak()\n= First\n" + LINES + "\n= Second\nThe end.\n",
    )
    fills = page_fills(good)
    assert fills[0].used < 0.5 and fills[-1].used < 0.5  # the title page, the last page
    assert any(f.used < 0.5 and not f.headings for f in fills[1:-1])  # First's last page
    assert half_empty_pages(fills) == []


def test_figures_count_as_content(tmp_path) -> None:
    from comparisons import figures as P
    from comparisons.report._figcache import svg_bytes

    with P.figure_style():
        t = np.arange(20.0)
        (tmp_path / "f.svg").write_bytes(svg_bytes(P.energy_figure([P.Series("e", t, t)])))
    body = '= First\nText.\n#v(8cm)\n#image("f.svg", width: 12cm)\n#pagebreak()\nMore.\n= Next\n'
    fills = page_fills(_typst_pdf(tmp_path, body))
    assert fills[0].used > 0.6 and half_empty_pages(fills) == []  # the figure fills page 1


@pytest.fixture
def registry(monkeypatch):
    R.load_extensions()
    reg: list = []
    monkeypatch.setattr(report_context, "_REGISTRY", reg)
    return reg


def _section(n_tables: int, n_rows: int, n_figs: int):
    def build(ctx: R.ReportContext) -> R.Section:
        from comparisons import figures as P

        t = np.arange(40, dtype=float)
        figs = [
            R.Figure(P.energy_figure([P.Series("d", t, np.exp(-0.05 * (k + 1) * t))]), f"decay {k}")
            for k in range(n_figs)
        ]
        tables = [
            R.Table(f"numbers {k}", ["name", "value"], [[f"x{j}", j / 7] for j in range(n_rows)])
            for k in range(n_tables)
        ]
        params = "[scene]\n" + "\n".join(f"  p{j} = {j}" for j in range(25))
        return R.Section(
            title="", claim="A claim. " * 30, figures=figs, tables=tables, verdict=True,
            verdict_text="A rule.", parameters=params,
        )  # fmt: skip

    return build


def test_a_report_of_tall_tables_and_figures_keeps_its_pages_full(registry, tmp_path) -> None:
    R.register_section(10, "Tables and figures")(_section(3, 30, 3))
    R.register_section(20, "Figures only")(_section(0, 0, 4))
    R.register_section(30, "One long table")(_section(1, 90, 1))
    out = tmp_path / "r.pdf"
    build = R.build_report(out, R.ReportConfig(progress=False, cache_dir=tmp_path / "c"))
    fills = page_fills(out)
    assert half_empty_pages(fills) == [], [(f.page, round(f.used, 2)) for f in fills]
    # every figure's caption on a page of its own section, never drifted into the next
    reader = pypdf.PdfReader(out)
    starts = [f.page for f in fills if any(h[:1].isdigit() for h in f.headings)]
    ends = [*(s - 1 for s in starts[1:]), starts[-1] + 100]
    n = 0
    for sec, first, last in zip(build.sections, starts, ends, strict=True):
        for _ in sec.figures:
            n += 1
            pages = [
                k + 1
                for k, p in enumerate(reader.pages)
                if re.search(rf"Figure {n}:", p.extract_text().replace("\xa0", " "))
            ]
            assert pages and first <= pages[0] <= last, (n, pages, first, last)
