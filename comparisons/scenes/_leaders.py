"""Reader of the ``[[leaders]]`` groups: selectors (at, edge, frame) and motions."""

from __future__ import annotations

from typing import Any

from discrete.lattice import Lattice
from discrete.leaders import LeaderGroup, MotionError, Still, Velocity
from discrete.leaders import Path as PathMotion

from . import _bounds
from ._reader import Reader, _show, _type
from ._spec import _LEADER_KEYS, _MOTION_KEYS

__all__: list[str] = []


class LeaderTables(Reader):
    """The leader groups of a scene, each with the key of its selector."""

    # ------------------------------------------------------------- leaders
    def leaders(self, v: Any, lat: Lattice) -> list[tuple[LeaderGroup, str]]:
        """Leader groups with their key ``leaders[g]`` (for later messages).

        Groups may share elements when they prescribe them the same motion and
        release (two still frames meeting at a corner): the shared elements
        stay in the first group. A group left with no element of its own is
        dropped. Different prescriptions for one element are refused.
        """
        if v is None:
            return []
        if isinstance(v, dict):
            self.fail("leaders", "must be an array of tables: write [[leaders]], not [leaders]")
        groups = self.array(v, "leaders")
        out: list[tuple[LeaderGroup, str]] = []
        owner: dict[int, tuple[int, str, Any, Any, int | None]] = {}
        for g, t in enumerate(groups):
            pre = f"leaders[{g}]"
            if not isinstance(t, dict):
                self.fail(pre, f"must be a table (got {_type(t)})")
            self.keys(t, pre, _LEADER_KEYS)
            sel = [k for k in ("at", "edge", "frame") if k in t]
            if len(sel) != 1:
                what = "none" if not sel else " and ".join(sel)
                self.fail(pre, f"give exactly one of at, edge, frame (got {what})")
            kind = sel[0]
            skey = f"{pre}.{kind}"
            indices = self.selector(t[kind], skey, kind, lat)
            if "motion" not in t:
                self.fail(
                    f"{pre}.motion",
                    "missing; give motion = 'still', {velocity = [...], until = T} or "
                    "{path = [[t, ...], ...]}",
                )
            motion = self.motion(t["motion"], f"{pre}.motion", lat.dim)
            release = None
            if "release" in t:
                release = self.integer(
                    t["release"], f"{pre}.release", minimum=0, maximum=_bounds.MAX_STEP
                )
            own = []
            for k in indices:
                f = lat.flat(k)
                if f not in owner:
                    owner[f] = (g, kind, t[kind], motion, release)
                    own.append(k)
                    continue
                h, hkind, hval, hmotion, hrelease = owner[f]
                if (hmotion, hrelease) != (motion, release):
                    self.fail(skey, _conflict(k, h, hkind, hval, kind, t[kind]))
            if not own:
                continue  # every element already held the same way by earlier groups
            try:
                group = LeaderGroup(indices=tuple(own), motion=motion, release=release)
            except MotionError as e:  # pragma: no cover - checked above
                self.fail(pre, str(e))
            out.append((group, pre))
        return out

    def selector(self, v: Any, key: str, kind: str, lat: Lattice) -> tuple[tuple[int, ...], ...]:
        if kind == "at":
            arr = self.array(v, key)
            if not arr:
                self.fail(key, "is empty; list at least one index, e.g. at = [[11, 11]]")
            if all(isinstance(c, int) and not isinstance(c, bool) for c in arr):
                if len(arr) != lat.dim:
                    self.fail(
                        key,
                        f"must be a list of indices, e.g. at = [{_show(arr)}] (got {_show(arr)})",
                    )
                arr = [arr]  # one index written flat: at = [11, 11]
            idx = []
            seen = set()
            for i, k in enumerate(arr):
                ki = self.index(k, f"{key}[{i}]", lat.dim)
                if not lat.contains(ki):
                    lim = [f"{-lat.r}..{n - 1 + lat.r}" for n in lat.shape]
                    self.fail(
                        f"{key}[{i}]",
                        f"{list(ki)} is outside the lattice {list(lat.shape)} and its "
                        f"{lat.r}-layer fictitious frame (allowed per axis: {', '.join(lim)})",
                    )
                if ki in seen:
                    self.fail(f"{key}[{i}]", f"element {list(ki)} listed twice")
                seen.add(ki)
                idx.append(ki)
            return tuple(idx)
        if not isinstance(v, str | list):
            self.fail(
                key,
                f"must be a side name, e.g. {kind} = 'left', or a list of them (got {_show(v)})",
            )
        sides = [v] if isinstance(v, str) else v
        if not sides:
            self.fail(key, "is empty; name at least one side")
        valid = ("left", "right") if lat.dim == 1 else ("left", "right", "bottom", "top")
        idx: list[tuple[int, ...]] = []
        seen = set()
        for i, s in enumerate(sides):
            sk = key if isinstance(v, str) else f"{key}[{i}]"
            s = self.string(s, sk, valid)
            found = lat.edge(s) if kind == "edge" else lat.frame(s)
            for k in map(tuple, found.tolist()):
                if k not in seen:  # corners shared by two frames count once
                    seen.add(k)
                    idx.append(k)
        return tuple(idx)

    def motion(self, v: Any, key: str, dim: int):
        if isinstance(v, str):
            if v != "still":
                self.fail(key, f"{_show(v)} unknown; the only named motion is 'still'")
            return Still(dim=dim)
        if not isinstance(v, dict):
            self.fail(
                key,
                f"must be 'still' or a table {{velocity = ...}} / {{path = ...}} (got {_type(v)})",
            )
        self.keys(v, key, _MOTION_KEYS)
        if "velocity" in v and "path" in v:
            self.fail(f"{key}.path", "give velocity or path, not both")
        if "velocity" in v:
            vel = self.vector(
                v["velocity"], f"{key}.velocity", dim, "velocity", f" on this {dim}D lattice"
            )
            until = None
            if "until" in v:
                until = self.number(
                    v["until"], f"{key}.until", minimum=0.0, maximum=_bounds.MAX_STEP
                )
            return Velocity(velocity=vel, until=until)
        if "until" in v:
            self.fail(f"{key}.until", "only used with velocity")
        if "path" not in v:
            self.fail(key, "needs velocity = [...] (with until) or path = [[t, ...], ...]")
        rows = self.array(v["path"], f"{key}.path")
        if not rows:
            self.fail(f"{key}.path", "is empty; give at least one [t, u...] point")
        pts = []
        for i, row in enumerate(rows):
            rk = f"{key}.path[{i}]"
            r = self.array(row, rk)
            if len(r) != dim + 1:
                self.fail(
                    rk,
                    f"a point is [t, {', '.join(f'u{c}' for c in 'xyz'[:dim])}] (got {_show(r)})",
                )
            vals = tuple(self.number(c, f"{rk}[{j}]") for j, c in enumerate(r))
            self.number(vals[0], f"{rk}[0]", maximum=_bounds.MAX_STEP)
            if vals[0] < 0:
                self.fail(f"{rk}[0]", f"times must be >= 0 (got {vals[0]})")
            if pts and vals[0] <= pts[-1][0]:
                self.fail(f"{rk}[0]", f"times must increase: t = {vals[0]} after t = {pts[-1][0]}")
            pts.append(vals)
        return PathMotion(points=tuple(pts))


def _toml(v: Any) -> str:
    """A selector value as it is written in a scene: ``"left"`` or ``["left", "bottom"]``."""
    if isinstance(v, str):
        return f'"{v}"'
    return "[" + ", ".join(_toml(x) for x in v) + "]" if isinstance(v, list) else str(v)


def _conflict(k: tuple, h: int, hkind: str, hval: Any, kind: str, val: Any) -> str:
    """Why one element cannot follow two groups, and the one-group form where there is one."""
    msg = (
        f"element {list(k)} is already a leader in leaders[{h}] ({hkind} = {_toml(hval)}) "
        "with another motion or release; an element follows one motion"
    )
    if kind == hkind and kind in ("edge", "frame"):
        sides = [hval] if isinstance(hval, str) else list(hval)
        sides += [s for s in ([val] if isinstance(val, str) else val) if s not in sides]
        return f"{msg}: to hold both sides with one motion write one group, {kind} = {_toml(sides)}"
    return f"{msg}: drop it from one group, or give both groups the same motion"
