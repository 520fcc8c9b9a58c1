"""The report as a Typst document: text escaping and the generated ``.typ`` source.

:func:`document` turns the built sections into Typst markup: a title block with
the provenance, a contents page, an introduction with the model's equations, a
summary table, one numbered heading per section (claim, rule and verdict,
numbered tables, numbered figures, the scene parameters as a compact table) and
an appendix table of every metric. Headings become the PDF's bookmarks.

Every piece of text that does not come from this module goes through
:func:`escape`, so a ``#``, ``$``, ``*`` or ``]`` in a caption or a scene value
is printed, never interpreted.
"""

from __future__ import annotations

import string
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ._allmetrics import UNITS_NOTE, Metric
from ._context import Section, Table, fmt, holds

__all__ = ["escape", "FigureFile", "document", "metrics_markup", "parameter_rows"]

#: Every ASCII punctuation character is escaped: each one means something somewhere in
#: Typst markup (``#`` code, ``$`` math, ``*``/``_`` emphasis, ``@`` references, ``<``/``>``
#: labels, ``//`` comments, ``=``/``-``/``+``/``/`` at a line start, ``~`` a fixed space ...),
#: and an escaped character always prints as itself.
_SPECIAL = frozenset(string.punctuation)


def escape(text: Any) -> str:
    """``text`` as Typst markup that prints exactly ``text``.

    Punctuation is backslash-escaped, a newline becomes a line break and other
    control characters are dropped. Numbers and other objects are formatted
    with :func:`~comparisons.report._context.fmt` first.
    """
    if not isinstance(text, str):
        text = fmt(text)
    out = []
    for ch in text.replace("\r\n", "\n"):
        if ch in _SPECIAL:
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\\n")
        elif ch == "\t":
            out.append(" ")
        elif ord(ch) < 32 or ord(ch) == 127:
            continue
        else:
            out.append(ch)
    return "".join(out)


@dataclass
class FigureFile:
    """A figure written for the document: its file name (in the build folder) and size."""

    name: str
    caption: str
    width_in: float
    height_in: float
    label: str


#: Text block of A4 with 2 cm margins, in inches; figures are scaled into it.
_TEXT_WIDTH_IN = (210 - 40) / 25.4
#: Figures are placed where they are written (no floats), so a figure that does not
#: fit below the text moves to the next page and leaves the rest of this one blank.
#: A figure with its caption takes at most 45 % of the text block: a page is left
#: only when less than that is free, so every page but a section's last is filled
#: below its middle.
_MAX_FIG_HEIGHT_IN = 0.38 * (297 - 40) / 25.4

_PREAMBLE = r"""#set document(title: "centroid-fe report", author: "centroid-fe",
  keywords: (KEYWORDS))
#set page(paper: "a4", margin: 2cm, numbering: "1", number-align: center)
#set text(size: 10pt)
#set par(justify: true)
#set heading(numbering: "1.")
#show heading.where(level: 1): set text(size: 13pt)
#show heading.where(level: 1): it => { pagebreak(weak: true); it }
#show figure.where(kind: table): set figure.caption(position: top)
#show figure.where(kind: table): set block(breakable: true)
#set figure(gap: 0.6em)
#show figure.caption: set text(size: 9pt)
#set table(inset: (x: 4pt, y: 2.5pt), stroke: 0.4pt + luma(160))
"""

