"""Sliding-window box sums for the frame sweep (1D and 2D).

Within one frame every element reads the same frozen configuration, so the
neighbour sums of elements that sit next to each other share most of their
terms. A frame is cut once per segment into *runs*: maximal straight lines of
consecutive elements, along the last axis where an element has a neighbour of
its frame there, else along the first axis. Along a run of direction ``s``
(flat stride) with cross direction ``t``:

- the *line sums* ``C_m(p) = sum_{|b| <= m} x[p + b t]`` are built nested,
  ``C_m = C_(m-1) + x[p - m t] + x[p + m t]`` (``2r`` additions per point);
- the box sum of radius ``m`` is ``2m + 1`` consecutive line sums. For m >= 3
  it slides, ``B_m(i+1) = B_m(i) + (C_m(i+1+m) - C_m(i-m))`` (two additions per
  element); for m = 1, 2 the ``2m`` additions are written out, because they
  vectorise along the run while a sliding sum is one chain of dependent
  additions, bound by their latency (on the machines measured, the direct
  form is faster up to m = 2).

That is ``2r + 3`` (r >= 3) or ``4r + 1`` (r = 1, 2: 5 and 9) additions per
element and coordinate for the plain ball, instead of the ``(2r+1)^2`` of a
direct sum (9 and 25).

The neighbourhood is any linear combination of box sums: with coefficients
``c_1..c_r`` the centroid is ``sum_m c_m (B_m - x_k) / sum_m c_m ((2m+1)^d - 1)``.
The plain ball is ``c_r = 1`` (others 0); a ball with ring weights
``w_1..w_r`` is ``c_m = w_m - w_(m+1)`` (``w_(r+1) = 0``); the ring of radius
``r`` alone is ``c_r = 1, c_(r-1) = -1``.

Runs are capped at :data:`RUN_MAX` elements, so the rounding of a sliding sum
never builds up along a long row, and the cut of a frame into runs never
depends on how many threads sweep it (every run is always summed the same way:
results are deterministic whatever the thread count or chunk size).

Only positions are read here; elements with broken bonds are recomputed slot
by slot by the caller after the runs of a frame are done.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types, uint64
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = [
    "RUN_MAX",
    "unit_ball_coefficients",
    "weights_to_coefficients",
    "coefficient_norm",
    "frame_runs",
    "sweep_runs",
    "THREAD_MIN_FRAME",
    "split_runs",
    "helper",
    "post",
    "finish",
]

#: longest run; longer lines of a frame are cut into pieces of at most this many elements
RUN_MAX = 128


def unit_ball_coefficients(r: int) -> np.ndarray:
    """Box coefficients of the plain ball of radius ``r``: ``(r,)`` float64, ``c_r = 1``."""
    c = np.zeros(int(r))
    c[-1] = 1.0
    return c


def weights_to_coefficients(weights) -> np.ndarray:
    """Box coefficients ``c_m = w_m - w_(m+1)`` of a ball with ring weights ``w_1..w_r``."""
    w = np.asarray(weights, dtype=np.float64)
    return w - np.append(w[1:], 0.0)


def coefficient_norm(coef: np.ndarray, dim: int) -> float:
    """``sum_m c_m ((2m+1)^d - 1)``: the total slot weight of the neighbourhood."""
    m = np.arange(1, len(coef) + 1)
    return float(np.dot(coef, (2 * m + 1) ** dim - 1))


def _runs_1d(el: np.ndarray, fr: np.ndarray, along: int) -> tuple[np.ndarray, ...]:
    """Maximal runs of ``el`` (sorted by (fr, el)) with step ``along``: (start, length, frame)."""
    brk = np.ones(el.size, dtype=bool)
    brk[1:] = (np.diff(el) != along) | (np.diff(fr) != 0)
    first = np.flatnonzero(brk)
    length = np.diff(np.append(first, el.size))
    return el[first], length, fr[first]


def frame_runs(
    order: np.ndarray, fstart: np.ndarray, strides: np.ndarray, run_max: int = RUN_MAX
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Cut frames ``1 ..`` of a segment into runs (frame 0, the pseudo-leaders, is left out).

    Parameters
    ----------
    order : (n_upd,) int64
        Flat padded indices, frame by frame (``order[fstart[f]:fstart[f+1]]``).
    fstart : (n_frames + 1,) int64
    strides : (d,) int64
        Flat strides of the padded array (d = 1 or 2).
    run_max : int

    Returns
    -------
    (order2, runs, rstart) or None for d > 2
        ``order2`` holds the same frames with each frame's elements laid out run
        after run; ``runs`` is ``(n_runs, 5)`` int64: first flat index, length,
        flat step along the run, flat step across it (0 in 1D), offset of the
        run's first element from its frame's start in ``order2``;
        ``runs[rstart[f]:rstart[f+1]]`` are the runs of frame ``f``.
    """
    d = len(strides)
    if d > 2:
        return None
    order = np.asarray(order, dtype=np.int64)
    fstart = np.asarray(fstart, dtype=np.int64)
    nfr = fstart.size - 1
    counts = np.diff(fstart)
    fr_of = np.repeat(np.arange(nfr, dtype=np.int64), counts)
    keep = fr_of >= 1
    el, fr = order[keep], fr_of[keep]
    srt = np.lexsort((el, fr))
    el, fr = el[srt], fr[srt]
    row = int(strides[0]) if d == 2 else 0
    h0, hn, hf = _runs_1d(el, fr, 1)
    if d == 2:
        lone = np.repeat(hn == 1, hn)  # elements with no frame neighbour along the last axis
        h0, hn, hf = h0[hn > 1], hn[hn > 1], hf[hn > 1]
        sel, sfr = el[lone], fr[lone]
        vs = np.lexsort((sel // row, sel % row, sfr))
        v0, vn, vf = _runs_1d(sel[vs], sfr[vs], row)
    else:
        v0 = vn = vf = np.zeros(0, dtype=np.int64)
    start = np.concatenate([h0, v0])
    length = np.concatenate([hn, vn])
    frame = np.concatenate([hf, vf])
    along = np.concatenate([np.ones(h0.size, np.int64), np.full(v0.size, row, np.int64)])
    across = np.concatenate([np.full(h0.size, row, np.int64), np.ones(v0.size, np.int64)])
    if d == 1:
        across[:] = 0
    # cap the length: piece p of a run starts p * run_max elements further on
    npiece = (length + run_max - 1) // run_max
    rep = np.repeat(np.arange(start.size), npiece)
    piece = np.arange(rep.size) - np.repeat(np.cumsum(npiece) - npiece, npiece)
    start = start[rep] + piece * run_max * along[rep]
    length = np.minimum(length[rep] - piece * run_max, run_max)
    frame, along, across = frame[rep], along[rep], across[rep]
    # runs of a frame together, in a fixed order (lines along the last axis first)
    rs = np.lexsort((start, along, frame))
    start, length, frame, along, across = (a[rs] for a in (start, length, frame, along, across))
    rstart = np.searchsorted(frame, np.arange(nfr + 1)).astype(np.int64)
    first_of_frame = np.cumsum(length) - length
    offset = first_of_frame - first_of_frame[rstart[frame]] if frame.size else first_of_frame
    runs = np.stack([start, length, along, across, offset], axis=1).astype(np.int64)
    within = np.arange(length.sum()) - np.repeat(first_of_frame, length)
    order2 = order.copy()
    order2[fstart[1] :] = np.repeat(start, length) + within * np.repeat(along, length)
    return order2, np.ascontiguousarray(runs), rstart


@njit(cache=True, nogil=True, inline="always")
def _plain1(xs, k0, n, s, t, o, w, tmp, cbuf):
    """One run of the 2D ball of radius 1: line sums, then boxes of three of them."""
    z = uint64(0)
    one = uint64(1)
    if s == 1:
        for c in range(uint64(2)):
            base = k0 - one
            for j in range(n + uint64(2)):
                cbuf[c, z, j] = xs[c, base - t + j] + xs[c, base + j] + xs[c, base + t + j]
        for c in range(uint64(2)):
            for i in range(n):
                bx = cbuf[c, z, i] + cbuf[c, z, i + one] + cbuf[c, z, i + uint64(2)]
                tmp[c, o + i] = (bx - xs[c, k0 + i]) * w
        return
    for c in range(uint64(2)):
        p = k0 - s
        for j in range(n + uint64(2)):
            cbuf[c, z, j] = xs[c, p - t] + xs[c, p] + xs[c, p + t]
            cbuf[c, one, j] = xs[c, p]
            p += s
    for c in range(uint64(2)):
        for i in range(n):
            bx = cbuf[c, z, i] + cbuf[c, z, i + one] + cbuf[c, z, i + uint64(2)]
            tmp[c, o + i] = (bx - cbuf[c, one, i + one]) * w


@njit(cache=True, nogil=True, inline="always")
def _plain2(xs, k0, n, s, t, o, w, tmp, cbuf):
    """One run of the 2D ball of radius 2: line sums, then boxes of five of them."""
    z = uint64(0)
    one = uint64(1)
    two = uint64(2)
    t2 = t + t
    if s == 1:
        for c in range(two):
            base = k0 - two
            for j in range(n + uint64(4)):
                lx = xs[c, base - t2 + j] + xs[c, base - t + j] + xs[c, base + j]
                cbuf[c, z, j] = lx + xs[c, base + t + j] + xs[c, base + t2 + j]
        for c in range(two):
            for i in range(n):
                bx = cbuf[c, z, i] + cbuf[c, z, i + one] + cbuf[c, z, i + two]
                bx += cbuf[c, z, i + uint64(3)] + cbuf[c, z, i + uint64(4)]
                tmp[c, o + i] = (bx - xs[c, k0 + i]) * w
        return
    for c in range(two):
        p = k0 - s - s
        for j in range(n + uint64(4)):
            lx = xs[c, p - t2] + xs[c, p - t] + xs[c, p]
            cbuf[c, z, j] = lx + xs[c, p + t] + xs[c, p + t2]
            cbuf[c, one, j] = xs[c, p]
            p += s
    for c in range(two):
        for i in range(n):
            bx = cbuf[c, z, i] + cbuf[c, z, i + one] + cbuf[c, z, i + two]
            bx += cbuf[c, z, i + uint64(3)] + cbuf[c, z, i + uint64(4)]
            tmp[c, o + i] = (bx - cbuf[c, one, i + two]) * w


@njit(cache=True, nogil=True)
def sweep_runs(xs, runs, a, b, coef, inv, tmp, cbuf):
    """Centroids of the elements of runs ``a .. b-1`` into ``tmp[c, offset + i]``.

    Two passes per run and coordinate. Line sums: ``cbuf[c, 0, j] = x(p_j)``,
    ``cbuf[c, m, j] = C_m(p_j)`` on the ``n + 2r`` points ``p_j`` of the run's
    line, nested in the radius; along a row every pass is contiguous and
    vectorises. Boxes: ``B_m(i) = sum_{q <= 2m} C_m(i + r - m + q)``; for m = 1, 2
    written out (it vectorises, while a sliding chain would be bound by the
    latency of its additions), for m >= 3 the box slides (add the incoming
    line sum, drop the outgoing one). Indices are unsigned (a negative-index
    test per load costs more than the sum) and the body calls nothing (a call
    with array arguments costs reference counting, more than a short run).

    Parameters
    ----------
    xs : (d, n_padded) float64, d = 1 or 2 (read only)
    runs : (n_runs, 5) int64, see :func:`frame_runs`
    coef : (r,) float64 box coefficients ``c_1..c_r``
    inv : float, ``1 / sum_m c_m ((2m+1)^d - 1)``
    tmp : (d, >= frame size) float64, output
    cbuf : (d, r + 1, >= RUN_MAX + 2 r) float64 scratch (line sums per radius)
    """
    d = xs.shape[0]
    nr = coef.size
    nz = 0
    csum = 0.0
    for m in range(nr):
        if coef[m] != 0.0:
            nz += 1
            csum += coef[m]
    z = uint64(0)
    one = uint64(1)
    ur = uint64(nr)
    mone = 0
    for m in range(nr):
        if coef[m] != 0.0:
            mone = m + 1
    w = coef[mone - 1] * inv
    plain = d == 2 and nz == 1 and mone <= 2  # the ball of radius 1 or 2: written out
    for u in range(a, b):
        k0 = uint64(runs[u, 0])
        n = uint64(runs[u, 1])
        s = uint64(runs[u, 2])
        t = uint64(runs[u, 3])
        o = uint64(runs[u, 4])
        if plain and mone == 1:
            _plain1(xs, k0, n, s, t, o, w, tmp, cbuf)
            continue
        if plain:
            _plain2(xs, k0, n, s, t, o, w, tmp, cbuf)
            continue
        base = k0 - ur * s
        nl = n + ur + ur
        for c in range(uint64(d)):
            # line sums
            if d == 1:
                p = base
                for j in range(nl):
                    cbuf[c, z, j] = xs[c, p]
                    p += s
            elif s == 1:
                for j in range(nl):
                    cbuf[c, z, j] = xs[c, base + j]
                for m in range(one, ur + one):
                    if coef[m - one] == 0.0:
                        continue
                    if m == 1:
                        lo = base - t
                        hi = base + t
                        for j in range(nl):
                            cbuf[c, one, j] = xs[c, lo + j] + xs[c, base + j] + xs[c, hi + j]
                        continue
                    for j in range(nl):
                        cbuf[c, m, j] = cbuf[c, z, j]
                    for q in range(one, m + one):
                        lo = base - q * t
                        hi = base + q * t
                        for j in range(nl):
                            cbuf[c, m, j] += xs[c, lo + j] + xs[c, hi + j]
            else:
                p = base
                for j in range(nl):
                    acc = xs[c, p]
                    cbuf[c, z, j] = acc
                    for m in range(one, ur + one):
                        acc += xs[c, p - m * t] + xs[c, p + m * t]
                        cbuf[c, m, j] = acc
                    p += s
        # boxes (all line sums first: a load that spans two fresh stores waits for them)
        for c in range(uint64(d)):
            if nz > 1:
                for i in range(n):
                    tmp[c, o + i] = -csum * cbuf[c, z, ur + i]
            for m in range(one, ur + one):
                cm = coef[m - one]
                if cm == 0.0:
                    continue
                lev = m if d == 2 else z
                j0 = ur - m
                if nz == 1 and m == 1:
                    w = cm * inv
                    for i in range(n):
                        bx = cbuf[c, lev, j0 + i] + cbuf[c, lev, j0 + i + 1]
                        bx += cbuf[c, lev, j0 + i + 2]
                        tmp[c, o + i] = (bx - cbuf[c, z, ur + i]) * w
                elif nz == 1 and m == 2:
                    w = cm * inv
                    for i in range(n):
                        bx = cbuf[c, lev, j0 + i] + cbuf[c, lev, j0 + i + 1]
                        bx += cbuf[c, lev, j0 + i + 2] + cbuf[c, lev, j0 + i + 3]
                        bx += cbuf[c, lev, j0 + i + 4]
                        tmp[c, o + i] = (bx - cbuf[c, z, ur + i]) * w
                elif m <= 2:
                    for i in range(n):
                        bx = 0.0
                        for q in range(m + m + one):
                            bx += cbuf[c, lev, j0 + i + q]
                        tmp[c, o + i] += cm * bx
                else:  # sliding box
                    w = m + m + one
                    bx = 0.0
                    for q in range(w):
                        bx += cbuf[c, lev, j0 + q]
                    last = n - one
                    if nz == 1:
                        wi = cm * inv
                        for i in range(last):
                            tmp[c, o + i] = (bx - cbuf[c, z, ur + i]) * wi
                            bx += cbuf[c, lev, j0 + i + w] - cbuf[c, lev, j0 + i]
                        tmp[c, o + last] = (bx - cbuf[c, z, ur + last]) * wi
                    else:
                        for i in range(last):
                            tmp[c, o + i] += cm * bx
                            bx += cbuf[c, lev, j0 + i + w] - cbuf[c, lev, j0 + i]
                        tmp[c, o + last] += cm * bx
            if nz > 1:
                for i in range(n):
                    tmp[c, o + i] *= inv


# ---------------------------------------------------------------- two threads
# A frame that is large enough is swept by two threads: the caller takes the
# runs before ``rsplit[f]``, a helper thread the rest. The helper is started
# once per compiled call (``run_segment``) and waits for work by spinning on a
# control array: ``ctl[0]`` is the number of the last job posted (-1: stop),
# ``ctl[8]`` the job's frame, ``ctl[16]`` the number of the last job the
# helper finished, ``ctl[24]`` the last job claimed (separate cache lines).
# Whoever claims a job first sweeps it: the caller takes its own job back when
# the helper has not started it. Each run is summed the same way whichever
# thread takes it, so results do not depend on the thread count.

#: a frame of at least this many elements is shared with the helper thread
THREAD_MIN_FRAME = 2048


@intrinsic
def _load_acquire(typingctx, arr, idx):
    sig = types.int64(arr, idx)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]])
        return builder.load_atomic(ptr, "acquire", 8)

    return sig, codegen


