"""Readers of the model tables: ``[lattice]``, ``[initial]`` and ``[fracture]`` (notch included)."""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import Any

import numpy as np

import discrete
from discrete.lattice import Lattice, LatticeError
from discrete.model import Fracture, Initial, ModelError

from . import _bounds
from ._reader import Reader, _show, _type
from ._spec import (
    _FRACTURE_KEYS,
    _INITIAL_KEYS,
    _INITIAL_ONLY,
    _LATTICE_KEYS,
    INITIAL_KINDS,
    NEIGHBOURHOODS,
)

__all__: list[str] = []


class ModelTables(Reader):
    """The lattice, the initial configuration and the fracture rule of a scene."""

    # ------------------------------------------------------------- lattice
    def lattice(self, t: dict) -> Lattice:
        self.keys(t, "lattice", _LATTICE_KEYS)
        if "shape" not in t:
            self.fail("lattice.shape", "missing; e.g. shape = [12, 12] (2D) or [20] (1D)")
        shape = self.array(t["shape"], "lattice.shape")
        if len(shape) not in (1, 2):
            self.fail("lattice.shape", f"must have 1 or 2 entries (got {len(shape)})")
        shape = tuple(
            self.integer(n, f"lattice.shape[{i}]", minimum=1) for i, n in enumerate(shape)
        )
        order = self.integer(t.get("order", 1), "lattice.order", minimum=1)
        spacing = self.number(t.get("spacing", 1.0), "lattice.spacing", positive=True)
        ab = t.get("boundary_distance", spacing)
        ab = self.number(ab, "lattice.boundary_distance", positive=True)
        hood = self.string(t.get("neighbourhood", "ball"), "lattice.neighbourhood", NEIGHBOURHOODS)
        weights = None
        if "weights" in t:
            w = self.array(t["weights"], "lattice.weights")
            weights = tuple(self.number(x, f"lattice.weights[{i}]") for i, x in enumerate(w))
        self.lattice_memory(shape, order)
        try:
            return Lattice(
                shape=shape,
                order=order,
                spacing=spacing,
                boundary_distance=ab,
                neighbourhood=hood,
                weights=weights,
            )
        except ModelError as e:  # neighbourhood and weights: stability is discrete's rule
            self.fail(e.key or "lattice", str(e))
        except LatticeError as e:  # pragma: no cover - checked above
            self.fail("lattice", str(e))

    def lattice_memory(self, shape: tuple[int, ...], order: int) -> None:
        """Refuse a lattice whose arrays alone exceed the memory, before building any."""
        parts = _bounds.lattice_bytes(shape, order)
        wide = parts["slots"] + parts["padded"] > 4 * parts["true"]  # the range dominates
        key = "lattice.order" if wide and order > 1 else "lattice.shape"
        parts = {"lattice": parts["padded"] + parts["true"], "neighbourhood": parts["slots"]}
        self.memory(key, parts, "use a smaller lattice or a shorter interaction range")

    # ------------------------------------------------------------- initial
    def initial(self, t: dict | None, lat: Lattice) -> Initial:
        if t is None:
            return Initial()
        self.keys(t, "initial", _INITIAL_KEYS)
        kind = self.string(t.get("kind", "reference"), "initial.kind", INITIAL_KINDS)
        for k, owners in _INITIAL_ONLY.items():
            if k in t and kind not in owners:
                used = " or ".join(f"'{o}'" for o in owners)
                self.warn(
                    f"initial.{k}", f"ignored: only used with kind = {used} (kind is '{kind}')"
                )
        try:
            if kind == "scaled":
                if "factor" not in t:
                    self.fail("initial.factor", "missing; kind = 'scaled' needs factor = c")
                return Initial(kind=kind, factor=self.number(t["factor"], "initial.factor"))
            if kind in ("random", "spectral"):
                if "amplitude" not in t:
                    self.fail("initial.amplitude", f"missing; kind = '{kind}' needs amplitude")
                amp = self.number(t["amplitude"], "initial.amplitude", minimum=0.0)
                seed = self.integer(t.get("seed", 0), "initial.seed", minimum=0)
                if kind == "random":
                    return Initial(kind=kind, amplitude=amp, seed=seed)
                exponent = self.number(t.get("exponent", 0.0), "initial.exponent")
                return Initial(kind=kind, amplitude=amp, seed=seed, exponent=exponent)
            if kind == "file":
                return Initial(kind=kind, positions=self.initial_file(t, lat))
        except ModelError as e:  # pragma: no cover - checked above
            self.fail(e.key or "initial", str(e))
        return Initial()

    def initial_file(self, t: dict, lat: Lattice) -> np.ndarray:
        if "path" not in t:
            self.fail("initial.path", "missing; kind = 'file' needs path = 'positions.npz'")
        rel = self.string(t["path"], "initial.path")
        base = self.source.parent if self.source is not None else Path.cwd()
        path = (base / rel).resolve()
        if not path.is_file():
            self.fail("initial.path", f"file not found: {path}")
        want = (*lat.shape, lat.dim)
        magic = {".npz": b"PK", ".npy": b"\x93NUMPY"}.get(path.suffix)
        if magic is not None:
            with path.open("rb") as fh:
                if fh.read(len(magic)) != magic:
                    self.fail("initial.path", f"{path.name} is not a NumPy {path.suffix} file")
        try:
            if path.suffix == ".npz":
                with np.load(path, allow_pickle=False) as z:
                    if "positions" not in z.files:
                        self.fail(
                            "initial.path", f"{path.name} has no array 'positions' (has {z.files})"
                        )
                    x = z["positions"]
            elif path.suffix == ".npy":
                x = np.load(path, allow_pickle=False)
            else:
                self.fail("initial.path", "must be a .npz file (array 'positions') or a .npy file")
        except (OSError, ValueError) as e:
            self.fail("initial.path", f"cannot read {path.name}: {e}")
        if not np.issubdtype(x.dtype, np.number) or np.iscomplexobj(x):
            self.fail("initial.path", f"'positions' must hold real numbers (dtype {x.dtype})")
        if x.shape != want:
            self.fail("initial.path", f"'positions' has shape {x.shape}, this lattice needs {want}")
        x = x.astype(float)
        if not np.all(np.isfinite(x)):
            self.fail("initial.path", "'positions' holds nan or inf")
        return x

    # ------------------------------------------------------------ fracture
    def fracture(self, t: dict | None, lat: Lattice) -> Fracture | None:
        if t is None:
            return None
        self.keys(t, "fracture", _FRACTURE_KEYS)
        # no threshold (absent or inf) = no breaking; defects still apply
        s_f = self.number(
            t.get("threshold", math.inf), "fracture.threshold", positive=True, allow_inf=True
        )
        if s_f <= 1.0:
            self.fail(
                "fracture.threshold",
                f"must be > 1 (got {s_f:g}): a bond breaks when stretched beyond threshold "
                "times its rest length, so at <= 1 every bond at rest breaks at step 1 "
                "(at exactly 1 by rounding)",
            )
        rho = None
        if "rho" in t:
            rho = self.number(t["rho"], "fracture.rho", minimum=0.0)
        defects = list(self.defects(t.get("defects", []), lat))
        if "notch" in t:
            defects += self.notch(t["notch"], lat)
        pairs = set()
        for b, (k, q) in enumerate(defects):
            key = (min(k, q), max(k, q))
            if key in pairs:
                self.fail(f"fracture.defects[{b}]", f"bond {list(k)}-{list(q)} listed twice")
            pairs.add(key)
        try:
            return Fracture(threshold=s_f, rho=rho, defects=tuple(defects))
        except ModelError as e:  # pragma: no cover - checked above
            self.fail(e.key or "fracture", str(e))

    def defects(self, v: Any, lat: Lattice):
        out = []
        slots = {tuple(o) for o in lat.offsets.tolist()}
        for b, pair in enumerate(self.array(v, "fracture.defects")):
            key = f"fracture.defects[{b}]"
            pr = self.array(pair, key)
            if len(pr) != 2:
                self.fail(key, f"a bond is a pair of indices [[i, j], [k, l]] (got {_show(pr)})")
            k = self.index(pr[0], f"{key}[0]", lat.dim)
            q = self.index(pr[1], f"{key}[1]", lat.dim)
            for i, e in enumerate((k, q)):
                if not lat.is_true(e):
                    self.fail(
                        f"{key}[{i}]", f"{list(e)} is not a true element of {list(lat.shape)}"
                    )
            if tuple(np.subtract(q, k).tolist()) not in slots:
                cheb = max(abs(a - c) for a, c in zip(k, q, strict=True))
                self.fail(
                    key,
                    f"{list(k)}-{list(q)} is not a bond: Chebyshev distance {cheb}, the "
                    f"bonds of this neighbourhood are {lat.bond_distances} apart",
                )
            out.append((k, q))
        return out

    def notch(self, v: Any, lat: Lattice) -> list:
        """``[fracture] notch = {side, at, depth, ...}`` through ``discrete.notch``.

        The keys are the keyword arguments of ``discrete.notch`` (read from its
        signature, so the helper can grow without touching this parser).
        """
        if not isinstance(v, dict):
            self.fail(
                "fracture.notch",
                f"must be a table, e.g. {{side = 'bottom', at = 5.5, depth = 2}} (got {_type(v)})",
            )
        notch = _notch_function()
        if notch is None:
            self.fail(
                "fracture.notch",
                "not available: this version of discrete has no notch(); list the cut bonds "
                "in fracture.defects instead",
            )
        params = tuple(p for p in inspect.signature(notch).parameters if p != "lattice")
        self.keys(v, "fracture.notch", params)
        kwargs = {}
        for k, val in v.items():
            key = f"fracture.notch.{k}"
            kwargs[k] = self.string(val, key) if k == "side" else self.number(val, key)
        try:
            bonds = notch(lat, **kwargs)
        except (TypeError, ValueError) as e:
            self.fail("fracture.notch", str(e))
        return [(tuple(int(c) for c in k), tuple(int(c) for c in q)) for k, q in bonds]


def _notch_function():
    notch = getattr(discrete, "notch", None)
    if notch is None:
        try:
            from discrete.crack import notch
        except ImportError:
            return None
    return notch
