"""The compiled frame sweep (time steps and fracture): the whole time loop in numba.

State layout: ``xs`` is ``(d, n_padded)`` float64, one contiguous row per
coordinate, indexed by the flat padded index of :class:`discrete.Lattice`
(structure of arrays, like the C reference sweep). Everything the loop needs
is flat integer or float arrays, so one compiled function serves 1D, 2D and 3D.

One call advances ``nsteps`` steps of one *segment* (a stretch of time in which
the set of starts, hence the frames, does not change). Leader positions are
``x_L(0) + u_g(t)`` with the group displacement table ``disp`` precomputed in
Python for exactly those steps, so no Python runs inside the loop.

Fast path: an element none of whose bonds is broken sums its neighbourhood as
``(2r+1)^(d-1)`` contiguous rows of ``2r+1`` values and subtracts itself, the
same order of additions as ``sweep.c`` (bit-identical results). A weighted
neighbourhood (a ring, or ball weights that differ) sums ``w_q x_q`` slot by
slot instead. In 2D both
coordinates are summed in one pass (the generic path loops over coordinates;
fusing them is what brings the kernel to the C speed). An element with a broken
bond takes the slot-by-slot path that substitutes the crack fictitious element
``x_k + rho_f (q - k)``.

Bonds are addressed per element: slot ``s >= n_slots // 2`` of true element
``k`` (rank ``rk``) is the bond to ``q = k + offsets[s]`` when ``q`` is true.
The table ``intact`` is slot-major, ``(n_slots, n_true)`` uint8, 1 where the
slot is an existing, intact true-true bond: ``intact[s, rk]`` and
``intact[n_slots - 1 - s, rank(q)]`` hold the same bond.

Status codes returned by :func:`run_segment`: ``0`` all steps done, ``1``
equilibrium reached (stopped early), ``2`` a non-finite position appeared.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import _sliding

__all__ = [
    "run_segment",
    "dee_state",
    "chebyshev_bfs",
    "STATUS_DONE",
    "STATUS_EQUILIBRIUM",
    "STATUS_NONFINITE",
]

STATUS_DONE = 0
STATUS_EQUILIBRIUM = 1
STATUS_NONFINITE = 2

# The small helpers below are plain compiled functions, not inlined by numba
# (``inline="always"``): LLVM inlines them where it pays, the kernel runs as fast
# (``centroid-fe bench --only kernel``), and compiling the kernel takes about half
# as long (a cold report spends that compile before its first section).

@njit(cache=True)
def _centroid_rows(xs, c, k, row_off, row_len, inv):
    acc = 0.0
    for r in range(row_off.size):
        b = k + row_off[r]
        for j in range(row_len):
            acc += xs[c, b + j]
    acc -= xs[c, k]
    return acc * inv


@njit(cache=True)
def _centroid_slots(xs, c, k, rk, slot_off, slot_w, slot_vec, intact, is_true, rho, inv):
    acc = 0.0
    xk = xs[c, k]
    for s in range(slot_off.size):
        q = k + slot_off[s]
        if intact[s, rk] or not is_true[q]:  # intact bond, or a fictitious neighbour
            acc += slot_w[s] * xs[c, q]
        else:  # the crack fictitious element follows k
            acc += slot_w[s] * (xk + rho * slot_vec[s, c])
    return acc * inv


@njit(cache=True)
def _centroid_weighted(xs, c, k, slot_off, slot_w, inv):
    acc = 0.0
    for s in range(slot_off.size):
        acc += slot_w[s] * xs[c, k + slot_off[s]]
    return acc * inv


# The frame loop has the fast path in the loop body: a call to a jitted helper
# per element costs more than the sum itself.
@njit(cache=True)
def _centroids_serial(
    xs, order, lo, hi, tmp, row_off, row_len, inv, use_table, rank, nbroken, intact, is_true,
    slot_off, slot_w, weighted, slot_vec, rho,
):  # fmt: skip
    d = xs.shape[0]
    for i in range(lo, hi):
        k = order[i]
        if use_table and nbroken[k] > 0:
            rk = rank[k]
            for c in range(d):
                tmp[c, i - lo] = _centroid_slots(
                    xs, c, k, rk, slot_off, slot_w, slot_vec, intact, is_true, rho, inv
                )
        elif weighted:
            for c in range(d):
                tmp[c, i - lo] = _centroid_weighted(xs, c, k, slot_off, slot_w, inv)
        elif d == 2:  # both coordinates in one pass
            sx = 0.0
            sy = 0.0
            for r in range(row_off.size):
                b = k + row_off[r]
                for j in range(row_len):
                    sx += xs[0, b + j]
                    sy += xs[1, b + j]
            sx -= xs[0, k]
            sy -= xs[1, k]
            tmp[0, i - lo] = sx * inv
            tmp[1, i - lo] = sy * inv
        else:
            for c in range(d):
                tmp[c, i - lo] = _centroid_rows(xs, c, k, row_off, row_len, inv)


@njit(cache=True)
def _write_back(xs, order, lo, hi, tmp, track):
    """Apply a frame's new positions; return (sum of new values, max squared move)."""
    d = xs.shape[0]
    guard = 0.0
    move = 0.0
    if track:
        for i in range(lo, hi):
            k = order[i]
            m = 0.0
            for c in range(d):
                v = tmp[c, i - lo]
                dv = v - xs[c, k]
                m += dv * dv
                guard += v
                xs[c, k] = v
            if m > move:
                move = m
    elif d == 2:
        for i in range(lo, hi):
            k = order[i]
            vx = tmp[0, i - lo]
            vy = tmp[1, i - lo]
            guard += vx + vy
            xs[0, k] = vx
            xs[1, k] = vy
    else:
        for i in range(lo, hi):
            k = order[i]
            for c in range(d):
                v = tmp[c, i - lo]
                guard += v
                xs[c, k] = v
    return guard, move


