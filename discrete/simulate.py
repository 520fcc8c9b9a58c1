"""Time stepping of a :class:`Model` (time steps and fracture): the thin shell around the kernel.

:func:`simulate` cuts the run into segments (between releases) and chunks
(for progress reports and bounded memory), precomputes the leader
displacements of each chunk, and calls :func:`discrete.kernel.run_segment`
once per chunk. Everything else (bond tables, frames, records) is set up here
in numpy.
"""

from __future__ import annotations

import itertools
import logging
import math
import os
import threading
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import _sliding
from . import kernel as _k
from .fracture import bonds_of, components, defect_bonds
from .frames import segments, t_motion_end
from .model import Model, ModelError
from .rules import load_scale
from .stencil import box_coefficients, ring_weights

__all__ = ["Result", "simulate", "NumericalError", "RECORDS"]

log = logging.getLogger(__name__)

RECORDS = ("final", "energy", "trajectory", "broken")

_EMPTY_I = np.zeros(0, dtype=np.int64)
_EMPTY_F = np.zeros(0, dtype=np.float64)
_NO_RUNS = np.zeros((0, 5), dtype=np.int64)

#: sweep frames with sliding box sums where the lattice allows it (1D, 2D)
SLIDING = True
#: target seconds of kernel work per compiled call when no ``chunk`` is given. Python
#: sees Ctrl-C (and calls ``progress``) only between calls, so this is how long an
#: interrupt may wait
CALL_SECONDS = 0.1
#: steps of the first call, before any step has been timed
FIRST_CHUNK = 16
#: most steps per call (bounds the per-call buffers of leader displacements and records)
MAX_CHUNK = 50_000
#: the clock the chunk sizes are measured with
_clock = time.perf_counter

#: share large frames with a second thread (see ``_sliding.THREAD_MIN_FRAME``): True,
#: False, or None (automatic: two cores or more and a load that leaves one free; a
#: helper that waits for a busy core costs more than it saves)
THREADS: bool | None = None


def _use_threads() -> bool:
    if THREADS is not None:
        return bool(THREADS)
    cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except OSError:  # no load average on this platform
        load = 0.0
    return cores >= 2 and load <= cores - 1.5


class NumericalError(ArithmeticError):
    """A position became NaN or infinite during the time stepping."""


@dataclass(frozen=True)
class Result:
    """Outcome of :func:`simulate`.

    Attributes
    ----------
    positions : (*shape, d) float64
        Final true positions ``C^t``.
    t : int
        Final time.
    energy : (t+1,) float64 or None
        DEE (eq. 2) of ``C^0 .. C^t`` if ``"energy"`` was recorded; the DEE of a
        step counts the bonds still intact after that step's fracture check.
    broken : (m, 2, d) int64
        Index pairs of every broken bond (defects first, then in breaking order).
    broken_step : (m,) int64
        Step each bond broke, 0 for defects.
    broken_energy : (m,) float64
        The bond's DEE term ``(|x_k - x_q| - a_b |q-k|)^2 / |q-k|^2`` when it broke
        (0 for defects).
    trajectory : (n_rec, *shape, d) float64 or None
        True positions at ``trajectory_steps`` (every ``every`` steps, 0 and the last).
    trajectory_steps : (n_rec,) int64 or None
    intact : (n_true, n_slots) bool or None
        Slot ``s`` of true element ``k`` (C order) is an intact true-true bond;
        ``None`` without fracture.
    split : bool
        The intact-bond graph has more than one component (False without fracture).
    equilibrium_reached : bool or None
        ``None`` unless ``until_equilibrium``.
    timings : dict
        Seconds spent in ``compile`` (the process's first numba call and the
        first kernel call: JIT start-up, compilation or cache load), ``setup``
        and ``kernel``.
    state : (n_padded, d) float64
        Final padded state including the fictitious frame.
    """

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
    timings: dict = field(default_factory=dict)
    state: np.ndarray | None = None

    def __repr__(self) -> str:
        """One line: lattice shape, final time, last recorded DEE, broken bonds (no arrays)."""
        shape = "x".join(str(n) for n in np.shape(self.positions)[:-1])
        parts = [f"shape={shape}", f"t={self.t}"]
        if self.energy is not None and len(self.energy):
            parts.append(f"dee={float(self.energy[-1]):.6g}")
        parts.append(f"broken={len(self.broken)}")
        if self.split:
            parts.append("split")
        if self.equilibrium_reached is not None:
            parts.append(f"equilibrium_reached={self.equilibrium_reached}")
        if self.trajectory_steps is not None:
            parts.append(f"frames={len(self.trajectory_steps)}")
        return f"Result({', '.join(parts)})"


