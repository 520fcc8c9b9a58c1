"""How full the report's pages are, read back from the PDF.

A page's content ends at its lowest piece of text or graphics (a glyph, a path
point of a vector figure, the corner of an image) above the bottom margin, where
only the page number sits. A page "ends above its middle" when that lowest point
is in the upper half of the page; the report allows that only on the last page
of a section (the page before a section heading, or the last page) and on the
front matter before the first section (title block, contents).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["PageFill", "page_fills", "half_empty_pages", "BOTTOM_MARGIN_PT"]

#: The report's bottom margin (2 cm) in PDF points: below it only the page number.
BOTTOM_MARGIN_PT = 2 / 2.54 * 72


@dataclass(frozen=True)
class PageFill:
    """One page: its number (from 1), the part of its height its content covers, its headings."""

    page: int
    used: float
    headings: tuple[str, ...]


def _y(cm: Sequence[float], x: float, y: float) -> float:
    return cm[1] * x + cm[3] * y + cm[5]


def _outline_pages(reader: Any) -> dict[int, list[str]]:
    out: dict[int, list[str]] = {}

    def walk(items: Any) -> None:
        for item in items:
            if isinstance(item, list):
                walk(item)
            else:
                out.setdefault(reader.get_destination_page_number(item), []).append(item.title)

    walk(reader.outline)
    return out


def page_fills(pdf: bytes | str | Path, *, bottom: float = BOTTOM_MARGIN_PT) -> list[PageFill]:
    """The fill of every page of ``pdf`` (bytes or a path)."""
    import pypdf

    reader = pypdf.PdfReader(io.BytesIO(pdf) if isinstance(pdf, bytes) else pdf)
    headings = _outline_pages(reader)
    fills = []
    for n, page in enumerate(reader.pages):
        height = float(page.mediabox.height)
        low: list[float] = []

        def text(t: str, cm: Any, tm: Any, font: Any, size: Any, low: list[float] = low) -> None:
            if t.strip():
                low.append(tm[4] * cm[1] + tm[5] * cm[3] + cm[5])

        def graphics(op: bytes, args: Any, cm: Any, tm: Any, low: list[float] = low) -> None:
            if op in (b"m", b"l"):
                low.append(_y(cm, float(args[0]), float(args[1])))
            elif op == b"c":
                low.append(_y(cm, float(args[4]), float(args[5])))
            elif op == b"re":
                x, y, _, h = (float(a) for a in args)
                low += [_y(cm, x, y), _y(cm, x, y + h)]
            elif op == b"Do":  # an image fills the unit square of its matrix
                low += [_y(cm, 0, 0), _y(cm, 1, 0), _y(cm, 0, 1), _y(cm, 1, 1)]

        page.extract_text(visitor_text=text, visitor_operand_before=graphics)
        body = [y for y in low if bottom < y <= height]
        lowest = min(body) if body else height
        fills.append(PageFill(n + 1, (height - lowest) / height, tuple(headings.get(n, ()))))
    return fills


def half_empty_pages(fills: Sequence[PageFill], *, middle: float = 0.5) -> list[int]:
    """Pages whose content ends above ``middle`` and which do not end a section.

    A page ends a section when the next page holds a heading (sections start on
    a new page) or when it is the last page; pages before the first heading are
    the front matter and may end anywhere.
    """
    first = next((f.page for f in fills if f.headings), None)
    bad = []
    for k, f in enumerate(fills):
        if first is None or f.page < first or k + 1 == len(fills) or fills[k + 1].headings:
            continue
        if f.used < middle:
            bad.append(f.page)
    return bad