@njit(cache=True)
def _dist2(xs, k, q):
    d = xs.shape[0]
    if d == 2:
        dx = xs[0, q] - xs[0, k]
        dy = xs[1, q] - xs[1, k]
        return dx * dx + dy * dy
    d2 = 0.0
    for c in range(d):
        dx = xs[c, q] - xs[c, k]
        d2 += dx * dx
    return d2


@njit(cache=True)
def dee_state(
    xs, true_flat, n_last, slot_off, slot_len, slot_in_sum, intact, use_table, a_b,
    pair_off, pair_len, is_true,
):  # fmt: skip
    """DEE (eq. 2) of a padded state over the intact bonds of the slots in the sum.

    Parameters
    ----------
    xs : (d, n_padded) float64
    true_flat : (n_true,) int64, C order; rows of ``n_last`` are contiguous
    n_last : int, number of true elements along the last axis
    slot_off : (n_slots,) int64 flat offsets
    slot_len : (n_slots,) float64 index length ``|q - k|``
    slot_in_sum : (n_slots,) uint8, 1 for the slots that enter (Chebyshev 1 for eq. 2)
    intact : (n_slots, n_true) uint8, 1 where the slot is an intact true-true bond
    use_table : bool, False: every true-true bond counts (``intact`` is then the
        bond-existence table)
    a_b : float
    pair_off : (m,) int64 flat offsets of further pairs that always count (first
        neighbours that are no slot of the neighbourhood, hence never broken)
    pair_len : (m,) float64 their index lengths
    is_true : (n_padded,) uint8
    """
    ns = slot_off.size
    nrows = true_flat.size // n_last
    e = 0.0
    for s in range(ns // 2, ns):
        if slot_in_sum[s] == 0:
            continue
        off = slot_off[s]
        ln = slot_len[s]
        rest = a_b * ln
        w = 1.0 / (ln * ln)
        for row in range(nrows):
            r0 = row * n_last
            f0 = true_flat[r0]
            acc = 0.0
            for j in range(n_last):
                if intact[s, r0 + j]:
                    dev = np.sqrt(_dist2(xs, f0 + j, f0 + j + off)) - rest
                    acc += dev * dev
            e += acc * w
    for p in range(pair_off.size):
        off = pair_off[p]
        ln = pair_len[p]
        rest = a_b * ln
        w = 1.0 / (ln * ln)
        for row in range(nrows):
            f0 = true_flat[row * n_last]
            acc = 0.0
            for j in range(n_last):
                if is_true[f0 + j + off]:
                    dev = np.sqrt(_dist2(xs, f0 + j, f0 + j + off)) - rest
                    acc += dev * dev
            e += acc * w
    return e


@njit(cache=True)
def _fracture_check(
    xs, step, true_flat, n_last, rank, slot_off, slot_len, thr, thr2_lo, intact, nbroken, a_b,
    brk_rank, brk_slot, brk_step, brk_energy, nbrk,
):  # fmt: skip
    """Break every intact bond with ``|x_k - x_q| > s_f a_b |q - k|`` (the fracture rule).

    Slot by slot and row by row: a branch-free pass flags a row that may hold a
    break (squared-distance pre-filter), only such rows are rescanned with the
    exact test. The check reads positions only, so breaking while scanning
    equals applying all breaks of the step together.

    Returns the *slack*: a length such that no intact bond can break before
    some element has moved by half of it (the smallest ``thr - |x_k - x_q|``
    over the bonds, taken against the pre-filter's lower threshold). The
    caller skips the check while the moves since it add up to less than that.
    """
    ns = slot_off.size
    nrows = true_flat.size // n_last
    d = xs.shape[0]
    n = nbrk[0]
    slack = np.inf
    for s in range(ns // 2, ns):
        off = slot_off[s]
        t2 = thr2_lo[s]
        gap = t2  # smallest t2 - |x_k - x_q|^2 over the intact bonds of the slot
        for row in range(nrows):
            r0 = row * n_last
            f0 = true_flat[r0]
            hit = 0
            if d == 2:  # row views: non-negative loop indices let LLVM vectorise
                ax = xs[0, f0 : f0 + n_last]
                ay = xs[1, f0 : f0 + n_last]
                bx = xs[0, f0 + off : f0 + off + n_last]
                by = xs[1, f0 + off : f0 + off + n_last]
                live = intact[s, r0 : r0 + n_last]
                for j in range(n_last):
                    dx = bx[j] - ax[j]
                    dy = by[j] - ay[j]
                    g = t2 - (dx * dx + dy * dy) if live[j] != 0 else t2
                    gap = min(gap, g)
                hit = gap < 0.0
            else:
                for j in range(n_last):
                    g = t2 - _dist2(xs, f0 + j, f0 + j + off) if intact[s, r0 + j] != 0 else t2
                    gap = min(gap, g)
                hit = gap < 0.0
            if not hit:
                continue
            for j in range(n_last):
                k = f0 + j
                q = k + off
                if intact[s, r0 + j]:
                    dist = np.sqrt(_dist2(xs, k, q))
                    if dist > thr[s]:
                        intact[s, r0 + j] = 0
                        intact[ns - 1 - s, rank[q]] = 0
                        nbroken[k] += 1
                        nbroken[q] += 1
                        dev = dist - a_b * slot_len[s]
                        brk_rank[n] = r0 + j
                        brk_slot[n] = s
                        brk_step[n] = step
                        brk_energy[n] = dev * dev / (slot_len[s] * slot_len[s])
                        n += 1
            gap = 0.0  # a row held a break: no slack for this slot this time
        lo = np.sqrt(t2)
        slack = min(slack, lo - np.sqrt(max(t2 - gap, 0.0)))
    nbrk[0] = n
    return slack


@njit(cache=True, nogil=True)
def run_segment(
    xs, t0, nsteps,
    lead_idx, lead_grp, lead_x0, disp,
    order, fstart,
    row_off, row_len, slot_off, slot_vec, slot_len, slot_in_sum, slot_w, weighted, inv,
    pair_off, pair_len,
    fict, fict_owner, fict_shift,
    true_flat, n_last, is_true, rank, use_table, check, intact, nbroken, rho, thr, thr2_lo,
    brk_rank, brk_slot, brk_step, brk_energy, nbrk,
    a_b, energy,
    every, traj, ntraj,
    track, tol2, t_stop_min,
    tmp,
    runs, rstart, coef, cinv, cbuf, rsplit, ctl,
):  # fmt: skip
    """Advance the padded state ``xs`` by up to ``nsteps`` steps from time ``t0``.

    ``order[fstart[n]:fstart[n+1]]`` are the flat indices of frame ``n``; frame 0
    holds the pseudo-leaders (moved from ``C^t`` in ``V_0``). ``disp[i]`` is the
    group displacement at time ``t0 + i``; ``energy[i]`` receives the DEE of
    ``C^(t0+i)`` for ``i >= 1`` when ``energy.size > 0``; ``traj`` receives the
    true positions of every step that is a multiple of ``every`` (``ntraj[0]``
    counts them). ``nbroken`` is indexed by flat padded index. ``slot_w`` are
    the slot weights and ``inv = 1 / sum w``; with ``weighted`` False every
    weight is 1 and the row sums of the box serve. ``pair_off``, ``pair_len``: the
    first-neighbour pairs of the DEE that are no slot (see :func:`dee_state`). A
    frame ``f`` with runs (``rstart[f + 1] > rstart[f]``, see
    :mod:`discrete._sliding`) takes the sliding box sums with coefficients
    ``coef`` (the neighbourhood as a sum of centred boxes; ``cinv`` the inverse
    total weight, ``cbuf`` their scratch), then its elements with a broken bond
    are redone slot by slot; a frame without runs takes the direct sum. Runs
    from ``rsplit[f]`` on are handed to the helper thread through ``ctl`` (see
    :func:`discrete._sliding.helper`; ``rsplit[f] == rstart[f + 1]``: none).
    Returns ``(status, steps_done, bad_flat_index)``.
    """
    d = xs.shape[0]
    nframes = fstart.size - 1
    want_energy = energy.size > 0
    # Fracture pre-filter. Within a segment a step moves every element by an average of
    # its neighbours' moves of this or the last step (the rule is a fixed convex
    # combination), so no element moves by more than ``bound = max(bound, leader
    # moves)``; the bound is measured exactly at the first step and after any break
    # (breaking changes the rule). The check is skipped while the bounds since the
    # last check add up to less than half of its slack.
    slack = -1.0
    moved = 0.0
    bound = 0.0
    exact = True
    job = 0  # frames handed to the helper thread
    cracked = False  # some bond is broken: the sliding frames redo such elements
    if use_table:
        for q in range(nbroken.size):
            if nbroken[q] > 0:
                cracked = True
                break
    for i in range(nsteps):
        mtrack = track or (check and exact)
        t1 = t0 + i + 1
        guard = 0.0
        move = 0.0
        # V_0: pseudo-leaders from C^t (before the leaders move), then the leaders
        lo = fstart[0]
        hi = fstart[1]
        if hi > lo:
            _centroids_serial(
                xs, order, lo, hi, tmp, row_off, row_len, inv, use_table, rank, nbroken, intact,
                is_true, slot_off, slot_w, weighted, slot_vec, rho,
            )  # fmt: skip
        for m in range(lead_idx.size):
            k = lead_idx[m]
            g = lead_grp[m]
            mv = 0.0
            for c in range(d):
                v = lead_x0[c, m] + disp[i + 1, g, c]
                dv = v - xs[c, k]
                mv += dv * dv
                guard += v
                xs[c, k] = v
            if mv > move:
                move = mv
        if hi > lo:
            gs, mv = _write_back(xs, order, lo, hi, tmp, mtrack)
            guard += gs
            if mv > move:
                move = mv
        # frames 1 .. n_max, each simultaneously from V_(n-1)
        for f in range(1, nframes):
            lo = fstart[f]
            hi = fstart[f + 1]
            hd = hi  # end of the direct sum
            if rstart[f + 1] > rstart[f]:  # sliding box sums along the frame's runs
                rs = rsplit[f]
                if rs < rstart[f + 1]:  # the helper thread takes the runs from rs on
                    job += 1
                    _sliding.post(ctl, job, f)
                _sliding.sweep_runs(xs, runs, rstart[f], rs, coef, cinv, tmp, cbuf)
                if rs < rstart[f + 1]:
                    _sliding.finish(
                        ctl, job, xs, runs, rs, rstart[f + 1], coef, cinv, tmp, cbuf
                    )  # fmt: skip
                if cracked:
                    for ii in range(lo, hi):
                        k = order[ii]
                        if nbroken[k] > 0:
                            rk = rank[k]
                            for c in range(d):
                                tmp[c, ii - lo] = _centroid_slots(
                                    xs, c, k, rk, slot_off, slot_w, slot_vec, intact, is_true,
                                    rho, inv,
                                )  # fmt: skip
                hd = lo  # done: no direct sum
            # the serial body written out here: no jitted call per frame
            for ii in range(lo, hd):
                k = order[ii]
                if use_table and nbroken[k] > 0:
                    rk = rank[k]
                    for c in range(d):
                        tmp[c, ii - lo] = _centroid_slots(
                            xs, c, k, rk, slot_off, slot_w, slot_vec, intact, is_true, rho, inv
                        )
                elif weighted:
                    for c in range(d):
                        tmp[c, ii - lo] = _centroid_weighted(xs, c, k, slot_off, slot_w, inv)
                elif d == 2:
                    sx = 0.0
                    sy = 0.0
                    if row_len == 3:  # unrolled, same order of additions
                        for r in range(row_off.size):
                            b = k + row_off[r]
                            sx += xs[0, b]
                            sy += xs[1, b]
                            sx += xs[0, b + 1]
                            sy += xs[1, b + 1]
                            sx += xs[0, b + 2]
                            sy += xs[1, b + 2]
                    elif row_len == 5:
                        for r in range(row_off.size):
                            b = k + row_off[r]
                            sx += xs[0, b]
                            sy += xs[1, b]
                            sx += xs[0, b + 1]
                            sy += xs[1, b + 1]
                            sx += xs[0, b + 2]
                            sy += xs[1, b + 2]
                            sx += xs[0, b + 3]
                            sy += xs[1, b + 3]
                            sx += xs[0, b + 4]
                            sy += xs[1, b + 4]
                    else:
                        for r in range(row_off.size):
                            b = k + row_off[r]
                            for j in range(row_len):
                                sx += xs[0, b + j]
                                sy += xs[1, b + j]
                    sx -= xs[0, k]
                    sy -= xs[1, k]
                    tmp[0, ii - lo] = sx * inv
                    tmp[1, ii - lo] = sy * inv
                else:
                    for c in range(d):
                        tmp[c, ii - lo] = _centroid_rows(xs, c, k, row_off, row_len, inv)
            if mtrack:
                gs, mv = _write_back(xs, order, lo, hi, tmp, mtrack)
                guard += gs
                if mv > move:
                    move = mv
            elif d == 2:
                for ii in range(lo, hi):
                    k = order[ii]
                    vx = tmp[0, ii - lo]
                    vy = tmp[1, ii - lo]
                    guard += vx + vy
                    xs[0, k] = vx
                    xs[1, k] = vy
            else:
                for ii in range(lo, hi):
                    k = order[ii]
                    for c in range(d):
                        v = tmp[c, ii - lo]
                        guard += v
                        xs[c, k] = v
        # last virtual step: fictitious non-leaders follow their owner
        for j in range(fict.size):
            for c in range(d):
                xs[c, fict[j]] = xs[c, fict_owner[j]] + fict_shift[c, j]
        if not np.isfinite(guard):  # name the first element, in update order, that broke
            for j in range(lead_idx.size):
                for c in range(d):
                    if not np.isfinite(xs[c, lead_idx[j]]):
                        return STATUS_NONFINITE, i + 1, lead_idx[j]
            for j in range(order.size):
                for c in range(d):
                    if not np.isfinite(xs[c, order[j]]):
                        return STATUS_NONFINITE, i + 1, order[j]
            # every position is finite: only the running sum overflowed, keep stepping
        if check:  # (move: every element's if mtrack, else the leaders')
            bound = np.sqrt(move) if exact else max(bound, np.sqrt(move))
            exact = False
            moved += bound
        if check and 2.0 * moved >= slack:
            moved = 0.0
            nb0 = nbrk[0]
            slack = _fracture_check(
                xs, t1, true_flat, n_last, rank, slot_off, slot_len, thr, thr2_lo, intact,
                nbroken, a_b, brk_rank, brk_slot, brk_step, brk_energy, nbrk,
            )  # fmt: skip
            exact = nbrk[0] > nb0
            cracked = cracked or exact
        if want_energy:
            energy[i + 1] = dee_state(
                xs, true_flat, n_last, slot_off, slot_len, slot_in_sum, intact, use_table, a_b,
                pair_off, pair_len, is_true,
            )  # fmt: skip
        if every > 0 and t1 % every == 0:
            n = ntraj[0]
            for j in range(true_flat.size):
                for c in range(d):
                    traj[n, j, c] = xs[c, true_flat[j]]
            ntraj[0] = n + 1
        if track and t1 >= t_stop_min and move <= tol2:
            return STATUS_EQUILIBRIUM, i + 1, -1
    return STATUS_DONE, nsteps, -1


@njit(cache=True)
def chebyshev_bfs(padded_shape, strides, starts):
    """Chebyshev index distance of every padded cell to the nearest start.

    Breadth-first search with the ``3^d - 1`` king moves, exact for the
    Chebyshev distance on a box. ``padded_shape``, ``strides``: ``(d,)`` int64;
    ``starts``: ``(s,)`` flat indices. Returns ``(n_padded,)`` int64, -1 if unreached.
    """
    d = padded_shape.size
    n = 1
    for a in range(d):
        n *= padded_shape[a]
    dist = np.full(n, -1, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    head = 0
    tail = 0
    for j in range(starts.size):
        s = starts[j]
        if dist[s] < 0:
            dist[s] = 0
            queue[tail] = s
            tail += 1
    coord = np.empty(d, dtype=np.int64)
    step = np.empty(d, dtype=np.int64)
    nmoves = 3**d
    while head < tail:
        f = queue[head]
        head += 1
        rem = f
        for a in range(d):
            coord[a] = rem // strides[a]
            rem -= coord[a] * strides[a]
        for m in range(nmoves):
            rem = m
            ok = True
            g = 0
            for a in range(d - 1, -1, -1):
                step[a] = rem % 3 - 1
                rem //= 3
                c = coord[a] + step[a]
                if c < 0 or c >= padded_shape[a]:
                    ok = False
                g += c * strides[a]
            if ok and dist[g] < 0:
                dist[g] = dist[f] + 1
                queue[tail] = g
                tail += 1
    return dist