def _check_args(steps, until_equilibrium, tol, max_steps, record, every) -> tuple[int, bool]:
    unknown = [r for r in record if r not in RECORDS]
    if unknown:
        raise ModelError(
            f"record: unknown entries {unknown}; pick from {list(RECORDS)}", key="run.record"
        )
    if isinstance(every, bool) or int(every) != every or every < 1:
        raise ModelError(f"every must be an integer >= 1 (got {every!r})", key="run.every")
    if until_equilibrium:
        if not (tol >= 0) or not math.isfinite(tol):
            raise ModelError(f"tol must be a finite number >= 0 (got {tol!r})", key="run.tol")
        cap = max_steps if steps is None else steps
        if isinstance(cap, bool) or int(cap) != cap or cap < 0:
            raise ModelError(
                f"max_steps must be an integer >= 0 (got {cap!r})", key="run.max_steps"
            )
        return int(cap), True
    if steps is None:
        raise ModelError("give steps=N or until_equilibrium=True", key="run.steps")
    if isinstance(steps, bool) or int(steps) != steps or steps < 0:
        raise ModelError(f"steps must be an integer >= 0 (got {steps!r})", key="run.steps")
    return int(steps), False


class _Chunks:
    """Steps per compiled call: fixed, or sized from the measured time per step.

    Adaptive sizing starts at :data:`FIRST_CHUNK` steps and then asks each call
    for :data:`CALL_SECONDS` worth of steps at the rate the last call ran,
    growing by at most a factor 2 per call (a call dominated by its fixed
    overhead, or too short for the clock, only doubles) and at most
    :data:`MAX_CHUNK`. While the time per step stays the same, no call lasts
    longer than ``max(CALL_SECONDS, FIRST_CHUNK x time per step)``; when steps
    get slower (bonds break, a helper thread waits), the next call shrinks at once.
    """

    def __init__(self, fixed: int | None):
        self.fixed = None if fixed is None else max(1, int(fixed))
        self.size = FIRST_CHUNK if self.fixed is None else self.fixed

    def next(self, remaining: int) -> int:
        return max(1, min(self.size, remaining))

    def record(self, steps: int, seconds: float) -> None:
        if self.fixed is not None or steps <= 0:
            return
        grow = min(2 * steps, MAX_CHUNK)
        if seconds <= 0.0:
            self.size = max(self.size, grow)
            return
        want = CALL_SECONDS * steps / seconds
        self.size = int(max(1, min(want, grow)))


class _Fracture:
    """Kernel-side fracture state: the per-element bond table and the break records.

    Without a threshold and without defects the table is empty and the kernel
    never reads it (no bookkeeping at all).
    """

    def __init__(self, model: Model, want_energy: bool):
        lat = model.lattice
        ns = lat.n_slots
        self.check = model.fracture_active
        self.defects = defect_bonds(model)
        self.use_table = self.check or self.defects.size > 0
        self.rho = model.rho
        need = self.use_table or want_energy
        self.bonds = bonds_of(lat) if need else None
        # slot-major (n_slots, n_true): 1 where the slot is an existing, intact true-true bond
        if need:
            self.intact = np.ascontiguousarray((self.bonds.id_table >= 0).T.astype(np.uint8))
        else:
            self.intact = np.zeros((ns, 0), dtype=np.uint8)
        self.nbroken = np.zeros(lat.n_padded if self.use_table else 0, dtype=np.int32)
        if self.defects.size:
            b, ids = self.bonds, self.defects
            self.intact[b.slot[ids], b.rank_k[ids]] = 0
            self.intact[ns - 1 - b.slot[ids], b.rank_q[ids]] = 0
            np.add.at(self.nbroken, b.flat_k[ids], 1)
            np.add.at(self.nbroken, b.flat_q[ids], 1)
        if self.check:
            self.thr = model.fracture.threshold * lat.a_b * lat.slot_length
            self.thr2_lo = self.thr * self.thr * (1.0 - 1e-12)
        else:
            self.thr = self.thr2_lo = _EMPTY_F
        cap = self.bonds.m if self.check else 0
        self.brk_rank = np.zeros(cap, dtype=np.int64)
        self.brk_slot = np.zeros(cap, dtype=np.int64)
        self.brk_step = np.zeros(cap, dtype=np.int64)
        self.brk_energy = np.zeros(cap, dtype=np.float64)
        self.nbrk = np.zeros(1, dtype=np.int64)


