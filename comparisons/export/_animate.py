"""Animations of a recorded run: one frame per recorded configuration.

Each frame shows the deformed lattice (elements and intact bonds), the broken
bonds as two short stubs on the crack faces (red, grey for defects), the
leaders (red dots; hollow once released, fictitious ones where their motion
puts them), the pseudo-leaders (orange diamonds) and, in an inset, the DEE
history with the current step marked. A ``.gif`` is written with Pillow, an
``.mp4`` with ffmpeg (only when matplotlib finds it).
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..io import check_output_dir, write_atomic
from ._fields import bond_break_steps, bond_cells, element_dee, intact_at
from ._load import ExportError, RunFrames
from ._sinks import FrameRenderer, ffmpeg_available, sink_for
from ._write import copy_writer, scratch_parent

__all__ = ["ANIMATION_FORMATS", "ffmpeg_available", "frame_dee", "animate_run"]

#: File suffixes :func:`animate_run` writes.
ANIMATION_FORMATS = (".gif", ".mp4")

_DEFECT = "#7F7F7F"
_PSEUDO = "#E69F00"

#: Length of a broken-bond stub, as a fraction of the bond's current length.
_STUB = 0.3


def frame_dee(frames: RunFrames) -> np.ndarray:
    """DEE of every frame, ``(n_frames,)``: the sum of the per-element DEE of the export."""
    lat = frames.lattice
    breaks = bond_break_steps(lat, frames.broken, frames.broken_step)
    return np.array(
        [
            element_dee(lat, x, intact_at(breaks, s)).sum()
            for s, x in zip(frames.steps.tolist(), frames.positions, strict=True)
        ]
    )


def _plane(x: np.ndarray) -> np.ndarray:
    """Positions ``(n, d)`` as ``(n, 2)`` for drawing (1D chains on the x axis)."""
    x = np.asarray(x, dtype=float)
    return x if x.shape[1] == 2 else np.column_stack([x[:, 0], np.zeros(len(x))])


def _stubs(p: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Two short segments per broken bond, from each end towards the other, ``(2m, 2, 2)``."""
    a, b = p[pairs[:, 0]], p[pairs[:, 1]]
    d = b - a
    return np.concatenate([np.stack([a, a + _STUB * d], 1), np.stack([b, b - _STUB * d], 1)])


