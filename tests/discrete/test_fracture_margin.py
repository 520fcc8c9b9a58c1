"""The fracture pre-filter never hides a break the exact test would make.

The kernel skips bonds (and whole steps) whose squared length is safely below
``thr^2 (1 - margin)``; a bond stretched by a hair (2e-13 relative) beyond
``s_f a_b |q - k|`` must still break at the very step the oracle says, in the
1D (generic) and the 2D (vectorised) scans, orthogonal and diagonal, at the
first step (row pre-filter) and after skipped steps (movement bound).
"""

from __future__ import annotations

import numpy as np
import pytest

from discrete import Fracture, Lattice, LeaderGroup, Model, Path, Still, simulate
from discrete.oracle import oracle_run

S_F = 1.25  # exact in binary: the threshold length is exact too
HAIR = 2e-13  # relative stretch beyond the threshold


def _pair(d: int, at: int, diagonal: bool = False, ulp: bool = False) -> tuple[Model, tuple]:
    """Two leaders (or two leader columns) whose bond reaches ``S_F (1 + HAIR)`` at step ``at``.

    Every element is a leader, so the bond length at each step is the prescribed
    one: the stretch is ``(S_F (1 + HAIR) - 1) t / at`` along x (``ulp``: the
    length one ulp above ``S_F``).
    """
    stretch = (np.nextafter(S_F, 2.0) if ulp else S_F * (1.0 + HAIR)) - 1.0
    if d == 1:
        lat = Lattice((2,))
        fixed, moved = ((0,),), ((1,),)
        u = (stretch,)
    elif not diagonal:
        lat = Lattice((2, 2))
        fixed, moved = ((0, 0), (0, 1)), ((1, 0), (1, 1))
        u = (stretch, 0.0)
    else:  # the diagonal (0,0)-(1,1): length sqrt2 -> S_F sqrt2 (1 + HAIR) along the diagonal
        lat = Lattice((2, 2))
        fixed, moved = ((0, 0), (0, 1), (1, 0)), ((1, 1),)
        u = (stretch, stretch)
    motion = Path(((float(at), *u),))
    leaders = (LeaderGroup(fixed, Still(dim=d)), LeaderGroup(moved, motion))
    bond = (fixed[0], moved[-1]) if diagonal or d == 1 else (fixed[0], moved[0])
    return Model(lat, leaders=leaders, fracture=Fracture(threshold=S_F)), bond


@pytest.mark.parametrize("ulp", [False, True], ids=["hair", "ulp"])
@pytest.mark.parametrize("d, diagonal", [(1, False), (2, False), (2, True)])
@pytest.mark.parametrize("at", [1, 9])
def test_a_bond_a_hair_beyond_the_threshold_breaks_when_the_oracle_says(d, diagonal, at, ulp):
    m, (k, q) = _pair(d, at, diagonal, ulp)
    ora = oracle_run(m, at + 3)
    want = sorted((tuple(a), tuple(b), int(s)) for a, b, s, _ in ora["broken"])
    assert (tuple(k), tuple(q), at) in want  # the oracle breaks it, at that step
    res = simulate(m, steps=at + 3)
    got = sorted(
        (tuple(p[0]), tuple(p[1]), int(s))
        for p, s in zip(res.broken.tolist(), res.broken_step.tolist(), strict=True)
    )
    assert got == want
    before = simulate(m, steps=at - 1) if at > 1 else None
    if before is not None:
        assert before.broken.shape[0] == 0


def test_the_hair_is_really_beyond_and_the_margin_really_matters():
    """The constructed length is above the threshold, and inside a flipped margin's band."""
    m, _ = _pair(1, 1)
    x = simulate(m, steps=1).positions[:, 0]
    length = x[1] - x[0]
    assert S_F < length < S_F * (1 + 1e-12) ** 0.5
