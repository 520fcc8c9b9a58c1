"""Leaders and their prescribed motions (docs/model.md, "Leaders").

A leader's position is ``x_L(t) = x_L(0) + u(t)`` where ``u`` is the motion's
displacement. Motions are evaluated for a whole time range at once
(:func:`leader_positions`) so the compiled time loop never calls Python.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Motion", "Velocity", "Path", "Still", "LeaderGroup", "MotionError"]


class MotionError(ValueError):
    """A motion is ill defined (non-finite values, decreasing times, ...)."""


class Motion:
    """Base class: ``displacement(t)`` for an array of integer times."""

    dim: int

    def displacement(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def end_time(self) -> float:
        """Time after which the displacement no longer changes (the leader is held)."""
        raise NotImplementedError  # pragma: no cover

    def largest(self, time: float) -> float:
        """Largest displacement magnitude ``max |u(t)|`` over ``0 <= t <= time``."""
        raise NotImplementedError  # pragma: no cover


@dataclass(frozen=True)
class Velocity(Motion):
    """Uniform motion ``u(t) = v min(t, until)`` (``until=None``: forever)."""

    velocity: tuple[float, ...]
    until: float | None = None

    def __post_init__(self) -> None:
        v = tuple(float(c) for c in self.velocity)
        object.__setattr__(self, "velocity", v)
        if not all(np.isfinite(v)):
            raise MotionError(f"velocity must be finite (got {list(v)})")
        if self.until is not None:
            if not np.isfinite(self.until) or self.until < 0:
                raise MotionError(f"until must be a finite time >= 0 (got {self.until!r})")
            object.__setattr__(self, "until", float(self.until))

    @property
    def dim(self) -> int:
        return len(self.velocity)

    def displacement(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        tt = t if self.until is None else np.minimum(t, self.until)
        return tt[..., None] * np.asarray(self.velocity)

    @property
    def end_time(self) -> float:
        if self.until is None:
            return 0.0 if not any(self.velocity) else np.inf
        return self.until

    def largest(self, time: float) -> float:
        speed = float(np.linalg.norm(self.velocity))
        if speed == 0.0:
            return 0.0
        t = time if self.until is None else min(time, self.until)
        return speed * max(float(t), 0.0)


@dataclass(frozen=True)
class Path(Motion):
    """Piecewise-linear displacement through ``points = ((t, u_x, u_y), ...)``.

    Times must increase strictly and be >= 0. Before the first point the
    displacement is interpolated from ``u(0) = 0`` (if the first time is > 0);
    after the last point the leader is held.
    """

    points: tuple[tuple[float, ...], ...]

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[0] < 1 or pts.shape[1] < 2:
            raise MotionError("path must be a list of [t, u_x(, u_y)] points")
        if not np.all(np.isfinite(pts)):
            raise MotionError("path values must be finite")
        if pts[0, 0] < 0:
            raise MotionError(f"path times must be >= 0 (got {pts[0, 0]})")
        if np.any(np.diff(pts[:, 0]) <= 0):
            raise MotionError(f"path times must increase strictly (got {pts[:, 0].tolist()})")
        object.__setattr__(self, "points", tuple(tuple(float(c) for c in p) for p in pts))

    @property
    def dim(self) -> int:
        return len(self.points[0]) - 1

    def _table(self) -> np.ndarray:
        pts = np.asarray(self.points)
        if pts[0, 0] > 0:
            pts = np.vstack([np.zeros((1, pts.shape[1])), pts])
        return pts

    def displacement(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        pts = self._table()
        cols = [np.interp(t, pts[:, 0], pts[:, 1 + c]) for c in range(self.dim)]
        return np.stack(cols, axis=-1)

    @property
    def end_time(self) -> float:
        return self.points[-1][0]

    def largest(self, time: float) -> float:
        # piecewise linear: the extremes are at the corners inside [0, time] and at time
        pts = self._table()
        t = np.append(pts[pts[:, 0] <= time, 0], min(max(float(time), 0.0), pts[-1, 0]))
        return float(np.linalg.norm(self.displacement(t), axis=-1).max())


@dataclass(frozen=True)
class Still(Motion):
    """A held leader: it keeps its initial position."""

    dim: int = 2

    def displacement(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.zeros((*t.shape, self.dim))

    @property
    def end_time(self) -> float:
        return 0.0

    def largest(self, time: float) -> float:
        return 0.0


@dataclass(frozen=True)
class LeaderGroup:
    """Elements (true or fictitious) sharing one prescribed motion.

    Parameters
    ----------
    indices : (m, d) int
        Element indices; fictitious indices allowed (e.g. ``(-1, 4)``).
    motion : Motion
    release : int or None
        After this step the group stops being prescribed: true elements become
        pseudo-leaders, fictitious ones follow their owner again.
    """

    indices: tuple[tuple[int, ...], ...]
    motion: Motion
    release: int | None = None

    def __post_init__(self) -> None:
        idx = tuple(tuple(int(c) for c in k) for k in self.indices)
        object.__setattr__(self, "indices", idx)
        if self.release is not None:
            if int(self.release) != self.release or self.release < 0:
                raise MotionError(f"release must be an integer step >= 0 (got {self.release!r})")
            object.__setattr__(self, "release", int(self.release))

    @property
    def index_array(self) -> np.ndarray:
        return np.asarray(self.indices, dtype=np.int64).reshape(len(self.indices), -1)
