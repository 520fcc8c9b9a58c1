"""The deformation sections' figures (tiny configuration): the numbers they draw are the
tables' numbers, compared panels share axes and colours, and leaders are marked."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.engine import turning_angles
from comparisons.figures import DEFECT_GID, LEADER_GID, defect_label
from comparisons.report import ReportConfig

GROUPS = (
    "Fig 4 (a)",
    "Fig 4 (a), matched speeds",
    "Fig 4/5 (b)",
    "Fig 6",
    "Fig 7",
    "Fig 8",
    "Fig 9-12",
)


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    return ReportConfig(tiny=True, cache_dir=tmp_path_factory.mktemp("cache"), progress=False)


@pytest.fixture(scope="module")
def sections(config, build_sections):
    return build_sections(config, GROUPS, styled=True)


def test_a_warm_build_keys_every_deformation_figure_as_the_cold_one_did(
    sections, config, build_sections, same_recipe_keys
):
    assert same_recipe_keys(sections, build_sections(config, GROUPS, styled=True)) >= 14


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


def _drawn_local(ax) -> list[tuple[list[float], float]]:
    """Turning angles recomputed from the drawn artists: per boundary drawn in ``ax``,
    ``([turn 1, turn 2, turn 3, min turn], local-hull defect)``, each turn the smaller
    of the two edges, as the tables print them."""
    out = []
    segs = [np.asarray(ln.get_xydata()) for ln in ax.lines if ln.get_gid() == DEFECT_GID]
    lengths = [float(np.linalg.norm(q[1] - q[0])) for q in segs]
    boundaries = [
        np.asarray(ln.get_xydata())[:-1]
        for ln in ax.lines
        if ln.get_gid() is None and len(ln.get_xydata()) > 8
    ]
    for nodes in (np.asarray(c.get_offsets()) for c in ax.collections):
        if not len(nodes) or nodes.shape != (6, 2):
            continue
        for loop in boundaries:
            idx = [np.flatnonzero(np.all(loop == q, axis=1)) for q in nodes]
            if all(len(i) == 1 for i in idx):
                t = turning_angles(loop)[[i[0] for i in idx]]  # nodes -3, -2, -1, 1, 2, 3
                turns = [min(t[2], t[3]), min(t[1], t[4]), min(t[0], t[5])]
                out.append(([*turns, min(turns)], lengths))
    return out


def _check_local_rows(fig, rows: list, first: int) -> int:
    """Every table row (turns at columns ``first .. first+3``, local hull next) is drawn."""
    drawn = [d for ax in _lattice_axes(fig) for d in _drawn_local(ax)]
    hits = 0
    for row in rows:
        want = [float(c) for c in row[first : first + 4]]
        hull = float(row[first + 4])
        for turns, lengths in drawn:
            if np.allclose(turns, want, rtol=0, atol=1e-12):
                assert hull == 0 or any(abs(ln - hull) < 1e-12 for ln in lengths)
                hits += 1
                break
    return hits


def test_fig5_zooms_draw_and_print_the_tables_local_measures(sections) -> None:
    s = sections["Fig 4/5 (b)"]
    rows = s.tables[0].rows  # shape, turn 1-3, min turn, local hull, ...
    panels, zoom, four = (f.fig for f in s.figures)
    assert _check_local_rows(zoom, rows, 1) == len(rows) == 6  # every reading, both continua
    shown = [r for r in rows if r[0] in ("FNI (discrete)", "SNI ball (discrete)")]
    shown += [r for r in rows if r[0] in ("Cauchy", "second gradient")]
    assert _check_local_rows(four, shown, 1) == 4
    printed = [t.get_text().replace("\n", ", ") for ax in zoom.axes for t in ax.texts]
    assert printed == [f"min turn {r[4]:.3g}\u00b0, local hull {r[5]:.3g} a" for r in rows]
    legend = " ".join(t.get_text() for t in four.legends[0].get_texts())
    assert all(f"min turn {r[4]:.3g}\u00b0, local hull {r[5]:.3g} a" in legend for r in shown)
    whole = [r[8] for r in shown]  # the whole-boundary hull defect, the labelled extra
    assert np.allclose(_defect_lengths(panels), whole, rtol=0, atol=1e-12)
    titles = [ax.get_title() for ax in _lattice_axes(panels)]
    assert all(defect_label(d) in t for d, t in zip(whole, titles, strict=True))
    zoom_lims = {(ax.get_xlim(), ax.get_ylim()) for ax in _lattice_axes(zoom)}
    assert len(zoom_lims) == 1  # one window for every shape, the last panel included


def test_fig4_zooms_draw_the_tables_local_measures_on_one_span(sections) -> None:
    s = sections["Fig 4 (a)"]
    rows = s.tables[0].rows  # scene, t, |u|, turn 1-3, min turn, local hull, ...
    zoom = s.figures[1].fig
    assert _check_local_rows(zoom, rows, 3) == len(rows) == 6
    axes = _lattice_axes(zoom)
    spans = {round(float(np.diff(ax.get_xlim())[0]), 12) for ax in axes}
    spans |= {round(float(np.diff(ax.get_ylim())[0]), 12) for ax in axes}
    assert len(spans) == 1
    pulled = {(ax.get_xlim(), ax.get_ylim()) for ax in axes if "pulled" in ax.get_title()}
    assert len(pulled) == 1  # every pulled reading in the very same window


def test_matched_speed_section_says_whether_the_contrast_survives(sections) -> None:
    s = sections["Fig 4 (a), matched speeds"]
    (table,) = s.tables
    assert [r[0] for r in table.rows] == ["FNI", "SNI ball", "SNI ring", "SNI w2 < 0"]
    for r in table.rows:  # the matched speed is the FNI speed times D / D_FNI
        assert r[6] == pytest.approx(r[3] * r[2], rel=1e-12)
    assert "matched speed" in s.verdict_text and (
        "survives" in s.verdict_text or "speed effect" in s.verdict_text
    )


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
    assert len(mapped) == 6  # two shaded lattices (cells and dots), two FE fields
    assert len({c.get_clim() for c in mapped}) == 1
    assert all(c.get_cmap() == mapped[0].get_cmap() for c in mapped)
