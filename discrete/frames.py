"""Starts, segments and frames of the propagation (docs/model.md, "Frames").

A *start* is a prescribed leader (true or fictitious) or a pseudo-leader. The
frame of a true non-start element is its smallest Chebyshev index distance to a
start. Starts change only at releases, so a run is cut into *segments* between
release times, each with its own frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .lattice import Lattice
from .model import Model
from .rules import prescribed_at

__all__ = ["Segment", "segments", "frame_index", "t_motion_end"]


@dataclass(frozen=True)
class Segment:
    """Steps ``t -> t+1`` with ``begin <= t < end`` share these starts and frames.

    Attributes
    ----------
    begin, end : int or float
        ``end`` is ``inf`` for the last segment.
    groups : tuple of int
        Indices of the leader groups prescribed in this segment.
    pseudo_flat : (p,) int64
        Flat padded indices of the pseudo-leaders (model's plus released true leaders).
    order : (n_upd,) int64
        Pseudo-leaders, then frame 1, frame 2, ... (flat padded indices).
    fstart : (n_frames + 2,) int64
        ``order[fstart[n]:fstart[n+1]]`` is frame ``n`` (frame 0 = pseudo-leaders).
    fict_follow : (nf,) int64
        Positions (into ``lattice.fictitious_flat``) of fictitious non-leaders.
    """

    begin: int
    end: float
    groups: tuple[int, ...]
    pseudo_flat: np.ndarray
    order: np.ndarray
    fstart: np.ndarray
    fict_follow: np.ndarray


def frame_index(lattice: Lattice, starts_flat: np.ndarray) -> np.ndarray:
    """Chebyshev index distance of every padded cell to the nearest start, ``(n_padded,)``.

    ``-1`` everywhere if there is no start.
    """
    from .kernel import chebyshev_bfs

    shape = np.asarray(lattice.padded_shape, dtype=np.int64)
    return chebyshev_bfs(shape, lattice.strides, np.asarray(starts_flat, dtype=np.int64))


def _group_flat(model: Model, g: int) -> np.ndarray:
    return np.atleast_1d(model.lattice.flat(model.leaders[g].index_array))


def segments(model: Model) -> list[Segment]:
    """The segments of a run, in time order (the last one is open-ended)."""
    lat = model.lattice
    releases = sorted({grp.release for grp in model.leaders if grp.release is not None} - {0})
    bounds = [0, *releases, math.inf]
    base_pseudo = [lat.flat(k) for k in model.pseudo_leaders]
    out: list[Segment] = []
    for begin, end in zip(bounds[:-1], bounds[1:], strict=True):
        prescribed, pseudo = [], list(base_pseudo)
        for g, grp in enumerate(model.leaders):
            if prescribed_at(grp, end):
                prescribed.append(g)
            else:  # released at or before `begin`
                pseudo.extend(int(f) for f in _group_flat(model, g) if lat.padded_is_true[f])
        lead = (
            np.concatenate([_group_flat(model, g) for g in prescribed])
            if prescribed
            else np.zeros(0, dtype=np.int64)
        )
        pseudo_flat = np.unique(np.asarray(pseudo, dtype=np.int64))
        starts = np.union1d(lead, pseudo_flat).astype(np.int64)
        dist = frame_index(lat, starts)
        movable = lat.true_flat[~np.isin(lat.true_flat, starts)]
        if starts.size == 0:  # nothing propagates: every element keeps its place
            movable = np.zeros(0, dtype=np.int64)
        fr = dist[movable]
        srt = np.lexsort((movable, fr))
        movable, fr = movable[srt], fr[srt]
        n_max = int(fr.max()) if fr.size else 0
        counts = np.bincount(fr, minlength=n_max + 1)[1:] if fr.size else np.zeros(0, np.int64)
        fstart = np.concatenate([[0, pseudo_flat.size], pseudo_flat.size + np.cumsum(counts)])
        order = np.concatenate([pseudo_flat, movable]).astype(np.int64)
        fict_follow = np.flatnonzero(~np.isin(lat.fictitious_flat, lead))
        out.append(
            Segment(
                begin=int(begin),
                end=end,
                groups=tuple(prescribed),
                pseudo_flat=pseudo_flat,
                order=order,
                fstart=fstart.astype(np.int64),
                fict_follow=fict_follow.astype(np.int64),
            )
        )
    return out


def t_motion_end(model: Model) -> float:
    """First time ``t`` at which the step into ``t`` moves no leader and follows every release.

    An equilibrium test looks at the step ``t - 1 -> t``, so it may stop no
    earlier than this. A group prescribed through ``C^R`` and released at ``R``
    follows the centroid rule from the step ``R -> R + 1`` on: the test must
    see that step (``R + 1``), else the release never takes effect. A released
    group's motion stops mattering at its release; ``inf`` if some prescribed
    motion never ends.
    """
    t = 0.0
    for grp in model.leaders:
        end = grp.motion.end_time
        if grp.release is not None:
            end = min(end, grp.release)
            t = max(t, grp.release + 1)
        t = max(t, end)
    return t