class _Leaders:
    """Where each leader is drawn at a step, and whether it is still prescribed."""

    def __init__(self, frames: RunFrames) -> None:
        lat, model = frames.lattice, frames.model
        start = frames.positions[0] if frames.steps[0] == 0 else model.x0()
        padded = lat.pad(np.asarray(start, dtype=float))
        self.groups = []
        for g in model.leaders:
            flat = np.atleast_1d(lat.flat(g.index_array))
            true = lat.padded_is_true[flat]
            ranks = np.where(true, lat.true_rank[flat], -1)
            self.groups.append((g, ranks, padded[flat]))
        self.pseudo = np.array(
            [lat.true_rank[lat.flat(k)] for k in model.pseudo_leaders], dtype=np.int64
        )

    def at(self, step: int, flat_x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(held, released)`` positions ``(k, d)`` of the leaders at ``step``."""
        d = flat_x.shape[1]
        held, free = [np.zeros((0, d))], [np.zeros((0, d))]
        for g, ranks, x0 in self.groups:
            released = g.release is not None and step > g.release
            true = ranks >= 0
            if released:
                free.append(flat_x[ranks[true]])
                continue
            pos = x0 + np.asarray(g.motion.displacement(np.array([step])), dtype=float)[0]
            pos[true] = flat_x[ranks[true]]
            held.append(pos)
        return np.concatenate(held), np.concatenate(free)


def _limits(points: list[np.ndarray], spacing: float) -> tuple[tuple, tuple]:
    """Axis limits holding every drawn point of every frame."""
    allp = np.concatenate([_plane(q) for q in points])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.06 * max(float((hi - lo).max()), spacing) + 0.5 * spacing
    return (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)


def animate_run(
    frames: RunFrames,
    out: str | Path,
    *,
    fps: int = 10,
    dpi: int = 80,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write the animation of ``frames`` to ``out`` (``.gif`` or ``.mp4``), atomically.

    Parameters
    ----------
    frames : RunFrames
        A recorded run (at least two frames).
    out : path
        The animation file; its type follows the suffix.
    fps : int
        Frames per second (each recorded configuration is one frame).
    dpi : int
        Resolution; the figure is 6.4 x 4.8 inches (512 x 384 pixels at 80 dpi).
    progress : callable ``(done, total)``, optional
        Called after each frame.
    """
    out = Path(out)
    if not frames.recorded or frames.n_frames < 2:
        raise ExportError(
            f"{frames.folder / 'result.npz'}: no trajectory to animate; run the scene with "
            'record = ["trajectory"] (and every = k for every k-th step)'
        )
    if fps < 1 or dpi < 10:
        raise ExportError(f"--fps must be >= 1 and the resolution >= 10 dpi (got {fps}, {dpi})")
    if out.is_dir():
        raise ExportError(f"{out}: --out: is a folder; give the animation file")
    sink_for(out, out, fps)  # an unknown type or a missing ffmpeg fails before any work
    check_output_dir(out.parent)
    from ..figures import figure_style

    with (
        figure_style(),
        tempfile.TemporaryDirectory(prefix=".animate-", dir=scratch_parent(out.parent)) as tmp,
    ):
        scratch = Path(tmp) / out.name
        sink = sink_for(out, scratch, fps)
        scene = _Scene(frames)
        renderer = FrameRenderer(scene.fig, scene.moving, dpi)
        try:
            for i in range(frames.n_frames):
                scene.show(i)
                sink.add(renderer.render())
                if progress is not None:
                    progress(i + 1, frames.n_frames)
            sink.close()
        except BaseException:
            sink.abort()
            raise
        return write_atomic(out, copy_writer(scratch))


class _Scene:
    """The figure of an animation and how each frame changes it."""

    def __init__(self, frames: RunFrames) -> None:
        from matplotlib.collections import LineCollection
        from matplotlib.figure import Figure

        from ..figures import COLORS

        self.frames = frames
        self.colors = COLORS
        lat = frames.lattice
        self.cells = bond_cells(lat)
        self.breaks = bond_break_steps(lat, frames.broken, frames.broken_step)
        self.defect = self.breaks == 0
        self.leaders = _Leaders(frames)
        self.dee = frame_dee(frames)
        self.flats = frames.positions.reshape(frames.n_frames, -1, lat.dim)
        steps = frames.steps.tolist()
        drawn = [*self.flats]
        for i, s in enumerate(steps):
            drawn += self.leaders.at(s, self.flats[i])
        xlim, ylim = _limits(drawn, lat.spacing)

        fig = self.fig = Figure(figsize=(6.4, 4.8), layout="none")  # axes placed by hand
        ax = fig.add_axes((0.08, 0.09, 0.6, 0.82))
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x / a")
        ax.set_ylabel("y / a")
        dot = float(np.clip(900.0 / max(lat.n_true, 1), 2.0, 16.0))
        self.bonds = LineCollection([], colors=COLORS["discrete"], linewidths=0.6, alpha=0.55)
        self.faces = LineCollection([], linewidths=1.8)
        ax.add_collection(self.bonds)
        ax.add_collection(self.faces)
        self.elems = ax.scatter([], [], s=dot, c=COLORS["discrete"], lw=0, zorder=3)
        big = dot * 5
        rim = {"edgecolors": "black", "linewidths": 0.6, "zorder": 5}
        self.held = ax.scatter([], [], s=big, c=COLORS["leader"], label="leader", **rim)
        self.free = ax.scatter(
            [], [], s=big, facecolors="none", edgecolors=COLORS["leader"], lw=1.2, zorder=5,
            label="released leader",
        )  # fmt: skip
        self.pseudo = ax.scatter([], [], s=big, marker="D", c=_PSEUDO, label="pseudo-leader", **rim)
        self.title = ax.set_title(" ", fontsize=8)
        inset = fig.add_axes((0.76, 0.58, 0.21, 0.3))
        self.energy = frames.energy
        if self.energy is not None:
            curve_t, curve = np.arange(self.energy.size), self.energy
        else:
            curve_t, curve = frames.steps, self.dee
        inset.plot(curve_t, curve, color=COLORS["discrete"], lw=1.0)
        positive = curve[curve > 0]
        if positive.size >= 2 and positive.max() > 1e3 * positive.min():
            inset.set_yscale("log")  # a relaxation spans decades; zeros are left out
        inset.set_title("DEE", fontsize=8)
        inset.set_xlabel("step", fontsize=7)
        inset.tick_params(labelsize=6)
        (self.mark,) = inset.plot([], [], "o", color=COLORS["leader"], ms=4)
        fig.legend(
            handles=[self.held, self.free, self.pseudo], loc="lower right", fontsize=7,
            frameon=False, bbox_to_anchor=(0.99, 0.08),
        )  # fmt: skip
        self.moving = [
            self.bonds, self.faces, self.elems, self.held, self.free, self.pseudo, self.title,
            self.mark,
        ]  # fmt: skip

    def show(self, i: int) -> None:
        """Set every moving artist to frame ``i``."""
        step = int(self.frames.steps[i])
        x = self.flats[i]
        p = _plane(x)
        gone = self.breaks <= step
        self.bonds.set_segments(p[self.cells[~gone]])
        self.faces.set_segments(_stubs(p, self.cells[gone]))
        broken = self.colors["broken"]
        self.faces.set_color([_DEFECT if d else broken for d in np.tile(self.defect[gone], 2)])
        self.elems.set_offsets(p)
        held, free = self.leaders.at(step, x)
        self.held.set_offsets(_plane(held))
        self.free.set_offsets(_plane(free))
        self.pseudo.set_offsets(p[self.leaders.pseudo])
        self.title.set_text(
            f"{self.frames.name}   t = {step}   broken = {int(gone.sum())}   "
            f"DEE = {self.dee[i]:.3g}"
        )
        e = self.energy
        y = float(e[step]) if e is not None and step < e.size else float(self.dee[i])
        self.mark.set_data([step], [y])
