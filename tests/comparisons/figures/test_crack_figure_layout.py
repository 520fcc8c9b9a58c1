"""The crack figures: legends clear of the data and the labels, faces with a gap, held frames.

Checked on the matplotlib objects after a draw: the bounding box of every
legend is compared with the axes' data area, its axis labels and tick labels.
"""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.figures import _fracture as F
from discrete.crack_study import PlateauStudy, fit_growth
from discrete.lattice import Lattice

BROKEN = np.array([[[2, 0], [3, 0]], [[2, 1], [3, 1]], [[2, 2], [3, 2]]])
STEPS = np.array([0, 7, 9])


def _history():
    class H:  # the attributes crack_history_figure reads
        steps = np.arange(21)
        broken_count = np.minimum(np.arange(21) // 4, 3)
        length = np.minimum(np.arange(21) / 8, 2.0)
        side = "bottom"

    return H()


def _figures():
    lat = Lattice((5, 4))
    x = lat.reference()
    held = np.array([[-1.0, float(j)] for j in range(4)])
    lead = x[-1]
    traj = np.stack([x, x, x])
    d = np.logspace(-2, -6, 5)
    dur = 10 + 20 * np.log(1 / d)
    study = PlateauStudy(1.0, d, 1 - d, dur + 5, dur, dur + 20, 5, fit_growth(d, dur))
    energy = np.concatenate([np.linspace(0, 4, 11), np.full(10, 4.0), np.linspace(4, 0.4, 10)])
    return {
        "lattice": F.broken_lattice_figure(x, BROKEN, STEPS, leaders=lead, held=held, title="t"),
        "snapshots": F.crack_snapshots_figure(
            traj, np.array([0, 5, 10]), BROKEN, STEPS, [0, 5, 10], leader_ranks=[19], held=held
        ),
        "energy": F.crack_energy_figure(energy, np.array([0, 3, 22, 23, 25]), markers={"stop": 10}),
        "history": F.crack_history_figure(_history(), markers={"stop": 5}),
        "plateau": F.plateau_figure(study, title="plateau"),
    }


def _label_boxes(ax, renderer):
    boxes = [ax.get_window_extent(renderer)]  # the data area itself
    for axis in (ax.xaxis, ax.yaxis):
        if axis.label.get_text():
            boxes.append(axis.label.get_window_extent(renderer))
        for tick in axis.get_ticklabels():
            if tick.get_visible() and tick.get_text():
                boxes.append(tick.get_window_extent(renderer))
    return boxes


@pytest.mark.parametrize("name", ["lattice", "snapshots", "energy", "history", "plateau"])
def test_legends_clear_the_data_and_every_label(name):
    fig = _figures()[name]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    assert legends, name
    assert not any(ax.get_legend() for ax in fig.axes)  # none inside an axes
    for leg in legends:
        lb = leg.get_window_extent(renderer)
        for ax in fig.axes:
            if not ax.get_visible():
                continue
            for box in _label_boxes(ax, renderer):
                assert not lb.overlaps(box), (name, ax.get_title())


def test_energy_legend_names_the_cumulative_count():
    fig = _figures()["energy"]
    texts = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert "bond breaks" in texts and any("cumulative" in t for t in texts)


def test_broken_bonds_show_two_faces_with_a_gap():
    fig = _figures()["lattice"]
    ax = fig.axes[0]
    red = [
        c
        for c in ax.collections
        if hasattr(c, "get_segments") and len(c.get_segments()) == 4  # 2 load bonds x 2 faces
    ]
    assert len(red) == 1
    seg = np.array(red[0].get_segments())
    # each face starts on an element and covers at most FACE_FRACTION of the bond
    lengths = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
    assert np.all(lengths <= F.FACE_FRACTION * 1.0 + 1e-12) and np.all(lengths > 0.2)


def test_held_frame_is_marked_in_lattice_and_snapshots():
    figs = _figures()
    for name in ("lattice", "snapshots"):
        axes = [a for a in figs[name].axes if a.get_visible()]
        for ax in axes:
            held = [c for c in ax.collections if c.get_gid() == F.HELD_GID]
            assert held and len(held[0].get_offsets()) == 4, name
    texts = [t.get_text() for t in figs["lattice"].legends[0].get_texts()]
    assert "held frame" in texts and "leader" in texts
