"""The model rules (time step, fracture, DEE) in plain numpy: the reference for the tests.

Readable and slow, written apart from the kernel path: positions live in a
padded ``(*padded_shape, d)`` array addressed by index tuples, frames are found
by brute force over the starts, broken bonds are kept per offset as boolean
grids, and each frame is one numpy fancy-indexing update. A ``hook`` sees
every virtual configuration (for the 1D monotonicity proof of the appendix).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from .model import Model

__all__ = ["oracle_run", "oracle_dee"]


def _offsets(r: int, d: int) -> list[tuple[int, ...]]:
    return [o for o in itertools.product(range(-r, r + 1), repeat=d) if any(o)]


def _weighted_offsets(r: int, d: int, ring_w: tuple[float, ...]) -> list[tuple[tuple, float]]:
    """``(offset, weight)`` of every slot: ring ``max |o|`` weighs ``ring_w[m - 1]``, 0 = absent."""
    out = []
    for o in _offsets(r, d):
        w = ring_w[max(abs(c) for c in o) - 1]
        if w != 0.0:
            out.append((o, float(w)))
    return out


class _Scene:
    def __init__(self, model: Model):
        lat = model.lattice
        self.model = model
        self.shape = np.array(lat.shape)
        self.d = lat.dim
        self.r = lat.r
        self.a_b = lat.a_b
        self.rho = model.rho
        self.weighted = _weighted_offsets(self.r, self.d, lat.ring_weights)
        self.offsets = [o for o, _ in self.weighted]
        self.weight_sum = sum(w for _, w in self.weighted)
        self.true_idx = np.array(list(itertools.product(*[range(n) for n in lat.shape])))
        pad = [range(-self.r, n + self.r) for n in lat.shape]
        every = np.array(list(itertools.product(*pad)))
        inside = np.all((every >= 0) & (every < self.shape), axis=1)
        self.fict_idx = every[~inside]
        # broken[o][k]: the bond k -> k+o is broken (k in the true grid)
        self.broken = {o: np.zeros(lat.shape, dtype=bool) for o in self.offsets}
        fr = model.fracture
        if fr is not None:
            for k, q in fr.defects:
                self._break(np.array(k), np.array(q))
        self.threshold = fr.threshold if (fr is not None and np.isfinite(fr.threshold)) else None
        self.events: list[tuple[tuple, tuple, int, float]] = []
        if fr is not None:
            self.events = [(tuple(k), tuple(q), 0, 0.0) for k, q in fr.defects]
        x0 = model.x0()
        self.x = np.zeros((*(lat.shape[a] + 2 * self.r for a in range(self.d)), self.d))
        self.x[self._at(self.true_idx)] = x0[tuple(self.true_idx.T)]
        self._follow_all()
        self.groups_x0 = [self.x[self._at(g.index_array)].copy() for g in model.leaders]

    def _at(self, idx: np.ndarray) -> tuple:
        """Index tuple into the padded array for element indices ``(m, d)``."""
        idx = np.asarray(idx).reshape(-1, self.d)
        return tuple((idx + self.r).T)

    def _break(self, k: np.ndarray, q: np.ndarray) -> None:
        o = tuple((q - k).tolist())
        self.broken[o][tuple(k)] = True
        self.broken[tuple((k - q).tolist())][tuple(q)] = True

    def _follow(self, fidx: np.ndarray) -> None:
        if fidx.size == 0:
            return
        owner = np.clip(fidx, 0, self.shape - 1)
        self.x[self._at(fidx)] = self.x[self._at(owner)] + self.a_b * (fidx - owner)

    def _follow_all(self) -> None:
        self._follow(self.fict_idx)

    def centroids(self, ks: np.ndarray) -> np.ndarray:
        """Weighted centroid of each element of ``ks`` ``(m, d)`` in the current array."""
        acc = np.zeros((len(ks), self.d))
        xk = self.x[self._at(ks)]
        for o, w in self.weighted:
            q = ks + np.array(o)
            val = self.x[self._at(q)].copy()
            q_true = np.all((q >= 0) & (q < self.shape), axis=1)
            cut = np.zeros(len(ks), dtype=bool)
            cut[q_true] = self.broken[o][tuple(ks[q_true].T)]
            val[cut] = xk[cut] + self.rho * np.array(o, dtype=float)
            acc += w * val
        return acc / self.weight_sum

    def prescribed(self, t1: int) -> list[int]:
        leaders = self.model.leaders
        return [g for g, grp in enumerate(leaders) if grp.release is None or t1 <= grp.release]

    def starts(self, t1: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lead = [self.model.leaders[g].index_array for g in self.prescribed(t1)]
        lead = np.concatenate(lead) if lead else np.zeros((0, self.d), dtype=int)
        pseudo = [tuple(k) for k in self.model.pseudo_leaders]
        for grp in self.model.leaders:
            if grp.release is not None and t1 > grp.release:
                for k in grp.index_array:
                    if np.all((k >= 0) & (k < self.shape)) and tuple(k) not in pseudo:
                        pseudo.append(tuple(k))
        pseudo = np.array(pseudo, dtype=int).reshape(-1, self.d)
        return lead, pseudo, np.concatenate([lead, pseudo])

    def step(self, t: int, hook: Callable[[np.ndarray], None] | None) -> None:
        t1 = t + 1
        lead, pseudo, starts = self.starts(t1)
        start_set = {tuple(s) for s in starts.tolist()}
        new_pseudo = self.centroids(pseudo) if len(pseudo) else None
        for g in self.prescribed(t1):
            grp = self.model.leaders[g]
            u = grp.motion.displacement(np.array([t1], dtype=float))[0]
            self.x[self._at(grp.index_array)] = self.groups_x0[g] + u
        if new_pseudo is not None:
            self.x[self._at(pseudo)] = new_pseudo
        if hook is not None:
            hook(self.x)
        # frames by brute force: min over starts of the Chebyshev index distance
        movable = np.array([k for k in self.true_idx.tolist() if tuple(k) not in start_set])
        if len(starts) and len(movable):
            cheb = np.abs(movable[:, None, :] - starts[None, :, :]).max(axis=2).min(axis=1)
            for n in range(1, int(cheb.max()) + 1):
                ks = movable[cheb == n]
                if len(ks):
                    self.x[self._at(ks)] = self.centroids(ks)
                    if hook is not None:
                        hook(self.x)
        lead_set = {tuple(k) for k in lead.tolist()}
        follow = np.array(
            [f for f in self.fict_idx.tolist() if tuple(f) not in lead_set], dtype=int
        ).reshape(-1, self.d)
        self._follow(follow)
        if hook is not None:
            hook(self.x)
        if self.threshold is not None:
            self.fracture_check(t1)

    def fracture_check(self, t1: int) -> None:
        found = []
        for o in self.offsets:
            if o <= tuple([0] * self.d):
                continue
            oa = np.array(o)
            length = float(np.linalg.norm(oa))
            for k in self.true_idx:
                q = k + oa
                if np.any(q < 0) or np.any(q >= self.shape) or self.broken[o][tuple(k)]:
                    continue
                dx = self.x[tuple(q + self.r)] - self.x[tuple(k + self.r)]
                dist = float(np.sqrt((dx**2).sum()))
                if dist > self.threshold * self.a_b * length:
                    e = (dist - self.a_b * length) ** 2 / length**2
                    found.append((k.copy(), q, e))
        for k, q, e in found:  # all breaks of the step together
            self._break(k, q)
            self.events.append((tuple(k.tolist()), tuple(q.tolist()), t1, e))

    def true_positions(self) -> np.ndarray:
        return self.x[tuple(slice(self.r, self.r + n) for n in self.shape)].copy()

    def dee(self) -> float:
        return oracle_dee(self.true_positions(), self.a_b, self.broken)


def oracle_dee(positions: np.ndarray, a_b: float, broken: dict | None = None) -> float:
    """DEE (eq. 2) of true positions ``(*shape, d)`` over Chebyshev-1 bonds not broken."""
    shape = positions.shape[:-1]
    d = len(shape)
    total = 0.0
    for o in _offsets(1, d):
        if o <= tuple([0] * d):
            continue
        length = float(np.linalg.norm(o))
        for k in itertools.product(*[range(n) for n in shape]):
            q = tuple(np.add(k, o))
            if any(c < 0 or c >= n for c, n in zip(q, shape, strict=True)):
                continue
            if broken is not None and o in broken and broken[o][k]:
                continue
            dist = float(np.linalg.norm(positions[q] - positions[k]))
            total += (dist - a_b * length) ** 2 / length**2
    return total


def oracle_run(
    model: Model,
    steps: int,
    *,
    hook: Callable[[np.ndarray], None] | None = None,
    energy: bool = False,
) -> dict:
    """Run ``steps`` time steps (with fracture) with plain numpy.

    Returns
    -------
    dict
        ``positions`` (*shape, d), ``padded`` (*padded_shape, d), ``energy``
        (steps+1,) or None, ``broken`` list of ``(k, q, step, energy)``.
    """
    sc = _Scene(model)
    hist = [sc.dee()] if energy else None
    for t in range(steps):
        sc.step(t, hook)
        if energy:
            hist.append(sc.dee())
    return {
        "positions": sc.true_positions(),
        "padded": sc.x.copy(),
        "energy": None if hist is None else np.array(hist),
        "broken": list(sc.events),
    }
