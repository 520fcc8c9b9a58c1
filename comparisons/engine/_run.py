"""Run a parsed scene and write its results (``result.npz``, ``summary.json``).

The functional core is :func:`run_scene` (a :class:`~comparisons.scenes.Scene`
in, a :class:`RunOutcome` out); :func:`result_arrays` and :func:`summary`
turn an outcome into the two output documents and :func:`write_run` writes
them atomically. Only :mod:`discrete` is imported: a discrete-only run never
loads scikit-fem or matplotlib.

``result.npz`` arrays
    ``positions`` (*shape, d) float64 final true positions; ``t`` () int64
    final time (for ``method = "direct"``: :func:`held_time`, the first step at
    which every leader is held, from which stepping converges to this state);
    ``broken`` (m, 2, d) int64 index pairs of every broken bond (defects
    included); ``broken_step`` (m,) int64 (0 for defects); ``broken_energy``
    (m,) float64 the bond's DEE term when it broke; ``energy`` (t+1,) float64
    DEE of C^0..C^t if recorded; ``trajectory`` (n, *shape, d) float64 and
    ``trajectory_steps`` (n,) int64 if recorded.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import discrete

from ..errors import RunFailed
from ..io import json_ready, json_writer, npz_writer, write_outputs
from ..progress import ProgressCallback
from ..provenance import provenance
from ..scenes import RunSpec, Scene

__all__ = [
    "RunOutcome",
    "held_time",
    "run_scene",
    "with_steps",
    "result_arrays",
    "summary",
    "write_run",
    "RESULT_FILE",
    "SUMMARY_FILE",
]

logger = logging.getLogger(__name__)

RESULT_FILE = "result.npz"
SUMMARY_FILE = "summary.json"


@dataclass(frozen=True)
class RunOutcome:
    """What a scene run produced (arrays as in the module docstring)."""

    scene: Scene
    method: str
    positions: np.ndarray
    t: int
    energy: np.ndarray | None
    broken: np.ndarray
    broken_step: np.ndarray
    broken_energy: np.ndarray
    trajectory: np.ndarray | None
    trajectory_steps: np.ndarray | None
    intact: np.ndarray | None
    split: bool
    equilibrium_reached: bool | None
    final_dee: float
    timings: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        """One line: scene, method, lattice shape, final time, DEE, broken bonds (no arrays)."""
        shape = "x".join(str(n) for n in self.scene.model.lattice.shape)
        parts = [
            f"scene={self.scene.name!r}",
            f"method={self.method!r}",
            f"shape={shape}",
            f"t={self.t}",
            f"dee={self.final_dee:.6g}",
            f"broken={len(self.broken)}",
        ]
        if self.split:
            parts.append("split")
        if self.equilibrium_reached is False:
            parts.append("equilibrium NOT reached")
        return f"RunOutcome({', '.join(parts)})"

    def leader_positions(self) -> np.ndarray:
        """Final positions ``(k, d)`` of the true leaders (fictitious ones are not stored)."""
        lat = self.scene.model.lattice
        idx = [k for g in self.scene.model.leaders for k in g.indices if lat.is_true(k)]
        if not idx:
            return np.zeros((0, lat.dim))
        return np.asarray([self.positions[tuple(k)] for k in idx], dtype=float)

    def figure(self):
        """The deformed lattice at the final time: broken bonds in red, leaders on top.

        A :class:`matplotlib.figure.Figure` (a chain is drawn along a line);
        matplotlib is imported here only.
        """
        from ._display import run_figure

        return run_figure(self)

    def _repr_png_(self) -> bytes:
        """Jupyter's rich display: :meth:`figure` as a PNG."""
        from ._display import run_png

        return run_png(self)


def with_steps(scene: Scene, steps: int) -> Scene:
    """The same scene run for exactly ``steps`` time steps (``--steps`` of the CLI)."""
    run = scene.run
    rec = run.record
    new = RunSpec(
        steps=steps,
        until=None,
        record=rec,
        every=run.every,
        method="step",
        tol=run.tol,
        max_steps=run.max_steps,
    )
    return dataclasses.replace(scene, run=new)


