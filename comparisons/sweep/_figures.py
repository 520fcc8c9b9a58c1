"""Figures of a sweep table: line figures (one axis), phase diagrams (two axes).

* One axis: :func:`line_figure` draws a summary number against the axis, one
  line per table (so sweeps over the same key, e.g. FNI and SNI against the
  lattice size, share a figure).
* Two axes: :func:`phase_figure` draws the outcome of every point on the grid:
  points that split coloured by their split step, stable points grey, failed
  or missing points white with a cross; the boundary between the split and
  the stable cells is drawn as a black line along the cell edges. A summary
  number without a split column is drawn as a coloured map (:func:`map_figure`).

The x (and y) coordinate of an axis is the first number in the value of its
first key (``lattice.shape = [12, 12]`` -> 12; a zipped axis uses its first
key); ``[figure] reference = r`` in the sweep file plots ``r - value`` instead
(e.g. ``s_c - s_f``). :func:`sweep_result` reads a sweep folder back into its
table and a figure: the entry point for a report.

matplotlib is imported inside the functions that draw.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..io import bytes_writer, write_outputs
from ._table import SweepTable, parse_cell, read_sweep

__all__ = [
    "FIGURES_DIR",
    "SweepResult",
    "axis_coordinate",
    "numeric_columns",
    "line_figure",
    "lines_figure",
    "phase_figure",
    "map_figure",
    "maps_figure",
    "sweep_figure",
    "sweep_result",
    "write_figures",
]

FIGURES_DIR = "figures"


def axis_coordinate(value: Any, reference: float | None = None) -> float | None:
    """The plotted coordinate of an axis value (see the module docstring)."""
    x = _first_number(value)
    if x is None:
        return None
    return reference - x if reference is not None else x


def _first_number(v: Any) -> float | None:
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, int | float):
        return float(v)
    if isinstance(v, list):
        for item in v:
            x = _first_number(item)
            if x is not None:
                return x
    return None


def _ok_rows(table: SweepTable) -> list[dict[str, str]]:
    return [r for r in table.rows if r.get("status") == "ok"]


def numeric_columns(table: SweepTable) -> list[str]:
    """Summary columns holding numbers (booleans count: split 0/1) in some ok row."""
    out = []
    for c in table.summary:
        vals = [parse_cell(r.get(c, "")) for r in _ok_rows(table)]
        if any(isinstance(v, int | float) for v in vals):
            out.append(c)
    return out


def _xy(table: SweepTable, column: str, axis: int = 0) -> tuple[list[float], list[float]]:
    key = table.axes[axis][0]
    ref = table.figure.reference if axis == 0 else None
    pts = []
    for r in _ok_rows(table):
        x = axis_coordinate(parse_cell(r.get(key, "")), ref)
        y = parse_cell(r.get(column, ""))
        if x is not None and isinstance(y, int | float) and math.isfinite(float(y)):
            pts.append((x, float(y)))
    pts.sort()
    return [p[0] for p in pts], [p[1] for p in pts]


def _new_figure(size=(5.0, 3.6)):
    from matplotlib.figure import Figure

    return Figure(figsize=size)


def _draw_line(ax, tables, column, labels, marks) -> None:
    for t, label in zip(tables, labels, strict=True):
        x, y = _xy(t, column)
        ax.plot(x, y, "o-", label=label)
    first = tables[0]
    for text, at in (marks or {}).items():
        ax.axvline(at, color="#9A9A9A", linestyle="--", linewidth=1.0, label=text)
    ax.set_xlabel(first.figure.x_label or first.axes[0][0])
    ax.set_ylabel(column)
    if first.figure.x_log:
        ax.set_xscale("log")
    if first.figure.y_log and column != "split":
        ax.set_yscale("log")
    if column == "split":
        ax.set_yticks([0, 1], ["stable", "split"])
    if len(tables) > 1 or marks:
        ax.legend()


def line_figure(
    tables: SweepTable | Sequence[SweepTable],
    column: str,
    *,
    labels: Sequence[str] | None = None,
    marks: Mapping[str, float] | None = None,
    title: str | None = None,
):
    """``column`` against the (first) axis of each table, one line per table.

    ``marks`` draws labelled vertical dashed lines (e.g. ``{"critical s_f": 1.1594}``).
    """
    tables = [tables] if isinstance(tables, SweepTable) else list(tables)
    labels = list(labels) if labels is not None else [t.name for t in tables]
    fig = _new_figure()
    ax = fig.add_subplot()
    _draw_line(ax, tables, column, labels, marks)
    ax.set_title(title or tables[0].name)
    return fig


def _panels(n: int, size=(2.9, 2.3)):
    """A figure with ``n`` panels in up to 3 columns; returns (figure, axes list)."""
    cols = min(3, n)
    rows = math.ceil(n / cols)
    fig = _new_figure((size[0] * cols, size[1] * rows))
    axes = [fig.add_subplot(rows, cols, i + 1) for i in range(n)]
    return fig, axes


def lines_figure(table: SweepTable, columns: Sequence[str] | None = None):
    """One line panel per summary number (default: every numeric column) of a one-axis table."""
    columns = list(columns) if columns is not None else numeric_columns(table)
    fig, axes = _panels(len(columns))
    for ax, c in zip(axes, columns, strict=True):
        _draw_line(ax, [table], c, [table.name], None)
    fig.suptitle(table.name)
    return fig


def _edges(centres: list[float], log: bool) -> list[float]:
    """Cell edges around sorted centres (midpoints; geometric on a log scale)."""
    if len(centres) == 1:
        c = centres[0]
        return [c * 0.9, c * 1.1] if log and c > 0 else [c - 0.5, c + 0.5]
    f = (lambda a, b: math.sqrt(a * b)) if log else (lambda a, b: 0.5 * (a + b))
    mids = [f(a, b) for a, b in zip(centres[:-1], centres[1:], strict=True)]
    first = centres[0] ** 2 / mids[0] if log else 2 * centres[0] - mids[0]
    last = centres[-1] ** 2 / mids[-1] if log else 2 * centres[-1] - mids[-1]
    return [first, *mids, last]


def _grid(table: SweepTable, column: str):
    """``(xs, ys, values)``: sorted coordinates and ``values[j][i]`` at (xs[i], ys[j])."""
    kx, ky = table.axes[0][0], table.axes[1][0]
    ref = table.figure.reference
    cells = {}
    xs_set, ys_set = set(), set()
    for r in table.rows:
        x = axis_coordinate(parse_cell(r.get(kx, "")), ref)
        y = axis_coordinate(parse_cell(r.get(ky, "")))
        if x is None or y is None:
            continue
        xs_set.add(x)
        ys_set.add(y)
        v = parse_cell(r.get(column, "")) if r.get("status") == "ok" else None
        cells[(x, y)] = v
    xs, ys = sorted(xs_set), sorted(ys_set)
    values = [[cells.get((x, y)) for x in xs] for y in ys]
    return xs, ys, values


def _axes_labels(ax, table: SweepTable) -> None:
    ax.set_xlabel(table.figure.x_label or table.axes[0][0])
    ax.set_ylabel(table.figure.y_label or table.axes[1][0])
    if table.figure.x_log:
        ax.set_xscale("log")
    if table.figure.y_log:
        ax.set_yscale("log")


def phase_figure(table: SweepTable, *, marks: Mapping[str, float] | None = None, title=None):
    """Split / stable over the two axes, split cells coloured by split step, boundary drawn."""
    import numpy as np
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    xs, ys, split = _grid(table, "split")
    _, _, step = _grid(table, "split_step")
    ex, ey = _edges(xs, table.figure.x_log), _edges(ys, table.figure.y_log)
    fig = _new_figure((5.6, 4.0))
    ax = fig.add_subplot()
    steps = np.array([[s if isinstance(s, int | float) else np.nan for s in row] for row in step])
    stable = np.array([[1.0 if v is False else np.nan for v in row] for row in split])
    ax.pcolormesh(ex, ey, stable, cmap=ListedColormap(["#D9D9D9"]), vmin=0, vmax=1)
    mesh = None
    if np.isfinite(steps).any():
        mesh = ax.pcolormesh(ex, ey, np.ma.masked_invalid(steps), cmap="viridis")
        fig.colorbar(mesh, ax=ax, label="split step")
    for j, row in enumerate(split):
        for i, v in enumerate(row):
            if v is None:
                ax.plot(xs[i], ys[j], "x", color="#CC0000")
    for j, row in enumerate(split):  # the boundary: edges between a split and a stable cell
        for i, v in enumerate(row):
            if i + 1 < len(row) and {v, row[i + 1]} == {True, False}:
                ax.plot([ex[i + 1]] * 2, [ey[j], ey[j + 1]], color="black", linewidth=1.8)
            if j + 1 < len(split) and {v, split[j + 1][i]} == {True, False}:
                ax.plot([ex[i], ex[i + 1]], [ey[j + 1]] * 2, color="black", linewidth=1.8)
    for text, at in (marks or {}).items():
        ax.axvline(at, color="#CC0000", linestyle="--", linewidth=1.0)
        ax.annotate(
            text,
            (at, ey[-1]),
            xytext=(2, -10),
            textcoords="offset points",
            color="#CC0000",
            fontsize=7,
        )
    ax.set_xlim(ex[0], ex[-1])
    ax.set_ylim(ey[0], ey[-1])
    _axes_labels(ax, table)
    handles = [
        Patch(facecolor="#D9D9D9", label="stable"),
        Line2D([], [], color="black", linewidth=1.8, label="split / stable boundary"),
    ]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0, -0.18), ncol=2)
    ax.set_title(title or f"{table.name}: stable / split")
    return fig


def _draw_map(fig, ax, table: SweepTable, column: str) -> None:
    import numpy as np

    xs, ys, vals = _grid(table, column)
    arr = np.array(
        [[float(v) if isinstance(v, int | float) else np.nan for v in row] for row in vals]
    )
    ex, ey = _edges(xs, table.figure.x_log), _edges(ys, table.figure.y_log)
    mesh = ax.pcolormesh(ex, ey, np.ma.masked_invalid(arr), cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=column)
    _axes_labels(ax, table)


def map_figure(table: SweepTable, column: str, *, title=None):
    """A summary number coloured over the two axes (failed or missing points blank)."""
    fig = _new_figure((5.6, 4.0))
    ax = fig.add_subplot()
    _draw_map(fig, ax, table, column)
    ax.set_title(title or f"{table.name}: {column}")
    return fig


def maps_figure(table: SweepTable, columns: Sequence[str] | None = None):
    """One map panel per summary number (default: every numeric column) of a two-axis table."""
    columns = list(columns) if columns is not None else numeric_columns(table)
    fig, axes = _panels(len(columns), size=(3.4, 2.6))
    for ax, c in zip(axes, columns, strict=True):
        _draw_map(fig, ax, table, c)
        ax.set_title(c)
    fig.suptitle(table.name)
    return fig


def sweep_figure(table: SweepTable, column: str | None = None, **kwargs):
    """The natural figure of a table: a line (one axis), the phase diagram or a map (two).

    ``column`` defaults to ``split`` when the table has one, else its first numeric column.
    """
    if column is None:
        nums = numeric_columns(table)
        column = "split" if "split" in table.summary else (nums[0] if nums else None)
    if column is None:
        raise ValueError(f"{table.name}: no numeric summary column to draw")
    if len(table.axes) == 1:
        return line_figure(table, column, **kwargs)
    if len(table.axes) == 2:
        if column == "split":
            return phase_figure(table, **kwargs)
        kwargs.pop("marks", None)
        return map_figure(table, column, **kwargs)
    raise ValueError(
        f"{table.name}: figures need one or two axes (the sweep has {len(table.axes)})"
    )


@dataclass(frozen=True)
class SweepResult:
    """A sweep folder read back: its table and the figure of one column."""

    table: SweepTable
    figure: Any
    column: str | None


def sweep_result(path: str | Path, column: str | None = None, **kwargs) -> SweepResult:
    """Read ``DIR/sweep.csv`` back into its table and figure (for a report section).

    Raises :class:`comparisons.errors.UserError` when the sweep was not run.
    ``kwargs`` go to :func:`sweep_figure` (e.g. ``marks={"critical": 1.1594}``).
    """
    from ..figures import figure_style

    table = read_sweep(path)
    with figure_style():
        fig = sweep_figure(table, column, **kwargs)
    return SweepResult(table=table, figure=fig, column=column)


def write_figures(folder: str | Path) -> list[Path]:
    """Write the sweep's figures under ``folder/figures/``; their paths.

    One axis: ``lines.pdf`` (a panel per summary number). Two axes:
    ``phase.pdf`` (when the verb has a split column) and ``maps.pdf`` (a panel
    per other summary number). More axes: none.
    """
    from ..figures import figure_style

    table = read_sweep(folder)
    if len(table.axes) not in (1, 2) or not _ok_rows(table):
        return []
    columns = numeric_columns(table)
    figs = {}
    with figure_style():
        if len(table.axes) == 1:
            figs["lines.pdf"] = lines_figure(table, columns)
        else:
            if "split" in table.summary:
                figs["phase.pdf"] = phase_figure(table)
                columns = [c for c in columns if c not in ("split", "split_step")]
            if columns:
                figs["maps.pdf"] = maps_figure(table, columns)
        files = {name: bytes_writer(_pdf(fig)) for name, fig in figs.items()}
    return write_outputs(Path(folder) / FIGURES_DIR, files)


def _pdf(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="pdf")
    return buf.getvalue()
