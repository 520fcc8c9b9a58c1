"""The typeset report: Typst escaping, missing values, the tiny report as a reader sees it."""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np
import pypdf
import pytest

import comparisons.report as R
from comparisons.cli import main
from comparisons.report._allmetrics import (
    DIMENSIONLESS,
    KNOWN_UNITS,
    METRIC_COLUMNS,
    UNKNOWN_UNIT,
    metric_rows,
    metrics,
    unit_of,
)
from comparisons.report._pagecheck import half_empty_pages, page_fills
from comparisons.report._typst import escape, metrics_markup, parameter_rows

HOSTILE = [
    "#set page(width: 1cm)",
    "$x^2$ and $",
    "*bold* _emph_ `raw` <label> @ref",
    "a \\ b \\\\ c [x] ] [",
    "// not a comment /* nor this */",
    "= not a heading",
    "- not a list",
    "+ not an enum",
    "/ term: no",
    "1. not numbered",
    "a ~ b -- c --- d ... 'q' \"dq\"",
    "#{ panic() }",
    'https://example.org/x "y"',
    "tab\there, ctrl\x07char, unicode δ^-0.131 σ²",
]


def _text(pdf) -> list[str]:
    return [page.extract_text().replace("\xa0", " ") for page in pypdf.PdfReader(pdf).pages]


def test_escape_prints_hostile_text_verbatim(tmp_path) -> None:
    import typst

    body = "\n\n".join(f"LINE{n}: {escape(s)}" for n, s in enumerate(HOSTILE))
    src = tmp_path / "t.typ"
    src.write_text('#set page(width: 40cm, height: auto)\n#set text(font: "DejaVu Sans Mono")\n'
                   + body, encoding="utf-8")  # fmt: skip
    typst.compile(str(src), output=str(tmp_path / "t.pdf"))
    text = "\n".join(_text(tmp_path / "t.pdf"))
    lines = re.findall(r"LINE(\d+): (.*)", text)
    assert len(lines) == len(HOSTILE)  # nothing swallowed a line or became a heading
    for n, printed in lines:
        want = "".join(ch for ch in HOSTILE[int(n)] if ch >= " " or ch == "\t")
        assert printed.split() == want.split(), (n, printed)


def test_escape_formats_numbers_and_missing_values() -> None:
    assert escape(None) == "—" and escape(float("nan")) == "—"
    assert escape(1.2345678) == "1\\.23" and escape(7) == "7"
    assert escape("a\nb") == "a\\\nb"


def test_fmt_never_prints_python_tokens() -> None:
    for value in (None, float("nan"), np.float64("nan")):
        assert R.fmt(value) == "—"
    assert R.fmt(None, missing="not reached") == "not reached"
    assert R.fmt(math.inf) == "∞" and R.fmt(-math.inf) == "−∞"
    assert R.fmt(np.bool_(True)) == "yes" and R.fmt(0.000123) == "1.23e-04"


def test_parameters_become_rows() -> None:
    rows, other = parameter_rows(
        "[fig8-fni]\n  lattice.shape = [21, 21]\n  run.until = 'equilibrium'\n"
        "  (tiny report: FE on the fixed refinement level 0)\n[b]\n  x = 1"
    )
    assert rows == [
        ["fig8-fni", "lattice.shape", "[21, 21]"],
        ["fig8-fni", "run.until", "'equilibrium'"],
        ["b", "x", "1"],
    ]
    assert other == ["tiny report: FE on the fixed refinement level 0"]


def test_metric_units_come_from_what_the_table_says() -> None:
    assert unit_of("Shape errors relative to U = 0.5 a", "rms / U", "FNI vs cauchy") == ("rms", "U")
    assert unit_of("Shape errors relative to U = 0.5 a", "max", "FNI") == ("max", "U")
    assert unit_of("Convexity defect (units of a)", "defect global", "FNI") == (
        "defect global",
        "a",
    )
    assert unit_of("Outcomes", "split step", "fig15") == ("split step", "steps")
    # what the old guesses got wrong: a step count, an energy and a ratio in a table "of a"
    for title, col, row in [
        ("Convexity defect of the boundary (units of a)", "t", "FNI pull"),  # steps
        ("Convexity defect of the boundary (units of a)", "DEE", "FNI pull"),
        ("Pulled vertex: defect over the pull (units of a)", "FNI", "FNI/SNI ratio"),
        ("Uniaxial equilibrium", "|x_step - x_direct| max", "FNI"),
        ("Release", "E(end)/E(release)", "FNI"),
    ]:
        unit = unit_of(title, col, row)[1]
        assert unit in ("steps", UNKNOWN_UNIT) and (unit == "steps") == (col == "t"), (col, unit)