def run_scene(scene: Scene, *, progress: ProgressCallback | None = None) -> RunOutcome:
    """Run ``scene`` as its ``[run]`` table says.

    ``method = "step"`` calls :func:`discrete.simulate`; ``method = "direct"``
    calls :func:`discrete.equilibrium` (the fixed point of the time step with
    every leader held where its motion ends) and steps nothing; its ``t`` is
    :func:`held_time`.

    Raises
    ------
    RunFailed
        If the computation fails (e.g. a non-finite state).
    """
    model, run = scene.model, scene.run
    lat = model.lattice
    t0 = time.perf_counter()
    try:
        if run.method == "direct":
            positions = np.asarray(discrete.equilibrium(model), dtype=float)
            d = lat.dim
            elapsed = time.perf_counter() - t0
            return RunOutcome(
                scene=scene,
                method="direct",
                positions=positions,
                t=held_time(model),
                energy=None,
                broken=np.zeros((0, 2, d), dtype=np.int64),
                broken_step=np.zeros(0, dtype=np.int64),
                broken_energy=np.zeros(0),
                trajectory=None,
                trajectory_steps=None,
                intact=None,
                split=False,
                equilibrium_reached=True,
                final_dee=float(discrete.dee(lat, positions)),
                timings={"solve": elapsed},
            )
        result = discrete.simulate(model, progress=progress, **run.simulate_options())
    except _discrete_errors() as e:
        raise RunFailed(f"{scene.source or scene.name}: run: {type(e).__name__}: {e}") from e
    elapsed = time.perf_counter() - t0
    timings = {k: float(v) for k, v in dict(result.timings or {}).items()}
    timings["simulate"] = elapsed
    positions = np.asarray(result.positions, dtype=float)
    return RunOutcome(
        scene=scene,
        method="step",
        positions=positions,
        t=int(result.t),
        energy=None if result.energy is None else np.asarray(result.energy, dtype=float),
        broken=np.asarray(result.broken, dtype=np.int64).reshape(-1, 2, lat.dim),
        broken_step=np.asarray(result.broken_step, dtype=np.int64).reshape(-1),
        broken_energy=np.asarray(result.broken_energy, dtype=float).reshape(-1),
        trajectory=result.trajectory,
        trajectory_steps=result.trajectory_steps,
        intact=result.intact,
        split=bool(result.split),
        equilibrium_reached=result.equilibrium_reached,
        final_dee=float(discrete.dee(lat, positions, result.intact)),
        timings=timings,
    )


def held_time(model: discrete.Model) -> int:
    """The first time step at which every leader is held: the end of its last motion.

    A direct solve computes the equilibrium with the leaders where their motions
    end, so this is the time from which stepping the scene converges to it (the
    comparison time of ``compare``, rounded up to a whole step); 0 when no
    leader moves.
    """
    ends = [float(g.motion.end_time) for g in model.leaders]
    return int(math.ceil(max(ends, default=0.0)))


def _discrete_errors() -> tuple[type[BaseException], ...]:
    """The error classes of :mod:`discrete` a run can raise on valid input."""
    return (
        discrete.NumericalError,
        discrete.ModelError,
        discrete.LatticeError,
        discrete.MotionError,
    )


def result_arrays(outcome: RunOutcome) -> dict[str, np.ndarray]:
    """The arrays of ``result.npz`` (see the module docstring), keyed by name."""
    rec = outcome.scene.run.record
    arrays: dict[str, np.ndarray] = {
        "positions": np.ascontiguousarray(outcome.positions, dtype=np.float64),
        "t": np.asarray(outcome.t, dtype=np.int64),
        "broken": np.asarray(outcome.broken, dtype=np.int64),
        "broken_step": np.asarray(outcome.broken_step, dtype=np.int64),
        "broken_energy": np.asarray(outcome.broken_energy, dtype=np.float64),
    }
    if "energy" in rec and outcome.energy is not None:
        arrays["energy"] = np.asarray(outcome.energy, dtype=np.float64)
    if "trajectory" in rec and outcome.trajectory is not None:
        arrays["trajectory"] = np.asarray(outcome.trajectory, dtype=np.float64)
        arrays["trajectory_steps"] = np.asarray(outcome.trajectory_steps, dtype=np.int64)
    return arrays


def summary(
    outcome: RunOutcome,
    *,
    steps_override: int | None = None,
    arrays: dict[str, np.ndarray] | None = None,
) -> dict[str, Any]:
    """The ``summary.json`` document: scene echo, headline numbers, timings, provenance.

    ``arrays`` (the :func:`result_arrays` of ``outcome``, if already built) only
    supplies the array shapes listed in the summary.
    """
    sc = outcome.scene
    arrays = result_arrays(outcome) if arrays is None else arrays
    n_defects = int(np.count_nonzero(outcome.broken_step == 0))
    return {
        "scene": {
            "name": sc.name,
            "description": sc.description,
            "source": None if sc.source is None else str(sc.source),
            "toml": json_ready(sc.raw),
        },
        "run": {**json_ready(dataclasses.asdict(sc.run)), "steps_override": steps_override},
        "method": outcome.method,
        "t": outcome.t,
        "final_dee": json_ready(outcome.final_dee),
        "broken_count": int(len(outcome.broken)),
        "broken_in_run": int(len(outcome.broken)) - n_defects,
        "split": bool(outcome.split),
        "equilibrium_reached": outcome.equilibrium_reached,
        "arrays": {k: list(v.shape) for k, v in arrays.items()},
        "timings": json_ready(outcome.timings),
        "provenance": provenance(sc.raw),
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
    }


def write_run(
    outcome: RunOutcome, out_dir: str | Path, *, steps_override: int | None = None
) -> list[Path]:
    """Write ``result.npz`` and ``summary.json`` into ``out_dir``, all or nothing."""
    t0 = time.perf_counter()
    arrays = result_arrays(outcome)
    doc = summary(outcome, steps_override=steps_override, arrays=arrays)
    doc["timings"]["serialise"] = time.perf_counter() - t0
    files = {RESULT_FILE: npz_writer(arrays), SUMMARY_FILE: json_writer(doc)}
    return write_outputs(out_dir, files)