def stop_tolerance(model: Model, tol: float, state0: np.ndarray | None = None) -> float:
    """Largest per-step move at which ``until_equilibrium`` stops (length units).

    ``tol`` holds as given for loads of a lattice spacing ``a`` or more; a
    smaller load scale ``S`` (:func:`discrete.load_scale`) scales it down to
    ``tol S / a``, so the stop is as tight relative to the loads whatever their
    size. It never goes below two ulps of the largest coordinate: positions are
    stored absolute, so smaller moves are rounding, and a run asked for less
    would cycle at that level until its cap.
    """
    lat = model.lattice
    if state0 is None:
        state0 = lat.pad(model.x0())
    scale = load_scale(model)
    a = float(lat.spacing)
    rel = min(1.0, scale / a) if math.isfinite(scale) else 1.0
    largest = float(np.abs(state0).max(initial=0.0)) + (scale if math.isfinite(scale) else 0.0)
    return max(float(tol) * rel, 2.0 * float(np.spacing(largest)))


def _unslotted_first_neighbours(lat) -> tuple[np.ndarray, np.ndarray]:
    """First-neighbour offsets (positive half) that are no slot: the DEE counts them always.

    Eq. (2) sums over Chebyshev-1 pairs whatever the neighbourhood; in a ring of
    order >= 2 (or a ball whose first ring weighs 0) those pairs are no bonds.
    Returns their flat offsets ``(m,)`` int64 and index lengths ``(m,)`` float64.
    """
    slot_set = {tuple(o) for o in lat.offsets.tolist()}
    zero = (0,) * lat.dim
    pairs = [
        o for o in itertools.product((-1, 0, 1), repeat=lat.dim) if o > zero and o not in slot_set
    ]
    off = np.array(pairs, dtype=np.int64).reshape(-1, lat.dim)
    return (off @ lat.strides).astype(np.int64), np.sqrt((off**2).sum(axis=1)).astype(float)


_WARM = False


def _warm_up() -> float:
    """Seconds spent on the process's first numba call (JIT start-up and cache load)."""
    global _WARM
    if _WARM:
        return 0.0
    t0 = time.perf_counter()
    one = np.ones(1, dtype=np.int64)
    _k.chebyshev_bfs(one, one, np.zeros(1, dtype=np.int64))
    _WARM = True
    return time.perf_counter() - t0


