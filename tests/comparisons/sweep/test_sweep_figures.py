"""Sweep figures and table mechanics on hand-made tables (no cluster)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from comparisons.figures import figure_style
from comparisons.sweep import (
    FigureSpec,
    SweepTable,
    axis_coordinate,
    line_figure,
    parse_cell,
    phase_figure,
    summary_cell,
)
from comparisons.sweep._run import _Throttled


def table(split_grid, xs=(1.1, 1.2, 1.3), ys=(60, 80), figure=None):
    """A two-axis run table: ``split_grid[j][i]`` at (xs[i], ys[j]); None = failed point."""
    rows = []
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            s = split_grid[j][i]
            rows.append(
                {
                    "point": f"p{i}{j}",
                    "s": str(x),
                    "stop": f"[{y}, {y}]",
                    "status": "error" if s is None else "ok",
                    "error": "",
                    "split": "" if s is None else summary_cell(s),
                    "split_step": summary_cell(100 + i) if s else "",
                }
            )
    return SweepTable(
        header=("point", "s", "stop", "status", "error", "split", "split_step"),
        rows=tuple(rows),
        axes=(("s",), ("stop",)),
        summary=("split", "split_step"),
        verb="run",
        name="t",
        figure=figure or FigureSpec(),
    )


def boundary_segments(fig):
    ax = fig.axes[0]
    return sorted(
        (tuple(np.round(ln.get_xdata(), 6)), tuple(np.round(ln.get_ydata(), 6)))
        for ln in ax.lines
        if ln.get_color() == "black" and len(ln.get_xdata()) == 2
    )


def test_phase_boundary_runs_between_split_and_stable_cells():
    # split (S) left of the boundary, stable (.) right; the boundary steps at stop = 80
    #   y=80: S S .     y=60: S . .
    t = table([[True, False, False], [True, True, False]])
    with figure_style():
        fig = phase_figure(t)
    assert boundary_segments(fig) == sorted(
        [
            ((1.15, 1.15), (50.0, 70.0)),  # between x=1.1 and 1.2 in the y=60 row
            ((1.25, 1.25), (70.0, 90.0)),  # between x=1.2 and 1.3 in the y=80 row
            ((1.15, 1.25), (70.0, 70.0)),  # the cell (1.2) that changes between the rows
        ]
    )


def test_failed_points_are_crossed_not_coloured():
    t = table([[True, None, False], [True, True, False]])
    with figure_style():
        fig = phase_figure(t)
    crosses = [ln for ln in fig.axes[0].lines if ln.get_marker() == "x"]
    assert len(crosses) == 1 and crosses[0].get_xdata()[0] == 1.2
    assert ((1.15, 1.15), (50.0, 70.0)) not in boundary_segments(fig)  # no boundary by a gap


def test_reference_and_first_number_give_the_plotted_x():
    assert axis_coordinate([[12, 12], [[11, 11]]]) == 12.0
    assert axis_coordinate(2.5, reference=3.0) == 0.5
    assert axis_coordinate("ring") is None
    t = table([[True, False, False], [True, True, False]], figure=FigureSpec(reference=1.4))
    one_axis = SweepTable(
        header=t.header, rows=t.rows[:3], axes=(("s",),), summary=t.summary, figure=t.figure
    )
    with figure_style():
        fig = line_figure(one_axis, "split_step")
    (x,) = fig.axes[0].lines[0].get_xdata()  # only the split point has a split step
    assert x == pytest.approx(1.4 - 1.1)


def test_cells_round_trip():
    for v in (None, True, False, 3, 0.1 + 0.2, 1e-300, [1, [2.5]]):
        assert parse_cell(summary_cell(v)) == v
    assert parse_cell("ring") == "ring"


def test_throttled_table_defers_a_rewrite_that_follows_too_soon():
    calls = []

    def slow_write():
        calls.append(time.perf_counter())
        time.sleep(0.05)

    t = _Throttled(slow_write)
    t.write()
    t.write()  # within 10 x 0.05 s of the first: deferred
    assert len(calls) == 1 and t.pending
    t.flush()
    assert len(calls) == 2 and not t.pending
    t.flush()
    assert len(calls) == 2  # nothing pending, nothing written
