"""Readers of ``[run]`` (pseudo-leaders included), ``[continuum]`` and the checks across tables."""

from __future__ import annotations

import math
from typing import Any

from continuum import get_model, model_names
from discrete.lattice import Lattice

from . import _bounds
from ._reader import Reader
from ._spec import (
    _CONTINUUM_KEYS,
    _RUN_KEYS,
    DOMAINS,
    LOADS,
    METHODS,
    PLANES,
    RECORDS,
    ContinuumSpec,
    RunSpec,
)

__all__: list[str] = []


class RunTables(Reader):
    """How far to run, what to record, and the FE counterparts."""

    # ----------------------------------------------------------------- run
    def run(self, t: dict, lat: Lattice) -> tuple[RunSpec, tuple[tuple[int, ...], ...]]:
        self.keys(t, "run", _RUN_KEYS)
        has_steps, has_until = "steps" in t, "until" in t
        if has_steps and has_until:
            self.fail("run.steps", "give either steps = N or until = 'equilibrium', not both")
        if not has_steps and not has_until:
            self.fail("run.steps", "missing; give steps = N or until = 'equilibrium'")
        steps = until = None
        if has_steps:
            steps = self.integer(t["steps"], "run.steps", minimum=1, maximum=_bounds.MAX_STEP)
            for k in ("tol", "max_steps"):
                if k in t:
                    self.warn(f"run.{k}", "ignored: only used with until = 'equilibrium'")
        else:
            until = self.string(t["until"], "run.until", ("equilibrium",))
        tol = self.number(t.get("tol", 1e-10), "run.tol", positive=True)
        max_steps = self.integer(
            t.get("max_steps", 100_000), "run.max_steps", minimum=1, maximum=_bounds.MAX_STEP
        )
        record = self.array(t.get("record", ["final"]), "run.record")
        rec: list[str] = []
        for i, r in enumerate(record):
            r = self.string(r, f"run.record[{i}]", RECORDS)
            if r in rec:
                self.fail(f"run.record[{i}]", f"{r!r} listed twice")
            rec.append(r)
        every = 1
        if "every" in t:
            every = self.integer(t["every"], "run.every", minimum=1, maximum=_bounds.MAX_STEP)
            if "trajectory" not in rec:
                self.warn("run.every", "ignored: only used with 'trajectory' in run.record")
        method = self.string(t.get("method", "step"), "run.method", METHODS)
        if method == "direct":
            if until is None:
                self.fail(
                    "run.method", "'direct' solves for the equilibrium: use until = 'equilibrium'"
                )
            extra = [r for r in rec if r not in ("final",)]
            if extra:
                self.fail(
                    "run.record", f"method = 'direct' computes only the final state; drop {extra}"
                )
        pseudo = self.pseudo(t.get("pseudo_leader"), lat)
        spec = RunSpec(
            steps=steps,
            until=until,
            tol=tol,
            max_steps=max_steps,
            record=tuple(rec),
            every=every,
            method=method,
        )
        return spec, pseudo

    def pseudo(self, v: Any, lat: Lattice) -> tuple[tuple[int, ...], ...]:
        if v is None:
            return ()
        arr = self.array(v, "run.pseudo_leader")
        if not arr:
            self.fail("run.pseudo_leader", "is empty; give an index like [6, 6] or a list of them")
        nested = any(isinstance(c, list) for c in arr)
        items = arr if nested else [arr]
        out, seen = [], set()
        for i, k in enumerate(items):
            key = f"run.pseudo_leader[{i}]" if nested else "run.pseudo_leader"
            ki = self.index(k, key, lat.dim)
            if not lat.is_true(ki):
                self.fail(key, f"{list(ki)} is not a true element of {list(lat.shape)}")
            if ki in seen:
                self.fail(key, f"{list(ki)} listed twice")
            seen.add(ki)
            out.append(ki)
        return tuple(out)

    # ------------------------------------------------------ cross checks
    def run_memory(self, run: RunSpec, lat: Lattice, fracture) -> None:
        """Refuse a run whose lattice, bond tables and recorded histories exceed the memory."""
        length = run.steps if run.steps is not None else run.max_steps
        parts = _bounds.lattice_bytes(lat.shape, lat.order)
        parts = {"lattice": parts["padded"] + parts["true"] + parts["slots"]}
        slots = _bounds.n_slots(lat.dim, lat.order, lat.neighbourhood)
        uses_bonds = fracture is not None or "energy" in run.record
        parts["bond tables"] = (
            _bounds.bond_bytes(lat.shape, lat.order, lat.neighbourhood) if uses_bonds else 0
        )
        if run.method == "direct":  # one sparse system, a row per coordinate of each element
            parts["direct solve"] = lat.n_true * lat.dim * (slots + 1) * 12
        else:
            parts.update(
                _bounds.history_bytes(
                    lat.n_true,
                    lat.dim,
                    length,
                    energy="energy" in run.record,
                    trajectory="trajectory" in run.record,
                    every=run.every,
                )
            )
        biggest = max(parts, key=parts.__getitem__)
        length_key = "run.steps" if run.steps is not None else "run.max_steps"
        key, advice = {
            "trajectory": (
                "run.record",
                f"the trajectory keeps {length // run.every + 2} frames of {lat.n_true} "
                "elements: record fewer frames (a larger run.every) or drop 'trajectory'",
            ),
            "energy": (length_key, f"{length} steps of DEE history: run fewer steps"),
        }.get(biggest, ("lattice.shape", "use a smaller lattice or a shorter range"))
        self.memory(key, parts, advice)

    def check_starts(self, lat: Lattice, leaders, pseudo) -> None:
        if not leaders and not pseudo:
            self.fail(
                "leaders",
                "nothing to start from: add a [[leaders]] group or run.pseudo_leader = [i, j]",
            )
        owner = {}
        for group, pre in leaders:
            for k in group.indices:
                owner[lat.flat(k)] = pre
        for i, k in enumerate(pseudo):
            f = lat.flat(k)
            if f in owner:
                key = "run.pseudo_leader" if len(pseudo) == 1 else f"run.pseudo_leader[{i}]"
                self.fail(key, f"{list(k)} is also a leader in {owner[f]}")

    def check_run_against_model(self, run: RunSpec, leaders, fracture, pseudo) -> None:
        if run.until_equilibrium:
            for group, pre in leaders:
                if group.release is None and math.isinf(group.motion.end_time):
                    self.fail(
                        f"{pre}.motion.until",
                        "run.until = 'equilibrium' needs every motion to end; give the "
                        "velocity an until = T (or a release)",
                    )
        if run.method == "direct":
            if fracture is not None and fracture.active:
                self.fail("run.method", "'direct' has no fracture; drop [fracture] or use 'step'")
            if not leaders:
                self.fail(
                    "run.method", "'direct' needs prescribed leaders (a spontaneous start has none)"
                )
            for group, pre in leaders:
                if group.release is not None:
                    self.fail(f"{pre}.release", "method = 'direct' holds every leader; no release")

    # ----------------------------------------------------------- continuum
    def continuum(self, t: dict | None, lat: Lattice, leaders) -> ContinuumSpec | None:
        if t is None:
            return None
        self.keys(t, "continuum", _CONTINUUM_KEYS)
        if lat.dim != 2:
            self.fail("continuum", f"FE counterparts are 2D only (the lattice is {lat.dim}D)")
        if not leaders:
            self.fail(
                "continuum", "the FE problems need prescribed leaders (loads); there are none"
            )
        ms = self.models(t)
        domain = self.string(t.get("domain", "cells"), "continuum.domain", DOMAINS)
        load = self.string(t.get("load", "patch"), "continuum.load", LOADS)
        force_point = self.boolean(t.get("force_point", False), "continuum.force_point")
        if load == "point":
            self.point_load(ms, force_point)
        patch = self.number(t.get("patch", 0.5), "continuum.patch", minimum=0.0)
        offset = self.number(t.get("offset", 0.0), "continuum.offset")
        lowest = -0.5 if domain == "cells" else 0.0
        if offset < lowest or (domain == "cells" and offset == lowest):
            self.fail(
                "continuum.offset",
                f"must be {'> -0.5' if domain == 'cells' else '>= 0'} on the {domain} domain "
                f"(got {offset}): the boundary cannot move inside the outermost nodes",
            )
        young = self.number(t.get("young", 1.0), "continuum.young", positive=True)
        poisson = self.number(t.get("poisson", 0.0), "continuum.poisson")
        if not -1.0 < poisson < 0.5:
            self.fail("continuum.poisson", f"must be in (-1, 0.5) (got {poisson})")
        plane = self.string(t.get("plane", "strain"), "continuum.plane", PLANES)
        length = self.number(t.get("length", 1.0), "continuum.length", minimum=0.0)
        tolerance: float | None = 1e-3
        refine = None
        if "refine" in t:
            if "tolerance" in t:
                self.fail("continuum.refine", "give tolerance or refine, not both")
            refine = self.integer(t["refine"], "continuum.refine", minimum=0)
            tolerance = None
        elif "tolerance" in t:
            tolerance = self.number(t["tolerance"], "continuum.tolerance", positive=True)
            if tolerance < _bounds.MIN_TOLERANCE:
                self.fail(
                    "continuum.tolerance",
                    f"must be >= {_bounds.MIN_TOLERANCE:g} (got {tolerance:g}): FE solutions "
                    "in double precision do not agree better than that between levels, so "
                    "the refinement would never stop",
                )
        degree = self.integer(t.get("degree", 2), "continuum.degree")
        if degree not in (1, 2):
            self.fail("continuum.degree", f"must be 1 or 2 (got {degree})")
        if refine is not None:
            self.fe_memory(ms, degree, refine)
        mindlin = None
        if "mindlin" in t:
            mindlin = self.vector(t["mindlin"], "continuum.mindlin", 5, "mindlin (a1..a5)")
        return ContinuumSpec(
            models=tuple(ms),
            domain=domain,
            load=load,
            patch=patch,
            offset=offset,
            young=young,
            poisson=poisson,
            plane=plane,
            length=length,
            tolerance=tolerance,
            refine=refine,
            degree=degree,
            mindlin=mindlin,
            force_point=force_point,
        )

    def models(self, t: dict) -> list[str]:
        """The ``models`` list, each a name registered with :func:`continuum.register_model`.

        The registry is read now, so a model registered before the scene is
        parsed is accepted like the built-in ones.
        """
        names = model_names()
        if "models" not in t:
            self.fail("continuum.models", f"missing; pick from {list(names)}")
        models = self.array(t["models"], "continuum.models")
        if not models:
            self.fail("continuum.models", f"is empty; pick from {list(names)}")
        ms: list[str] = []
        for i, m in enumerate(models):
            m = self.string(m, f"continuum.models[{i}]", names)
            if m in ms:
                self.fail(f"continuum.models[{i}]", f"{m!r} listed twice")
            ms.append(m)
        return ms

    def point_load(self, models: list[str], force_point: bool) -> None:
        """Refuse ``load = "point"`` for a model that has no mesh limit for it."""
        entries = [get_model(m) for m in models]
        local = [e.name for e in entries if "point" not in e.loads]
        if not local:
            return
        if not force_point:
            takers = [n for n in model_names() if "point" in get_model(n).loads]
            self.fail(
                "continuum.load",
                f"a point displacement has no mesh limit for {local} (of the registered models "
                f"only {takers} take one); use load = 'patch', or force_point = true for a "
                "refinement study",
            )
        stuck = [e.name for e in entries if e.name in local and "force_point" not in e.keywords]
        if stuck:
            self.fail(
                "continuum.force_point",
                f"{stuck} cannot prescribe a point displacement at one node; use load = 'patch'",
            )

    def fe_memory(self, models: list[str], degree: int, refine: int) -> None:
        """Refuse a fixed level whose FE systems cannot fit (the level above is solved too)."""
        if refine > 40:  # 2**80 unknowns: no need to count the bytes to say no
            self.fail(
                "continuum.refine",
                f"level {refine} has more than 1e24 unknowns; levels above about 8 do not fit "
                "any machine (each level has four times the unknowns of the one below)",
            )
        parts = {m: _bounds.fe_bytes(m, degree, refine + 1) for m in models}
        dofs = max(_bounds.fe_dofs(m, degree, refine + 1) for m in models)
        self.memory(
            "continuum.refine",
            parts,
            f"level {refine} and the level above it (for the error estimate) have up to "
            f"{dofs:.3g} unknowns; use a lower refine or a tolerance",
        )
