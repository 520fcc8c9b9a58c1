"""The deformation sections' figures (tiny configuration): the numbers they draw are the
tables' numbers, compared panels share axes and colours, and leaders are marked."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.figures import DEFECT_GID, LEADER_GID, defect_label, figure_style
from comparisons.report import ReportConfig, ReportContext, registered_sections

GROUPS = ("Fig 4 (a)", "Fig 4/5 (b)", "Fig 6", "Fig 7", "Fig 8", "Fig 9-12")


@pytest.fixture(scope="module")
def sections(tmp_path_factory):
    cfg = ReportConfig(tiny=True, cache_dir=tmp_path_factory.mktemp("cache"), progress=False)
    ctx = ReportContext(cfg)
    out = {}
    with figure_style():
        for _, title, build in registered_sections():
            key = title.split(":")[0]
            if key in GROUPS:
                out[key] = build(ctx)
    return out


def _lattice_axes(fig) -> list:
    """Axes that draw lattice dots or a boundary polygon (not colour bars, not histories)."""
    return [
        ax
        for ax in fig.axes
        if ax.get_visible() and ax.get_xlabel() == "x / a" and ax.get_ylabel() == "y / a"
    ]


def _has_leaders(ax) -> bool:
    return any(c.get_gid() == LEADER_GID and len(c.get_offsets()) for c in ax.collections)


def test_every_lattice_figure_marks_its_leaders(sections) -> None:
    seen = 0
    for key, s in sections.items():
        for n, f in enumerate(s.figures):
            for ax in _lattice_axes(f.fig):
                assert _has_leaders(ax), f"{key}, figure {n + 1}, {ax.get_title()!r}"
                seen += 1
    assert seen >= 20


def _defect_lengths(fig) -> list[float]:
    out = []
    for ax in fig.axes:
        for line in ax.lines:
            if line.get_gid() == DEFECT_GID:
                p, q = np.asarray(line.get_xydata())
                out.append(float(np.linalg.norm(q - p)))
    return out


def test_fig5_zooms_draw_and_print_the_tables_defects(sections) -> None:
    s = sections["Fig 4/5 (b)"]
    near = [row[1] for row in s.tables[0].rows]  # defect near the vertex, units of a (a = 1)
    whole = [row[2] for row in s.tables[0].rows]
    panels, zoom, four = (f.fig for f in s.figures)
    assert np.allclose(_defect_lengths(zoom), near, rtol=0, atol=1e-12)
    assert np.allclose(_defect_lengths(four), near, rtol=0, atol=1e-12)
    printed = [t.get_text() for ax in zoom.axes for t in ax.texts]
    assert printed == [defect_label(d) for d in near]
    legend = " ".join(t.get_text() for t in four.legends[0].get_texts())
    assert all(defect_label(d) in legend for d in near)
    assert np.allclose(_defect_lengths(panels), whole, rtol=0, atol=1e-12)
    titles = [ax.get_title() for ax in _lattice_axes(panels)]
    assert all(defect_label(d) in t for d, t in zip(whole, titles, strict=True))


def test_fig4_zooms_draw_the_tables_defects_on_one_span(sections) -> None:
    s = sections["Fig 4 (a)"]
    near = [row[5] for row in s.tables[0].rows]
    zoom = s.figures[1].fig
    assert np.allclose(_defect_lengths(zoom), near, rtol=0, atol=1e-12)
    spans = {round(float(np.diff(ax.get_xlim())[0]), 12) for ax in _lattice_axes(zoom)}
    assert len(spans) == 1


def test_compared_panels_share_axes_and_one_colour_scale(sections) -> None:
    panels = sections["Fig 4/5 (b)"].figures[0].fig
    zoom = sections["Fig 4/5 (b)"].figures[1].fig
    snaps = sections["Fig 6"].figures[0].fig
    for fig in (panels, zoom, snaps, sections["Fig 8"].figures[0].fig):
        axes = _lattice_axes(fig)
        assert len(axes) >= 2
        assert len({ax.get_xlim() for ax in axes}) == 1, fig
        assert len({ax.get_ylim() for ax in axes}) == 1, fig
    mapped = [
        c for ax in _lattice_axes(panels) for c in ax.collections if c.get_array() is not None
    ]
    assert len(mapped) == 4  # two shaded lattices, two FE fields
    assert len({c.get_clim() for c in mapped}) == 1
    assert all(c.get_cmap() == mapped[0].get_cmap() for c in mapped)
