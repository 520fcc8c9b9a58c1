"""Error maps: the node colours are the errors given, one colour scale, leaders marked."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.figures import (
    ERRORMAP_GID,
    LEADER_GID,
    ErrorMap,
    PlotError,
    errormap_figure,
    figure_style,
)


def _nodes(n: int = 6) -> np.ndarray:
    return np.stack(np.meshgrid(np.arange(n), np.arange(n), indexing="ij"), -1).reshape(-1, 2) * 1.0


def _node_collections(fig):
    return [c for ax in fig.axes for c in ax.collections if c.get_gid() == ERRORMAP_GID]


def test_colours_are_the_errors_on_one_shared_scale() -> None:
    pts = _nodes()
    rng = np.random.default_rng(1)
    e1, e2 = rng.random(len(pts)), 3.0 * rng.random(len(pts))
    with figure_style():
        fig = errormap_figure([ErrorMap("a", pts, e1), ErrorMap("b", pts, e2)])
    cols = _node_collections(fig)
    assert len(cols) == 2
    np.testing.assert_allclose(cols[0].get_array(), e1)
    np.testing.assert_allclose(cols[1].get_array(), e2)
    # one scale: 0 .. the largest error of all panels, the same for both
    assert {c.get_clim() for c in cols} == {(0.0, float(max(e1.max(), e2.max())))}
    np.testing.assert_allclose(cols[0].get_offsets(), pts)


def test_vmax_sets_the_top_of_the_scale() -> None:
    pts = _nodes()
    with figure_style():
        fig = errormap_figure([ErrorMap("a", pts, np.ones(len(pts)))], vmax=2.5)
    assert _node_collections(fig)[0].get_clim() == (0.0, 2.5)


def test_leaders_are_marked_where_given() -> None:
    pts = _nodes()
    lead = pts[[0, -1]]
    with figure_style():
        fig = errormap_figure(
            [ErrorMap("a", pts, np.zeros(len(pts)), lead), ErrorMap("b", pts, np.zeros(len(pts)))]
        )
    marked = [ax for ax in fig.axes for c in ax.collections if c.get_gid() == LEADER_GID]
    assert len(marked) == 1
    got = [c for c in marked[0].collections if c.get_gid() == LEADER_GID][0].get_offsets()
    np.testing.assert_allclose(got, lead)


def test_from_fields_is_the_node_distance_over_U() -> None:
    pts = _nodes(3)
    ud = np.zeros((9, 2))
    uc = np.zeros((9, 2))
    uc[4] = [3.0, 4.0]
    m = ErrorMap.from_fields("x", pts, ud, uc, U=2.0)
    expected = np.zeros(9)
    expected[4] = 2.5
    np.testing.assert_allclose(m.error, expected)


def test_bad_inputs_are_refused() -> None:
    pts = _nodes(3)
    with pytest.raises(PlotError, match="8 errors for 9 nodes"):
        ErrorMap("x", pts, np.zeros(8))
    with pytest.raises(PlotError, match="finite"):
        ErrorMap("x", pts, np.full(9, np.nan))
    with pytest.raises(PlotError, match="shapes"):
        ErrorMap.from_fields("x", pts, np.zeros((9, 2)), np.zeros((8, 2)), 1.0)
    with pytest.raises(PlotError, match="at least one"):
        errormap_figure([])


def test_length_profile_lines_are_the_profiles_sorted_by_length() -> None:
    from comparisons.figures import length_profile_figure

    with figure_style():
        fig = length_profile_figure({"SNI": [(1.0, 0.17), (0.01, 0.04), (0.3, 0.07)]})
    ax = fig.axes[0]
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "SNI")
    np.testing.assert_allclose(line.get_xdata(), [0.01, 0.3, 1.0])
    np.testing.assert_allclose(line.get_ydata(), [0.04, 0.07, 0.17])
    assert ax.get_xscale() == "log"
    with pytest.raises(PlotError, match="at least one"):
        length_profile_figure({})