@intrinsic
def _store_release(typingctx, arr, idx, val):
    sig = types.void(arr, idx, val)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]])
        builder.store_atomic(args[2], ptr, "release", 8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _claim(typingctx, arr, idx, job):
    """Atomically ``arr[idx]: job - 1 -> job``; True for the one thread that did it."""
    sig = types.boolean(arr, idx, job)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]])
        prev = builder.sub(args[2], ir.Constant(args[2].type, 1))
        res = builder.cmpxchg(ptr, prev, args[2], "acq_rel", "acquire")
        return builder.extract_value(res, 1)

    return sig, codegen


@njit(cache=True, nogil=True)
def post(ctl, job, f):
    """Offer the helper's share of frame ``f`` as job number ``job``."""
    ctl[8] = f
    _store_release(ctl, 0, job)


@njit(cache=True, nogil=True)
def finish(ctl, job, xs, runs, a, b, coef, inv, tmp, cbuf):
    """After the caller's share: take job ``job`` back if the helper has not claimed it
    (a helper that is not running costs nothing then), else wait until it is done."""
    if _claim(ctl, 24, job):
        sweep_runs(xs, runs, a, b, coef, inv, tmp, cbuf)
        return
    while _load_acquire(ctl, 16) != job:
        pass


@njit(cache=True, nogil=True)
def helper(ctl, xs, runs, rstart, rsplit, coef, inv, tmp, cbuf):
    """The helper thread's loop: claim and sweep runs ``rsplit[f] .. rstart[f+1]-1`` of
    each posted frame ``f``; returns when ``ctl[0] < 0``."""
    seen = 0
    while True:
        job = _load_acquire(ctl, 0)
        if job < 0:
            return
        if job == seen:
            continue
        seen = job
        f = ctl[8]
        if _claim(ctl, 24, job):
            sweep_runs(xs, runs, rsplit[f], rstart[f + 1], coef, inv, tmp, cbuf)
            _store_release(ctl, 16, job)


def split_runs(runs: np.ndarray, rstart: np.ndarray, min_frame: int) -> np.ndarray:
    """``rsplit``: per frame, the first run left to the helper (``rstart[f+1]``: none).

    Frames of at least ``min_frame`` elements are cut where half their elements
    are done; smaller frames stay with the caller.
    """
    nfr = rstart.size - 1
    rsplit = rstart[1:].copy()
    for f in range(nfr):
        a, b = int(rstart[f]), int(rstart[f + 1])
        if b - a < 2:
            continue
        sizes = runs[a:b, 1]
        total = int(sizes.sum())
        if total < min_frame:
            continue
        rsplit[f] = a + int(np.searchsorted(np.cumsum(sizes), total / 2.0)) + 1
        rsplit[f] = min(rsplit[f], b - 1)
    return rsplit.astype(np.int64)
