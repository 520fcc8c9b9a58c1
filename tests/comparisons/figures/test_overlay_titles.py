"""The ``compare`` overlay with one, two or three models: no panel title touches another
title, the figure title, or another panel (measured after the layout, boxes not shrunk)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from comparisons import figures as P
from comparisons.figures import figure_style


def _scene(n_models: int):
    i, j = np.meshgrid(np.arange(12), np.arange(12), indexing="ij")
    X = np.stack([i, j], -1).reshape(-1, 2).astype(float) - 1.0  # a frame around the body
    r = np.linalg.norm(X - X[-1], axis=1)
    u = 1.5 * np.exp(-r / 1.5)[:, None] * np.array([1.0, 1.0]) / np.sqrt(2)
    names = ["cauchy", "second_gradient", "homogenized"][:n_models]
    return X, u, {n: (1.0 + 0.1 * k) * u for k, n in enumerate(names)}


def _title_boxes(fig) -> list[tuple[str, object]]:
    fig.canvas.draw()
    out = [("suptitle", fig._suptitle.get_window_extent())] if fig._suptitle else []
    for ax in fig.axes:
        if ax.get_visible() and ax.get_title():
            out.append((ax.get_title(), ax.title.get_window_extent()))
    return out


def _clashes(fig) -> list[tuple[str, str]]:
    boxes = _title_boxes(fig)
    bad = [(a, b) for (a, ba), (b, bb) in itertools.combinations(boxes, 2) if ba.overlaps(bb)]
    for name, box in boxes:
        for ax in fig.axes:
            own = ax.get_title() == name
            if ax.get_visible() and not own and box.overlaps(ax.get_tightbbox()):
                bad.append((name, ax.get_title() or ax.get_label()))
    return bad


@pytest.mark.parametrize("styled", [True, False])
@pytest.mark.parametrize("n_models", [1, 2, 3])
def test_overlay_titles_are_pairwise_disjoint(n_models: int, styled: bool) -> None:
    X, u, fields = _scene(n_models)

    def check() -> None:
        fig = P.overlay_figure(X, u, fields, title="fig8-sni-with-a-long-scene-name")
        titles = _title_boxes(fig)
        assert len(titles) == n_models + 1  # every panel titled, and the figure
        assert _clashes(fig) == []

    if styled:
        with figure_style():
            check()
    else:
        check()


def test_the_clash_check_sees_touching_titles() -> None:
    """On a figure without a layout engine, long titles run into each other."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.0, 2.0))
    FigureCanvasAgg(fig)
    a, b = fig.subplots(1, 2)
    a.set_title("a long title that runs over")
    b.set_title("the other long title")
    assert _clashes(fig)