_INTRODUCTION = r"""
#heading(numbering: none)[The model and the quantities measured]
A lattice of elements $x_k$, indexed by integer positions $k$, is moved by a few
leaders that follow a prescribed motion. Between two actual configurations the
algorithm passes through virtual ones: starting at the leader and proceeding in
concentric square frames, every element moves to the weighted centroid of its
neighbours within the interaction range (first neighbours: Chebyshev distance 1),

$ x_k <- (sum_q w_q y_q) / (sum_q w_q), $

where $y_q = x_q$ when the bond $k q$ is intact and $y_q$ is the position of the
fictitious element that replaces $q$ once the bond is broken (or $q$ lies outside
the body); the paper's model has $w_q = 1$. A bond breaks for good when its actual
length exceeds $s_f a_b |q - k|$.

The discrete energy equivalent (DEE, the paper's eq. 2) sums over the pairs of
first neighbours, $a_b$ being the lattice step and $|q - k|$ the index distance
($1$ or $sqrt(2)$):

$ cal(E)^D = sum_((k, q)) (|x_k - x_q| - a_b |q - k|)^2 / (|q - k|^2). $

Under a uniaxial load without fracture the DEE gives the discrete stress (eq. 3,
$alpha = 1$, units with $2E = 1$), $A$ being the area of the deformed boundary
polygon:

$ (sigma^D)^2 = alpha cal(E)^D / A. $

Griffith's energy of a body of area $A$ with $l$ bonds broken by the load
(eqs. 4 and 5) and the coefficient $beta$ read from the cracked equilibrium
(eq. 6) are

$ E_"TOT" = E_b + (sigma^D)^2 A - (sigma^D)^2 beta l^2, quad
  beta = ((sigma^D)^2 A - alpha cal(E)^D_"crack") / ((sigma^D)^2 l^2), $

with the energy spent breaking the bonds estimated as the paper does (eq. 7), a
bond of Chebyshev distance 1 held exactly at its threshold,

$ E_b = alpha n a_b^2 (s_f - 1)^2, quad n = l, $

and also summed from the DEE term each broken bond held when it broke. The energy
balance compares $E_b + cal(E)^D_"crack"$ with the DEE of the same load without
fracture.

Lengths are in units of the lattice step $a$; shape errors are relative to $U$,
the largest prescribed displacement.
"""


def _cell(value: Any) -> str:
    return f"[{escape(value)}]"


def table_markup(t: Table, label: str, *, size: str = "8.5pt", columns: str | None = None) -> str:
    """One numbered table: a figure of kind table with the title as its caption."""
    ncol = max([len(t.columns), *(len(r) for r in t.rows)] or [1])
    header = ", ".join(f"[*{escape(c)}*]" for c in t.columns)
    header += ", []" * (ncol - len(t.columns))
    cells = []
    for row in t.rows:
        row = list(row) + [""] * (ncol - len(row))
        cells.append(", ".join(_cell(c) for c in row))
    body = ",\n    ".join(cells)
    note = f"\n#text(size: 8pt, fill: luma(70))[{escape(t.note)}]" if t.note else ""
    return (
        f"#figure(\n  text(size: {size}, table(\n    columns: {columns or ncol}, align: left,\n"
        f"    table.header({header}),\n    {body}\n  )),\n"
        f"  caption: [{escape(t.title)}],\n) <{label}>{note}\n"
    )


def parameter_rows(parameters: str) -> tuple[list[list[str]], list[str]]:
    """Split a section's parameter text into ``[scene, parameter, value]`` rows and free lines.

    The text is the one :meth:`ReportContext.parameters` prints: a ``[scene]`` line
    followed by indented ``key = value`` lines; any other line is kept as text.
    """
    rows: list[list[str]] = []
    other: list[str] = []
    scene = ""
    for raw in parameters.splitlines():
        line = raw.strip()
        if not line:
            continue
        if line.startswith("[") and line.endswith("]") and "=" not in line:
            scene = line[1:-1]
        elif "=" in line and raw.startswith(" "):
            key, value = (s.strip() for s in line.split("=", 1))
            rows.append([scene, key, value])
        else:
            other.append(line.strip("()"))
    return rows, other


#: Characters (7 pt) that fit in half the text width: a parameter table this narrow
#: is printed as two tables side by side, half the rows each.
_HALF_WIDTH_CHARS = 62


def _parameter_table(scenes: Sequence[str], rows: Sequence[tuple[str, list[str | None]]]) -> str:
    cells = ["[]", *(f"[*{escape(s)}*]" for s in scenes)]
    for key, got in rows:
        cells.append(_cell(key))
        if len(scenes) > 1 and len(set(got)) == 1:
            cells.append(f"table.cell(colspan: {len(scenes)})[#raw({_typst_string(got[0])})]")
        else:
            cells += [f"[#raw({_typst_string(v)})]" if v is not None else "[]" for v in got]
    return (
        f"table(columns: {len(scenes) + 1}, stroke: none, inset: (x: 3pt, y: 1.5pt),\n  "
        + ", ".join(cells)
        + "\n)"
    )