def simulate(
    model: Model,
    *,
    steps: int | None = None,
    until_equilibrium: bool = False,
    tol: float = 1e-10,
    max_steps: int = 100_000,
    record: tuple[str, ...] = ("final",),
    every: int = 1,
    progress: Callable[[int, int], None] | None = None,
    chunk: int | None = None,
) -> Result:
    """Run the centroid model in time (docs/model.md, "One time step" and "Fracture").

    Parameters
    ----------
    model : Model
    steps : int, optional
        Run exactly this many steps. With ``until_equilibrium`` it replaces
        ``max_steps`` as the cap.
    until_equilibrium : bool
        Stop at the first step ``t`` whose step ``t - 1 -> t`` moves no leader
        and comes after every release (a release at ``R`` first acts on the step
        ``R -> R + 1``), where ``max_k |x_k^t - x_k^(t-1)|`` over the true
        elements and leaders is at most the stop tolerance (``tol``, relative
        to the loads). If the cap is reached first, the run returns with
        ``equilibrium_reached=False`` and a warning.
    tol : float
        Length units, for loads of a lattice spacing or more: the run stops at
        a move ``<= tol x min(1, S / a)`` with ``S`` the load scale, but never
        below the rounding of the positions (see :func:`stop_tolerance`).
    max_steps : int
    record : tuple of str
        Any of ``"final"`` (implied), ``"energy"``, ``"trajectory"``, ``"broken"``
        (the broken-bond list is always returned; it costs nothing extra).
    every : int
        Trajectory stride in steps (step 0 and the last step are always kept).
    progress : callable ``(done_steps, total_steps)``, optional
        Called between compiled chunks, never per step.
    chunk : int, optional
        Steps per compiled call. Default: sized from the measured time per step
        so that a call lasts about :data:`CALL_SECONDS` (Ctrl-C is honoured
        between calls). The results do not depend on it.

    Returns
    -------
    Result

    Raises
    ------
    NumericalError
        A position became NaN or infinite (names the step and element).
    """
    compile_s = _warm_up()
    t_setup = time.perf_counter()
    total, track = _check_args(steps, until_equilibrium, tol, max_steps, record, every)
    lat = model.lattice
    d = lat.dim
    want_energy = "energy" in record
    want_traj = "trajectory" in record
    every = int(every)
    chunks = _Chunks(chunk)

    x0 = model.x0()
    state0 = lat.pad(x0)  # (n_padded, d): fictitious at owner + a_b (f - o)
    xs = np.ascontiguousarray(state0.T)  # (d, n_padded)
    fr = _Fracture(model, want_energy)
    n_last = int(lat.shape[-1])
    # box rows for the fast path: (2r+1)^(d-1) runs of 2r+1 along the last axis
    r = lat.r
    box = np.array(list(itertools.product(range(-r, r + 1), repeat=d)), dtype=np.int64)
    row_off = (box[box[:, -1] == -r] @ lat.strides).astype(np.int64)
    row_len = 2 * r + 1
    slot_off = lat.flat_offsets.astype(np.int64)
    slot_vec = lat.offsets.astype(np.float64)
    slot_len = lat.slot_length.astype(np.float64)
    slot_in_sum = (lat.slot_chebyshev == 1).astype(np.uint8)  # eq. (2): first neighbours
    pair_off, pair_len = _unslotted_first_neighbours(lat)
    weighted = not lat.uniform_ball
    slot_w = lat.slot_weights.astype(np.float64) if weighted else np.ones(lat.n_slots)
    inv = 1.0 / (float(slot_w.sum()) if weighted else lat.n_slots)
    is_true = lat.padded_is_true.astype(np.uint8)
    rank = lat.true_rank.astype(np.int64)
    true_flat = lat.true_flat.astype(np.int64)
    fshift_all = np.ascontiguousarray(lat.fictitious_shift.T)
    segs = segments(model)
    tol_move = stop_tolerance(model, tol, state0) if track else 0.0
    t_end = t_motion_end(model)
    t_stop_min = int(math.ceil(t_end)) if math.isfinite(t_end) else -1
    if track and t_stop_min < 0:
        warnings.warn(
            "until_equilibrium: a leader motion never ends, so the run cannot reach "
            f"equilibrium; it will stop at the cap of {total} steps",
            stacklevel=2,
        )
    group_x0 = {}
    for g, grp in enumerate(model.leaders):
        flat = np.atleast_1d(lat.flat(grp.index_array))
        group_x0[g] = (flat, state0[flat])

    energy = np.zeros(total + 1) if want_energy else None
    if want_energy:
        energy[0] = _k.dee_state(
            xs, true_flat, n_last, slot_off, slot_len, slot_in_sum, fr.intact, fr.use_table,
            lat.a_b, pair_off, pair_len, is_true,
        )  # fmt: skip
    traj_list = [x0.reshape(1, -1, d).copy()] if want_traj else []
    traj_steps = [0] if want_traj else []
    max_frame = max([1] + [int(np.diff(s.fstart).max(initial=0)) for s in segs])
    tmp = np.zeros((d, max_frame))
    # the neighbourhood as a sum of centred boxes (the plain ball: c_r = 1, others 0)
    coef = np.asarray(box_coefficients(ring_weights(r, lat.neighbourhood, lat.weights), r))
    cinv = 1.0 / _sliding.coefficient_norm(coef, d)
    cbuf = np.zeros((d, r + 1, _sliding.RUN_MAX + 2 * r))
    cbuf2 = np.zeros_like(cbuf)  # the helper thread's
    ctl = np.zeros(32, dtype=np.int64)
    timings = {"compile": compile_s, "setup": 0.0, "kernel": 0.0}
    timings["setup"] = time.perf_counter() - t_setup

    t = 0
    status = _k.STATUS_DONE
    first_call = True
    helper_ready = False
    for seg in segs:
        if t >= total or status != _k.STATUS_DONE:
            break
        seg_stop = total if math.isinf(seg.end) else min(total, int(seg.end))
        if seg_stop <= t:
            continue
        lead_flat = [group_x0[g][0] for g in seg.groups]
        lead_grp = [
            np.full(group_x0[g][0].size, j, dtype=np.int64) for j, g in enumerate(seg.groups)
        ]
        lead_x0 = [group_x0[g][1] for g in seg.groups]
        if lead_flat:
            lead_flat = np.concatenate(lead_flat).astype(np.int64)
            lead_grp = np.concatenate(lead_grp)
            lead_x0 = np.ascontiguousarray(np.concatenate(lead_x0).T)
        else:
            lead_flat, lead_grp, lead_x0 = _EMPTY_I, _EMPTY_I, np.zeros((d, 0))
        fict = lat.fictitious_flat[seg.fict_follow].astype(np.int64)
        fowner = lat.fictitious_owner[seg.fict_follow].astype(np.int64)
        fshift = np.ascontiguousarray(fshift_all[:, seg.fict_follow])
        sliding = _sliding.frame_runs(seg.order, seg.fstart, lat.strides) if SLIDING else None
        if sliding is None:
            order, runs, rstart = seg.order, _NO_RUNS, np.zeros(seg.fstart.size, np.int64)
        else:
            order, runs, rstart = sliding
        rsplit = rstart[1:].copy()  # no frame shared
        if runs.size and _use_threads():
            rsplit = _sliding.split_runs(runs, rstart, _sliding.THREAD_MIN_FRAME)
        threaded = bool(np.any(rsplit < rstart[1:]))
        while t < seg_stop and status == _k.STATUS_DONE:
            n = chunks.next(seg_stop - t)
            times = np.arange(t, t + n + 1)
            disp = np.zeros((n + 1, len(seg.groups), d))
            for j, g in enumerate(seg.groups):
                disp[:, j, :] = model.leaders[g].motion.displacement(times)
            if not np.all(np.isfinite(disp)):
                bad = int(times[np.flatnonzero(~np.all(np.isfinite(disp), axis=(1, 2)))[0]])
                raise NumericalError(f"leader displacement is not finite at step {bad}")
            e_buf = np.zeros(n + 1) if want_energy else _EMPTY_F
            n_tr = ((t + n) // every - t // every) if want_traj else 0
            tr_buf = np.zeros((n_tr, lat.n_true, d))
            ntraj = np.zeros(1, dtype=np.int64)
            args = (
                xs, t, n, lead_flat, lead_grp, lead_x0, disp, order, seg.fstart,
                row_off, row_len, slot_off, slot_vec, slot_len, slot_in_sum, slot_w, weighted, inv,
                pair_off, pair_len, fict, fowner, fshift,
                true_flat, n_last, is_true, rank, fr.use_table, fr.check, fr.intact, fr.nbroken,
                fr.rho, fr.thr, fr.thr2_lo, fr.brk_rank, fr.brk_slot, fr.brk_step, fr.brk_energy,
                fr.nbrk,
                lat.a_b, e_buf, every if want_traj else 0, tr_buf, ntraj,
                track, tol_move**2, t_stop_min if t_stop_min >= 0 else np.iinfo(np.int64).max,
                tmp, runs, rstart, coef, cinv, cbuf, rsplit, ctl,
            )  # fmt: skip
            if first_call:  # compile or load from cache, measured apart from the run
                c0 = time.perf_counter()
                _k.run_segment(*args[:2], 0, *args[3:])
                timings["compile"] += time.perf_counter() - c0
                first_call = False
            hargs = (ctl, xs, runs, rstart, rsplit, coef, cinv, tmp, cbuf2)
            if threaded and not helper_ready:  # compile or load it apart from the run
                c0 = time.perf_counter()
                ctl[0] = -1
                _sliding.helper(*hargs)
                timings["compile"] += time.perf_counter() - c0
                helper_ready = True
            k0 = _clock()
            if threaded:  # one helper thread per compiled call, not per frame
                ctl[:] = 0
                helper = threading.Thread(target=_sliding.helper, args=hargs, daemon=True)
                helper.start()
            try:
                status, done, bad = _k.run_segment(*args)
            finally:
                if threaded:
                    ctl[0] = -1
                    helper.join()
            spent = _clock() - k0
            timings["kernel"] += spent
            chunks.record(int(done), spent)
            if status == _k.STATUS_NONFINITE:
                step = t + done
                where = lat.unflat(bad).tolist() if bad >= 0 else "unknown (overflow)"
                raise NumericalError(
                    f"non-finite position at step {step}, element {where}: the motion or the "
                    "initial configuration drives the lattice out of floating-point range"
                )
            if want_energy:
                energy[t + 1 : t + done + 1] = e_buf[1 : done + 1]
            if want_traj and ntraj[0]:
                traj_list.append(tr_buf[: ntraj[0]].copy())
                first = (t // every + 1) * every
                traj_steps.extend(range(first, first + every * int(ntraj[0]), every))
            t += int(done)
            if progress is not None:
                progress(t, total)

    reached = None
    if track:
        reached = status == _k.STATUS_EQUILIBRIUM
        if not reached:
            warnings.warn(
                f"until_equilibrium: no equilibrium within {total} steps (a move <= "
                f"{tol_move:.3g} per step, tol={tol} relative to the loads); "
                "returning the last state",
                stacklevel=2,
            )
    state = np.ascontiguousarray(xs.T)
    positions = lat.unpad(state).copy()
    if want_energy:
        energy = energy[: t + 1].copy()
    traj = traj_steps_arr = None
    if want_traj:
        if traj_steps[-1] != t:
            traj_list.append(positions.reshape(1, -1, d).copy())
            traj_steps.append(t)
        traj = np.concatenate(traj_list).reshape(-1, *lat.shape, d)
        traj_steps_arr = np.asarray(traj_steps, dtype=np.int64)

    nb = int(fr.nbrk[0])
    if fr.use_table:
        b = fr.bonds
        ids = np.concatenate([fr.defects, b.id_table[fr.brk_rank[:nb], fr.brk_slot[:nb]]])
        broken = b.pairs(ids)
        broken_step = np.concatenate([np.zeros(fr.defects.size, np.int64), fr.brk_step[:nb]])
        broken_energy = np.concatenate([np.zeros(fr.defects.size), fr.brk_energy[:nb]])
        intact = np.ascontiguousarray(fr.intact.T.astype(bool))
        split = components(lat, intact)[0] > 1
    else:
        broken = np.zeros((0, 2, d), dtype=np.int64)
        broken_step = np.zeros(0, dtype=np.int64)
        broken_energy = np.zeros(0)
        intact, split = None, False
    log.debug("simulate: t=%d, %d broken, timings %s", t, broken.shape[0], timings)
    return Result(
        positions=positions,
        t=int(t),
        energy=energy,
        broken=broken,
        broken_step=broken_step,
        broken_energy=broken_energy,
        trajectory=traj,
        trajectory_steps=traj_steps_arr,
        intact=intact,
        split=bool(split),
        equilibrium_reached=reached,
        timings=timings,
        state=state,
    )