def test_stated_units_win_and_rows_carry_their_labels() -> None:
    sec = R.Section(
        title="Fig 8: corners",
        tables=[
            R.Table("t", ["pair", "rms / U", "ok"], [["FNI", 0.25, True], ["SNI", None, 1]]),
            R.Table("u", ["name", "E", "n", "x"], [["x", 2.0, 3, 1.5]], units=["", "E(0)", ""]),
        ],
    )
    assert list(metric_rows([sec])) == [
        ["1. Fig 8", "t", "FNI", "rms", "0.25", "U"],
        ["1. Fig 8", "t", "SNI", "ok", "1", UNKNOWN_UNIT],
        ["1. Fig 8", "u", "x", "E", "2", "E(0)"],
        ["1. Fig 8", "u", "x", "n", "3", DIMENSIONLESS],
        ["1. Fig 8", "u", "x", "x", "1.5", UNKNOWN_UNIT],  # no entry: not stated
    ]
    markup = metrics_markup(metrics([sec]))
    assert markup.count("table.cell(colspan: 4") == 2  # one group row per table
    assert markup.count("@tab-1") == 1 and markup.count("@tab-2") == 1


# ------------------------------------------------------------ the tiny report


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The CI build, once: every catalogue row on the real scenes, coarse FE, cold caches."""
    tmp = tmp_path_factory.mktemp("tiny")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("CENTROID_FE_CACHE", str(tmp / "cache"))
        import contextlib
        import io

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            code = main(["report", "--tiny", "--out", str(tmp / "report.pdf"), "--quiet",
                         "--gallery", str(tmp)])  # fmt: skip
    return code, buf.getvalue().splitlines(), tmp, _text(tmp / "report.pdf")


def test_tiny_report_has_every_section(tiny) -> None:
    code, lines, tmp, pages = tiny
    reader = pypdf.PdfReader(tmp / "report.pdf")
    titles = reader.metadata["/Keywords"].split("; ")
    assert titles == R.section_titles()
    assert code == 0, lines
    assert not [s for s in lines if "ERROR" in s]
    # rows whose claim is a model invariant (also tested in the discrete suite)
    for title in ("Fig 6: released vertex", "Fig 7: same displacement, fast vs slow"):
        assert [s for s in lines if s.startswith(title) and s.endswith(": holds")], title
    text = "\n".join(pages)
    for title in titles:
        assert title.split(":")[0] in text
    for name in ("overlay-fig8", "vertex-zoom-fig5", "dee-decay-fig9"):
        assert (tmp / f"{name}.png").stat().st_size < 150_000


def _titles(outline) -> list[str]:
    out = []
    for item in outline:
        out += _titles(item) if isinstance(item, list) else [item.title]
    return out


def test_tiny_report_reads_like_a_paper(tiny) -> None:
    _, _, tmp, pages = tiny
    reader = pypdf.PdfReader(tmp / "report.pdf")
    marks = _titles(reader.outline)
    assert len(marks) >= 12
    for n, title in enumerate(R.section_titles(), 1):
        assert f"{n}. {title}" in marks, title
    contents = [p for p in pages if p.lstrip().startswith("Contents")]
    assert contents and "1. Fig 4" in contents[0]
    for n, page in enumerate(pages, 1):  # the page number closes every page's text
        assert re.search(rf"(^|\n)\s*{n}\s*$", page), (n, page[-200:])
    # no page ends above its middle but a section's last one (sections start on a new page)
    fills = page_fills(tmp / "report.pdf")
    assert half_empty_pages(fills) == [], [(f.page, round(f.used, 2)) for f in fills]
    text = "\n".join(pages)
    assert "Figure 1:" in text and "Table 1:" in text
    assert not re.findall(r"\b(None|nan|NaN)\b", text)
    assert not re.findall(r"\bSPEC\b|\b[Ii]ssues?\b|\.\./shared", text)
    assert str(Path.cwd()) not in text.replace("\n", "")  # folders are named as the user typed


def test_tiny_report_metrics_csv_is_the_appendix(tiny) -> None:
    _, _, tmp, pages = tiny
    with open(tmp / "report-metrics.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == METRIC_COLUMNS and len(rows) > 50
    start = next(n for n, p in enumerate(pages) if p.lstrip().startswith("Appendix: every metric"))
    appendix = "\n".join(pages[start:])
    # each table's title once, on the row that opens its group (the CSV repeats it per line)
    for short in sorted({r[0] for r in rows[1:]}):
        tables = {r[1] for r in rows[1:] if r[0] == short}
        opened = re.findall(rf"(^|\n){re.escape(short)} \(Table \d+\)", appendix)
        assert len(opened) == len(tables), short
    for row in rows[1:]:
        assert row[4] in appendix and row[4] not in ("", "None", "nan")
        assert row[5] in (*KNOWN_UNITS, DIMENSIONLESS, UNKNOWN_UNIT), row
