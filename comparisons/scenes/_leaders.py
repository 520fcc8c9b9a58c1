"""Reader of the ``[[leaders]]`` groups: selectors (at, edge, frame) and motions."""

from __future__ import annotations

from typing import Any

from discrete.lattice import Lattice
from discrete.leaders import LeaderGroup, MotionError, Still, Velocity
from discrete.leaders import Path as PathMotion

from ._reader import Reader, _type
from ._spec import _LEADER_KEYS, _MOTION_KEYS

__all__: list[str] = []


class LeaderTables(Reader):
    """The leader groups of a scene, each with the key of its selector."""

    # ------------------------------------------------------------- leaders
    def leaders(self, v: Any, lat: Lattice) -> list[tuple[LeaderGroup, str]]:
        """Leader groups with the key of their selector (for later messages)."""
        if v is None:
            return []
        if isinstance(v, dict):
            self.fail("leaders", "must be an array of tables: write [[leaders]], not [leaders]")
        groups = self.array(v, "leaders")
        out: list[tuple[LeaderGroup, str]] = []
        owner: dict[int, int] = {}
        for g, t in enumerate(groups):
            pre = f"leaders[{g}]"
            if not isinstance(t, dict):
                self.fail(pre, f"must be a table (got {_type(t)})")
            self.keys(t, pre, _LEADER_KEYS)
            sel = [k for k in ("at", "edge", "frame") if k in t]
            if len(sel) != 1:
                what = "none" if not sel else " and ".join(sel)
                self.fail(pre, f"give exactly one of at, edge, frame (got {what})")
            skey = f"{pre}.{sel[0]}"
            indices = self.selector(t[sel[0]], skey, sel[0], lat)
            for k in indices:
                f = lat.flat(k)
                if f in owner:
                    self.fail(skey, f"element {list(k)} is already a leader in leaders[{owner[f]}]")
                owner[f] = g
            if "motion" not in t:
                self.fail(
                    f"{pre}.motion",
                    "missing; give motion = 'still', {velocity = [...], until = T} or "
                    "{path = [[t, ...], ...]}",
                )
            motion = self.motion(t["motion"], f"{pre}.motion", lat.dim)
            release = None
            if "release" in t:
                release = self.integer(t["release"], f"{pre}.release", minimum=0)
            try:
                group = LeaderGroup(indices=indices, motion=motion, release=release)
            except MotionError as e:  # pragma: no cover - checked above
                self.fail(pre, str(e))
            out.append((group, skey))
        return out

    def selector(self, v: Any, key: str, kind: str, lat: Lattice) -> tuple[tuple[int, ...], ...]:
        if kind == "at":
            arr = self.array(v, key)
            if not arr:
                self.fail(key, "is empty; list at least one index, e.g. at = [[11, 11]]")
            if all(isinstance(c, int) and not isinstance(c, bool) for c in arr):
                if len(arr) != lat.dim:
                    self.fail(key, f"must be a list of indices, e.g. at = [{arr!r}] (got {arr!r})")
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
        sides = [v] if isinstance(v, str) else self.array(v, key)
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
                self.fail(key, f"{v!r} unknown; the only named motion is 'still'")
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
                until = self.number(v["until"], f"{key}.until", minimum=0.0)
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
                    rk, f"a point is [t, {', '.join(f'u{c}' for c in 'xyz'[:dim])}] (got {r!r})"
                )
            vals = tuple(self.number(c, f"{rk}[{j}]") for j, c in enumerate(r))
            if vals[0] < 0:
                self.fail(f"{rk}[0]", f"times must be >= 0 (got {vals[0]})")
            if pts and vals[0] <= pts[-1][0]:
                self.fail(f"{rk}[0]", f"times must increase: t = {vals[0]} after t = {pts[-1][0]}")
            pts.append(vals)
        return PathMotion(points=tuple(pts))