def _parameters_markup(parameters: str) -> str:
    """The scene parameters as one table: a row per parameter, a column per scene.

    A value shared by every scene is printed once across the scene columns; a
    narrow table of many rows is split into two halves side by side.
    """
    rows, other = parameter_rows(parameters)
    out = ["*Scene parameters.* "]
    if other:
        out.append(escape("; ".join(other)) + "\n")
    if not rows:
        return "".join(out)
    scenes = list(dict.fromkeys(s for s, _, _ in rows))
    values: dict[str, dict[str, str]] = {}
    for s, k, v in rows:
        values.setdefault(k, {})[s] = v
    table = [(key, [by_scene.get(s) for s in scenes]) for key, by_scene in values.items()]
    width = max(len(k) for k in values) + sum(
        max([len(s), *(len(got[n] or "") for _, got in table)]) + 2 for n, s in enumerate(scenes)
    )
    if len(table) >= 8 and width <= _HALF_WIDTH_CHARS:
        half = (len(table) + 1) // 2
        body = (
            "grid(columns: (1fr, 1fr), column-gutter: 12pt, "
            f"{_parameter_table(scenes, table[:half])}, {_parameter_table(scenes, table[half:])})"
        )
    else:
        body = _parameter_table(scenes, table)
    return "".join(out) + f"\n#text(size: 7pt, {body})\n"


def _typst_string(text: str) -> str:
    """``text`` as a Typst string literal."""
    body = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return '"' + "".join(ch for ch in body if ord(ch) >= 32) + '"'


def _figure_markup(f: FigureFile) -> str:
    scale = min(1.0, _TEXT_WIDTH_IN / f.width_in, _MAX_FIG_HEIGHT_IN / f.height_in)
    return (
        f'#figure(image("{f.name}", width: {f.width_in * scale:.3f}in), '
        f"caption: [{escape(f.caption)}]) <{f.label}>\n"
    )


def _section_markup(
    n: int, s: Section, figures: Sequence[FigureFile], table_labels: Sequence[str]
) -> str:
    out = [f"\n= {escape(s.title)} <sec-{n}>\n"]
    if s.error:
        out.append(
            f'*This section could not be built.* #text(fill: rgb("#cc0000"))[{escape(s.error)}]\n'
        )
        return "".join(out)
    if s.claim:
        out.append(f"*What the paper claims.* {escape(s.claim)}\n\n")
    refs = [f"@{lab}" for lab in table_labels] + [f"@{f.label}" for f in figures]
    computed = f" Numbers in {', '.join(refs)}." if refs else ""
    out.append(
        f"*Rule and verdict: {escape(holds(s.verdict))}.* {escape(s.verdict_text)}{computed}\n\n"
    )
    for t, lab in zip(s.tables, table_labels, strict=True):
        out.append(table_markup(t, lab))
    # text before figures: a figure that does not fit moves to the next page whole and
    # leaves less than half a page blank, where a few lines of text would spill onto
    # a page of their own
    if s.parameters:
        out.append(_parameters_markup(s.parameters))
    out.append(f"\n#text(size: 7pt, fill: luma(100))[Section built in {s.seconds:.1f} s.]\n")
    for f in figures:
        out.append(_figure_markup(f))
    return "".join(out)


