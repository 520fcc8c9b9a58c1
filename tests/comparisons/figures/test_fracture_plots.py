"""Fracture figures on constructed data (comparisons.figures._fracture)."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.cli.crack import snapshot_times
from comparisons.figures import _fracture as F
from discrete.crack_study import PlateauStudy, fit_growth
from discrete.lattice import Lattice


def test_broken_ranks_and_stubs():
    ranks = F.broken_ranks((4, 3), np.array([[[1, 0], [2, 0]], [[0, 2], [1, 1]]]))
    assert ranks.tolist() == [[3, 6], [2, 4]]
    flat = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 0.4]])
    st = F._stubs(flat, np.array([[0, 1], [0, 2]]), length=0.6)
    # two stubs per bond, each along the bond, 0.6 long or a third of the bond if shorter
    # (a gap stays between the two faces however short the bond)
    np.testing.assert_allclose(st[0], [[0, 0], [0.6, 0]])
    np.testing.assert_allclose(st[2], [[3, 0], [2.4, 0]])
    np.testing.assert_allclose(st[1], [[0, 0], [0, 0.4 * F.FACE_FRACTION]])


def test_figures_draw_what_they_are_given():
    lat = Lattice((5, 4))
    x = lat.reference()
    broken = np.array([[[2, 0], [3, 0]], [[2, 1], [3, 1]]])
    steps = np.array([0, 7])
    fig = F.broken_lattice_figure(x, broken, steps, title="t")
    ax = fig.axes[0]
    # intact bonds (all FNI bonds minus the 2 broken), defect stubs, load stubs
    sizes = sorted(len(c.get_segments()) for c in ax.collections if hasattr(c, "get_segments"))
    # 4*4 + 5*3 orthogonal + 2*4*3 diagonal bonds, 2 broken: 53 intact; 2 stubs per broken bond
    assert sizes == [2, 2, 53]
    traj = np.stack([x, x, x])
    snap = F.crack_snapshots_figure(traj, np.array([0, 5, 10]), broken, steps, [0, 10])
    assert sum(a.get_visible() for a in snap.axes) == 2
    e = F.crack_energy_figure(np.linspace(0, 1, 11), steps, markers={"stop": 5})
    assert e.axes
    d = np.logspace(-2, -6, 5)
    dur = 10 + 20 * np.log(1 / d)
    study = PlateauStudy(1.0, d, 1 - d, dur + 5, dur, dur + 20, 5, fit_growth(d, dur))
    assert F.plateau_figure(study).axes[0].get_xscale() == "log"


@pytest.mark.parametrize(
    "doc, t_final, expected",
    [
        (
            {"leaders_stop": 360, "plateau": {"t_open": 803}, "split_step": 842},
            1400,
            [360, 803, 842, 1400],
        ),
        (
            {"leaders_stop": 80, "plateau": {"t_open": None}, "split_step": None},
            1000,
            [80, 250, 500, 1000],
        ),
    ],
)
def test_snapshot_times(doc, t_final, expected):
    assert snapshot_times(doc, t_final) == expected