def metrics_markup(metrics: Sequence[Metric]) -> str:
    """The appendix of every metric: one row per metric, grouped under its section and table.

    A group starts with a row naming the section and the table (with a reference
    to it); its metrics follow with their row label, quantity, value and unit.
    """
    out = [
        "\n#heading(numbering: none)[Appendix: every metric] <appendix-metrics>\n",
        "Every number of every section's tables, one row per metric, under the section and "
        "the table it comes from. The same rows, with the section and the table on each "
        "line, are written as `report-metrics.csv` beside this PDF. " + escape(UNITS_NOTE) + "\n\n",
    ]
    cells = []
    group = None
    for m in metrics:
        if (m.section, m.table_index) != group:
            group = (m.section, m.table_index)
            cells.append(
                f"table.cell(colspan: 4, fill: luma(235))[*{escape(m.section)}* "
                f"(@tab-{m.table_index + 1}) {escape(m.table)}]"
            )
        cells.append(", ".join(_cell(c) for c in (m.row, m.quantity, m.value, m.unit)))
    header = "table.header([*row*], [*quantity*], [*value*], [*unit*])"
    body = ",\n    ".join(cells)
    out.append(
        "#text(size: 7.5pt, table(\n    columns: (1.4fr, 1.6fr, auto, auto), align: left,\n"
        f"    {header},\n    {body}\n))\n"
    )
    return "".join(out)


def _title_block(prov: dict, date: str, configuration: str) -> str:
    packages = ", ".join(f"{k} {fmt(v)}" for k, v in prov["packages"].items())
    rows = [
        ["date", date],
        ["centroid-fe", prov["centroid-fe"]],
        ["git revision", prov["git"] or "not a git checkout"],
        ["configuration", configuration],
        ["packages", packages],
    ]
    cells = ", ".join(f"[*{escape(k)}*], {_cell(v)}" for k, v in rows)
    return (
        "#align(center)[\n"
        '  #text(size: 17pt, weight: "bold")[Centroid-based propagating lattices vs. continua]\n'
        "  #v(0.4em)\n  #text(size: 10.5pt)[Reproduction report]\n]\n#v(1em)\n"
        "Reproduction report of Della Corte, Battista, dell'Isola, Giorgio (2017), _Modeling "
        "deformable bodies using discrete systems with centroid\\-based propagating "
        "interaction: fracture and crack evolution_, against scikit\\-fem Cauchy, Mindlin "
        "second\\-gradient and homogenized continua. Every number in this report was "
        "computed by the run that wrote it; every verdict follows from the rule stated in "
        "its section.\n\n"
        f"#text(size: 8.5pt, table(columns: (auto, 1fr), stroke: none, {cells}))\n"
        "#pagebreak()\n#outline(depth: 1)\n#pagebreak()\n"
    )


def document(
    sections: Sequence[Section],
    figures: Sequence[Sequence[FigureFile]],
    metrics: Sequence[Metric],
    *,
    prov: dict,
    date: str,
    configuration: str,
) -> str:
    """The whole Typst source of the report.

    Parameters
    ----------
    sections : the built sections, in order
    figures : the written figure files of each section (same order)
    metrics : every metric (:func:`~comparisons.report._allmetrics.metrics`), the appendix
    prov : the :func:`~comparisons.provenance.provenance` block
    date, configuration : printed in the title block
    """
    # one keyword string: the section titles, "; " apart (titles may hold commas)
    keywords = _typst_string("; ".join(s.title for s in sections))
    out = [_PREAMBLE.replace("KEYWORDS", keywords + ",")]
    out.append(_title_block(prov, date, configuration))
    out.append(_INTRODUCTION)
    rows = []
    for n, s in enumerate(sections, 1):
        verdict = "ERROR" if s.error else holds(s.verdict)
        key = "; ".join(f"{k} {fmt(v)}" for k, v in s.summary.items())
        rows.append([f"{n}. {s.title.split(':', 1)[0]}", verdict, key])
    out.append("\n#heading(numbering: none)[Summary]\n")
    out.append(
        table_markup(
            Table(
                "Every section, its verdict and headline numbers",
                ["section", "verdict", "headline numbers"],
                rows,
            ),
            "tab-summary",
        )
    )
    tab = 0
    for n, (s, figs) in enumerate(zip(sections, figures, strict=True), 1):
        labels = [f"tab-{tab + k + 1}" for k in range(len(s.tables))]
        tab += len(s.tables)
        out.append(_section_markup(n, s, figs, labels))
    out.append(metrics_markup(metrics))
    return "".join(out)
